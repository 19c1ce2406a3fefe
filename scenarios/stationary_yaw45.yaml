# A stationary platform with the UAV starting yawed 45 degrees away from the cue's heading:
# exercises the yaw gain schedule (level 1 above 15 deg) and the scanning mode.
duration_s: 30.0
platform:
  kind: stationary
  speed_mps: 0.0
landing:
  threshold_m: 0.15
initial:
  forward_m: -3.0
  side_m: 1.5
  yaw_deg: 45.0
