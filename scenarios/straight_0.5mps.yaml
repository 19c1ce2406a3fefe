# The paper's Case 1: the platform drives straight at 0.5 m/s; the UAV starts on the ground
# 3 m behind and 1.5 m to the side of the pad centre.
duration_s: 30.0
platform:
  kind: straight
  speed_mps: 0.5
  accel_mps2: 1.0
landing:
  threshold_m: 0.15
initial:
  forward_m: -3.0
  side_m: 1.5
  yaw_deg: 0.0
