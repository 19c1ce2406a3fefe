# The pad marker (guidance.kind pad_marker, a downward camera) from the paper's start: on
# the ground 3 m behind and 1.5 m beside a pad at rest. Nothing is in view after take-off:
# the precision landing climbs to its search altitude (10 m, PX4's PLD_SRCH_ALT), finds the
# tag there and descends onto it.
duration_s: 60.0
platform:
  kind: stationary
  speed_mps: 0.0
guidance:
  kind: pad_marker
camera:
  pitch_deg: -90.0  # straight down, on the gimbal ...
  offset_forward_m: 0.0  # ... under the centre of mass, as on precision-landing rigs
landing:
  threshold_m: 0.15
