# Both cues (guidance.kind fused): the forward camera on the vertical board brings the UAV
# from the paper's start (Table 2's straight 2 m/s); a second camera looking down reads the
# pad's AprilTag; the relative-state estimator fuses the two; the UAV flies the precision
# landing (descend while centred, search when lost).
duration_s: 60.0
platform:
  kind: straight
  speed_mps: 2.0
  accel_mps2: 1.0
guidance:
  kind: fused
landing:
  threshold_m: 0.15
