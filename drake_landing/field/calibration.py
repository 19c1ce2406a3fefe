"""Camera calibration from chessboard views (``python -m drake_landing.calibrate``).

Pure functions (no Drake): :func:`calibrate` runs OpenCV's chessboard calibration on a set
of views (intrinsics and distortion, Zhang's method as ``cv2.calibrateCamera`` implements
it, or ``cv2.fisheye.calibrate`` for a fisheye lens), rejecting views that would spoil it: no
board or a partial one (the detectors need every inner corner), an image of another size,
and after a first solve the views whose own reprojection error is far above the others' (a
board that moved during the exposure, a blurred one, a wrong detection), solved again
without them. Each view's board is searched by both of OpenCV's detectors (the sector-based
``findChessboardCornersSB`` and the classic ``findChessboardCorners`` with ``cornerSubPix``):
a view either reads is used, with the sector-based detector's corners where it reads it
(OpenCV's more accurate one on sharp views), unless the classic detector's corners fit the
camera clearly better over the whole set (its reprojection error less than
CLASSIC_PREFERRED_RATIO of the other's: the sector-based corners of dark, noisy photographs
are the noisier). Each view's
sharpness is measured (``cv2.estimateChessboardSharpness``: the black-to-white edge width)
and only rejects it with an explicit ``max_edge_width_px`` (no fixed limit: a real lens's
edges are wider than a renderer's).

The file it writes: :mod:`drake_landing.camera.calibration_file`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import cv2
import numpy as np

from drake_landing.camera.calibration_file import (
    LENS_MODELS,
    CalibrationError,
    CameraCalibration,
)

MIN_VIEWS = 4
_SB_FLAGS = cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_EXHAUSTIVE | cv2.CALIB_CB_ACCURACY
_CB_FLAGS = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
_SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.001)
# The classic detector's corners are used for every view it reads when their solve's RMS
# error is below this fraction of the sector-based corners' (on rendered and sharp real
# views the two are within 10 % of each other, and the sector-based corners give the truer
# lens model; on noisy views the classic window averages the noise away).
CLASSIC_PREFERRED_RATIO = 0.85


@dataclass
class ViewResult:
    """What happened to one view: its corners (cols * rows, 2) if used, or why not; the
    detector whose corners are used ("sb" or "classic")."""
    name: str
    corners: np.ndarray | None = None
    edge_width_px: float = math.nan
    reprojection_error_px: float = math.nan
    rejected: str = ""  # empty: used
    detector: str = ""
    # Each detector's corners of this view (cols * rows, 2), row-major from the same corner.
    candidates: dict = field(default_factory=dict, repr=False)


def parse_board(text: str) -> tuple[int, int]:
    """'COLSxROWS' of inner corners, as OpenCV's calibration sample counts them."""
    parts = str(text).lower().replace(" ", "").split("x")
    try:
        cols, rows = (int(p) for p in parts)
    except ValueError:
        raise CalibrationError(f"--board must be COLSxROWS of inner corners, e.g. 9x6 "
                               f"(got {text!r})") from None
    if cols < 2 or rows < 2:
        raise CalibrationError(f"--board needs at least 2x2 inner corners (got {text!r})")
    return cols, rows


def board_points(board: tuple[int, int], square_m: float) -> np.ndarray:
    """The inner corners (cols * rows, 3) on the board plane z = 0, row-major from the first
    corner the detector reports, m."""
    cols, rows = board
    grid = np.mgrid[0:cols, 0:rows].T.reshape(-1, 2) * square_m
    return np.c_[grid, np.zeros(len(grid))].astype(np.float32)


def find_board(grey: np.ndarray, board: tuple[int, int]) -> np.ndarray | None:
    """All the inner corners of a calibration board (cols * rows, 2) px, or None if the
    board is not in view or only partly: the sector-based detector's, else the classic
    one's (:func:`find_board_both`)."""
    found = find_board_both(grey, board)
    return found.get("sb", found.get("classic"))


def find_board_both(grey: np.ndarray, board: tuple[int, int]) -> dict[str, np.ndarray]:
    """The inner corners (cols * rows, 2) px that each of OpenCV's detectors finds: "sb"
    (findChessboardCornersSB, exhaustive, sub-pixel accurate) and "classic"
    (findChessboardCorners, then cornerSubPix in a window of a third of a square), in the
    same row-major order (the classic grid turned to start at the SB grid's first corner);
    empty where neither reads the whole board."""
    out = {}
    n = board[0] * board[1]
    found, corners = cv2.findChessboardCornersSB(grey, board, flags=_SB_FLAGS)
    if found and corners is not None and len(corners) == n:
        out["sb"] = corners.reshape(-1, 2).astype(np.float64)
    found, corners = cv2.findChessboardCorners(grey, board, flags=_CB_FLAGS)
    if found and corners is not None and len(corners) == n:
        pts = corners.reshape(-1, 2)
        gaps = np.linalg.norm(pts[:, None] - pts[None], axis=2)
        np.fill_diagonal(gaps, np.inf)
        half = int(np.clip(round(0.35 * float(np.median(gaps.min(axis=1)))), 2, 11))
        refined = cv2.cornerSubPix(grey, corners.astype(np.float32), (half, half), (-1, -1),
                                   _SUBPIX_CRITERIA).reshape(-1, 2).astype(np.float64)
        if "sb" in out:
            refined = _same_order(refined, out["sb"], board)
        if refined is not None:
            out["classic"] = refined
    return out


