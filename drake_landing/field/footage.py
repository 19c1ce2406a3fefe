"""The cue pose estimator outside the simulator: a video file, a folder of images, or live
video (a camera, a stream, a file played at its rate; :mod:`~drake_landing.field.live`).

Runs the simulator's own :class:`~drake_landing.cue_pose.estimator.CuePoseEstimator`
(the same detector, undistortion with the calibration, pose solver and filter), frame by
frame, its periodic update driven at each frame's time (:class:`OfflineEstimator`), and
writes ``poses.csv`` and the annotated frames, handing each pose to a sink on the way (a
MAVLink link; :func:`estimate_footage`; the command is ``python -m drake_landing.estimate``).

Size: the offline and the live loop share the per-frame path and the annotation here.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import cv2
import numpy as np
from pydrake.systems.sensors import ImageRgba8U

from drake_landing.camera import camera_model
from drake_landing.camera.calibration_file import CalibrationError, CameraCalibration
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose.estimator import CuePoseEstimator, EstimatorSetup, reject_reason
from drake_landing.cue_pose.layout import CuePoseVector
from drake_landing.field.images import IMAGE_SUFFIXES, image_files, read_image
from drake_landing.field.live import CapturedFrame, capture_frames

if TYPE_CHECKING:
    from drake_landing.scenario.schema import Scenario

POSE_COLUMNS = ("frame", "file", "t", "valid", "fwd", "side", "vert", "yaw",
                "reprojection_error_px", "roll", "pitch", "points", "reject_reason")
# What to try when most frames are refused for a reason (the "no cue" error's advice).
ADVICE = {
    "not_found": "check --board (inner corners, cols x rows) and --square-mm",
    "larger_board": "the grid found continues past its edge: give --board the whole "
                    "board's inner corners",
    "no_level_pose": "the camera is not level: try --no-level-camera",
    "reprojection": "the corners do not fit a pose: try --no-level-camera if the camera "
                    "is not level, else check that --calibration is this camera's",
    "behind_camera": "check that --calibration is this camera's",
    "pnp_failed": "check that --calibration is this camera's",
    "yaw_limit": "the board is seen almost edge-on",
    "no_contrast": "the board is too dark or washed out",
    "grid_folded": "check --board", "grid_spacing": "check --board",
    "mixed_squares": "check --board", "no_margin": "the cue needs its white margin",
    "grid_not_planar": "the lens bends the grid: calibrate it (python -m "
                       "drake_landing.calibrate)",
    "filter_outlier": "try --no-filter",
    "unreadable": "the images cannot be decoded",
    "corrupt": "the images are truncated or damaged",
    "frame_size": "the frames are not the calibration's size",
    "unsupported_format": "the frames are not 8-bit grey, BGR or BGRA",
    "error": "the estimator failed on these frames (the first error is in summary.json)",
}
# What a frame that cannot be used is refused as (poses.csv reject_reason), beside the
# estimator's own reasons.
FRAME_PROBLEMS = ("unreadable", "corrupt", "frame_size", "unsupported_format", "error")
VIDEO_SUFFIXES = (".mp4", ".avi", ".mkv", ".mov", ".m4v", ".webm", ".mpg", ".mpeg", ".wmv")


class EstimateError(ValueError):
    """Bad input to the offline estimator: a one-line message for the user."""


class PoseSink(Protocol):
    """Where each frame's pose goes besides poses.csv (a MAVLink link): ``send`` gets the
    frame and its accepted pose (None: no pose) and returns its poses.csv cells (one per
    ``columns``); ``summary`` its part of the run's summary."""
    columns: tuple[str, ...]

    def send(self, frame: CapturedFrame, pose: np.ndarray | None,
             attitude: np.ndarray | None) -> list: ...

    def summary(self) -> dict: ...


@dataclass
class Footage:
    """Frames (name, image or None if it cannot be decoded, the problem: "", "unreadable",
    "corrupt"), their rate and count."""
    frames: Iterator[tuple[str, np.ndarray | None, str]]
    fps: float
    count: int  # for the progress bar (a video's header may be approximate)
    is_video: bool


