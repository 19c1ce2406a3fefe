"""The relative-state estimator as a Drake system on the 0.1 s tick (``estimator.filter:
kalman``): the EKF of :mod:`drake_landing.estimation.relative_state` between the cue pose
estimator and the controllers."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_landing.common.named_vector import named_vector
from drake_landing.common.settings import moved_attribute
from drake_landing.cue_pose.layout import CUE_POSE_SIZE, CuePoseVector
from drake_landing.estimation import platform_motion as pm
from drake_landing.estimation import relative_state as rs
from drake_landing.estimation.deck_wave import cue_spread_m, deck_period_s
from drake_landing.vehicle.dynamics import drag_coefficients
from drake_landing.vehicle.vectors import ODOMETRY_SIZE, Odometry

if TYPE_CHECKING:
    from drake_landing.estimation.settings import KalmanConfig
    from drake_landing.scenario.schema import Scenario

# The log port: [x (N), its standard deviations (N), the frame's NIS (NaN: none), what
# became of it (FRAME_*)].
KF_LOG_SIZE = 2 * rs.N + 2
FRAME_NONE, FRAME_FUSED, FRAME_MIRRORED, FRAME_REFUSED = 0.0, 1.0, 2.0, -1.0
# After the filter's state: the capture time of the last frame passed to the filter, and
# that frame's image fields (passed on in cue_pose).
LastFrame = named_vector("LastFrame", ["captured_s", ("image", (
    "px_offset_x", "px_offset_y", "corner_count", "reprojection_error_px")),
    "pad_captured_s"])


@dataclass(frozen=True)
class RelativeStateSetup:
    """The filter's model, whose ``kalman`` section also holds the system's thresholds."""
    kf: rs.KfParams
    cue_height_m: float = 0.25  # the cue frame's origin above the pad (the pad marker's noise)
    # The board's camera ahead of the pad camera's (guidance.kind fused): the pad frames are
    # moved there, the camera the filter's measurement model has.
    pad_camera_behind_m: float = 0.0

    @property
    def kalman(self) -> KalmanConfig:
        """The scenario's kalman section."""
        return self.kf.kalman

    # Former fields, read where they now live (with a warning).
    min_updates = moved_attribute("min_updates", "kalman.min_updates",
                                  lambda self: self.kalman.min_updates)
    active_speed_sigma_mps = moved_attribute(
        "active_speed_sigma_mps", "kalman.active_speed_sigma_mps",
        lambda self: self.kalman.active_speed_sigma_mps)
    coast_s = moved_attribute("coast_s", "kalman.coast_s",
                              lambda self: self.kalman.coast_s)
    reacquire_sigma_m = moved_attribute("reacquire_sigma_m", "kalman.reacquire_sigma_m",
                                        lambda self: self.kalman.reacquire_sigma_m)
    reacquire_s = moved_attribute("reacquire_s", "kalman.reacquire_s",
                                  lambda self: self.kalman.reacquire_s)

    @classmethod
    def from_scenario(cls, s: Scenario) -> RelativeStateSetup:
        """From the scenario's ``kalman``, ``odometry``, ``camera`` and ``uav`` sections."""
        k = s.kalman
        c1, c2 = drag_coefficients(s.uav, s.autopilot.max_tilt_deg)
        T = s.outer_loop_period_s
        return cls(kf=rs.KfParams(
            period_s=T, camera_forward_m=s.camera.offset_forward_m,
            camera_up_m=s.camera.offset_up_m, drag_linear=c1, drag_quadratic=c2,
            mass_kg=s.uav.mass_kg, cue_ahead_m=s.cue.forward_offset_m, kalman=k,
            odometry_velocity_sigma_mps=max(s.odometry.velocity_noise_mps, 0.01),
            odometry_yaw_sigma_rad=max(math.radians(s.odometry.yaw_noise_deg), 1e-3),
            history=max(2, math.ceil(k.history_s / T) + 1), **deck_model(s)),
            cue_height_m=s.cue.height_m,
            pad_camera_behind_m=s.camera.offset_forward_m
            - s.guidance.pad_camera_offset_forward_m)


