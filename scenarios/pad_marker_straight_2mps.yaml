# The industry's way: a downward camera reads an AprilTag on the pad (a 0.6 m tag with a
# 0.12 m one nested for the last metre) and flies PX4's precision landing. The platform
# drives straight at 2 m/s (Table 2's); the UAV is handed over 5 m above the pad and up to
# 1.5 m off it, as a GNSS approach leaves it (it keeps the platform's speed).
duration_s: 60.0
platform:
  kind: straight
  speed_mps: 2.0
  accel_mps2: 1.0
guidance:
  kind: pad_marker
camera:
  pitch_deg: -90.0  # straight down, on the gimbal ...
  offset_forward_m: 0.0  # ... under the centre of mass, as on precision-landing rigs
initial:
  forward_m: -1.0
  side_m: 0.5
  altitude_m: 5.0
controller:
  takeoff_altitude_m: 5.0
landing:
  threshold_m: 0.15
monte_carlo:
  initial_forward_m: [-1.5, 1.5]
  initial_side_m: [-1.5, 1.5]
  initial_yaw_deg: [-10.0, 10.0]
