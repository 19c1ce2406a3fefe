# The paper's Case 2: the platform drives straight at 8.5 m/s, close to the UAV's top speed,
# so the pitch command saturates and limits the authority of the other axes.
duration_s: 60.0
platform:
  kind: straight
  speed_mps: 8.5
  accel_mps2: 1.0
landing:
  threshold_m: 0.15
