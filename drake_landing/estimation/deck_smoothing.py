"""Station keeping independent of a moving deck's oscillation, pure (no Drake): the
relative-state estimator's cue placed in the odometry frame and smoothed, seen from where
the UAV is now (``controller.deck_filter_s``, ``heave_filter_s``)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_landing.perception.cue_pose import I

# State: [initialized, cue x, y (odometry frame, m), its velocity vx, vy (m/s), the cue
# height's mean (m), the last height (m), its rate, smoothed (m/s)].
STATE_SIZE = 8
# The heave rate's smoothing (s): two frames, against the estimate's noise.
HEAVE_RATE_FILTER_S = 0.2


@dataclass(frozen=True)
class DeckSmoothing:
    """Time constants (s) of the horizontal (alpha-beta: a steady course passes without lag)
    and vertical (first order) smoothing; 0 turns an axis off."""
    horizontal_s: float
    vertical_s: float
    period_s: float
    camera_forward_m: float  # the camera ahead of the UAV's centre

    @property
    def active(self) -> bool:
        return self.horizontal_s > 0 or self.vertical_s > 0


def alpha_beta_gains(period_s: float, time_constant_s: float) -> tuple[float, float]:
    """The critically damped alpha-beta tracker (discounted least squares) with memory
    time_constant_s: a constant-velocity course is followed without lag."""
    lam = math.exp(-period_s / time_constant_s)
    return 1.0 - lam * lam, (1.0 - lam) ** 2


def deck_heave(state: np.ndarray) -> np.ndarray:
    """[the cue's height above its mean (m), its rate (m/s)]: the deck's heave where the
    cue stands (NaN before the first estimate)."""
    if state[0] < 0.5:
        return np.full(2, np.nan)
    return np.array([state[6] - state[5], state[7]])


def smooth(params: DeckSmoothing, state: np.ndarray, cue_pose: np.ndarray, uav_xy, uav_z,
           uav_yaw, platform_velocity_xy=(0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
    """(new state, the cue pose to fly on) for one tick. A valid estimate places the cue in
    the odometry frame from the UAV's own place there (uav_xy dead-reckoned, uav_z its
    altitude) and heading; the smoothed place, seen from where the UAV is now, gives fwd,
    side and vert. Without a valid estimate the track coasts and the pose passes through.
    platform_velocity_xy: where the track's velocity starts (the platform's, frame O)."""
    new = np.asarray(state, float).copy()
    out = np.array(cue_pose, float)
    T = params.period_s
    valid = cue_pose[I["valid"]] > 0.5 and bool(np.all(np.isfinite(cue_pose[1:5])))
    if not valid:
        if new[0] > 0.5:
            new[1:3] += new[3:5] * T
        return new, out
    psi = float(uav_yaw + cue_pose[I["yaw"]])  # the cue normal's heading
    ahead = np.array([math.cos(psi), math.sin(psi)])
    right = np.array([math.sin(psi), -math.cos(psi)])
    cam = np.asarray(uav_xy, float) + params.camera_forward_m * np.array(
        [math.cos(uav_yaw), math.sin(uav_yaw)])
    cue_xy = cam + cue_pose[I["fwd"]] * ahead + cue_pose[I["side"]] * right
    cue_z = float(uav_z - cue_pose[I["vert"]])  # the camera's mount offset cancels
    if new[0] < 0.5:
        new[:] = (1.0, cue_xy[0], cue_xy[1], *platform_velocity_xy, cue_z, cue_z, 0.0)
    else:
        rate = (cue_z - new[6]) / T
        new[7] += (1.0 - math.exp(-T / HEAVE_RATE_FILTER_S)) * (rate - new[7])
        new[6] = cue_z
        if params.horizontal_s > 0:
            alpha, beta = alpha_beta_gains(T, params.horizontal_s)
            predicted = new[1:3] + new[3:5] * T
            residual = cue_xy - predicted
            new[1:3] = predicted + alpha * residual
            new[3:5] += beta / T * residual
        else:
            new[1:3], new[3:5] = cue_xy, 0.0
        if params.vertical_s > 0:
            new[5] += (1.0 - math.exp(-T / params.vertical_s)) * (cue_z - new[5])
        else:
            new[5] = cue_z
    d = new[1:3] - cam
    out[I["fwd"]], out[I["side"]] = float(d @ ahead), float(d @ right)
    out[I["vert"]] = float(uav_z - new[5])
    return new, out
