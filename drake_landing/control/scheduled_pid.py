"""The gain-scheduled PID outer loop as a Drake system on the 0.1 s tick.

It estimates nothing: the platform's motion and the wind's push come from the relative-state
estimator (``estimator.filter: kalman``); on the paper's chain (``moving_average``) the law
is the paper's PID on the filtered pose, with the drag of the UAV's own velocity fed
forward."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.common.numeric import clip
from drake_landing.common.settings import moved_attribute
from drake_landing.control import pid
from drake_landing.control.flight_modes import (
    ModeParams,
    body_velocity,
    fall_back_m,
    heave_follow,
    heave_follow_accel_mps2,
    hold_tilt_pct,
    tilt_under_vertical_accel_pct,
    vertical_setpoint_m,
)
from drake_landing.cue_pose.layout import CUE_POSE_SIZE, CuePoseVector
from drake_landing.estimation.platform_motion import MOTION_SIZE, PlatformMotion
from drake_landing.vehicle.dynamics import STATE_SIZE

if TYPE_CHECKING:
    from drake_landing.control.settings import ControllerConfig
    from drake_landing.scenario.schema import Scenario

AXES = ("roll", "pitch", "yaw", "throttle")
# Per-axis diagnostics: [level, p, i, d] x 4.
DIAGNOSTICS_SIZE = 16


@dataclass(frozen=True)
class PidSetup:
    """The ScheduledPid's parameters: one schedule per axis (the PID core's own type) and
    the mode selector's parameters, whose controller section the rest is read from."""
    roll_schedule: pid.AxisSchedule
    pitch_schedule: pid.AxisSchedule
    yaw_schedule: pid.AxisSchedule
    throttle_schedule: pid.AxisSchedule
    vert_setpoint_m: float
    modes: ModeParams  # the setpoints, period and fall-back of the landing aim point

    @property
    def controller(self) -> ControllerConfig:
        """The scenario's controller section."""
        return self.modes.controller

    @property
    def fwd_setpoint_m(self) -> float:
        return self.modes.fwd_setpoint_m

    @property
    def period_s(self) -> float:
        return self.modes.period_s

    @property
    def max_yaw_rate_rad_s(self) -> float:
        """The yaw rate at 100 % (for the turn's feed-forward)."""
        return self.modes.max_yaw_rate_rad_s

    # Former fields, read where they now live (with a warning).
    roll = moved_attribute("roll", "roll_schedule", lambda self: self.roll_schedule)
    pitch = moved_attribute("pitch", "pitch_schedule", lambda self: self.pitch_schedule)
    yaw = moved_attribute("yaw", "yaw_schedule", lambda self: self.yaw_schedule)
    throttle = moved_attribute("throttle", "throttle_schedule",
                               lambda self: self.throttle_schedule)
    yaw_level1_scale = moved_attribute("yaw_level1_scale", "controller.yaw_level1_scale",
                                       lambda self: self.controller.yaw_level1_scale)
    approach_speed_mps = moved_attribute("approach_speed_mps", "controller.approach_speed_mps",
                                         lambda self: self.controller.approach_speed_mps)
    approach_gain_per_s = moved_attribute("approach_gain_per_s", "controller.approach_gain_per_s",
                                          lambda self: self.controller.approach_gain_per_s)
    approach_start_m = moved_attribute("approach_start_m", "controller.approach_start_m",
                                       lambda self: self.controller.approach_start_m)
    latency_scale_s = moved_attribute("latency_scale_s", "controller.latency_scale_s",
                                      lambda self: self.controller.latency_scale_s)
    approach_height_m = moved_attribute("approach_height_m", "controller.approach_height_m",
                                        lambda self: self.controller.approach_height_m)

    @classmethod
    def from_scenario(cls, s: Scenario) -> PidSetup:
        """The PID's parameters from a scenario."""
        k = s.controller

        def schedule(levels, switches):
            return pid.AxisSchedule(
                levels=tuple(pid.Gains(g.kp, g.ki, g.kd) for g in levels),
                switch_at=tuple(switches), hysteresis=k.level_hysteresis,
                integral_limit=k.integral_limit_pct, bleed_s=k.bumpless_bleed_s,
                integration_rate=k.integration_rate)

        return cls(roll_schedule=schedule(k.roll_levels, [k.roll_switch_m]),
                   pitch_schedule=schedule(k.pitch_levels, k.pitch_switch_m),
                   yaw_schedule=schedule(k.yaw_levels, [math.radians(k.yaw_switch_deg)]),
                   throttle_schedule=schedule([k.throttle], []),
                   vert_setpoint_m=vertical_setpoint_m(s),
                   modes=ModeParams.from_scenario(s))


