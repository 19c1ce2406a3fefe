"""Station keeping independent of the deck's motion: the cue pose the controllers see,
with the cue's oscillation at the encounter frequency filtered out."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_landing.control.flight_modes import body_velocity
from drake_landing.estimation.relative_state import MOTION_SIZE, TURN_RATE_INDEX
from drake_landing.perception.cue_pose import CUE_POSE_SIZE, I
from drake_landing.vehicle.dynamics import STATE_SIZE

if TYPE_CHECKING:
    from drake_landing.scenario.schema import Scenario


def alpha_beta_gains(period_s: float, time_constant_s: float) -> tuple[float, float]:
    """The critically damped alpha-beta tracker (discounted least squares) with memory
    time_constant_s: a constant-acceleration model, so the ship's steady course passes
    without lag, unlike a first-order low-pass."""
    lam = math.exp(-period_s / time_constant_s)
    return 1.0 - lam * lam, (1.0 - lam) ** 2


# State: [initialized, cue x, y (world, m), its velocity vx, vy (m/s), the cue height's
# mean (m), the last raw height (m), its rate, smoothed (m/s)].
STATE_SIZE_FILTER = 8
# The heave rate's smoothing (s): two frames, against the estimate's noise.
HEAVE_RATE_FILTER_S = 0.2


@dataclass(frozen=True)
class DeckFilterParams:
    """Time constants (s) of the horizontal (alpha-beta: the ship's steady course passes
    without lag) and vertical (first order) filters; 0 turns an axis off."""
    horizontal_s: float
    vertical_s: float
    period_s: float
    camera_forward_m: float  # the camera ahead of the UAV's centre

    @classmethod
    def from_scenario(cls, s: Scenario) -> DeckFilterParams:
        """From controller.deck_filter_s and controller.heave_filter_s."""
        return cls(horizontal_s=s.controller.deck_filter_s,
                   vertical_s=s.controller.heave_filter_s, period_s=s.outer_loop_period_s,
                   camera_forward_m=s.camera.offset_forward_m)


def cue_heading(cue_pose, uav_state) -> float:
    """The cue normal's heading in the world (rad): the UAV's plus the relative yaw."""
    return float(uav_state[5] + cue_pose[I["yaw"]])


def camera_xy(params: DeckFilterParams, uav_state) -> np.ndarray:
    """The camera's horizontal position from the UAV's own odometry (world, m)."""
    c, s = math.cos(uav_state[5]), math.sin(uav_state[5])
    return np.array([uav_state[0] + params.camera_forward_m * c,
                     uav_state[1] + params.camera_forward_m * s])


def deck_heave(state: np.ndarray) -> np.ndarray:
    """[the cue's height above its mean (m), its rate (m/s)]: the deck's heave where the
    cue stands, as the UAV sees it (NaN before the first estimate)."""
    if state[0] < 0.5:
        return np.full(2, np.nan)
    return np.array([state[6] - state[5], state[7]])


def deck_platform_motion(state: np.ndarray, uav_state: np.ndarray,
                         turn_rate_rad_s: float = 0.0) -> np.ndarray:
    """The filtered deck's motion in the relative-state filter's ``platform_motion`` layout
    (:func:`drake_landing.estimation.relative_state.platform_motion`): its tracked velocity in
    the UAV's heading frame, the turn rate given (the filter's), the acceleration of that turn
    only (the surge and sway at the encounter frequency are what this filter drops) and the
    velocity relative to the UAV's own. NaN before the first estimate."""
    if state[0] < 0.5:
        return np.full(MOTION_SIZE, np.nan)
    c, s = math.cos(uav_state[5]), math.sin(uav_state[5])
    forward = c * state[3] + s * state[4]
    left = -s * state[3] + c * state[4]
    uav_forward, uav_left = body_velocity(uav_state)
    w = turn_rate_rad_s
    return np.array([forward, left, w, -w * left, w * forward, forward - uav_forward,
                     left - uav_left])


