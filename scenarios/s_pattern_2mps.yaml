# The paper's Case 3 twice as fast: the platform weaves in an S-pattern at 2 m/s (heading
# swings +-30 deg over a 20 m wavelength: a heading rate of up to 0.33 rad/s).
duration_s: 60.0
platform:
  kind: s_pattern
  speed_mps: 2.0
  accel_mps2: 1.0
  s_amplitude_deg: 30.0
  s_wavelength_m: 20.0
landing:
  threshold_m: 0.15
