"""The planar ambiguity's other branch of a camera frame and which branch a track restarts
on (pure numpy)."""

from __future__ import annotations

import math

import numpy as np


def wrap(angle: float) -> float:
    """An angle in [-pi, pi)."""
    return (angle + math.pi) % math.tau - math.pi


def mirrored(z) -> np.ndarray:
    """The planar ambiguity's other branch of a measured [fwd, side, vert, yaw]: the same
    line of sight with the board's angle to it reversed (phi -> -phi): side changes sign,
    the yaw turns by -2 phi, fwd and vert stay."""
    fwd, side = float(z[0]), float(z[1])
    phi = math.atan2(side, fwd)
    return np.array([fwd, -side, z[2], wrap(z[3] - 2.0 * phi)])


def restart_branch(z, heading: float, heading_var: float, uav_yaw: float
                   ) -> tuple[np.ndarray, bool]:
    """(the branch of frame z to restart a track on, whether it is the mirror), against a
    prediction's platform heading (rad) and its variance: the solver's own branch unless the
    mirror's heading is nearer the prediction's by more than twice its spread (the heading
    drifts slowest of what a prediction holds; within its spread the choice would be a
    coin's, the solver's residual is not)."""
    zm = mirrored(z)
    sigma = math.sqrt(max(heading_var, 0.0))
    off, off_m = (abs(wrap(uav_yaw + m[3] - heading)) for m in (z, zm))
    if off_m + 2.0 * sigma < off:
        return zm, abs(math.atan2(z[1], z[0])) > math.radians(1.0)
    return np.asarray(z, float), False
