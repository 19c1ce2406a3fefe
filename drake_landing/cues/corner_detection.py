"""Finding the checkerboard's inner corners in an image: pure functions, no Drake systems.

1. :func:`detect_corners`: the inner corners, searched in a crop around the previous
   detection when there is one (rescaled so a square spans a detector-friendly number of
   pixels: this is what keeps a far cue tracked), else in the full frame; sub-pixel
   refinement (``cornerSubPix``, Forstner's least squares); ``findChessboardCornersSB`` on the
   crop as a fallback; every search is bounded in size.
2. :func:`order_corners`: a fixed order from the board geometry (rows top to bottom, then left
   to right): the level gimballed camera makes image position unambiguous, whereas OpenCV's
   own order can flip for the 180-degree-symmetric board (:func:`order_grid` for a camera
   that rolls).
3. :func:`grid_problem` and :func:`board_problem`: the corners are a flat grid (judged in
   the board's frame: any roll, any perspective) and a whole board: its squares alternate,
   and it does not continue beyond its edge as a patch of a larger checkerboard would.

With a calibrated lens (``DetectorParams.lens``) the order and both judgements are made
where an ideal pinhole camera would see the corners: a strong barrel lens bends a large
board's rows and columns far beyond what a flat grid's perspective explains.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from drake_landing.cues import board_presence
from drake_landing.cues.board_checks import (
    PATTERN,
    PointLens,
    board_problem,
    square_contrast,
    square_px,
    to_ideal,
)

N_CORNERS = 9
# The presence test's crops fall back to findChessboardCornersSB, and retry at a larger
# scale, below this square (px): a far board's, at a few px a square.
SB_MAX_SQUARE_PX = 10.0
_SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 40, 1e-3)
_CB_FLAGS = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE


@dataclass
class Detection:
    """The ordered points (px) and which search found them."""
    # (N, 2) pixel positions: the inner corners in the fixed order of order_corners (then,
    # from the checkerboard cue, its outer corners, NaN rows where not measured).
    corners: np.ndarray
    method: str  # "crop", "full", "crop_sb", "full_sb"


def order_corners(corners: np.ndarray, pattern: tuple[int, int] = PATTERN) -> np.ndarray:
    """Rows from the top of the image, each row from the left: index cols r + c matches
    cue_model.inner_corners_Q (pattern = (cols, rows) of inner corners). Valid for a level
    camera (rows stay near horizontal)."""
    pts = np.asarray(corners, float).reshape(-1, 2)
    return pts[row_order(pts, pattern)]


def row_order(points: np.ndarray, pattern: tuple[int, int] = PATTERN) -> np.ndarray:
    """The indices that put points (N, 2) in order_corners' order."""
    cols, rows = pattern
    by_row = np.argsort(points[:, 1], kind="stable").reshape(rows, cols)
    return np.concatenate([r[np.argsort(points[r, 0], kind="stable")] for r in by_row])


def order_grid(corners: np.ndarray, pattern: tuple[int, int] = PATTERN,
               grey: np.ndarray | None = None, lens: PointLens | None = None) -> np.ndarray:
    """The detector's row-major grid (pattern = (cols, rows)) turned so that it reads as
    order_corners does, rows from the top and each from the left: of the grid's symmetries
    (a half turn; for a square grid also the quarter turns and transposes that keep its
    shape), the one whose row direction points most to the image's right and column
    direction most down. With the image (grey), first those that put a black square at the
    board's top left: a board whose half turn swaps its colours (an odd number of squares
    along one side, OpenCV's 10 x 7) then reads the same at any roll (lens: the image's
    calibrated lens, for sampling the squares)."""
    cols, rows = pattern
    g = np.asarray(corners, float).reshape(rows, cols, 2)
    candidates = [g, g[::-1, ::-1]]
    if cols == rows:
        t = g.transpose(1, 0, 2)
        candidates += [t, t[::-1, ::-1], g[::-1, :], g[:, ::-1], t[::-1, :], t[:, ::-1]]
    else:
        candidates += [g[::-1, :], g[:, ::-1]]

    def score(c):
        along = c[:, -1] - c[:, 0]  # across each row
        down = c[-1, :] - c[0, :]  # down each column
        along = along / np.linalg.norm(along, axis=1, keepdims=True)
        down = down / np.linalg.norm(down, axis=1, keepdims=True)
        a, d = along.mean(axis=0), down.mean(axis=0)
        handed = a[0] * d[1] - a[1] * d[0] > 0  # not mirrored
        return along[:, 0].mean() + down[:, 1].mean() + (10.0 if handed else 0.0)

    if grey is not None:
        contrast = [square_contrast(grey, c.reshape(-1, 2), pattern, lens) for c in candidates]
        if max(contrast) > 0 > min(contrast):
            candidates = [c for c, k in zip(candidates, contrast) if k > 0]
    return max(candidates, key=score).reshape(-1, 2)