def open_footage(path: str | Path, fps: float | None = None) -> Footage:
    """A video file (its own frame rate unless fps is given) or a folder of images sorted by
    name (fps required to give them times: default 10, the simulator's outer loop)."""
    path = Path(path)
    if not path.exists():
        raise EstimateError(f"input not found: {path}")
    if path.is_dir():
        try:
            files = image_files(path)
        except CalibrationError as e:
            raise EstimateError(str(e)) from None

        def images():
            for f in files:
                yield (f.name, *read_image(f))

        return Footage(images(), fps or 10.0, len(files), False)
    if path.suffix.lower() in IMAGE_SUFFIXES:
        raise EstimateError(f"{path} is one image: give the folder of images, or a video")
    capture = cv2.VideoCapture(str(path))
    ok, first = capture.read() if capture.isOpened() else (False, None)
    if not ok or first is None:
        capture.release()
        raise EstimateError(f"cannot read a frame of video {path} (not a video, or a codec "
                            "OpenCV's build lacks)")
    rate = fps or capture.get(cv2.CAP_PROP_FPS)
    if not rate or not math.isfinite(rate) or rate <= 0:
        capture.release()
        raise EstimateError(f"video {path} does not say its frame rate: give --fps")
    count = int(capture.get(cv2.CAP_PROP_FRAME_COUNT) or 0)

    return Footage(capture_frames(capture, first), float(rate), count, True)


def usable_image(image: np.ndarray | None, width: int, height: int
                 ) -> tuple[np.ndarray | None, str]:
    """(BGR image, "") of a frame the estimator can take (8-bit grey, BGR or BGRA, the
    calibration's width x height), or (None, why): "unreadable", "unsupported_format",
    "frame_size"."""
    if image is None:
        return None, "unreadable"
    if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim not in (2, 3) \
            or (image.ndim == 3 and image.shape[2] not in (1, 3, 4)):
        return None, "unsupported_format"
    if image.shape[1] != width or image.shape[0] != height:
        return None, "frame_size"
    if image.ndim == 2 or image.shape[2] == 1:
        return cv2.cvtColor(image, cv2.COLOR_GRAY2BGR), ""
    if image.shape[2] == 4:
        return cv2.cvtColor(image, cv2.COLOR_BGRA2BGR), ""
    return image, ""


def estimator_setup(scenario: Scenario, calib: CameraCalibration, fps: float) -> EstimatorSetup:
    """The scenario's estimator (cue, detector, solver, filter) at the calibration's
    intrinsics, its update period one frame."""
    setup = EstimatorSetup.from_scenario(scenario, calib.camera_matrix.copy(),
                                         calib.distortion_coefficients.copy(),
                                         calib.distortion_model)
    return dataclasses.replace(setup, width=calib.image_width, height=calib.image_height,
                               period_s=1.0 / fps)


class OfflineEstimator:
    """Drives a CuePoseEstimator one frame at a time, outside a simulator: the frame is
    fixed on its image input at t = k / fps and its periodic update applied."""

    def __init__(self, setup: EstimatorSetup):
        self.setup = setup
        self.system = CuePoseEstimator(setup, source="image")
        self.context = self.system.CreateDefaultContext()
        # Fixed once; each frame is converted into it in place (GetMutableData tells the
        # context that it changed) instead of a 3.7 MB copy into a new fixed value.
        self._fixed = self.system.color_image_input_port().FixValue(
            self.context, ImageRgba8U(setup.width, setup.height))
        self._k = 0

    def step(self, bgr: np.ndarray, t: float | None = None
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(filtered cue_pose, raw_cue_pose, cue_points, cue_attitude) after this frame,
        taken at t (s; default k / fps: a live source's frames come when they come)."""
        h, w = bgr.shape[:2]
        if (w, h) != (self.setup.width, self.setup.height):
            raise EstimateError(f"frame {self._k} is {w}x{h} but the calibration is for "
                                f"{self.setup.width}x{self.setup.height} (calibrate at the "
                                "footage's resolution)")
        rgba = self._fixed.GetMutableData().get_mutable_value().mutable_data
        cv2.cvtColor(bgr, cv2.COLOR_BGR2RGBA, dst=rgba)
        self.context.SetTime(self._k * self.setup.period_s if t is None else t)
        update = self.system.EvalUniquePeriodicDiscreteUpdate(self.context)
        self.context.get_mutable_discrete_state().SetFrom(update)
        self._k += 1
        return (self.system.cue_pose_output_port().Eval(self.context).copy(),
                self.system.raw_cue_pose_output_port().Eval(self.context).copy(),
                self.system.cue_points_output_port().Eval(self.context).copy(),
                self.system.cue_attitude_output_port().Eval(self.context).copy())


def pose_row(k: int, name: str, t: float, pose: np.ndarray, attitude: np.ndarray,
             level_camera: bool, fresh: bool, reason: str = "") -> list:
    """One poses.csv row (POSE_COLUMNS); empty pose fields unless this frame gave a pose,
    and then reason (``reject_reason``) says why not."""
    view = CuePoseVector(pose)
    valid = fresh and view.valid > 0.5
    row = [k, name, f"{t:.4f}", int(valid)]
    if not valid:
        return row + [""] * (len(POSE_COLUMNS) - len(row) - 1) + [reason]
    row += [f"{value:.5f}" for value in view.pose]
    row.append(f"{view.reprojection_error_px:.4f}")
    row += ["", ""] if level_camera else [f"{attitude[0]:.5f}", f"{attitude[1]:.5f}"]
    row.append(int(view.corner_count))
    row.append("")
    return row


def frame_reason(setup: EstimatorSetup, bgr: np.ndarray, raw: np.ndarray) -> str:
    """Why a frame has no pose in poses.csv: the raw measurement's reason
    (:func:`reject_reason`), or ``filter_outlier`` when the frame gave one the filter did
    not pass."""
    if CuePoseVector(raw).valid > 0.5:
        return "filter_outlier"
    frame = cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB) if setup.cue.image == "rgb" \
        else cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)
    return reject_reason(setup, frame) or "filter_outlier"


