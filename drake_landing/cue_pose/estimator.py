"""The cue pose estimator as a Drake system, on the outer loop's 0.1 s tick."""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import ImageRgba8U

from drake_landing.camera import camera_model
from drake_landing.camera.calibration_file import read_calibration
from drake_landing.camera.gimbal_frame import camera_R_LC
from drake_landing.common.named_vector import named_vector
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose import pose_filter
from drake_landing.cue_pose.layout import CUE_POSE_SIZE, CuePoseVector
from drake_landing.cue_pose.settings import EstimatorConfig
from drake_landing.cues import corner_detection
from drake_landing.cues.base import Cue, frame_for
from drake_landing.cues.registry import make_cue
from drake_landing.vehicle.dynamics import STATE_SIZE

if TYPE_CHECKING:
    from drake_landing.scenario.schema import Scenario

# The tracking state: whether the cue's box is known, the box (px), and the frames missed
# since the last valid one.
TrackState = named_vector("TrackState", ["has_box", ("box", ("u_min", "v_min", "u_max",
                                                              "v_max")), "frames_missed"])
# After this many frames without the cue the filter's window is stale: restart it.
FILTER_STALE_FRAMES = 3


@dataclass(frozen=True)
class EstimatorSetup:
    """Everything the estimator needs, derived from a scenario."""

    K: np.ndarray
    width: int
    height: int
    cue: Cue  # the plug-in: its model points and its detector
    # The cue plug-in's detector settings (drake_landing.cues's contract, below this block).
    detector: corner_detection.DetectorParams
    estimator: EstimatorConfig  # the scenario's estimator section: pose solve and filter
    period_s: float
    # The camera's OpenCV distortion coefficients: detected points are undistorted before
    # the pose solve (None or zeros: an ideal pinhole).
    distortion: np.ndarray | None = None
    distortion_model: str = "opencv"  # camera_model.LENS_MODELS: "opencv" or "fisheye"
    # A camera pitched on its mount: its optical frame in the mount's level frame (the pose
    # is the level frame's); None: it looks along it (camera.pitch_deg 0).
    R_LC: np.ndarray | None = None

    @property
    def yaw_prior_sigma_rad(self) -> float:
        """The tracking yaw prior's standard deviation (0: no prior)."""
        return math.radians(self.estimator.yaw_prior_sigma_deg)

    @property
    def full_search_every(self) -> int:
        """While lost, the full-scale whole-frame search's period (frames)."""
        return self.estimator.full_search_every

    @property
    def pose(self) -> EstimatorConfig:
        """Deprecated: the pose solve's settings are the estimator section's."""
        warnings.warn("EstimatorSetup.pose is EstimatorSetup.estimator (the pose solve "
                      "reads the estimator section)", FutureWarning, stacklevel=2)
        return self.estimator

    @property
    def filter(self) -> EstimatorConfig:
        """Deprecated: the filter's settings are the estimator section's."""
        warnings.warn("EstimatorSetup.filter is EstimatorSetup.estimator (the filter reads "
                      "the estimator section)", FutureWarning, stacklevel=2)
        return self.estimator

    def ideal_points(self, uv: np.ndarray) -> np.ndarray:
        """Image pixels -> where an ideal pinhole camera of K sees them (the lens removed)."""
        return camera_model.undistort_points(uv, self.K, self.distortion,
                                             self.distortion_model)

    def lost_search(self, frames_missed: float) -> EstimatorSetup:
        """The setup for a frame searched whole after frames_missed misses: the coarse
        search only, but every full_search_every-th frame (the first included)."""
        if self.full_search_every <= 1 or int(frames_missed) % self.full_search_every == 0:
            return self
        return dataclasses.replace(self, detector=dataclasses.replace(self.detector,
                                                                     full_search=False))

    @property
    def corners_Q(self) -> np.ndarray:
        """The cue's model points (N, 3), in its detections' order."""
        return self.cue.points_Q

    @classmethod
    def from_scenario(cls, scenario: Scenario, K: np.ndarray,
                      distortion: np.ndarray | None = None,
                      distortion_model: str = "opencv", cue=None,
                      camera=None) -> EstimatorSetup:
        """The estimator's parameters from a scenario and the camera matrix K (and
        distortion of distortion_model; None: the scenario camera's calibration's, if it
        has one). cue, camera: a cue section and a camera section other than the
        scenario's (the fused guidance's pad marker and its camera)."""
        e = scenario.estimator
        cam = camera or scenario.camera
        if distortion is None and cam.calibration:
            calib = read_calibration(cam.calibration)
            distortion, distortion_model = calib.distortion_coefficients, calib.distortion_model
        if distortion is not None:
            distortion = np.asarray(distortion, float).ravel()
        return cls(
            K=K, width=cam.width, height=cam.height, cue=make_cue(cue or scenario.cue),
            detector=corner_detection.DetectorParams(
                target_square_px=e.target_square_px, max_upscale=e.max_upscale,
                crop_margin_squares=e.crop_margin_squares,
                use_sb_fallback=e.long_range_fallback, level_camera=e.level_camera,
                coarse_scale=e.coarse_search_scale, presence_test=e.presence_test,
                lens=camera_model.lens_or_none(K, distortion, distortion_model)),
            estimator=e, period_s=scenario.outer_loop_period_s, distortion=distortion,
            distortion_model=distortion_model, R_LC=camera_R_LC(cam))


