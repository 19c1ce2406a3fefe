# Table 2 of the paper: the platform drives straight at 6 m/s.
duration_s: 60.0
platform:
  kind: straight
  speed_mps: 6.0
  accel_mps2: 1.0
landing:
  threshold_m: 0.15