def annotate(bgr: np.ndarray, pose: np.ndarray, points: np.ndarray, attitude: np.ndarray,
             setup: EstimatorSetup, t: float, level_camera: bool) -> np.ndarray:
    """The frame with the detected points, the cue frame's axes (x red right, y green down,
    z blue into the board) and the numbers."""
    out = bgr.copy()
    scale = max(1, round(out.shape[1] / 1280))
    pts = points.reshape(-1, 2)
    for i, (u, v) in enumerate(pts):
        if np.isfinite(u) and np.isfinite(v):
            colour = (0, 200, 255) if i else (255, 0, 255)  # the first point in magenta
            cv2.circle(out, (round(u), round(v)), 4 * scale, colour, scale, cv2.LINE_AA)
    view = CuePoseVector(pose)
    valid = view.valid > 0.5 and np.all(np.isfinite(pts))
    if valid:
        roll, pitch = attitude
        R_QC = pnp.rotation_from_yaw_pitch_roll(view.yaw, pitch, roll)
        p_QC = -np.array([view.side, view.vert, view.fwd])
        R_CQ = R_QC.T
        tvec = -R_CQ @ p_QC
        length = 0.5 * setup.cue.pattern_width_m
        axes_Q = np.array([[0, 0, 0], [length, 0, 0], [0, length, 0], [0, 0, length]], float)
        axes_C = axes_Q @ R_CQ.T + tvec
        if np.all(axes_C[:, 2] > 0.01):  # all in front of the camera
            uv = camera_model.project_points(axes_C, setup.K, setup.distortion,
                                             setup.distortion_model)
            origin, *ends = (tuple(int(round(c)) for c in p) for p in uv.reshape(-1, 2))
            for end, colour in zip(ends, ((0, 0, 255), (0, 255, 0), (255, 0, 0))):  # BGR
                cv2.line(out, origin, end, colour, 2 * scale, cv2.LINE_AA)
        text = (f"t {t:.2f} s  fwd {view.fwd:.3f}  side {view.side:.3f}  vert "
                f"{view.vert:.3f} m  yaw {math.degrees(view.yaw):.1f} deg")
        if not level_camera:
            text += f"  roll {math.degrees(roll):.1f}  pitch {math.degrees(pitch):.1f} deg"
        text += f"  {view.reprojection_error_px:.2f} px"
        colour = (40, 220, 40)
    else:
        text, colour = f"t {t:.2f} s  no cue", (40, 40, 230)
    font, size = cv2.FONT_HERSHEY_SIMPLEX, 0.6 * scale
    (w, h), base = cv2.getTextSize(text, font, size, scale)
    cv2.rectangle(out, (4, 4), (16 + w, 16 + h + base), (0, 0, 0), cv2.FILLED)
    cv2.putText(out, text, (10, 10 + h), font, size, colour, scale, cv2.LINE_AA)
    return out


def __getattr__(name: str):
    # The estimate's loop lives in estimate_run (which reads this module's parts).
    if name == "estimate_footage":
        from drake_landing.field.estimate_run import estimate_footage
        return estimate_footage
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
