"""Collision avoidance by stopping distance (pure): whether the UAV, braking at its tilt
limit after its reaction time, stops short of the cue while the platform goes on
decelerating as estimated; and when it cannot, the escape: brake and climb over the board.

A vehicle braking hard in front of a UAV hovering a metre behind its board closes the gap
faster than the UAV's tilt can follow (25 deg of tilt decelerates 4.6 m/s^2, and the
attitude takes a fifth of a second to get there): from a platform braking at 4 m/s^2 or
more the board comes at the UAV whatever it does horizontally. The way out is up, as a
pilot would go: the board is 0.7 m tall, the UAV climbs that in about 0.4 s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.estimation.platform_motion import PlatformMotion

# The prediction's time grid (s): long enough for a platform at 8.5 m/s braking at 1 m/s^2
# to be overtaken or left behind, fine enough for a tenth of a second of reaction.
HORIZON_S, STEP_S = 4.0, 0.02
_T = np.arange(0.0, HORIZON_S + STEP_S / 2, STEP_S)


@dataclass(frozen=True)
class EscapeParams:
    """From the scenario: the UAV's braking limit and reaction, and the board's geometry."""
    margin_m: float  # least predicted gap accepted (controller.escape_margin_m; 0: off)
    brake_mps2: float  # the deceleration at the tilt limit, g tan(max tilt)
    reaction_s: float  # until that deceleration: the attitude loop's time constant + a frame
    front_m: float  # the UAV's nose ahead of the camera (the gap is fwd less this)
    clear_vert_m: float  # camera above the board's centre at which the UAV is above it

    @property
    def on(self) -> bool:
        return self.margin_m > 0


def least_gap_m(gap_m: float, platform_speed_mps: float, platform_accel_mps2: float,
                uav_speed_mps: float, brake_mps2: float, reaction_s: float,
                uav_decel_mps2: float = 0.0) -> float:
    """The least gap (m) between the UAV's nose and the board ahead if the UAV keeps its
    present deceleration uav_decel_mps2 for reaction_s and then brakes at brake_mps2 until
    it moves no faster than the platform, while the platform keeps its acceleration (a
    deceleration until it stops). Speeds are along the board's normal (the approach),
    forward positive."""
    vp = platform_speed_mps + platform_accel_mps2 * _T
    if platform_accel_mps2 < 0:
        vp = np.maximum(vp, min(platform_speed_mps, 0.0))
    now = min(uav_decel_mps2, brake_mps2)
    vu = uav_speed_mps - now * np.minimum(_T, reaction_s) - brake_mps2 * np.maximum(
        _T - reaction_s, 0.0)
    closing = vu - vp
    # The gap shrinks until the braking UAV has slowed to the platform's speed, then no
    # more (it follows the platform from there).
    stop = np.flatnonzero((closing <= 0.0) & (_T >= reaction_s))
    end = int(stop[0]) + 1 if stop.size else len(_T)
    shrink = np.concatenate([[0.0], np.cumsum(0.5 * (closing[1:end] + closing[:end - 1])
                                              * STEP_S)])
    return float(gap_m - max(shrink.max(), 0.0))


def must_escape(params: EscapeParams, fwd_m: float, platform_motion, uav_forward_mps: float,
                uav_pitch_rad: float = 0.0) -> bool:
    """Whether the board would come within margin_m: fwd_m the camera's distance to the
    board, platform_motion the relative-state filter's (its forward velocity and
    acceleration in the UAV's heading frame), uav_forward_mps and uav_pitch_rad the UAV's
    own (pitched up, it already decelerates at g tan(-pitch))."""
    if not params.on or platform_motion is None or not all(
            math.isfinite(float(v)) for v in platform_motion[:5]):
        return False
    motion = PlatformMotion(platform_motion)
    return least_gap_m(fwd_m - params.front_m, float(motion.v_forward),
                       float(motion.a_forward), uav_forward_mps, params.brake_mps2,
                       params.reaction_s, GRAVITY_MPS2 * math.tan(-uav_pitch_rad)
                       ) < params.margin_m


def escape_throttle_pct(params: EscapeParams, vert_m: float) -> float:
    """Full climb until the UAV is above the board (vert_m: the camera above its centre),
    then hold the altitude."""
    return 100.0 if vert_m < params.clear_vert_m else 0.0
