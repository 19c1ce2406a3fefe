"""Physical constants shared by the blocks."""

GRAVITY_MPS2 = 9.81  # standard gravity, m/s^2