def grid_problem(corners: np.ndarray, pattern: tuple[int, int] = PATTERN,
                 image_corners: np.ndarray | None = None) -> str | None:
    """Why these ordered corners (pattern = (cols, rows), row-major) are not a view of a
    flat grid, or None: judged in the board's own frame, so any roll and perspective pass.
    Every cell must turn the same way (no fold), its sides be of one scale (within 3x), and
    the homography of the grid explain every corner to within a quarter of a square (the
    barrel lens of OpenCV's sample photographs bends a 9 x 6 grid by up to 0.11 of one; a
    wrong grid by far more). With a lens, corners are where an ideal camera sees them and
    image_corners where the image has them: the scale may be even in either (a fisheye's
    pinhole view stretches a board far off its axis)."""
    cols, rows = pattern
    g = np.asarray(corners, float).reshape(rows, cols, 2)
    if not np.all(np.isfinite(g)):
        return "grid_not_planar"  # beyond a fisheye's pinhole view
    a, b = g[:-1, 1:] - g[:-1, :-1], g[1:, :-1] - g[:-1, :-1]
    turn = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    if not (np.all(turn > 0) or np.all(turn < 0)):
        return "grid_folded"
    spacing = _spacings(g)
    if spacing.min() <= 0 or (spacing.max() > 3.0 * spacing.min() and not (
            image_corners is not None and _even(_spacings(
                np.asarray(image_corners, float).reshape(rows, cols, 2))))):
        return "grid_spacing"
    board = np.array([(x, y) for y in range(rows) for x in range(cols)], np.float32)
    H, _ = cv2.findHomography(board, g.reshape(-1, 2).astype(np.float32), 0)
    if H is None:
        return "grid_not_planar"
    fit = cv2.perspectiveTransform(board.reshape(-1, 1, 2), H).reshape(-1, 2)
    if np.linalg.norm(fit - g.reshape(-1, 2), axis=1).max() > 0.25 * np.median(spacing):
        return "grid_not_planar"
    return None


def _spacings(g: np.ndarray) -> np.ndarray:
    return np.concatenate([np.linalg.norm(np.diff(g, axis=1), axis=2).ravel(),
                           np.linalg.norm(np.diff(g, axis=0), axis=2).ravel()])


def _even(spacing: np.ndarray) -> bool:
    return bool(spacing.min() > 0 and spacing.max() <= 3.0 * spacing.min())


def _refine(grey: np.ndarray, corners: np.ndarray, square_px: float) -> np.ndarray:
    half = int(np.clip(round(square_px * 0.35), 2, 11))
    pts = corners.reshape(-1, 1, 2).astype(np.float32)
    cv2.cornerSubPix(grey, pts, (half, half), (-1, -1), _SUBPIX_CRITERIA)
    return pts.reshape(-1, 2).astype(float)


def point_spacing_px(points: np.ndarray) -> float:
    """The median distance from each point to its nearest neighbour (px): a grid's square
    size, whatever order its points are in."""
    points = np.asarray(points, float).reshape(-1, 2)
    gaps = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    np.fill_diagonal(gaps, np.inf)
    return float(np.median(gaps.min(axis=1)))


