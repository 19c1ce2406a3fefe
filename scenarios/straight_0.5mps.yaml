# The paper's Case 1: platform driving straight at 0.5 m/s, UAV 1.5 m to the side.
platform:
  kind: straight
  speed_mps: 0.5