def filter_step(params: DeckFilterParams, state: np.ndarray, cue_pose: np.ndarray,
                uav_state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(new state, the cue pose to fly on) for one tick. A valid estimate places the cue in
    the world by the UAV's own odometry (position, heading) plus the measured relative pose;
    the filtered place, seen from where the UAV is now, gives fwd, side and vert. Without a
    valid estimate the track coasts and the pose passes through unchanged."""
    new = np.asarray(state, float).copy()
    out = np.array(cue_pose, float)
    T = params.period_s
    valid = cue_pose[I["valid"]] > 0.5 and bool(np.all(np.isfinite(cue_pose[1:5])))
    if not valid:
        if new[0] > 0.5:
            new[1:3] += new[3:5] * T
        return new, out
    psi = cue_heading(cue_pose, uav_state)
    ahead, right = np.array([math.cos(psi), math.sin(psi)]), np.array([math.sin(psi),
                                                                        -math.cos(psi)])
    cam = camera_xy(params, uav_state)
    cue_xy = cam + cue_pose[I["fwd"]] * ahead + cue_pose[I["side"]] * right
    cue_z = float(uav_state[2] - cue_pose[I["vert"]])  # the camera's mount offset cancels
    if new[0] < 0.5:
        # Start on the UAV's own velocity: the platform's, roughly, when it keeps pace.
        new[:] = (1.0, cue_xy[0], cue_xy[1], uav_state[6], uav_state[7], cue_z, cue_z, 0.0)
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
    out[I["vert"]] = float(uav_state[2] - new[5])
    return new, out


class DeckMotionFilter(LeafSystem):
    """Between the estimator and the controllers on a moving deck: the pilot's rule of
    holding station independent of the deck's motion. The cue is placed in the world by the
    UAV's own odometry (no GPS: its integrated velocity and heading) plus each estimate; an
    alpha-beta tracker (``controller.deck_filter_s``) keeps the ship's steady course and
    drops the cue's surge and sway at the encounter frequency, a low-pass
    (``controller.heave_filter_s``) its heave; the pose the PID and the mode selector see is
    the filtered cue seen from where the UAV is now. The odometry is the simulated state
    (drift-free over the seconds the filter remembers).

    .. pydrake_system::

        name: DeckMotionFilter
        input_ports:
        - cue_pose_in
        - uav_state
        - platform_motion_in (optional)
        output_ports:
        - cue_pose
        - deck_heave
        - platform_motion

    - ``cue_pose_in`` (10): from :class:`CuePoseEstimator`.
    - ``uav_state`` (12): the UAV's own state (odometry).
    - ``cue_pose`` (10): the same fields, fwd, side and vert filtered while valid.
    - ``deck_heave`` (2): ``[height above its mean (m), rate (m/s)]`` of the cue, from the
      last valid estimate (NaN before one): the mode selector lands in a lull of the deck's
      motion with it (``controller.landing_quiet_heave_m``).
    - ``platform_motion_in`` (7, optional): the relative-state filter's; its turn rate is
      kept, its velocity and acceleration (which follow the deck's surge and sway) are not.
    - ``platform_motion`` (7): the filtered deck's (:func:`deck_platform_motion`), for the
      controllers in place of the relative-state filter's.
    """

    def __init__(self, params: DeckFilterParams):
        super().__init__()
        self._params = params
        self._input = self.DeclareVectorInputPort("cue_pose_in", CUE_POSE_SIZE)
        self._uav = self.DeclareVectorInputPort("uav_state", STATE_SIZE)
        self._motion_in = self.DeclareVectorInputPort("platform_motion_in", MOTION_SIZE)
        self._state = self.DeclareDiscreteState(STATE_SIZE_FILTER)
        self.DeclarePeriodicDiscreteUpdateEvent(params.period_s, 0.0, self._update)
        # The output is this tick's filter step from the stored state, so the controllers
        # reading it at the tick see the new estimate without an extra period of delay.
        self._output = self.DeclareVectorOutputPort(
            "cue_pose", CUE_POSE_SIZE, self._calc,
            prerequisites_of_calc={self.xd_ticket(), self._input.ticket(),
                                   self._uav.ticket()})
        self._heave = self.DeclareVectorOutputPort(
            "deck_heave", 2, self._calc_heave,
            prerequisites_of_calc={self.xd_ticket(), self._input.ticket(),
                                   self._uav.ticket()})

        self._motion = self.DeclareVectorOutputPort(
            "platform_motion", MOTION_SIZE, self._calc_motion,
            prerequisites_of_calc={self.xd_ticket(), self._input.ticket(),
                                   self._uav.ticket(), self._motion_in.ticket()})

    def platform_motion_in_input_port(self):
        return self._motion_in

    def platform_motion_output_port(self):
        return self._motion

    def deck_heave_output_port(self):
        return self._heave

    def cue_pose_in_input_port(self):
        return self._input

    def uav_state_input_port(self):
        return self._uav

    def cue_pose_output_port(self):
        return self._output

    def _step(self, context):
        return filter_step(self._params, context.get_discrete_state(self._state).get_value(),
                           self._input.Eval(context), self._uav.Eval(context))

    def _update(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._state).SetFromVector(self._step(context)[0])

    def _calc(self, context, output):
        output.SetFromVector(self._step(context)[1])

    def _calc_heave(self, context, output):
        output.SetFromVector(deck_heave(self._step(context)[0]))

    def _calc_motion(self, context, output):
        turn = 0.0
        if self._motion_in.HasValue(context):
            turn = float(self._motion_in.Eval(context)[TURN_RATE_INDEX])
        output.SetFromVector(deck_platform_motion(self._step(context)[0],
                                                  self._uav.Eval(context),
                                                  turn if math.isfinite(turn) else 0.0))