def deck_model(s: Scenario) -> dict:
    """The platform model's KfParams fields: on a moving deck (``controller.deck_filter_s``
    or ``heave_filter_s`` > 0) the cue's oscillation has states of its own (the wave filter
    of :mod:`drake_landing.estimation.deck_wave`, each axis on while its time constant is
    > 0) and those time constants are the mean course's acceleration and vertical velocity
    correlation times (their spreads the ``kalman`` section's, which a ship's scenario sets
    small); elsewhere the ``kalman`` section's manoeuvring platform."""
    k, c = s.kalman, s.controller
    fields = {"course_accel_time_s": k.accel_time_s,
              "course_vertical_time_s": k.vertical_time_s}
    if c.deck_filter_s <= 0 and c.heave_filter_s <= 0:
        return fields
    period, p = deck_period_s(k, s.platform), s.platform
    horizontal, heave = k.deck_horizontal_sigma_m, k.deck_heave_sigma_m
    for key, value in (("deck_horizontal_sigma_m", horizontal), ("deck_heave_sigma_m", heave)):
        if value <= 0 and p.kind != "ship":
            raise ValueError(f"kalman.{key} must be set (> 0) for a deck model "
                             f"(controller.deck_filter_s) on a platform of kind {p.kind!r}")
    if horizontal <= 0 or heave <= 0:
        spread = cue_spread_m(p, s.cue)
        horizontal, heave = horizontal if horizontal > 0 else spread[0], \
            heave if heave > 0 else spread[1]
    fields.update(wave_period_s=period)
    if c.deck_filter_s > 0:
        fields.update(course_accel_time_s=c.deck_filter_s,
                      wave_horizontal_sigma_m=horizontal)
    if c.heave_filter_s > 0:
        fields.update(course_vertical_time_s=c.heave_filter_s,
                      wave_vertical_sigma_m=heave)
    return fields


PREDICTION_SIZE = pm.CuePrediction.size


def outputs(setup: RelativeStateSetup, result: rs.StepResult, odometry, extra
            ) -> dict[str, np.ndarray]:
    """The system's output vectors from one filter step (pure)."""
    x, P = result.x, result.P
    yaw = float(Odometry(odometry).yaw)
    cue = CuePoseVector(np.zeros(CUE_POSE_SIZE))
    heave = np.full(pm.DeckHeave.size, math.nan)
    if result.initialized:
        # The mean course (on a deck; elsewhere the cue itself: no wave states).
        z, _ = rs.measure(setup.kf, x, yaw, wave=False)
        if setup.kf.wave_sigma()[2] > 0:
            heave = x[[rs.WZ, rs.WVZ]].copy()
        fresh = result.since_fused_s <= setup.kalman.coast_s + 1e-9 and result.confirmed
        active = fresh and result.fused_count >= setup.kalman.min_updates and math.sqrt(
            P[rs.SPEED, rs.SPEED]) <= setup.kalman.active_speed_sigma_mps
        cue.valid, cue.pose, cue.filter_active = float(fresh), z, float(active)
        cue.image = LastFrame(extra).image
        sigma_xy = math.sqrt(max(P[rs.RX, rs.RX] + P[rs.RY, rs.RY], 0.0))
        trusted = sigma_xy <= setup.kalman.reacquire_sigma_m and result.since_fused_s <= \
            setup.kalman.reacquire_s and result.confirmed
        motion = pm.platform_motion(x, yaw)
        fwd, side, _, cue_yaw = z
        prediction = pm.CuePrediction(np.zeros(PREDICTION_SIZE))
        prediction.trusted = float(trusted)
        prediction.fwd, prediction.side, prediction.yaw = fwd, side, cue_yaw
        prediction.platform_v = pm.PlatformMotion(motion).velocity
        prediction.sigmas = pm.rate_uncertainty(setup.kf, x, P, yaw)
    else:
        cue.valid = 0.0
        prediction = pm.CuePrediction(np.full(PREDICTION_SIZE, math.nan))
        prediction.trusted = 0.0
        motion = np.full(pm.MOTION_SIZE, math.nan)
    c, s = math.cos(yaw), math.sin(yaw)
    disturbance = np.array([c * x[rs.DX] + s * x[rs.DY], -s * x[rs.DX] + c * x[rs.DY]])
    how = FRAME_NONE
    if result.fused:
        how = FRAME_MIRRORED if result.mirrored else FRAME_FUSED
    elif result.refused:
        how = FRAME_REFUSED
    log = np.concatenate([x, np.sqrt(np.maximum(np.diag(P), 0.0)), [result.nis, how]])
    return {"cue_pose": np.asarray(cue), "platform_motion": motion,
            "disturbance_accel": disturbance, "cue_prediction": np.asarray(prediction),
            "kf_log": log, "deck_heave": heave}


