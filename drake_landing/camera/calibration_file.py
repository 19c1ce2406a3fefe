"""The camera calibration file, which ``calibrate`` writes and the simulated camera, the
estimator and the field tools read.

The file is an OpenCV ``FileStorage`` YAML with the keys OpenCV's calibration sample writes
and reads (``image_width``, ``image_height``, ``camera_matrix``, ``distortion_coefficients``,
``avg_reprojection_error``, ``per_view_reprojection_errors``, ``board_width``,
``board_height``, ``square_size``, ``nr_of_frames``, ``calibration_time``, ``fisheye_model``:
1 for OpenCV's fisheye model, whose ``distortion_coefficients`` are its k1..k4), plus the views
used and rejected: :func:`read_calibration` and :func:`write_calibration`.

"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

# OpenCV's distortion models: (k1, k2, p1, p2[, k3[, k4, k5, k6[, s1..s4[, tx, ty]]]]).
DISTORTION_LENGTHS = (4, 5, 8, 12, 14)
LENS_MODELS = ("opencv", "fisheye")  # camera_model.LENS_MODELS (calibrate's --lens)


class CalibrationError(ValueError):
    """A calibration that cannot be made or read: the message is one line for the user."""


@dataclass
class CameraCalibration:
    """Intrinsics of one camera at one resolution (OpenCV's pinhole + distortion model)."""
    image_width: int
    image_height: int
    camera_matrix: np.ndarray  # K (3, 3), px
    distortion_coefficients: np.ndarray  # (N,), OpenCV's order
    avg_reprojection_error: float = math.nan  # RMS over all corners of the views used, px
    per_view_reprojection_errors: np.ndarray = field(default_factory=lambda: np.zeros(0))
    views: list[str] = field(default_factory=list)  # the views used, in order
    rejected_views: list[str] = field(default_factory=list)
    rejection_reasons: list[str] = field(default_factory=list)
    board: tuple[int, int] = (0, 0)  # (cols, rows) of inner corners
    square_size_m: float = math.nan
    # Standard deviations of fx, fy, cx, cy (px) from the solve (OpenCV's estimate).
    intrinsics_std: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    # The camera on the vehicle (optional keys, for LANDING_TARGET): fixed at this pitch
    # (deg, + up; None: level-stabilised) and its position from the vehicle's origin (m, FRD).
    mount_pitch_deg: float | None = None
    mount_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    # "opencv" (cv2.calibrateCamera's radial-tangential model) or "fisheye" (cv2.fisheye's
    # k1..k4; the file's fisheye_model: 1, as OpenCV's calibration sample writes it).
    distortion_model: str = "opencv"

    @property
    def fx(self) -> float:
        return float(self.camera_matrix[0, 0])

    @property
    def fy(self) -> float:
        return float(self.camera_matrix[1, 1])

    @property
    def cx(self) -> float:
        return float(self.camera_matrix[0, 2])

    @property
    def cy(self) -> float:
        return float(self.camera_matrix[1, 2])

    @property
    def distorted(self) -> bool:
        return bool(np.any(self.distortion_coefficients != 0))


def _write_strings(fs, name: str, values: list[str]) -> None:
    fs.startWriteStruct(name, cv2.FileNode_SEQ)
    for v in values:
        fs.write("", v)
    fs.endWriteStruct()


FILE_SUFFIXES = (".yaml", ".yml", ".xml", ".json")  # what OpenCV's FileStorage writes


def check_output_path(path: str | Path) -> None:
    """Raises CalibrationError unless path names a file FileStorage can write."""
    if Path(path).suffix.lower() not in FILE_SUFFIXES:
        raise CalibrationError(f"--output must end in .yaml, .yml, .xml or .json (OpenCV "
                               f"FileStorage), got {Path(path).name!r}")


def write_calibration(path: str | Path, calib: CameraCalibration) -> None:
    """Writes the calibration as OpenCV FileStorage YAML (see the module docstring)."""
    check_output_path(path)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    if not fs.isOpened():
        raise CalibrationError(f"cannot write {path}")
    fs.write("calibration_time", time.strftime("%a %b %d %H:%M:%S %Y"))
    fs.write("nr_of_frames", len(calib.views))
    fs.write("image_width", int(calib.image_width))
    fs.write("image_height", int(calib.image_height))
    fs.write("board_width", int(calib.board[0]))
    fs.write("board_height", int(calib.board[1]))
    fs.write("square_size", float(calib.square_size_m))
    if calib.distortion_model == "fisheye":
        fs.write("fisheye_model", 1)
    fs.write("camera_matrix", np.asarray(calib.camera_matrix, np.float64))
    fs.write("distortion_coefficients",
             np.asarray(calib.distortion_coefficients, np.float64).reshape(-1, 1))
    fs.write("avg_reprojection_error", float(calib.avg_reprojection_error))
    fs.write("per_view_reprojection_errors",
             np.asarray(calib.per_view_reprojection_errors, np.float64).reshape(-1, 1))
    fs.write("intrinsics_std_fx_fy_cx_cy",
             np.asarray(calib.intrinsics_std, np.float64).reshape(-1, 1))
    _write_strings(fs, "views", calib.views)
    _write_strings(fs, "rejected_views", calib.rejected_views)
    _write_strings(fs, "rejection_reasons", calib.rejection_reasons)
    if calib.mount_pitch_deg is not None:
        fs.write("mount_pitch_deg", float(calib.mount_pitch_deg))
    if any(calib.mount_offset_m):
        fs.write("mount_offset_m", np.asarray(calib.mount_offset_m, np.float64).reshape(-1, 1))
    fs.release()


def _strings(node) -> list[str]:
    if node.empty() or not node.isSeq():
        return []
    return [node.at(i).string() for i in range(node.size())]


def read_calibration(path: str | Path) -> CameraCalibration:
    """Reads a calibration file (this package's or OpenCV's sample's); CalibrationError,
    one line, for a missing file, one OpenCV cannot parse, a missing key or a bad value."""
    path = Path(path)
    if not path.is_file():
        raise CalibrationError(f"calibration file not found: {path}")
    try:
        fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    except Exception:  # cv2.error, or SystemError from the binding on a parse error
        fs = None
    if fs is None or not fs.isOpened():
        raise CalibrationError(f"not an OpenCV FileStorage file: {path}")
    try:
        def node(key):
            n = fs.getNode(key)
            if n.empty():
                raise CalibrationError(f"{path}: no '{key}' (an OpenCV calibration file has "
                                       "image_width, image_height, camera_matrix, "
                                       "distortion_coefficients)")
            return n

        width, height = int(node("image_width").real()), int(node("image_height").real())
        K = node("camera_matrix").mat()
        D = node("distortion_coefficients").mat()
        avg = fs.getNode("avg_reprojection_error")
        per_view = fs.getNode("per_view_reprojection_errors")
        calib = CameraCalibration(
            image_width=width, image_height=height,
            camera_matrix=None if K is None else np.asarray(K, float),
            distortion_coefficients=None if D is None else np.asarray(D, float).ravel(),
            avg_reprojection_error=float(avg.real()) if not avg.empty() else math.nan,
            per_view_reprojection_errors=(np.asarray(per_view.mat(), float).ravel()
                                          if not per_view.empty() and per_view.isMap()
                                          else np.zeros(0)),
            views=_strings(fs.getNode("views")),
            rejected_views=_strings(fs.getNode("rejected_views")),
            rejection_reasons=_strings(fs.getNode("rejection_reasons")))
        std = fs.getNode("intrinsics_std_fx_fy_cx_cy")
        if not std.empty() and std.mat() is not None:
            calib.intrinsics_std = np.asarray(std.mat(), float).ravel()[:4]
        fisheye = fs.getNode("fisheye_model")
        if not fisheye.empty() and fisheye.real() != 0:
            calib.distortion_model = "fisheye"
        bw, bh, sq = (fs.getNode(k) for k in ("board_width", "board_height", "square_size"))
        if not (bw.empty() or bh.empty()):
            calib.board = (int(bw.real()), int(bh.real()))
        if not sq.empty():
            calib.square_size_m = float(sq.real())
        _read_mount(fs, calib, path)
    finally:
        fs.release()
    check_calibration(calib, str(path))
    return calib


def _read_mount(fs, calib: CameraCalibration, path: Path) -> None:
    pitch, offset = fs.getNode("mount_pitch_deg"), fs.getNode("mount_offset_m")
    if not pitch.empty():
        value = pitch.real()
        if not (math.isfinite(value) and -90.0 <= value <= 90.0):
            raise CalibrationError(f"{path}: mount_pitch_deg must be -90..90 (got {value:g})")
        calib.mount_pitch_deg = float(value)
    if not offset.empty():
        values = offset.mat() if offset.isMap() else np.array(
            [offset.at(i).real() for i in range(offset.size())])
        values = np.asarray(values, float).ravel()
        if values.size != 3 or not np.all(np.isfinite(values)):
            raise CalibrationError(f"{path}: mount_offset_m must be three numbers (m, FRD)")
        calib.mount_offset_m = tuple(float(v) for v in values)


def check_calibration(calib: CameraCalibration, where: str = "calibration") -> None:
    """CalibrationError for values no camera has."""
    if calib.image_width < 1 or calib.image_height < 1:
        raise CalibrationError(f"{where}: image_width and image_height must be >= 1 (got "
                               f"{calib.image_width}x{calib.image_height})")
    K = calib.camera_matrix
    if K is None or K.shape != (3, 3) or not np.all(np.isfinite(K)):
        raise CalibrationError(f"{where}: camera_matrix must be a finite 3x3 matrix")
    if not (K[0, 0] > 0 and K[1, 1] > 0 and K[2, 2] == 1 and K[1, 0] == 0 and K[2, 0] == 0
            and K[2, 1] == 0):
        raise CalibrationError(f"{where}: camera_matrix must be [[fx, s, cx], [0, fy, cy], "
                               "[0, 0, 1]] with fx, fy > 0")
    if not (0 <= K[0, 2] <= calib.image_width and 0 <= K[1, 2] <= calib.image_height):
        raise CalibrationError(f"{where}: the principal point ({K[0, 2]:g}, {K[1, 2]:g}) is "
                               f"outside the {calib.image_width}x{calib.image_height} image")
    D = calib.distortion_coefficients
    if calib.distortion_model == "fisheye":
        if D is None or len(D) != 4 or not np.all(np.isfinite(D)):
            raise CalibrationError(f"{where}: a fisheye's distortion_coefficients must be 4 "
                                   "finite numbers (OpenCV's fisheye k1..k4)")
    elif D is None or len(D) not in DISTORTION_LENGTHS or not np.all(np.isfinite(D)):
        raise CalibrationError(f"{where}: distortion_coefficients must be {DISTORTION_LENGTHS}"
                               " finite numbers (OpenCV's models)")
