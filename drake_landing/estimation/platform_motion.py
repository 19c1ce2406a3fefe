"""What the controllers read from the relative-state filter's state (pure numpy): the
platform's motion in the UAV's heading frame and the spread of the rates the landing
predictor extrapolates with."""

from __future__ import annotations

import math

import numpy as np

from drake_landing.common.named_vector import named_vector
from drake_landing.estimation import relative_state as rs

# What platform_motion gives: the platform's velocity, turn rate and acceleration in the
# UAV's heading frame, and its velocity relative to the UAV.
PlatformMotion = named_vector("PlatformMotion", [
    "v_forward", "v_left", "turn_rate", "a_forward", "a_left", "relative_v_forward",
    "relative_v_left"], spans={"velocity": ("v_forward", "v_left")})
MOTION_SIZE = PlatformMotion.size
TURN_RATE_INDEX = PlatformMotion.index_of("turn_rate")

# The predicted cue while it is lost: whether it is trusted, where (fwd, side m, yaw rad),
# the platform's velocity (forward, left m/s) and the spread the landing predictor allows
# for (sigma of the relative forward velocity, of the platform velocity's left part).
CuePrediction = named_vector("CuePrediction", [
    "trusted", "fwd", "side", "yaw", "platform_v_forward", "platform_v_left",
    "relative_v_forward_sigma", "platform_v_left_sigma"],
    spans={"platform_v": ("platform_v_forward", "platform_v_left"),
           "sigmas": ("relative_v_forward_sigma", "platform_v_left_sigma")})
# The cue's height above its mean (m) and its rate (m/s): the filter's wave.
DeckHeave = named_vector("DeckHeave", ["height_m", "rate_mps"])


def rate_uncertainty(params: rs.KfParams, x: np.ndarray, P: np.ndarray, uav_yaw: float
                     ) -> tuple[float, float]:
    """(sigma of the cue's forward velocity relative to the UAV, of the platform's velocity
    across the UAV's heading), m/s, with the odometry heading's noise they are resolved at:
    the spread of the rates the landing predictor extrapolates the touchdown with."""
    d, v = x[rs.HEADING] - uav_yaw, x[rs.SPEED]
    forward = np.zeros(rs.N)  # of v cos(heading - yaw) less the UAV's own forward velocity
    forward[[rs.SPEED, rs.HEADING, rs.UVX, rs.UVY]] = (
        math.cos(d), -v * math.sin(d), -math.cos(uav_yaw), -math.sin(uav_yaw))
    left = np.zeros(rs.N)  # of v sin(heading - yaw), the platform's velocity to the UAV's left
    left[[rs.SPEED, rs.HEADING]] = math.sin(d), v * math.cos(d)
    yaw_var = params.odometry_yaw_sigma_rad ** 2
    var_f = float(forward @ P @ forward) + (v * math.sin(d)) ** 2 * yaw_var
    var_l = float(left @ P @ left) + (v * math.cos(d)) ** 2 * yaw_var
    return math.sqrt(max(var_f, 0.0)), math.sqrt(max(var_l, 0.0))


def platform_motion(x: np.ndarray, uav_yaw: float) -> np.ndarray:
    """[velocity forward, left (m/s), turn rate (rad/s), acceleration forward, left (m/s^2),
    velocity relative to the UAV forward, left (m/s)] of the platform's turning point (the
    pad: where the UAV lands) in the UAV's heading frame. The relative velocity is the
    filter's own difference: its errors in the platform's and the UAV's velocity are
    correlated (the position track observes the difference), so it is better known than
    the platform's velocity less any other estimate of the UAV's."""
    c, s = math.cos(x[rs.HEADING] - uav_yaw), math.sin(x[rs.HEADING] - uav_yaw)
    v, a, w = x[rs.SPEED], x[rs.ACCEL], x[rs.TURN]
    cu, su = math.cos(uav_yaw), math.sin(uav_yaw)
    u_fwd, u_left = cu * x[rs.UVX] + su * x[rs.UVY], -su * x[rs.UVX] + cu * x[rs.UVY]
    return np.array([v * c, v * s, w, a * c - v * w * s, a * s + v * w * c,
                     v * c - u_fwd, v * s - u_left])