class RelativeStateEstimator(LeafSystem):
    """One estimator of the platform relative to the UAV: the extended Kalman filter of
    :mod:`drake_landing.estimation.relative_state`, propagated every ``period_s`` on the
    UAV's odometry and corrected by each new cue pose at the instant its frame was captured
    (late frames through the odometry history), gated against the prediction (a mirrored
    pose is taken on its right branch, a false one refused).

    The outputs are this tick's filter step from the stored state and the current inputs (as
    the controllers read them on the same tick), so the controllers fly the estimate
    predicted to now.

    .. pydrake_system::

        name: RelativeStateEstimator
        input_ports:
        - measurement
        - measurement_time
        - odometry
        - pad_measurement (optional)
        - pad_measurement_time (optional)
        output_ports:
        - cue_pose
        - platform_motion
        - disturbance_accel
        - cue_prediction
        - kf_log
        - deck_heave

    - ``measurement`` (10): the estimator's ``raw_cue_pose`` (unfiltered).
    - ``measurement_time`` (1, s): its ``raw_capture_time``.
    - ``odometry`` (7): from :class:`drake_landing.vehicle.odometry.UavOdometry`.
    - ``pad_measurement`` (10), ``pad_measurement_time`` (1, s): the pad marker's estimator's
      (``guidance.kind: fused``), moved to the board camera's place
      (:func:`~drake_landing.estimation.relative_state.moved_frame`): a frame captured with
      the board's is fused with it by their covariances
      (:func:`~drake_landing.estimation.relative_state.fuse_frames`), a newer one alone is
      the tick's frame. Unconnected: the board's only.
    - ``cue_pose`` (10): the ``cue_pose`` layout, ``fwd, side, vert, yaw`` predicted to now;
      ``valid`` while a frame was fused within ``kalman.coast_s``; ``filter_active`` once
      ``kalman.min_updates`` frames are fused and the platform's speed is known to
      ``kalman.active_speed_sigma_mps``; the pixel fields are the last frame's.
    - ``platform_motion`` (7): ``[velocity forward, left (m/s), turn rate (rad/s),
      acceleration forward, left (m/s^2), velocity relative to the UAV forward, left
      (m/s)]`` of the platform in the UAV's heading frame (NaN before it is seen).
    - ``disturbance_accel`` (2, m/s^2): the push on the UAV that its attitude does not
      explain (wind), ``[forward, left]`` in its heading frame.
    - ``cue_prediction`` (8): ``[trusted, fwd, side, yaw, platform velocity forward, left,
      sigma of the relative forward velocity, of the platform velocity's left part (m/s)]``:
      the predicted cue while lost (and the spread the landing predictor allows for),
      trusted while its position is known to ``kalman.reacquire_sigma_m`` and for at most
      ``kalman.reacquire_s`` (the mode selector flies to it).
    - ``kf_log`` (38): the state, its standard deviations, the frame's normalized innovation
      squared and what became of it (1 fused, 2 fused mirrored, -1 refused, 0 no frame):
      ``log.csv``'s ``kf_*`` columns.
    - ``deck_heave`` (2): on a deck with its heave modelled (``controller.heave_filter_s``),
      the cue's ``[height above its mean (m), rate (m/s)]``, the filter's wave (NaN
      elsewhere or before the first frame): the mode selector lands in a lull with it.

    On a moving deck (``controller.deck_filter_s``, ``heave_filter_s``) ``cue_pose``,
    ``platform_motion`` and ``cue_prediction`` are the cue's mean course: the controllers
    hold station on it, not on the deck's surge, sway and heave.
    """

    def __init__(self, setup: RelativeStateSetup):
        super().__init__()
        self._setup = setup
        self._measurement = self.DeclareVectorInputPort("measurement", CUE_POSE_SIZE)
        self._time = self.DeclareVectorInputPort("measurement_time", 1)
        self._pad_measurement = self.DeclareVectorInputPort("pad_measurement", CUE_POSE_SIZE)
        self._pad_time = self.DeclareVectorInputPort("pad_measurement_time", 1)
        self._odometry = self.DeclareVectorInputPort("odometry", ODOMETRY_SIZE)
        last = LastFrame(np.zeros(LastFrame.size))
        last.captured_s = last.pad_captured_s = -math.inf
        initial = np.r_[rs.empty_state(setup.kf), np.asarray(last)]
        self._state = self.DeclareDiscreteState(initial)
        self.DeclarePeriodicDiscreteUpdateEvent(setup.kf.period_s, 0.0, self._update)
        tickets = {self.xd_ticket(), self._measurement.ticket(), self._time.ticket(),
                   self._odometry.ticket(), self._pad_measurement.ticket(),
                   self._pad_time.ticket()}
        # One filter step a tick, shared by every output and the update.
        self._step_cache = self.DeclareCacheEntry(
            "relative-state filter step", ValueProducer(
                allocate=lambda: AbstractValue.Make(None),
                calc=lambda context, value: value.set_value(self._compute(context))),
            prerequisites_of_calc=tickets)
        self._ports = {}
        for name, size in (("cue_pose", CUE_POSE_SIZE), ("platform_motion", pm.MOTION_SIZE),
                           ("disturbance_accel", 2), ("cue_prediction", PREDICTION_SIZE),
                           ("kf_log", KF_LOG_SIZE), ("deck_heave", 2)):
            self._ports[name] = self.DeclareVectorOutputPort(
                name, size, lambda context, output, name=name: output.SetFromVector(
                    self._step_cache.Eval(context)[3][name]),
                prerequisites_of_calc={self._step_cache.ticket()})

    @property
    def setup(self) -> RelativeStateSetup:
        return self._setup

    def measurement_input_port(self):
        return self._measurement

    def measurement_time_input_port(self):
        return self._time

    def odometry_input_port(self):
        return self._odometry

    def pad_measurement_input_port(self):
        return self._pad_measurement

    def pad_measurement_time_input_port(self):
        return self._pad_time

    def cue_pose_output_port(self):
        return self._ports["cue_pose"]

    def platform_motion_output_port(self):
        return self._ports["platform_motion"]

    def disturbance_accel_output_port(self):
        return self._ports["disturbance_accel"]

    def cue_prediction_output_port(self):
        return self._ports["cue_prediction"]

    def kf_log_output_port(self):
        return self._ports["kf_log"]

    def deck_heave_output_port(self):
        return self._ports["deck_heave"]

    def _compute(self, context):
        """(filter result, extra state, odometry, outputs) of this tick."""
        setup = self._setup
        stored = context.get_discrete_state(self._state).get_value()
        n = setup.kf.state_size()
        filter_state, extra = stored[:n], LastFrame(stored[n:].copy())
        tick = round(context.get_time() / setup.kf.period_s)
        odometry = self._odometry.Eval(context)
        measurement = self._measurement.Eval(context)
        captured_s = float(self._time.Eval(context)[0])
        frame = capture_tick = None
        seen = CuePoseVector(measurement)
        if seen.valid > 0.5 and math.isfinite(captured_s) and captured_s != extra.captured_s:
            frame = seen.pose
            capture_tick = round(captured_s / setup.kf.period_s)
            extra.captured_s = captured_s
            extra.image = seen.image
        frame, capture_tick = self._with_pad_frame(context, extra, frame, capture_tick)
        result = rs.step(setup.kf, filter_state, tick, odometry, frame, capture_tick)
        return result, np.asarray(extra), odometry, outputs(setup, result, odometry, extra)

    def _with_pad_frame(self, context, extra, frame, capture_tick):
        """The tick's frame with the pad marker's (guidance.kind fused): the two fused by
        their covariances when captured together (rs.fuse_frames), else the newer one."""
        if not self._pad_measurement.HasValue(context):
            return frame, capture_tick
        pad = CuePoseVector(self._pad_measurement.Eval(context))
        captured_s = float(self._pad_time.Eval(context)[0])
        if not (pad.valid > 0.5 and math.isfinite(captured_s)
                and captured_s != extra.pad_captured_s):
            return frame, capture_tick
        extra.pad_captured_s = captured_s
        pad_tick = round(captured_s / self._setup.kf.period_s)
        pad_frame = rs.moved_frame(pad.pose, self._setup.pad_camera_behind_m)
        if frame is not None and pad_tick == capture_tick:
            return rs.fuse_frames(self._setup.kf, frame, pad_frame,
                                  self._setup.cue_height_m), capture_tick
        if frame is not None and capture_tick > pad_tick:
            return frame, capture_tick
        extra.image = pad.image
        return pad_frame, pad_tick

    def _update(self, context, discrete_state):
        result, extra, _, _ = self._step_cache.Eval(context)
        discrete_state.get_mutable_vector(self._state).SetFromVector(
            np.concatenate([result.state, extra]))