@dataclass(frozen=True)
class DetectorParams:
    # Target size of a square in the (rescaled) search image, px: findChessboardCorners is
    # reliable from about 10 px per square.
    """Crop tracking and rescaling parameters of the corner detector."""
    target_square_px: float = 18.0
    max_upscale: float = 4.0
    # A crop is the previous corner box grown by this many squares on each side.
    crop_margin_squares: float = 3.0
    # Largest image handed to a detector, in pixels (bounds the time per frame).
    max_search_pixels: int = 1280 * 720
    use_sb_fallback: bool = True
    # Without a crop and without the presence test, the whole frame is first searched at
    # this scale (area-averaged: a quarter of the pixels, the sensor's noise halved), then
    # at full scale only if that fails: a noisy, textured frame costs the plain detector up
    # to seconds at full scale and a tenth of that here. 0: off.
    coarse_scale: float = 0.5
    # False: no full-scale whole-frame search after a failed coarse one, and the presence
    # test from half scale (a lost cue's tracker looks at full scale every few frames).
    full_search: bool = True
    # Without a crop, a board-presence test (board_presence: the image's checkerboard
    # corners, grouped) instead of searching the whole frame: only around a group of
    # corners is the board searched for. False: the coarse and full whole-frame searches.
    presence_test: bool = True
    presence_min_contrast: float = 30.0  # grey levels between a corner's black and white
    # The gimbal keeps the camera level, so rows of corners stay near horizontal and image
    # position orders them (order_corners). False (a camera that rolls): the detector's own
    # grid is kept and only turned to read from the top left (order_grid: by the board's
    # colours at any roll where they tell its ends apart, else for |roll| < 45 deg).
    level_camera: bool = True
    # The image's calibrated lens (None: a pinhole): the grid is judged and ordered where
    # an ideal camera sees it.
    lens: PointLens | None = None


def _search(grey: np.ndarray, x0: int, y0: int, x1: int, y1: int, scale: float,
            use_sb: bool, pattern: tuple[int, int] = PATTERN) -> tuple[np.ndarray | None, str]:
    sub = grey[y0:y1, x0:x1]
    if sub.size == 0:
        return None, ""
    if scale != 1.0:
        interp = cv2.INTER_CUBIC if scale > 1 else cv2.INTER_AREA
        sub = cv2.resize(sub, None, fx=scale, fy=scale, interpolation=interp)
    found, pts = cv2.findChessboardCorners(sub, pattern, flags=_CB_FLAGS)
    how = "cb"
    if not found and use_sb:
        found, pts = cv2.findChessboardCornersSB(sub, pattern, flags=cv2.CALIB_CB_NORMALIZE_IMAGE)
        how = "sb"
    if not found or pts is None or len(pts) != pattern[0] * pattern[1]:
        return None, ""
    if how == "cb":
        # The plain detector's corners are its quads' (a few px off in a blurred, noisy
        # frame): refined at the search scale first, so that the full image's refinement
        # starts within its window of the corner and not on one of its edges.
        half = int(np.clip(round(0.35 * point_spacing_px(pts)), 2, 11))
        pts = pts.reshape(-1, 1, 2).astype(np.float32)
        cv2.cornerSubPix(sub, pts, (half, half), (-1, -1), _SUBPIX_CRITERIA)
    pts = pts.reshape(-1, 2).astype(float)
    # Map back to full-frame pixel coordinates (pixel centres at integers in both).
    pts = (pts + 0.5) / scale - 0.5 + [x0, y0]
    return pts, how


def detect_corners(grey: np.ndarray, prior_box: tuple[float, float, float, float] | None = None,
                   params: DetectorParams = DetectorParams(),
                   pattern: tuple[int, int] = PATTERN,
                   reasons: list | None = None) -> Detection | None:
    """Finds and orders the inner corners (pattern = (cols, rows) of them: the cue's 3 x 3
    by default). prior_box = (u_min, v_min, u_max, v_max) of the previous detection's
    corners: search a crop around it first. Then the whole frame: crops around the
    board-presence test's corners (:func:`.board_presence.board_candidates`; method
    "presence"), or with
    ``params.presence_test`` off a coarse then a full-scale search of the frame. reasons:
    if given, each failed search's reason is appended ("not_found", or a
    :func:`grid_problem` / :func:`board_problem`)."""
    for name, (x0, y0, x1, y1), scale, use_sb in _attempts(grey, prior_box, params, pattern,
                                                           reasons):
        pts, how = _search(grey, x0, y0, x1, y1, scale, use_sb, pattern)
        if pts is None:
            _note(reasons, "not_found")
            continue
        lens = params.lens
        ordered = _ordered(grey, pts, pattern, params.level_camera, lens)
        problem = _grid_problem(ordered, pattern, lens)
        if problem is None:
            refined = _refine(grey, ordered, square_px(ordered, pattern))
            # (refined in the detector's row-major order, then ordered again)
            refined = _ordered(grey, refined, pattern, params.level_camera, lens)
            problem = _grid_problem(refined, pattern, lens) \
                or board_problem(grey, refined, pattern, lens)
        if problem is not None:
            _note(reasons, problem)  # e.g. 3 x 3 corners of a larger checkerboard
            continue
        return Detection(corners=refined, method=name if how == "cb" else name + "_sb")
    return None


