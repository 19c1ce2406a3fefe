"""The flight mode logic, pure (no Drake): which commands the PID flies and which are
replaced, decided once per 0.1 s tick.

Modes (the paper's, plus the take-off that precedes them):

- ``TAKEOFF``: climb on the UAV's own altitude sensing to the take-off altitude;
- ``SCANNING``: no valid cue for longer than the loss timeout: stop (brake on the
  autopilot's own velocity estimate), then yaw at a constant rate until one valid detection;
  if the cue was last seen closer than ``scan_backoff_m`` (it overfills the view), back
  away instead of turning;
- ``TRACKING``: the gain-scheduled PIDs fly all four axes;
- safety, which supersedes tracking, axis by axis:
  ``DIRECTIONAL`` (filter not yet active, or beyond the range where side and yaw are
  reliable: roll +-10 % from the cue's pixel offset when it is more than 15 % off centre,
  yaw 0), ``COLLISION`` (forward error past the pad centre: pitch at most -10 %),
  ``LANDING`` (inside the landing threshold in both horizontal axes with the filter active:
  throttle -100 % until touchdown; latched).

The reported mode is the highest of those active (LANDING > COLLISION > DIRECTIONAL >
TRACKING). Each axis of the override is ``PID`` (the PID's command), ``SET`` (the override
value) or ``AT_MOST`` (min of the PID's command and the value).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import Scenario
from .cue_pose_estimator import I

TAKEOFF, SCANNING, TRACKING, DIRECTIONAL, COLLISION, LANDING = range(6)
MODE_NAMES = ("takeoff", "scanning", "tracking", "directional", "collision", "landing")
PID, SET, AT_MOST = 0.0, 1.0, 2.0
ROLL, PITCH, YAW, THROTTLE = range(4)

# Selector state: [mode, last_valid_t, tracking_start_t, landing_latched, threshold_t,
#                  last_valid_fwd, override (4), how (4)]
STATE_SIZE = 14
_MODE, _LAST_VALID, _TRACK_START, _LATCHED, _THRESHOLD_T, _LAST_FWD = range(6)
_OVERRIDE = slice(6, 10)
_HOW = slice(10, 14)


@dataclass(frozen=True)
class ModeParams:
    fwd_setpoint_m: float
    threshold_m: float
    takeoff_altitude_m: float
    takeoff_gain_pct_per_m: float
    takeoff_tolerance_m: float
    scan_yaw_pct: float
    scan_brake_gain_pct_per_mps: float
    scan_stopped_speed_mps: float
    cue_lost_timeout_s: float
    directional_roll_pct: float
    directional_offset_fraction: float
    directional_range_m: float
    collision_pitch_pct: float
    landing_throttle_pct: float
    scan_backoff_m: float
    scan_backoff_pitch_pct: float

    @classmethod
    def from_scenario(cls, s: Scenario) -> "ModeParams":
        k = s.controller
        return cls(fwd_setpoint_m=forward_setpoint_m(s), threshold_m=s.landing.threshold_m,
                   takeoff_altitude_m=k.takeoff_altitude_m,
                   takeoff_gain_pct_per_m=k.takeoff_gain_pct_per_m,
                   takeoff_tolerance_m=k.takeoff_tolerance_m, scan_yaw_pct=k.scan_yaw_pct,
                   scan_brake_gain_pct_per_mps=k.scan_brake_gain_pct_per_mps,
                   scan_stopped_speed_mps=k.scan_stopped_speed_mps,
                   cue_lost_timeout_s=k.cue_lost_timeout_s,
                   directional_roll_pct=k.directional_roll_pct,
                   directional_offset_fraction=k.directional_offset_fraction,
                   directional_range_m=k.directional_range_m,
                   collision_pitch_pct=k.collision_pitch_pct,
                   landing_throttle_pct=k.landing_throttle_pct,
                   scan_backoff_m=k.scan_backoff_m,
                   scan_backoff_pitch_pct=k.scan_backoff_pitch_pct)


def forward_setpoint_m(s: Scenario) -> float:
    """Camera-to-cue forward distance with the UAV centre over the pad centre."""
    return s.cue.forward_offset_m - s.camera.offset_forward_m


def vertical_setpoint_m(s: Scenario) -> float:
    """The estimator's vert (cue origin below the camera) with the UAV centre at the hover
    height above the pad: negative, the cue is above."""
    return -(s.cue.height_m - s.controller.hover_height_m - s.camera.offset_up_m)


def initial_state() -> np.ndarray:
    state = np.zeros(STATE_SIZE)
    state[_MODE] = TAKEOFF
    state[_LAST_VALID] = -math.inf
    state[_TRACK_START] = math.nan
    state[_THRESHOLD_T] = math.nan
    state[_LAST_FWD] = math.inf
    return state


def mode_of(state: np.ndarray) -> int:
    return int(state[_MODE])


def tracking_start_time(state: np.ndarray) -> float:
    return float(state[_TRACK_START])


def threshold_time(state: np.ndarray) -> float:
    return float(state[_THRESHOLD_T])


def _brake(params: ModeParams, uav_state: np.ndarray) -> tuple[float, float]:
    """Roll, pitch (%) opposing the body-frame horizontal velocity."""
    yaw = uav_state[5]
    vx, vy = uav_state[6], uav_state[7]
    forward = math.cos(yaw) * vx + math.sin(yaw) * vy
    left = -math.sin(yaw) * vx + math.cos(yaw) * vy
    k = params.scan_brake_gain_pct_per_mps
    pitch = float(np.clip(-k * forward, -50, 50))
    roll = float(np.clip(k * left, -50, 50))  # Moving left: roll right (+) to stop.
    return roll, pitch


def step(params: ModeParams, state: np.ndarray, t: float, cue_pose: np.ndarray,
         uav_state: np.ndarray) -> np.ndarray:
    """The selector's update at time t, from the estimate of the previous frame."""
    s = state.copy()
    override = np.zeros(4)
    how = np.full(4, PID)
    valid = cue_pose[I["valid"]] > 0.5
    if valid:
        s[_LAST_VALID] = t
        s[_LAST_FWD] = cue_pose[I["fwd"]]
    mode = int(s[_MODE])

    if mode == TAKEOFF:
        z, vz = uav_state[2], uav_state[8]
        error = params.takeoff_altitude_m - z
        if abs(error) <= params.takeoff_tolerance_m and abs(vz) < 0.2:
            mode = TRACKING if valid else SCANNING
        else:
            override[:] = 0.0
            override[THROTTLE] = float(np.clip(params.takeoff_gain_pct_per_m * error, -100, 100))
            how[:] = SET
            s[_MODE], s[_OVERRIDE], s[_HOW] = TAKEOFF, override, how
            return s

    lost = (t - s[_LAST_VALID]) > params.cue_lost_timeout_s + 1e-9
    if s[_LATCHED] > 0:
        mode = LANDING
        override[THROTTLE], how[THROTTLE] = params.landing_throttle_pct, SET
        if not valid:  # Blind for the last centimetres: hold the attitude level.
            override[:3], how[:3] = 0.0, SET
    elif lost:
        mode = SCANNING
        roll, pitch = _brake(params, uav_state)
        speed = math.hypot(uav_state[6], uav_state[7])
        yaw = params.scan_yaw_pct if speed < params.scan_stopped_speed_mps else 0.0
        if s[_LAST_FWD] < params.scan_backoff_m:
            # Lost from close by (the cue overfills the view): back away, do not turn.
            pitch, yaw = params.scan_backoff_pitch_pct, 0.0
        override[:] = [roll, pitch, yaw, 0.0]
        how[:] = SET
    elif not valid:
        # A brief dropout: keep flying the PID, which holds its last command.
        mode = mode if mode != SCANNING else TRACKING
    else:
        if math.isnan(s[_TRACK_START]):
            s[_TRACK_START] = t
        mode = TRACKING
        fwd_error = cue_pose[I["fwd"]] - params.fwd_setpoint_m
        side_error = cue_pose[I["side"]]
        filter_active = cue_pose[I["filter_active"]] > 0.5
        if not filter_active or cue_pose[I["fwd"]] > params.directional_range_m:
            mode = DIRECTIONAL
            offset = cue_pose[I["px_offset_x"]]
            roll = 0.0
            if abs(offset) > params.directional_offset_fraction:
                roll = math.copysign(params.directional_roll_pct, offset)
            override[ROLL], override[YAW] = roll, 0.0
            how[ROLL] = how[YAW] = SET
        if fwd_error < 0:
            mode = COLLISION
            override[PITCH], how[PITCH] = params.collision_pitch_pct, AT_MOST
        if (filter_active and abs(fwd_error) <= params.threshold_m
                and abs(side_error) <= params.threshold_m):
            mode = LANDING
            s[_LATCHED] = 1.0
            s[_THRESHOLD_T] = t
            override[THROTTLE], how[THROTTLE] = params.landing_throttle_pct, SET
    s[_MODE], s[_OVERRIDE], s[_HOW] = mode, override, how
    return s


def combine(state: np.ndarray, pid_command: np.ndarray) -> np.ndarray:
    """The command flown: the PID's, with the selector's overrides applied."""
    override, how = state[_OVERRIDE], state[_HOW]
    out = np.asarray(pid_command, float).copy()
    out = np.where(how == SET, override, out)
    return np.where(how == AT_MOST, np.minimum(out, override), out)
