"""The touchdown a descent onto a heaving deck would make, predicted from the wave filter's
heave (pure, no Drake): what the landing's window and its wave-off decide on.

The deck's heave ahead is the wave filter's own model of it, a damped resonator at the
encounter period started from its estimate (about one descent ahead it keeps the sea's
phase: ``analysis/deck_prediction.py``); the UAV's descent is the autopilot's first-order
vertical loop commanded the landing's rate plus the ridden fraction of the deck's
predicted rate, the loop :func:`.flight_modes.descent_profile` integrates.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from drake_landing.common.constants import GRAVITY_MPS2


def vertical_loop_accel_mps2(gain_per_s: float, vz_command_mps: float, vz_mps: float) -> float:
    """The autopilot's vertical loop: acceleration gain (vz_cmd - vz), up positive, no lower
    than -g (the rotors cannot pull the UAV down)."""
    return max(gain_per_s * (vz_command_mps - vz_mps), -GRAVITY_MPS2)


@dataclass(frozen=True)
class DescentModel:
    """A controlled descent riding a fraction of the deck's heave."""
    vz_command_mps: float  # the landing's descent rate (negative: down)
    gain_per_s: float  # the autopilot's vertical-speed gain
    follow_fraction: float  # of the deck's heave rate, added to the command
    wave_period_s: float  # the wave filter's resonator
    wave_damping: float


def predicted_touchdown(model: DescentModel, gap_m: float, uav_vz_mps: float,
                        heave_m: float, heave_rate_mps: float, horizon_s: float = 3.0,
                        dt_s: float = 0.01) -> tuple[float, float]:
    """(time to contact (s), closing speed at contact (m/s, positive closing)) of the
    descent from now: the UAV's underside gap_m above the deck, descending at uav_vz_mps (up
    positive), the deck heave_m above its mean and rising at heave_rate_mps. (inf, NaN)
    without contact within horizon_s."""
    w = 2.0 * math.pi / model.wave_period_s
    z, v, vz, gap, t = heave_m, heave_rate_mps, uav_vz_mps, gap_m, 0.0
    while t < horizon_s:
        # Semi-implicit Euler: the resonator keeps its energy over a few periods.
        v += (-w * w * z - 2.0 * model.wave_damping * w * v) * dt_s
        z += v * dt_s
        vz += vertical_loop_accel_mps2(
            model.gain_per_s, model.vz_command_mps + model.follow_fraction * v, vz) * dt_s
        gap += (vz - v) * dt_s
        t += dt_s
        if gap <= 0.0:
            return t, v - vz
    return math.inf, math.nan
