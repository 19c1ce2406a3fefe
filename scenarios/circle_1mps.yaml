# The paper's Case 4: the platform drives a circle (left turn, 8 m radius) at 1 m/s, turning
# more than 90 degrees before the UAV lands.
duration_s: 40.0
platform:
  kind: circle
  speed_mps: 1.0
  accel_mps2: 1.0
  circle_radius_m: 8.0
landing:
  threshold_m: 0.15