def _same_order(corners: np.ndarray, reference: np.ndarray, board: tuple[int, int]
                ) -> np.ndarray | None:
    """corners in reference's row-major order: the grid's symmetry (a half turn, a flip)
    that puts each corner nearest its reference; None if none does (another grid)."""
    cols, rows = board
    g = corners.reshape(rows, cols, 2)
    options = [g, g[::-1, ::-1], g[::-1, :], g[:, ::-1]]
    best = min(options, key=lambda o: float(np.abs(o.reshape(-1, 2) - reference).max()))
    best = best.reshape(-1, 2)
    gaps = np.linalg.norm(np.diff(reference.reshape(rows, cols, 2), axis=1), axis=2)
    if np.abs(best - reference).max() > 0.5 * float(np.median(gaps)):
        return None
    return best


def edge_width_px(grey: np.ndarray, board: tuple[int, int], corners: np.ndarray) -> float:
    """The board's mean black-to-white transition width (10 % to 90 %), px: about 1-2 px
    for a sharp image, wider with defocus or motion blur."""
    pts = corners.reshape(-1, 1, 2).astype(np.float32)
    result, _ = cv2.estimateChessboardSharpness(grey, board, pts)
    return float(result[0])


def detect_views(images: Iterable[tuple[str, np.ndarray | None]], board: tuple[int, int],
                 max_edge_width_px: float, progress=None) -> tuple[list[ViewResult],
                                                                  tuple[int, int]]:
    """Finds the board in each (name, image[, problem]) (image None: unreadable, or the
    problem: "unreadable", "corrupt") and judges its sharpness;
    returns the per-view results and the image size (that of the first readable view).
    images is read once (a generator keeps one image in memory at a time)."""
    results, size = [], None
    for name, image, *problem in images:
        if progress is not None:
            progress.update(1)
        view = ViewResult(name)
        results.append(view)
        if image is None:
            view.rejected = f"{(problem or ['unreadable'])[0] or 'unreadable'} image"
            continue
        grey = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        h, w = grey.shape
        if size is None:
            size = (w, h)
        if (w, h) != size:
            view.rejected = f"size {w}x{h} differs from the first view's {size[0]}x{size[1]}"
            continue
        view.candidates = find_board_both(grey, board)
        if not view.candidates:
            view.rejected = "no complete board (absent, partly out of view or too blurred)"
            continue
        view.detector = "sb" if "sb" in view.candidates else "classic"
        view.corners = view.candidates[view.detector]
        view.edge_width_px = edge_width_px(grey, board, view.corners)
        if not view.edge_width_px <= max_edge_width_px:
            view.rejected = (f"blurred: edge width {view.edge_width_px:.2f} px > "
                             f"{max_edge_width_px:g}")
            view.corners = None
            continue
    return results, size


def _solve(views: list[ViewResult], object_points, size, flags, lens: str = "opencv"):
    """(rms, K, D, intrinsics std (4; NaN for a fisheye), per-view rms, rvecs, tvecs)."""
    obj = [object_points] * len(views)
    img = [v.corners.reshape(-1, 1, 2).astype(np.float32) for v in views]
    if lens == "fisheye":
        return _solve_fisheye(obj, img, size, flags)
    rms, K, D, rvecs, tvecs, std_intrinsics, _, per_view = cv2.calibrateCameraExtended(
        obj, img, size, None, None, flags=flags)
    return float(rms), K, D.ravel(), std_intrinsics.ravel(), per_view.ravel(), rvecs, tvecs


def _solve_fisheye(obj, img, size, flags):
    """cv2.fisheye.calibrate (skew fixed at 0, extrinsics re-estimated); its per-view RMS
    from the fisheye projection (it reports none, nor the intrinsics' deviations)."""
    obj = [o.reshape(-1, 1, 3).astype(np.float64) for o in obj]
    img = [i.reshape(-1, 1, 2).astype(np.float64) for i in img]
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 100, 1e-9)
    fisheye_flags = cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW | flags
    try:
        rms, K, D, rvecs, tvecs = cv2.fisheye.calibrate(obj, img, size, None, None,
                                                        flags=fisheye_flags, criteria=criteria)
    except cv2.error as e:
        raise CalibrationError(f"the fisheye model does not fit these views "
                               f"({str(e).strip().splitlines()[-1]})") from None
    per_view = np.array([_view_rms(o, i, r, t, K, D, "fisheye")
                         for o, i, r, t in zip(obj, img, rvecs, tvecs)])
    return float(rms), K, D.ravel(), np.full(4, np.nan), per_view, rvecs, tvecs