def measure_frame(setup: EstimatorSetup, grey: np.ndarray | None, keypoints: np.ndarray | None,
                  prior_box, yaw_prior=None) -> tuple[pnp.CuePose | None, np.ndarray | None]:
    """One frame's raw measurement: (pose or None, the ordered corners used or None).
    yaw_prior: (yaw, sigma) rad from the filter while tracking, or None."""
    pose, corners, _ = measure_frame_points(setup, grey, keypoints, prior_box, yaw_prior)
    return pose, corners


def measure_frame_points(setup: EstimatorSetup, grey: np.ndarray | None,
                         keypoints: np.ndarray | None, prior_box, yaw_prior=None
                         ) -> tuple[pnp.CuePose | None, np.ndarray | None, np.ndarray | None]:
    """measure_frame, and all the cue's points as found (N, 2) px in the image, NaN rows for
    unseen ones (None when the cue was not found or its pose rejected)."""
    if grey is not None:
        detection = setup.cue.detect(grey, prior_box, setup.detector)
        if detection is None:
            return None, None, None
        points = detection.corners
    else:
        points = keypoints
    # A plug-in may see part of its points (NaN rows), as the synthetic camera does.
    seen = np.all(np.isfinite(points), axis=1)
    if seen.sum() < setup.cue.min_points:
        return None, None, None
    corners, p_Q = (points, setup.corners_Q) if seen.all() else (points[seen],
                                                                  setup.corners_Q[seen])
    # A real lens: solve on where a pinhole camera would see the points (the corners
    # returned stay in the image, for the tracking crop).
    ideal = setup.ideal_points(corners)
    front = setup.cue.seen_from_front
    pose = pnp.estimate_pose(setup.K, p_Q, ideal, setup.estimator, yaw_prior, R_LC=setup.R_LC,
                             seen_from_front=front)
    n = setup.cue.n_track_points
    if pose is None and len(p_Q) > n and seen[:n].all():
        # The outer points, farther from the centre, are the first to leave the level
        # camera's model (a board rolled with a deck, a bent print): the inner ones alone
        # may still fit it.
        pose = pnp.estimate_pose(setup.K, p_Q[:n], ideal[:n], setup.estimator, yaw_prior,
                                 R_LC=setup.R_LC, seen_from_front=front)
    if pose is None:
        return None, None, None
    return pose, corners, np.asarray(points, float)


def tracked_points(setup: EstimatorSetup, points: np.ndarray) -> np.ndarray:
    """The seen ones of the points that frame the tracking box (the plug-in's leading
    ``n_track_points``: the checkerboard's inner corners), (M, 2) px; all the seen points
    if fewer than two of those are (the synthetic camera's partial views)."""
    points = np.asarray(points, float)
    seen = np.all(np.isfinite(points), axis=1)
    lead = seen[:setup.cue.n_track_points]
    return points[:len(lead)][lead] if lead.sum() >= 2 else points[seen]


def reject_reason(setup: EstimatorSetup, grey: np.ndarray) -> str:
    """Why a frame searched whole gives no pose: the detector's reason (the plug-in's
    ``why_not_found``) or the pose solve's (:func:`drake_landing.cue_pose.pose.
    estimate_pose`), e.g. ``not_found``, ``larger_board``, ``reprojection``; "" if it gives
    one."""
    detection = setup.cue.detect(grey, None, setup.detector)
    if detection is None:
        return setup.cue.why_not_found(grey, setup.detector)
    points = detection.corners
    seen = np.all(np.isfinite(points), axis=1)
    if seen.sum() < setup.cue.min_points:
        return "too_few_points"
    ideal = setup.ideal_points(points[seen])
    reasons = []
    pose = pnp.estimate_pose(setup.K, setup.corners_Q[seen], ideal, setup.estimator,
                             reasons=reasons, R_LC=setup.R_LC,
                             seen_from_front=setup.cue.seen_from_front)
    return "" if pose is not None else (reasons[-1] if reasons else "pnp_failed")


