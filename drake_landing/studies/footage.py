"""Measurements of the real-footage tools against rendered ground truth.

Shared by ``tests/test_real_footage.py`` and ``analysis/real_footage.py``: calibration views
of a board rendered through a known lens, how well a calibration recovers that lens (each
pixel's ray, the distortion's displacement field), and the offline estimator's errors on a
flown approach against the truth in the simulator's log.
"""

from __future__ import annotations

import csv
from pathlib import Path

import cv2
import numpy as np

from drake_landing.camera.calibration_file import CameraCalibration
from drake_landing.camera.camera_model import undistort_points
from drake_landing.studies.board_views import BoardViewRenderer, calibration_poses

# The calibration board of the studies: 9 x 6 inner corners of 30 mm (an A4 print).
BOARD, SQUARE_M = (9, 6), 0.03
_CRITERIA = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 40, 1e-12)


def render_views(folder: Path, K: np.ndarray, width: int, height: int,
                 distortion: np.ndarray | None, n: int, seed: int,
                 distance_m: tuple[float, float] = (0.4, 0.75)) -> BoardViewRenderer:
    """n PNG views of the study board in folder (view_00.png, ...), as a person calibrating
    takes them (board_views.calibration_poses), through the lens (K, distortion)."""
    renderer = BoardViewRenderer(BOARD, SQUARE_M, K, width, height, distortion=distortion)
    folder.mkdir(parents=True, exist_ok=True)
    for i, X in enumerate(calibration_poses(renderer, n, np.random.default_rng(seed),
                                            distance_m)):
        cv2.imwrite(str(folder / f"view_{i:02d}.png"),
                    cv2.cvtColor(renderer.render(X), cv2.COLOR_RGB2BGR))
    return renderer


def _central_grid(width: int, height: int, fraction: float) -> np.ndarray:
    lo, hi = (1 - fraction) / 2, (1 + fraction) / 2
    u, v = np.meshgrid(np.linspace(lo, hi, 33) * (width - 1),
                       np.linspace(lo, hi, 25) * (height - 1))
    return np.c_[u.ravel(), v.ravel()]


def ray_error_px(K: np.ndarray, D: np.ndarray, calib: CameraCalibration, width: int,
                 height: int, fraction: float = 0.8) -> float:
    """The largest difference between the true lens's and the calibration's ray of a pixel
    over the central fraction of the image (in pixels of the true focal length)."""
    pts = _central_grid(width, height, fraction).reshape(-1, 1, 2)
    truth = cv2.undistortPoints(pts, K, D, criteria=_CRITERIA).reshape(-1, 2)
    model = cv2.undistortPoints(pts, calib.camera_matrix, calib.distortion_coefficients,
                                criteria=_CRITERIA).reshape(-1, 2)
    return float(np.linalg.norm((model - truth) * [K[0, 0], K[1, 1]], axis=1).max())


def distortion_field_error(K: np.ndarray, D: np.ndarray, calib: CameraCalibration,
                           width: int, height: int) -> dict:
    """How well the calibration's distortion model matches the lens's: the displacement
    each model applies to a pixel (undistorted minus distorted position, each with its own
    K), compared over the central 80 % and the whole image. Returns central_max_px,
    max_px, max_fraction (of the true displacement there), true_max_px."""
    out = {}
    for name, fraction in (("central", 0.8), ("all", 1.0)):
        pts = _central_grid(width, height, fraction)
        true_shift = undistort_points(pts, K, D) - pts
        model_shift = undistort_points(pts, calib.camera_matrix,
                                       calib.distortion_coefficients) - pts
        error = np.linalg.norm(model_shift - true_shift, axis=1)
        size = np.linalg.norm(true_shift, axis=1)
        out[name] = (float(error.max()), float((error / np.maximum(size, 1.0)).max()),
                     float(size.max()))
    return {"central_max_px": out["central"][0], "max_px": out["all"][0],
            "max_fraction": out["all"][1], "true_max_px": out["all"][2]}


def intrinsics_error(K: np.ndarray, calib: CameraCalibration) -> dict:
    """Relative errors of fx, fy, cx, cy."""
    got = (calib.fx, calib.fy, calib.cx, calib.cy)
    want = (K[0, 0], K[1, 1], K[0, 2], K[1, 2])
    return {name: float(g / w - 1) for name, g, w in zip(("fx", "fy", "cx", "cy"), got, want)}


def read_rows(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def errors_against_truth(poses: list[dict], log: list[dict], in_loop: bool = False
                         ) -> np.ndarray:
    """|estimate - truth| (fwd, side, vert m, yaw rad) of each valid frame k against log row
    k (the truth when frame k was taken). poses: poses.csv rows; in_loop: instead the
    estimate the loop flew on at row k (log.csv's est_*: the relative-state estimator's,
    which predicts the frame's latency away, so it is of row k's time too)."""
    rows = []
    for k, p in enumerate(poses[:len(log)]):
        source, prefix = (log[k], "est_") if in_loop else (p, "")
        valid = float(source[prefix + "valid"]) > 0.5
        if valid:
            rows.append([abs(float(source[prefix + c]) - float(log[k]["true_" + c]))
                         for c in ("fwd", "side", "vert", "yaw")])
    return np.array(rows).reshape(-1, 4)