def _view_rms(obj, img, rvec, tvec, K, D, lens: str) -> float:
    if lens == "fisheye":
        uv, _ = cv2.fisheye.projectPoints(obj.reshape(-1, 1, 3), rvec, tvec, K, D)
    else:
        uv, _ = cv2.projectPoints(obj.reshape(-1, 1, 3), rvec, tvec, K, D)
    d = uv.reshape(-1, 2) - np.asarray(img, float).reshape(-1, 2)
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


def _use_detector(views: list[ViewResult], preferred: str) -> None:
    """Each view's corners: the preferred detector's where it read the board."""
    for view in views:
        view.detector = preferred if preferred in view.candidates else \
            next(iter(view.candidates))
        view.corners = view.candidates[view.detector]


def calibrate(images: Iterable[tuple[str, np.ndarray | None]], board: tuple[int, int],
              square_m: float, *, max_edge_width_px: float = math.inf,
              outlier_factor: float = 3.0, min_outlier_px: float = 0.5,
              flags: int = 0, progress=None, lens: str = "opencv"
              ) -> tuple[CameraCalibration, list[ViewResult]]:
    """Calibrates from (name, BGR or grey image) views of a board of (cols, rows) inner
    corners of square_m squares, for OpenCV's lens model lens ("opencv" or "fisheye"). A
    view whose own RMS reprojection error exceeds both outlier_factor times the median
    view's and min_outlier_px is dropped and the camera solved again (repeated while that
    finds one). The sector-based detector's corners are used where it reads the board, the
    classic one's elsewhere, or the classic one's wherever it reads the board if the
    camera solved from them fits CLASSIC_PREFERRED_RATIO times better. Raises
    CalibrationError when fewer than MIN_VIEWS views are usable."""
    if not square_m > 0:
        raise CalibrationError(f"--square-mm must be > 0 (got {square_m * 1000:g})")
    if lens not in LENS_MODELS:
        raise CalibrationError(f"--lens must be one of {', '.join(LENS_MODELS)} (got {lens!r})")
    results, size = detect_views(images, board, max_edge_width_px, progress)
    used = [v for v in results if not v.rejected]
    if not used:
        raise CalibrationError(f"no {board[0]}x{board[1]} board found in any of the "
                               f"{len(results)} images (check --board: inner corners, "
                               "COLSxROWS)")
    if len(used) < MIN_VIEWS:
        raise CalibrationError(f"only {len(used)} usable views of the {board[0]}x{board[1]} "
                               f"board out of {len(results)}: at least {MIN_VIEWS} are needed")
    object_points = board_points(board, square_m)
    _use_detector(used, "sb")
    used, solved = _solve_dropping_outliers(used, object_points, size, flags, lens,
                                            outlier_factor, min_outlier_px)
    if any(len(v.candidates) == 2 for v in used):
        _use_detector(used, "classic")
        classic = _solve(used, object_points, size, flags, lens)
        if classic[0] < CLASSIC_PREFERRED_RATIO * solved[0]:
            used, solved = _solve_dropping_outliers(used, object_points, size, flags, lens,
                                                    outlier_factor, min_outlier_px)
        else:
            _use_detector(used, "sb")
    rms, K, D, std, per_view = solved[:5]
    for view, error in zip(used, per_view):
        view.reprojection_error_px = float(error)
    rejected = [v for v in results if v.rejected]
    calib = CameraCalibration(
        image_width=size[0], image_height=size[1], camera_matrix=K,
        distortion_coefficients=D, avg_reprojection_error=rms,
        per_view_reprojection_errors=np.asarray(per_view, float),
        views=[v.name for v in used], rejected_views=[v.name for v in rejected],
        rejection_reasons=[v.rejected for v in rejected], board=tuple(board),
        square_size_m=square_m, intrinsics_std=np.asarray(std[:4], float).copy(),
        distortion_model=lens)
    return calib, results


def _solve_dropping_outliers(used, object_points, size, flags, lens, outlier_factor,
                             min_outlier_px):
    """The views left and the solve once no view's error is an outlier's."""
    while True:
        solved = _solve(used, object_points, size, flags, lens)
        per_view = solved[4]
        limit = max(outlier_factor * float(np.median(per_view)), min_outlier_px)
        worst = int(np.argmax(per_view))
        if per_view[worst] <= limit or len(used) <= MIN_VIEWS:
            return used, solved
        used[worst].rejected = (f"reprojection error {per_view[worst]:.2f} px > {limit:.2f} "
                                "(an outlier among the views)")
        used[worst].reprojection_error_px = float(per_view[worst])
        used = [v for v in used if not v.rejected]
