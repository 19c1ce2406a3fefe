"""The flight mode selector as a Drake system on the 0.1 s tick."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_landing.control import flight_modes
from drake_landing.cue_pose.layout import CUE_POSE_SIZE
from drake_landing.estimation.platform_motion import MOTION_SIZE
from drake_landing.estimation.relative_state_estimator import PREDICTION_SIZE
from drake_landing.vehicle.dynamics import STATE_SIZE


class FlightModeSelector(LeafSystem):
    """Chooses, every period_s, between take-off, scanning, tracking and the safety modes
    (see :mod:`drake_landing.control.flight_modes`), and applies its overrides to the PID's command.

    .. pydrake_system::

        name: FlightModeSelector
        input_ports:
        - cue_pose
        - pid_command
        - uav_state
        - platform_velocity (optional)
        - disturbance_tilt (optional)
        - deck_heave (optional)
        - cue_prediction (optional)
        - platform_motion (optional)
        output_ports:
        - command
        - overridden
        - mode
        - timing

    - ``cue_pose`` (10): from :class:`CuePoseEstimator`.
    - ``pid_command`` (4, %): from :class:`ScheduledPid`.
    - ``uav_state`` (12): the autopilot's own state estimate (altitude for take-off,
      velocity for braking); the relative pose comes only from the cue.
    - ``disturbance_tilt`` (2, %): roll and pitch that cancel the observed disturbance
      (ScheduledPid's), added to the take-off's and scanning's station keeping.
    - ``platform_velocity`` (2, m/s): the platform's velocity ``[forward, left]`` in the UAV's
      heading frame (the relative-state estimator's, through :class:`ScheduledPid`): the
      predicted touchdown point's
      side rate is the UAV's own lateral velocity minus it; unconnected or NaN: the
      difference of the last two estimates.
    - ``deck_heave`` (2): the cue's ``[height above its mean (m), rate (m/s)]`` from
      the :class:`RelativeStateEstimator`'s deck model: with
      ``controller.landing_quiet_heave_m`` the landing waits for a lull.
    - ``cue_prediction`` (8): ``[trusted, fwd, side, yaw, platform velocity forward, left,
      sigma of the relative forward velocity, of the platform velocity's left part (m/s)]``
      from the :class:`RelativeStateEstimator`: while the cue is lost and the prediction
      trusted, scanning flies to where it can be seen (unconnected: stop and turn).
    - ``platform_motion`` (7): the :class:`RelativeStateEstimator`'s: with it the collision
      mode also escapes a platform braking harder than the UAV can follow (brake, climb
      over the board; ``controller.escape_margin_m``).
    - ``command`` (4, %): to the autopilot (direct feedthrough of ``pid_command``).
    - ``overridden`` (4): 1 on each axis where ``command`` replaces the PID's, 2 where it
      caps it (the collision mode's pitch), 0 where it is the PID's.
    - ``mode`` (1): the mode code, ``flight_modes.MODE_NAMES``.
    - ``timing`` (4): ``[tracking start time, time the threshold was reached]`` (s, NaN
      until they happen), the descents waved off (``controller.waveoff_closing_mps``) and
      the precision landing's searches begun (``guidance``).
    """

    def __init__(self, params: flight_modes.ModeParams, period_s: float):
        super().__init__()
        self._params = params
        self._cue_pose = self.DeclareVectorInputPort("cue_pose", CUE_POSE_SIZE)
        self._pid = self.DeclareVectorInputPort("pid_command", 4)
        self._uav = self.DeclareVectorInputPort("uav_state", STATE_SIZE)
        self._platform_velocity = self.DeclareVectorInputPort("platform_velocity", 2)
        self._disturbance_tilt = self.DeclareVectorInputPort("disturbance_tilt", 2)
        self._deck_heave = self.DeclareVectorInputPort("deck_heave", 2)
        self._prediction = self.DeclareVectorInputPort("cue_prediction", PREDICTION_SIZE)
        self._motion = self.DeclareVectorInputPort("platform_motion", MOTION_SIZE)
        self._state = self.DeclareDiscreteState(flight_modes.initial_state())
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self._command = self.DeclareVectorOutputPort(
            "command", BasicVector(4), self._calc_command,
            prerequisites_of_calc={self.xd_ticket(), self._pid.ticket()})
        self._overridden = self.DeclareVectorOutputPort(
            "overridden", BasicVector(4), self._calc_overridden,
            prerequisites_of_calc={self.xd_ticket(), self._pid.ticket()})
        self._mode = self.DeclareVectorOutputPort(
            "mode", BasicVector(1), self._calc_mode, prerequisites_of_calc={self.xd_ticket()})
        self._timing = self.DeclareVectorOutputPort(
            "timing", BasicVector(4), self._calc_timing, prerequisites_of_calc={self.xd_ticket()})

    @property
    def params(self) -> flight_modes.ModeParams:
        return self._params

    def cue_pose_input_port(self):
        return self._cue_pose

    def pid_command_input_port(self):
        return self._pid

    def uav_state_input_port(self):
        return self._uav

    def platform_velocity_input_port(self):
        return self._platform_velocity

    def disturbance_tilt_input_port(self):
        return self._disturbance_tilt

    def deck_heave_input_port(self):
        return self._deck_heave

    def cue_prediction_input_port(self):
        return self._prediction

    def platform_motion_input_port(self):
        return self._motion

    def command_output_port(self):
        return self._command

    def overridden_output_port(self):
        return self._overridden

    def mode_output_port(self):
        return self._mode

    def timing_output_port(self):
        return self._timing

    def _selector_state(self, context) -> np.ndarray:
        return context.get_discrete_state(self._state).get_value()

    def _update(self, context, discrete_state):
        velocity = self._platform_velocity.Eval(context) \
            if self._platform_velocity.HasValue(context) else None
        tilt = self._disturbance_tilt.Eval(context) \
            if self._disturbance_tilt.HasValue(context) else (0.0, 0.0)
        heave = self._deck_heave.Eval(context) if self._deck_heave.HasValue(context) \
            else None
        prediction = self._prediction.Eval(context) if self._prediction.HasValue(context) \
            else None
        motion = self._motion.Eval(context) if self._motion.HasValue(context) else None
        new = flight_modes.step(self._params, self._selector_state(context), context.get_time(),
                                self._cue_pose.Eval(context), self._uav.Eval(context),
                                velocity, tilt, heave, prediction, motion)
        discrete_state.get_mutable_vector(self._state).SetFromVector(new)

    def _calc_command(self, context, output):
        output.SetFromVector(flight_modes.combine(self._selector_state(context),
                                                  self._pid.Eval(context)))

    def _calc_overridden(self, context, output):
        output.SetFromVector(flight_modes.overridden_axes(self._selector_state(context),
                                                          self._pid.Eval(context)))

    def _calc_mode(self, context, output):
        output.SetAtIndex(0, flight_modes.mode_of(self._selector_state(context)))

    def _calc_timing(self, context, output):
        state = self._selector_state(context)
        output.SetFromVector([flight_modes.tracking_start_time(state),
                              flight_modes.threshold_time(state),
                              flight_modes.waveoffs(state), flight_modes.searches(state)])