def approach_rate(setup: PidSetup, error: float) -> float:
    """The closing speed (m/s) asked for at this error: zero inside approach_start_m (the
    linear loop the margins were computed for), then a ramp of approach_gain_per_s up to
    approach_speed_mps. Added to the error's rate it makes the derivative act on the
    deviation from that closing speed."""
    if setup.controller.approach_speed_mps <= 0:
        return 0.0
    k = setup.controller
    excess = max(abs(error) - k.approach_start_m, 0.0)
    return math.copysign(min(k.approach_speed_mps, k.approach_gain_per_s * excess), error)


# The approach height applies in full this far behind the hover point (m) and fades out by
# APPROACH_HEIGHT_END_M.
APPROACH_HEIGHT_START_M, APPROACH_HEIGHT_END_M = 1.5, 0.5


def approach_height(setup: PidSetup, fwd_error: float) -> float:
    """How much higher than the hover height to fly (m) at this forward error."""
    if setup.controller.approach_height_m <= 0:
        return 0.0
    ramp = (fwd_error - APPROACH_HEIGHT_END_M) / (APPROACH_HEIGHT_START_M
                                                  - APPROACH_HEIGHT_END_M)
    return setup.controller.approach_height_m * min(max(ramp, 0.0), 1.0)


def errors(setup: PidSetup, cue_pose: np.ndarray, uav_state=None,
           setpoint_offset=None) -> np.ndarray:
    """Per-axis errors, signed so that a positive error asks for a positive command:
    [side (cue to the right: roll right), forward (behind the setpoint: pitch forward),
    -yaw (looking right of the cue normal: yaw left), -(vert - setpoint) (too high: down)].
    The forward setpoint leads the pad centre by the fall-back of the final drop at the UAV's
    own speed (zero at rest), so a landing released there touches down at the centre.
    setpoint_offset (4): added to the [side (m), fwd (m), yaw (rad), vert (m)] setpoints of
    the estimator's quantities (None: zero)."""
    estimate = CuePoseVector(cue_pose)
    lead = 0.0 if uav_state is None else fall_back_m(setup.modes, uav_state)
    d = np.zeros(4) if setpoint_offset is None else np.asarray(setpoint_offset, float)
    fwd_error = estimate.fwd - (setup.fwd_setpoint_m + d[1]) + lead
    higher = approach_height(setup, fwd_error)
    return np.array([estimate.side - d[0], fwd_error,
                     -(estimate.yaw - d[2]),
                     -(estimate.vert - (setup.vert_setpoint_m + d[3] + higher))])


def drag_feedforward(setup: PidSetup, platform_velocity_mps) -> tuple[float, float]:
    """(roll, pitch) % that keep pace with the platform against drag, from its velocity
    (forward, left) in the UAV's heading frame, so the PIDs only correct the relative
    position and a catching-up UAV gets no extra push."""
    return hold_tilt_pct(setup.modes, *platform_velocity_mps)