def _crop_attempts(name: str, box, shape, params: DetectorParams, pattern, use_sb: bool,
                   retry: bool = True):
    """A crop around a corner box (u_min, v_min, u_max, v_max[, square px]), rescaled so
    that a square spans about target_square_px, and (retry) one retry at a larger scale."""
    h, w = shape
    u0, v0, u1, v1 = box[:4]
    # The inner corners span (cols - 1) x (rows - 1) squares (a level camera's grid);
    # measured, where the presence test's corners give it (any roll).
    square = box[4] if len(box) > 4 else max((u1 - u0) / (pattern[0] - 1),
                                             (v1 - v0) / (pattern[1] - 1))
    margin = params.crop_margin_squares * square + 4
    x0, y0 = int(max(0, math.floor(u0 - margin))), int(max(0, math.floor(v0 - margin)))
    x1, y1 = int(min(w, math.ceil(u1 + margin))), int(min(h, math.ceil(v1 + margin)))
    scale = float(np.clip(params.target_square_px / max(square, 1e-3), 0.25,
                          params.max_upscale))
    scale = min(scale, math.sqrt(params.max_search_pixels / max((x1 - x0) * (y1 - y0), 1)))
    yield name, (x0, y0, x1, y1), scale, use_sb
    # The detectors fail on some frames at one scale and not at another (aliasing at a
    # few px per square): one retry at a larger scale.
    larger = min(scale * 1.5, params.max_upscale * 1.5)
    if retry and larger > scale * 1.2:
        yield name, (x0, y0, x1, y1), larger, False


def _attempts(grey, prior_box, params: DetectorParams, pattern, reasons):
    """The searches to try in turn (name, (x0, y0, x1, y1), scale, with the SB fallback):
    the prior box's crop, then the whole frame's (the presence test's crops, found only
    when they are needed, or the coarse and full-scale searches)."""
    h, w = grey.shape
    if prior_box is not None:
        yield from _crop_attempts("crop", prior_box, (h, w), params, pattern,
                                  params.use_sb_fallback)
    if params.presence_test:
        seen = False
        for boxes in board_presence.board_candidate_levels(
                grey, pattern, params.presence_min_contrast, full_scale=params.full_search):
            seen = seen or bool(boxes)
            for box in boxes:
                # The retry at a larger scale and the SB detector only for a far board.
                far = box[4] < SB_MAX_SQUARE_PX
                yield from _crop_attempts("presence", box, (h, w), params, pattern,
                                          params.use_sb_fallback and far, retry=far)
        if not seen:
            _note(reasons, "not_found")
        return
    full_scale = min(1.0, math.sqrt(params.max_search_pixels / (w * h)))
    coarse = full_scale * params.coarse_scale
    if 0 < coarse < full_scale:
        yield "coarse", (0, 0, w, h), coarse, False
    if params.full_search or not 0 < coarse < full_scale:
        yield "full", (0, 0, w, h), full_scale, False


def _note(reasons: list | None, reason: str) -> None:
    if reasons is not None:
        reasons.append(reason)


def _grid_problem(corners: np.ndarray, pattern: tuple[int, int], lens: PointLens | None):
    """grid_problem of image corners, judged where an ideal camera sees them."""
    if lens is None:
        return grid_problem(corners, pattern)
    return grid_problem(lens.to_ideal(corners), pattern, corners)


def _ordered(grey: np.ndarray, pts: np.ndarray, pattern: tuple[int, int],
             level_camera: bool, lens: PointLens | None = None) -> np.ndarray:
    """The fixed order: by position for a level camera (order_corners, where an ideal
    camera sees them), unless that does not read as a grid (a rolled view), then the
    detector's grid turned by the board's colours and position (order_grid)."""
    if level_camera:
        order = row_order(to_ideal(lens, pts), pattern)
        if _grid_problem(pts[order], pattern, lens) is None:
            return pts[order]
    return order_grid(pts, pattern, grey, lens)


def corner_box(corners: np.ndarray) -> tuple[float, float, float, float]:
    """(u_min, v_min, u_max, v_max) of a set of corners (px)."""
    return (float(corners[:, 0].min()), float(corners[:, 1].min()),
            float(corners[:, 0].max()), float(corners[:, 1].max()))
