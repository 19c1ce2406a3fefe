# The paper's Case 4 twice as fast: the platform drives a circle (left turn, 8 m radius) at
# 2 m/s: a lateral acceleration of 0.5 m/s^2, a heading rate of 0.25 rad/s.
duration_s: 60.0
platform:
  kind: circle
  speed_mps: 2.0
  accel_mps2: 1.0
  circle_radius_m: 8.0
landing:
  threshold_m: 0.15
