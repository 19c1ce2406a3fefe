# The paper's Case 3: the platform weaves in an S-pattern at 1 m/s (heading swings +-30 deg
# over a 20 m wavelength).
duration_s: 40.0
platform:
  kind: s_pattern
  speed_mps: 1.0
  accel_mps2: 1.0
  s_amplitude_deg: 30.0
  s_wavelength_m: 20.0
landing:
  threshold_m: 0.15