def motion_feedforward(setup: PidSetup, platform_motion) -> tuple[float, float, float]:
    """(roll, pitch, yaw) % that follow a turning, accelerating platform: the tilt of its
    acceleration (along its path and the curvature's v w across it, in the UAV's heading
    frame) and its turn rate, so the loops only correct what is left."""
    motion = PlatformMotion(platform_motion)
    a_fwd, a_left = float(motion.a_forward), float(motion.a_left)
    k = 100.0 / setup.modes.max_tilt_rad
    # Nose down (+pitch) accelerates forward; accelerating left takes roll left (-).
    pitch = k * math.atan(a_fwd / GRAVITY_MPS2)
    roll = -k * math.atan(a_left / GRAVITY_MPS2)
    # A left turn (+ rate) is a negative yaw command (positive turns right).
    yaw = -100.0 * float(PlatformMotion(platform_motion).turn_rate) / setup.max_yaw_rate_rad_s
    return (clip(roll, -100, 100), clip(pitch, -100, 100),
            clip(yaw, -100, 100))


def tilt_against(setup: PidSetup, forward_mps2: float, left_mps2: float
                 ) -> tuple[float, float]:
    """(roll, pitch) % whose tilt cancels a disturbance acceleration [forward, left] (m/s^2,
    the UAV's heading frame)."""
    k = 100.0 / setup.modes.max_tilt_rad
    # Nose down (+pitch) accelerates forward; roll right (+) accelerates to the right.
    pitch = k * math.atan(-forward_mps2 / GRAVITY_MPS2)
    roll = k * math.atan(left_mps2 / GRAVITY_MPS2)
    return clip(roll, -100, 100), clip(pitch, -100, 100)


# The previous measured errors [initialized, side, forward] (the derivative acts on the
# measurement: a moved setpoint is not platform motion).
MEASURED_STATE_SIZE = 3