def _pose_vector(valid: float, pose, active: float, common) -> np.ndarray:
    """A cue_pose vector: valid, the pose [fwd, side, vert, yaw], filter_active and the
    image fields (common)."""
    out = CuePoseVector(np.empty(CUE_POSE_SIZE))
    out.valid, out.pose, out.filter_active, out.image = valid, pose, active, common
    return np.asarray(out)


def _track_vector(box) -> np.ndarray:
    """The tracking state of a frame that found the cue in box (u0, v0, u1, v1)."""
    out = TrackState(np.zeros(TrackState.size))
    out.has_box, out.box = 1.0, box
    return np.asarray(out)


def _lost_track(missed: float) -> np.ndarray:
    """The tracking state of a frame that missed the cue (missed in a row)."""
    out = TrackState(np.zeros(TrackState.size))
    out.frames_missed = missed
    return np.asarray(out)


class CuePoseEstimator(LeafSystem):
    """Detects the cue, solves its pose and filters it, every ``period_s``.

    The update at each tick reads the camera at that instant and stores the estimate in
    discrete state; the ``cue_pose`` output is that state, so a controller updating on the
    same tick acts on the previous frame's estimate (one sample of vision latency, the
    paper's 0.1 s cycle).

    .. pydrake_system::

        name: CuePoseEstimator
        input_ports:
        - color_image (source="image") or keypoints (source="keypoints")
        - uav_state (optional)
        - frame_info (optional)
        output_ports:
        - cue_pose
        - raw_cue_pose
        - cue_box
        - frame_age
        - cue_points
        - cue_attitude
        - raw_capture_time

    - ``color_image``: ImageRgba8U from the gimballed RgbdSensor.
    - ``keypoints``: (N, 2) array of pixel positions, NaN rows for unseen points, in the
      order of the cue plug-in's ``points_Q`` (the synthetic camera; for the checkerboard
      its 9 inner corners and 16 outer ones).
    - ``uav_state`` (12): only its heading (index 5, the autopilot's own attitude estimate,
      no GPS) is read: the yaw prior is carried over the UAV's turn since the last frame, so
      the prior follows the cue when the UAV yaws instead of holding the solve back (and,
      at eye level, onto the mirror branch, which moves the other way). Unconnected: the
      prior is the last yaw as it was.
    - ``frame_info`` (2): ``[frame delivered, index of the frame captured]`` from
      CameraFaults; the filter fits each sample at its capture time and outputs the trend
      at the current frame. Unconnected: every frame is captured now.
    - ``cue_pose`` (10): ``[valid, fwd, side, vert (m), yaw (rad), filter_active,
      px_offset_x, px_offset_y (fractions of width/height from the image centre), corner_count,
      reprojection_error_px]``, filtered. An invalid frame keeps the last valid estimate with
      valid = 0; after FILTER_STALE_FRAMES invalid frames the filter restarts on the next
      detection.
    - ``raw_cue_pose`` (10): the same, unfiltered (filter_active is 0).
    - ``cue_box`` (6): ``[has_box, u_min, v_min, u_max, v_max, frames missed]``: the last
      frame's corner box (px; has_box 0 when that frame missed the cue) and how many frames
      in a row missed it (the WindowedCamera renders around the box).
    - ``frame_age`` (1, s): how old the frame behind the last valid estimate was when it
      arrived (0 unless CameraFaults delays frames): the PID softens its gains with it.
    - ``cue_points`` (2N): the last frame's points in the image, ``[u0, v0, u1, v1, ...]``
      px in the plug-in's order, NaN for unseen ones and all NaN when the frame gave no
      pose (for annotating frames and videos).
    - ``cue_attitude`` (2, rad): ``[roll, pitch]`` of the camera relative to the cue from the
      last valid frame (``pnp.CuePose``): 0 from the level-camera solve, measured with
      ``estimator.level_camera: false`` (the 6-DoF solve; not filtered).
    - ``raw_capture_time`` (1, s): when the frame behind ``raw_cue_pose`` was captured
      (NaN before the first pose): the relative-state estimator fuses it at that instant.
    """

    def __init__(self, setup: EstimatorSetup, source: str = "image"):
        super().__init__()
        if source not in ("image", "keypoints"):
            raise ValueError(f"source must be 'image' or 'keypoints', got {source!r}")
        self._setup = setup
        self._source = source
        if source == "image":
            self._input = self.DeclareAbstractInputPort(
                "color_image", AbstractValue.Make(ImageRgba8U()))
        else:
            self._input = self.DeclareAbstractInputPort(
                "keypoints", AbstractValue.Make(np.full((len(setup.corners_Q), 2), np.nan)))
        self._pose_state = self.DeclareDiscreteState(CUE_POSE_SIZE)
        self._raw_state = self.DeclareDiscreteState(CUE_POSE_SIZE)
        self._filter_state = self.DeclareDiscreteState(
            pose_filter.initial_state(setup.estimator.filter_window))
        self._track_state = self.DeclareDiscreteState(TrackState.size)
        self._uav = self.DeclareVectorInputPort("uav_state", STATE_SIZE)
        self._frame_info = self.DeclareVectorInputPort("frame_info", 2)
        self._heading_state = self.DeclareDiscreteState(np.full(1, np.nan))  # at last update
        self.DeclarePeriodicDiscreteUpdateEvent(setup.period_s, 0.0, self._update)
        self._cue_pose = self.DeclareStateOutputPort("cue_pose", self._pose_state)
        self._raw_pose = self.DeclareStateOutputPort("raw_cue_pose", self._raw_state)
        self._cue_box = self.DeclareStateOutputPort("cue_box", self._track_state)
        self._age_state = self.DeclareDiscreteState(1)
        self._frame_age = self.DeclareStateOutputPort("frame_age", self._age_state)
        self._points_state = self.DeclareDiscreteState(np.full(2 * len(setup.corners_Q), np.nan))
        self._cue_points = self.DeclareStateOutputPort("cue_points", self._points_state)
        self._attitude_state = self.DeclareDiscreteState(2)
        self._cue_attitude = self.DeclareStateOutputPort("cue_attitude", self._attitude_state)
        self._capture_state = self.DeclareDiscreteState(np.full(1, np.nan))
        self._raw_capture_time = self.DeclareStateOutputPort("raw_capture_time",
                                                             self._capture_state)

    @property
    def setup(self) -> EstimatorSetup:
        return self._setup

    def color_image_input_port(self):
        if self._source != "image":
            raise RuntimeError("this estimator reads keypoints, not images")
        return self._input

    def keypoints_input_port(self):
        if self._source != "keypoints":
            raise RuntimeError("this estimator reads images, not keypoints")
        return self._input

    def uav_state_input_port(self):
        return self._uav

    def frame_info_input_port(self):
        return self._frame_info

    def cue_pose_output_port(self):
        return self._cue_pose

    def raw_cue_pose_output_port(self):
        return self._raw_pose

    def cue_box_output_port(self):
        return self._cue_box

    def frame_age_output_port(self):
        return self._frame_age

    def cue_points_output_port(self):
        return self._cue_points

    def cue_attitude_output_port(self):
        return self._cue_attitude

    def raw_capture_time_output_port(self):
        return self._raw_capture_time

    def _update(self, context, discrete_state):
        setup = self._setup
        pose_vec = context.get_discrete_state(self._pose_state).get_value().copy()
        raw_vec = context.get_discrete_state(self._raw_state).get_value().copy()
        filt = context.get_discrete_state(self._filter_state).get_value()
        track = TrackState(context.get_discrete_state(self._track_state).get_value())
        prior_box = tuple(track.box) if track.has_box > 0 else None

        value = self._input.Eval(context)
        tick = round(context.get_time() / setup.period_s)
        yaw_prior = self._yaw_prior(context, discrete_state, pose_vec)
        missed = track.frames_missed
        if self._frame_info.HasValue(context) and self._frame_info.Eval(context)[0] < 0.5 \
                and CuePoseVector(pose_vec).valid > 0.5 and missed < FILTER_STALE_FRAMES:
            # No new frame this tick (dropped, late): not a miss of the cue. The filter's trend
            # carries the estimate to now, for at most FILTER_STALE_FRAMES ticks.
            predicted = pose_filter.predict(filt, setup.estimator, float(tick))
            if predicted is not None and np.all(np.isfinite(predicted)):
                CuePoseVector(pose_vec).pose = predicted
                discrete_state.get_mutable_vector(self._pose_state).SetFromVector(pose_vec)
                held = TrackState(np.array(track))
                held.frames_missed = missed + 1
                discrete_state.get_mutable_vector(self._track_state).SetFromVector(np.asarray(held))
                return
        if self._source == "image":
            rgba = np.asarray(value.data)
            frame = frame_for(setup.cue, rgba)  # grey, or colour for a colour cue
            pose, corners, points = measure_frame_points(
                setup if prior_box is not None else setup.lost_search(missed), frame, None,
                prior_box, yaw_prior)
        else:
            pose, corners, points = measure_frame_points(setup, None, np.asarray(value, float),
                                                         None, yaw_prior)
        discrete_state.get_mutable_vector(self._points_state).SetFromVector(
            np.full(2 * len(setup.corners_Q), np.nan) if points is None else points.ravel())

        if pose is None:
            CuePoseVector(pose_vec).valid = 0.0
            CuePoseVector(raw_vec).valid = 0.0
            discrete_state.get_mutable_vector(self._pose_state).SetFromVector(pose_vec)
            discrete_state.get_mutable_vector(self._raw_state).SetFromVector(raw_vec)
            discrete_state.get_mutable_vector(self._track_state).SetFromVector(
                _lost_track(missed + 1))
            return
        if missed >= FILTER_STALE_FRAMES:
            # Re-acquired after a loss: the window holds where the cue was, not where it is.
            filt = pose_filter.initial_state(setup.estimator.filter_window)
        self._store_pose(context, discrete_state, pose, points, filt, tick)

    def _yaw_prior(self, context, discrete_state, pose_vec):
        """(yaw, sigma) for the pose solve, or None; keeps the UAV's heading for the next.
        While the cue is in sight, the last estimate's yaw (filtered once the window is
        full) is the prior: near eye level the planar ambiguity's mirror branch wins a few
        frames in ten without it, and one such frame while the window fills used to lock
        the filter onto the mirror (side and yaw flipped)."""
        setup = self._setup
        heading = self._uav.Eval(context)[5] if self._uav.HasValue(context) else math.nan
        previous_heading = context.get_discrete_state(self._heading_state).get_value()[0]
        discrete_state.get_mutable_vector(self._heading_state).SetFromVector([heading])
        if setup.yaw_prior_sigma_rad > 0 and CuePoseVector(pose_vec).valid > 0.5:
            turned = heading - previous_heading  # NaN without a heading: no carry-over
            turned = math.remainder(turned, math.tau) if math.isfinite(turned) else 0.0
            # The relative yaw is about the cue's down axis: a left turn (+) decreases it.
            return (CuePoseVector(pose_vec).yaw - turned, setup.yaw_prior_sigma_rad)
        return None

    def _store_pose(self, context, discrete_state, pose, points, filt, tick: int) -> None:
        """A frame's pose into the filter, and the raw and filtered estimates into state."""
        setup = self._setup
        track = tracked_points(setup, points)
        offset = camera_model.cue_pixel_offset(track, setup.width, setup.height)
        raw = pose.as_array()
        # The filter fits against when each frame was captured and answers for now: a late
        # frame's estimate is carried forward by the trend (latency compensation).
        captured = tick
        if self._frame_info.HasValue(context):
            info = self._frame_info.Eval(context)
            if info[0] > 0.5:
                captured = int(info[1])
        new_filter, out = pose_filter.filter_step(filt, raw, setup.estimator, float(captured),
                                                  float(tick))
        discrete_state.get_mutable_vector(self._age_state).SetFromVector(
            [(tick - captured) * setup.period_s])
        if not np.all(np.isfinite(out.value)):  # cannot happen with a finite sample: guard
            new_filter, out = pose_filter.initial_state(setup.estimator.filter_window), \
                pose_filter.FilterOutput(raw.copy(), False, np.zeros(4, bool))
        common = [*offset, pose.n_corners, pose.reprojection_error_px]
        discrete_state.get_mutable_vector(self._attitude_state).SetFromVector(
            [pose.roll, pose.pitch])
        discrete_state.get_mutable_vector(self._raw_state).SetFromVector(
            _pose_vector(1.0, raw, 0.0, common))
        discrete_state.get_mutable_vector(self._capture_state).SetFromVector(
            [captured * setup.period_s])
        discrete_state.get_mutable_vector(self._pose_state).SetFromVector(
            _pose_vector(1.0, out.value, float(out.active), common))
        discrete_state.get_mutable_vector(self._filter_state).SetFromVector(new_filter)
        discrete_state.get_mutable_vector(self._track_state).SetFromVector(
            _track_vector(corner_detection.corner_box(track)))
