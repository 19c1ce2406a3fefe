"""The camera frame's noise as the relative-state filter models it, the planar ambiguity's
other branch of a frame and which branch a track restarts on (pure numpy)."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from drake_landing.estimation.relative_state import KfParams


def wrap(angle: float) -> float:
    """An angle in [-pi, pi)."""
    return (angle + math.pi) % math.tau - math.pi


def measurement_noise(params: KfParams, z) -> np.ndarray:
    """R (4 x 4) of a measured [fwd, side, vert, yaw]: independent errors in range r,
    bearing, vertical and the board's yaw, through fwd = r cos(phi), side = r sin(phi), with
    phi the board normal's angle to the line of sight (phi = board yaw - bearing)."""
    fwd, side = float(z[0]), float(z[1])
    r = math.hypot(fwd, side)
    phi = math.atan2(side, fwd)
    s_r = params.range_noise_m + params.range_noise_per_m2 * r * r
    s_b = params.bearing_noise_rad
    s_v = params.vert_noise_m + params.vert_noise_per_m2 * r * r
    s_y = params.yaw_noise_rad + params.yaw_noise_rad_per_m * r
    cphi, sphi = math.cos(phi), math.sin(phi)
    # d[fwd, side, vert, yaw] / d[range, bearing, vertical, board yaw]
    J = np.array([[cphi, r * sphi, 0.0, -r * sphi],
                  [sphi, -r * cphi, 0.0, r * cphi],
                  [0.0, 0.0, 1.0, 0.0],
                  [0.0, 0.0, 0.0, 1.0]])
    R = J @ np.diag([s_r * s_r, s_b * s_b, s_v * s_v, s_y * s_y]) @ J.T
    # The frame is placed at the odometry's heading, which has its own noise.
    R[3, 3] += params.odometry_yaw_sigma_rad ** 2
    return R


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
