# Beyond the paper: the small ship of ship_ss4_5mps under way at 5 m/s in sea state 6 (1/4
# Froude scale: a 40 m patrol vessel at 10 m/s in Hs 5 m, Tp 12.4 s seas from 30 deg off
# the port bow; the pad heaves 0.38 m and 0.79 m/s rms), the cue gyro-stabilised on the
# hangar face.
duration_s: 60.0  # the time-to-touchdown budget (p95) in a rough sea
platform:
  kind: ship
  speed_mps: 5.0
  sea_state: 6
  wave_from_deg: 30.0
  vehicle_length_m: 2.0  # the flight deck, from the stern
cue:
  forward_offset_m: 1.5  # on the hangar face, 6 m ahead of the spot at full scale
  height_m: 0.6
  stabilized: true
camera:
  height: 960  # 4:3 (the sensor's full height): a 54 deg vertical view for a heaving cue
initial:
  forward_m: -4.0
  side_m: 1.0
  altitude_m: 1.75
controller:
  hover_height_m: 0.6  # above the pad's mean height: clear of its heave
  deck_filter_s: 2.0  # hold station independent of the deck's surge and sway
  heave_filter_s: 4.0  # and of its heave
  approach_height_m: 0.4  # over the stern, not into it
  takeoff_altitude_m: 1.75
  landing_throttle_pct: -25.0  # 1 m/s: a controlled descent, not a drop
  landing_dwell_s: 0.5  # hold station inside the box,
  landing_predicted_fraction: 0.3  # well inside it,
  landing_predicted_max_fraction: 0.5
  # then descend riding 0.8 of the deck's heave (its rate fed forward, the tilt held
  # against the thrust's swings): the deck closes on the descent at a fifth of its rate,
  # so no lull is needed (controller.landing_quiet_heave_m), and the cue heaves a fifth
  # as much in the view
  heave_follow_fraction: 0.8
  lost_climb_altitude_m: 3.0
  # The gain schedule's near levels over the whole final approach (1.4 m from the cue).
  pitch_switch_m: [6.0, 2.0]
  roll_switch_m: 2.0
kalman:
  # A ship holds its course: its mean course's acceleration, turn and heading noise are
  # small (the deck's surge, sway and heave are the filter's wave states, kalman.deck_*).
  accel_sigma_mps2: 0.01
  turn_rate_sigma_rad_s: 0.01
  heading_sigma_rad_per_sqrt_s: 0.002
  vertical_sigma_mps: 0.02  # the mean height's vertical velocity
landing:
  threshold_m: 0.15
monte_carlo:
  initial_forward_m: [-5.0, -3.0]
  initial_side_m: [-1.5, 1.5]
  initial_yaw_deg: [-10.0, 10.0]