def pid_update(setup: PidSetup, states: np.ndarray, cue_pose: np.ndarray,
               applied: np.ndarray | None, overridden: np.ndarray | None, fresh: bool,
               uav_state=None, setpoint_offset=None, measured_state=None,
               disturbance_tilt_pct=None, frame_age_s: float = 0.0, platform_motion=None,
               deck_heave=None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(new per-axis states (4, 7), commands (4), diagnostics (16), new measured-error
    state (3)) for one valid estimate. applied/overridden: what the selector flew, and on
    which axes it replaced the PID. setpoint_offset: see :func:`errors`. Without uav_state
    there is no feedforward.
    platform_motion (7, the relative-state filter's, its mean course on a deck): pitch
    and roll take their derivative from its relative velocity and feed forward the drag of
    the platform's velocity and the tilt of its turn and acceleration; yaw feeds forward its
    turn rate. Without it (the paper's chain) the derivative is the measured error's
    difference and the drag fed forward is the UAV's own velocity's.
    disturbance_tilt_pct: (roll, pitch) % against the wind's push (the filter's), added to
    the feedforward. deck_heave (2, the filter's): with ``controller.heave_follow_fraction``
    the throttle rides that share of it (:func:`.flight_modes.heave_follow`)."""
    e = errors(setup, cue_pose, uav_state, setpoint_offset)
    motion = None
    if platform_motion is not None and np.all(np.isfinite(platform_motion)):
        motion = np.asarray(platform_motion, float)

    def flown(k):
        return None if overridden is None or overridden[k] < 0.5 else float(applied[k])

    def capped(k):
        return overridden is not None and overridden[k] > 1.5

    dt = setup.period_s
    new = states.copy()
    commands = np.zeros(4)
    diagnostics = np.zeros(DIAGNOSTICS_SIZE)
    roll_turn = pitch_turn = yaw_turn = 0.0
    if motion is not None:
        roll_turn, pitch_turn, yaw_turn = motion_feedforward(setup, motion)
    new[2], yaw = pid.pid_step(setup.yaw_schedule, states[2], e[2], dt, flown(2), fresh=fresh,
                               feedforward=yaw_turn, capped=capped(2))
    scale = setup.controller.yaw_level1_scale if yaw.level == 0 else 1.0
    # The measured errors (no setpoint offset: a moved setpoint is not platform motion).
    e_measured = e if setpoint_offset is None else errors(setup, cue_pose, uav_state)
    previous = np.zeros(MEASURED_STATE_SIZE) if measured_state is None \
        else np.asarray(measured_state, float)
    measured = np.array([1.0, e_measured[0], e_measured[1]])
    e_side, e_fwd = e[0], e[1]
    late = latency_scale(setup, frame_age_s)
    roll_ff = pitch_ff = 0.0
    d_side = d_fwd = None
    if uav_state is not None:
        if motion is not None:
            seen = PlatformMotion(motion)
            roll_ff, pitch_ff = drag_feedforward(setup, seen.velocity)
            # The filter's own relative velocity (its two velocities' errors cancel).
            d_fwd, d_side = seen.relative_v_forward, -seen.relative_v_left
        else:
            roll_ff, pitch_ff = drag_feedforward(setup, body_velocity(uav_state))
            if not fresh and previous[0] > 0.5:
                d_side, d_fwd = (measured[1:] - previous[1:]) / dt
        roll_ff, pitch_ff = roll_ff + roll_turn, pitch_ff + pitch_turn
        if disturbance_tilt_pct is not None:
            roll_ff += disturbance_tilt_pct[0]
            pitch_ff += disturbance_tilt_pct[1]
        if d_fwd is not None and CuePoseVector(cue_pose).filter_active > 0.5:
            # Only on a settled estimate: a closing speed asked on top of a restarting
            # estimate's rate drove one approach at 3 m/s into the cue.
            # (slower with late frames, like the gains)
            d_side += late * approach_rate(setup, e_side)
            d_fwd += late * approach_rate(setup, e_fwd)
    new[0], roll = pid.pid_step(setup.roll_schedule, states[0], e_side, dt, flown(0), scale * late,
                                fresh, roll_ff, d_side, capped(0))
    new[1], pitch = pid.pid_step(setup.pitch_schedule, states[1], e_fwd, dt, flown(1), scale * late,
                                 fresh, pitch_ff, d_fwd, capped(1))
    # (The heave followed: the vertical setpoint moves with it, its rate fed forward.)
    heave_up_m, throttle_ff = heave_follow(setup.modes, deck_heave)
    new[3], throttle = pid.pid_step(setup.throttle_schedule, states[3], e[3] + heave_up_m, dt,
                                    flown(3), late, fresh, throttle_ff, capped=capped(3))
    for k, step in enumerate((roll, pitch, yaw, throttle)):
        commands[k] = step.output
        diagnostics[4 * k:4 * k + 4] = [step.level, step.p, step.i, step.d]
    _hold_horizontal_thrust(setup, commands, deck_heave)
    return new, commands, diagnostics, measured


def latency_scale(setup: PidSetup, frame_age_s: float) -> float:
    """The gains' factor for an estimate frame_age_s old: 1 / (1 + age /
    controller.latency_scale_s) (1 without the scale)."""
    if setup.controller.latency_scale_s > 0 and frame_age_s > 0:
        return 1.0 / (1.0 + frame_age_s / setup.controller.latency_scale_s)
    return 1.0


def _hold_horizontal_thrust(setup: PidSetup, commands: np.ndarray, deck_heave) -> None:
    """Riding the heave accelerates the UAV up and down: its roll and pitch (in place)
    tilted so that the horizontal thrust stays what the PIDs asked for (at 7.5 m/s the
    drag's tilt would otherwise surge the UAV back and forth by a quarter metre)."""
    accel = heave_follow_accel_mps2(setup.modes, deck_heave)
    for k in (0, 1):
        commands[k] = tilt_under_vertical_accel_pct(setup.modes, commands[k], accel)


class ScheduledPid(LeafSystem):
    """Gain-scheduled PIDs on the cue pose, every period_s: pitch from the forward error
    (3 levels), roll from the side error (2), yaw from the relative yaw (2; level 1 also
    scales pitch and roll down), throttle from the vertical error (1). Integrators, previous
    errors and levels live in discrete state. Bumpless level switching and anti-windup, and
    the integrators track ``applied_command`` (what the mode selector actually flew) so
    control resumes without a jump after an override. With an invalid estimate the commands
    are held.

    .. pydrake_system::

        name: ScheduledPid
        input_ports:
        - cue_pose
        - applied_command (optional)
        - overridden (optional)
        - uav_state (optional)
        - setpoint_offset (optional)
        - frame_age (optional)
        - platform_motion (optional)
        - disturbance_accel (optional)
        - deck_heave (optional)
        output_ports:
        - pid_command
        - diagnostics
        - platform_velocity
        - disturbance_tilt

    - ``cue_pose`` (10): from :class:`CuePoseEstimator` or :class:`RelativeStateEstimator`.
    - ``applied_command`` (4, %): the command flown over the last period, and
      ``overridden`` (4): 1 on the axes where it was not the PID's, 2 where it was capped
      (from the mode selector): there the integral holds (under a cap it may unwind) and the
      output tracks what was flown.
    - ``uav_state`` (12): the autopilot's own velocity, for the landing aim point's lead
      and the drag feedforward (unconnected: neither).
    - ``setpoint_offset`` (4): moves the setpoints of ``[side (m), fwd (m), yaw (rad),
      vert (m)]`` (unconnected: zero); the frequency-domain validation steps it. The flight
      modes (landing box, collision) keep the pad's own setpoints.
    - ``frame_age`` (1, s): the estimator's; pitch, roll and throttle gains are divided by
      ``1 + age / controller.latency_scale_s`` (unconnected: 0).
    - ``platform_motion`` (7) and ``disturbance_accel`` (2): from the
      :class:`RelativeStateEstimator` (``estimator.filter: kalman``): the platform's
      velocity, turn and acceleration and the relative velocity, and the wind's
      acceleration (m/s^2, the UAV's heading frame) to tilt against.
    - ``deck_heave`` (2): the filter's ``[height above its mean (m), rate (m/s)]`` of the
      cue: with ``controller.heave_follow_fraction`` the vertical setpoint rides that
      fraction of it, its rate fed forward (unconnected: the mean height).
    - ``pid_command`` (4, %): ``[roll, pitch, yaw, throttle]`` in [-100, 100].
    - ``diagnostics`` (16): per axis ``[level, P, I, D]`` (levels from 0, the farthest).
    - ``platform_velocity`` (2, m/s): ``platform_motion``'s velocity ``[forward, left]`` in
      the UAV's heading frame (NaN without it): the mode selector predicts the touchdown's
      side drift with it.
    - ``disturbance_tilt`` (2, %): ``[roll, pitch]`` that cancel ``disturbance_accel``
      (zeros without it): the mode selector's take-off and station keeping add it, so wind
      does not blow the UAV off while it cannot see the cue.
    """

    def __init__(self, setup: PidSetup):
        super().__init__()
        self._setup = setup
        self._cue_pose = self.DeclareVectorInputPort("cue_pose", CUE_POSE_SIZE)
        self._applied = self.DeclareVectorInputPort("applied_command", 4)
        self._overridden = self.DeclareVectorInputPort("overridden", 4)
        self._uav = self.DeclareVectorInputPort("uav_state", STATE_SIZE)
        self._offset = self.DeclareVectorInputPort("setpoint_offset", 4)
        self._frame_age = self.DeclareVectorInputPort("frame_age", 1)
        self._motion = self.DeclareVectorInputPort("platform_motion", MOTION_SIZE)
        self._disturbance_in = self.DeclareVectorInputPort("disturbance_accel", 2)
        self._deck_heave = self.DeclareVectorInputPort("deck_heave", 2)
        self._axes = self.DeclareDiscreteState(4 * pid.AXIS_STATE_SIZE)
        self._command = self.DeclareDiscreteState(4)
        self._diagnostics = self.DeclareDiscreteState(DIAGNOSTICS_SIZE)
        self._stale = self.DeclareDiscreteState(1)  # 1 after an invalid estimate
        self._measured = self.DeclareDiscreteState(MEASURED_STATE_SIZE)
        self.DeclarePeriodicDiscreteUpdateEvent(setup.period_s, 0.0, self._update)
        self._pid_command = self.DeclareStateOutputPort("pid_command", self._command)
        self._diagnostics_port = self.DeclareStateOutputPort("diagnostics", self._diagnostics)
        self._platform_velocity_port = self.DeclareVectorOutputPort(
            "platform_velocity", 2, self._calc_platform_velocity,
            prerequisites_of_calc={self._motion.ticket()})
        self._disturbance_tilt_port = self.DeclareVectorOutputPort(
            "disturbance_tilt", 2, self._calc_disturbance_tilt,
            prerequisites_of_calc={self._uav.ticket(), self._disturbance_in.ticket()})

    @property
    def setup(self) -> PidSetup:
        return self._setup

    def cue_pose_input_port(self):
        return self._cue_pose

    def applied_command_input_port(self):
        return self._applied

    def overridden_input_port(self):
        return self._overridden

    def uav_state_input_port(self):
        return self._uav

    def setpoint_offset_input_port(self):
        return self._offset

    def frame_age_input_port(self):
        return self._frame_age

    def platform_motion_input_port(self):
        return self._motion

    def disturbance_accel_input_port(self):
        return self._disturbance_in

    def deck_heave_input_port(self):
        return self._deck_heave

    def pid_command_output_port(self):
        return self._pid_command

    def diagnostics_output_port(self):
        return self._diagnostics_port

    def platform_velocity_output_port(self):
        return self._platform_velocity_port

    def disturbance_tilt_output_port(self):
        return self._disturbance_tilt_port

    def _update(self, context, discrete_state):
        cue_pose = self._cue_pose.Eval(context)
        pose = CuePoseVector(cue_pose)
        if pose.valid < 0.5 or not np.all(np.isfinite(pose.pose)):
            # No estimate (or a non-finite one, which the estimator never sends): hold.
            discrete_state.get_mutable_vector(self._stale).SetFromVector([1.0])
            return
        applied = self._applied.Eval(context) if self._applied.HasValue(context) else None
        overridden = self._overridden.Eval(context) if self._overridden.HasValue(context) \
            else None
        states = context.get_discrete_state(self._axes).get_value().reshape(
            4, pid.AXIS_STATE_SIZE)
        fresh = context.get_discrete_state(self._stale).get_value()[0] > 0.5
        uav_state = self._uav.Eval(context) if self._uav.HasValue(context) else None
        offset = self._offset.Eval(context) if self._offset.HasValue(context) else None
        age = float(self._frame_age.Eval(context)[0]) if self._frame_age.HasValue(context) \
            else 0.0
        motion = self._motion.Eval(context) if self._motion.HasValue(context) else None
        heave = self._deck_heave.Eval(context) if self._deck_heave.HasValue(context) else None
        new, commands, diagnostics, measured = pid_update(
            self._setup, states, cue_pose, applied, overridden, fresh, uav_state, offset,
            context.get_discrete_state(self._measured).get_value(),
            self._disturbance_tilt(context), age, motion, heave)
        if not np.all(np.isfinite(commands)):
            # A NaN command can not reach the autopilot: keep the last one and the state.
            discrete_state.get_mutable_vector(self._stale).SetFromVector([1.0])
            return
        discrete_state.get_mutable_vector(self._axes).SetFromVector(new.ravel())
        discrete_state.get_mutable_vector(self._command).SetFromVector(commands)
        discrete_state.get_mutable_vector(self._diagnostics).SetFromVector(diagnostics)
        discrete_state.get_mutable_vector(self._stale).SetFromVector([0.0])
        discrete_state.get_mutable_vector(self._measured).SetFromVector(measured)

    def _disturbance_tilt(self, context) -> tuple[float, float] | None:
        """(roll, pitch) % against the wind the relative-state filter sees; None without
        it or the UAV's state."""
        if not (self._uav.HasValue(context) and self._disturbance_in.HasValue(context)):
            return None
        return tilt_against(self._setup, *self._disturbance_in.Eval(context))

    def _calc_disturbance_tilt(self, context, output):
        tilt = self._disturbance_tilt(context)
        output.SetFromVector([0.0, 0.0] if tilt is None else tilt)

    def _calc_platform_velocity(self, context, output):
        motion = self._motion.Eval(context) if self._motion.HasValue(context) else None
        output.SetFromVector(np.full(2, np.nan) if motion is None else motion[0:2])
