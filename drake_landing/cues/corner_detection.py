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
3. :func:`has_cue_margin`: the white margin and the squares' colours around the corners
   found, which a patch of another checkerboard fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

PATTERN = (3, 3)
N_CORNERS = 9
_SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 40, 1e-3)
_CB_FLAGS = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE


@dataclass
class Detection:
    """The 9 ordered inner corners (px) and which search found them."""
    corners: np.ndarray  # (9, 2) pixel positions, in the fixed order of order_corners.
    method: str  # "crop", "full", "crop_sb", "full_sb"


def order_corners(corners: np.ndarray, pattern: tuple[int, int] = PATTERN) -> np.ndarray:
    """Rows from the top of the image, each row from the left: index cols r + c matches
    cue_model.inner_corners_Q (pattern = (cols, rows) of inner corners). Valid for a level
    camera (rows stay near horizontal)."""
    cols, rows = pattern
    pts = np.asarray(corners, float).reshape(-1, 2)
    by_row = pts[np.argsort(pts[:, 1], kind="stable")]
    ordered = [row[np.argsort(row[:, 0], kind="stable")]
               for row in by_row.reshape(rows, cols, 2)]
    return np.concatenate(ordered)


def order_grid(corners: np.ndarray, pattern: tuple[int, int] = PATTERN) -> np.ndarray:
    """The detector's row-major grid (pattern = (cols, rows)) turned so that it reads as
    order_corners does, rows from the top and each from the left, for a camera rolled by
    less than 45 degrees: of the grid's symmetries (a half turn; for a square grid also the
    quarter turns and transposes that keep its shape), the one whose row direction points
    most to the image's right and column direction most down."""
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

    return max(candidates, key=score).reshape(-1, 2)


def _looks_like_grid(corners: np.ndarray, pattern: tuple[int, int] = PATTERN) -> bool:
    """Cheap shape check before PnP: rows of corners, rows separated vertically, columns
    horizontally, and spacings of one scale (a wrong grid has none of these)."""
    g = corners.reshape(pattern[1], pattern[0], 2)
    dx = np.diff(g[:, :, 0], axis=1)
    dy = np.diff(g[:, :, 1], axis=0)
    if dx.min() <= 0 or dy.min() <= 0:
        return False
    spacing = np.concatenate([dx.ravel(), dy.ravel()])
    return spacing.max() < 3.0 * spacing.min()


def _refine(grey: np.ndarray, corners: np.ndarray, square_px: float) -> np.ndarray:
    half = int(np.clip(round(square_px * 0.35), 2, 11))
    pts = corners.reshape(-1, 1, 2).astype(np.float32)
    cv2.cornerSubPix(grey, pts, (half, half), (-1, -1), _SUBPIX_CRITERIA)
    return pts.reshape(-1, 2).astype(float)


def _square_px(corners: np.ndarray, pattern: tuple[int, int] = PATTERN) -> float:
    g = np.asarray(corners, float).reshape(pattern[1], pattern[0], 2)  # ordered corners
    return float(np.median(np.concatenate([
        np.linalg.norm(np.diff(g, axis=1), axis=2).ravel(),
        np.linalg.norm(np.diff(g, axis=0), axis=2).ravel()])))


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
    # The gimbal keeps the camera level, so rows of corners stay near horizontal and image
    # position orders them (order_corners). False (a camera that rolls): the detector's own
    # grid is kept and only turned to read from the top left (order_grid, |roll| < 45 deg).
    level_camera: bool = True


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
    pts = pts.reshape(-1, 2).astype(float)
    # Map back to full-frame pixel coordinates (pixel centres at integers in both).
    pts = (pts + 0.5) / scale - 0.5 + [x0, y0]
    return pts, how


def detect_corners(grey: np.ndarray, prior_box: tuple[float, float, float, float] | None = None,
                   params: DetectorParams = DetectorParams(),
                   pattern: tuple[int, int] = PATTERN) -> Detection | None:
    """Finds and orders the inner corners (pattern = (cols, rows) of them: the cue's 3 x 3
    by default). prior_box = (u_min, v_min, u_max, v_max) of the previous detection's
    corners: search a crop around it first."""
    h, w = grey.shape
    attempts = []
    if prior_box is not None:
        u0, v0, u1, v1 = prior_box
        # The inner corners span (cols - 1) x (rows - 1) squares.
        square = max((u1 - u0) / (pattern[0] - 1), (v1 - v0) / (pattern[1] - 1))
        margin = params.crop_margin_squares * square + 4
        x0, y0 = int(max(0, math.floor(u0 - margin))), int(max(0, math.floor(v0 - margin)))
        x1, y1 = int(min(w, math.ceil(u1 + margin))), int(min(h, math.ceil(v1 + margin)))
        scale = float(np.clip(params.target_square_px / max(square, 1e-3), 0.25,
                              params.max_upscale))
        scale = min(scale, math.sqrt(params.max_search_pixels / max((x1 - x0) * (y1 - y0), 1)))
        attempts.append(("crop", (x0, y0, x1, y1), scale, params.use_sb_fallback))
        # The detectors fail on some frames at one scale and not at another (aliasing at a
        # few px per square): one retry at a larger scale before the full-frame search.
        retry = min(scale * 1.5, params.max_upscale * 1.5)
        if retry > scale * 1.2:
            attempts.append(("crop", (x0, y0, x1, y1), retry, False))
    full_scale = min(1.0, math.sqrt(params.max_search_pixels / (w * h)))
    attempts.append(("full", (0, 0, w, h), full_scale, False))
    for name, (x0, y0, x1, y1), scale, use_sb in attempts:
        pts, how = _search(grey, x0, y0, x1, y1, scale, use_sb, pattern)
        if pts is None:
            continue
        order = order_corners if params.level_camera else order_grid
        ordered = order(pts, pattern)
        if not _looks_like_grid(ordered, pattern):
            continue
        refined = _refine(grey, ordered, _square_px(ordered, pattern))
        if params.level_camera:
            refined = order_corners(refined, pattern)
        if not _looks_like_grid(refined, pattern):
            continue
        if not has_cue_margin(grey, refined, pattern):
            continue  # 3 x 3 corners of some other checkerboard: not the cue
        return Detection(corners=refined, method=name if how == "cb" else name + "_sb")
    return None


# Board coordinates in squares, origin at the centre of the inner corners (which are at -1,
# 0, 1): the 4 x 4 squares span -2..2, the white margin -3..-2 and 2..3.
_MARGIN_SAMPLES = np.array([(x, y) for y in (-2.5, 2.5) for x in (-2.0, -1.0, 0.0, 1.0, 2.0)]
                           + [(x, y) for x in (-2.5, 2.5) for y in (-2.0, -1.0, 0.0, 1.0, 2.0)])
_BLACK_SAMPLES = np.array([(-1.5, -1.5), (0.5, -1.5), (-0.5, -0.5), (1.5, -0.5),
                           (-1.5, 0.5), (0.5, 0.5), (-0.5, 1.5), (1.5, 1.5)])
_WHITE_SAMPLES = np.array([(x + 1.0, y) for x, y in _BLACK_SAMPLES if x + 1.0 < 2.0]
                          + [(x - 1.0, y) for x, y in _BLACK_SAMPLES if x - 1.0 > -2.0])
_GRID = np.array([(x, y) for y in (-1.0, 0.0, 1.0) for x in (-1.0, 0.0, 1.0)])


def board_samples(pattern: tuple[int, int]) -> tuple[np.ndarray, ...]:
    """(inner-corner grid, black-square centres, white-square centres, margin points) of a
    board with pattern = (cols, rows) inner corners, in squares from the grid's centre (the
    top-left square black). The cue's 3 x 3 keeps the sample sets it was tuned with."""
    if tuple(pattern) == PATTERN:
        return _GRID, _BLACK_SAMPLES, _WHITE_SAMPLES, _MARGIN_SAMPLES
    cols, rows = pattern[0] + 1, pattern[1] + 1  # squares
    grid = np.array([(x - (pattern[0] - 1) / 2, y - (pattern[1] - 1) / 2)
                     for y in range(pattern[1]) for x in range(pattern[0])], float)
    centres = [((c - cols / 2 + 0.5), (r - rows / 2 + 0.5), (r + c) % 2 == 0)
               for r in range(rows) for c in range(cols)]
    black = np.array([(x, y) for x, y, b in centres if b])
    white = np.array([(x, y) for x, y, b in centres if not b])
    xs, ys = np.arange(-cols / 2, cols / 2 + 0.5), np.arange(-rows / 2, rows / 2 + 0.5)
    margin = np.array([(x, y) for y in (-rows / 2 - 0.5, rows / 2 + 0.5) for x in xs]
                      + [(x, y) for x in (-cols / 2 - 0.5, cols / 2 + 0.5) for y in ys])
    return grid, black, white, margin


def has_cue_margin(grey: np.ndarray, corners: np.ndarray,
                   pattern: tuple[int, int] = PATTERN) -> bool:
    """Whether the 3 x 3 corners are the cue's: the squares around them alternate as the
    4 x 4 board does and a white margin surrounds it, sampled through the homography of the
    corners. A 3 x 3 patch of a larger checkerboard (the fault layer's distractor) has
    squares where the cue has its margin. Samples outside the image are not judged; fewer
    than 8 margin samples in view (the board at the image edge) pass."""
    grid, black_samples, white_samples, margin_samples = board_samples(pattern)
    H, _ = cv2.findHomography(grid.astype(np.float32), corners.astype(np.float32))
    if H is None:
        return False
    h, w = grey.shape

    def values(points):
        uv = cv2.perspectiveTransform(points.reshape(-1, 1, 2).astype(np.float32), H)
        uv = uv.reshape(-1, 2)
        out = []
        for u, v in uv:
            x, y = int(round(u)), int(round(v))
            if 1 <= x < w - 1 and 1 <= y < h - 1:
                out.append(float(np.median(grey[y - 1:y + 2, x - 1:x + 2])))
            else:
                out.append(math.nan)
        return np.array(out)

    black, white = values(black_samples), values(white_samples)
    margin = values(margin_samples)
    black, white = black[np.isfinite(black)], white[np.isfinite(white)]
    seen = margin[np.isfinite(margin)]
    if len(black) < 4 or len(white) < 4:
        return False
    threshold = 0.5 * (np.median(black) + np.median(white))
    if np.median(white) - np.median(black) < 20:  # no contrast to judge by
        return False
    if len(seen) < 8:
        return True
    return bool(np.all(seen > threshold))


def corner_box(corners: np.ndarray) -> tuple[float, float, float, float]:
    """(u_min, v_min, u_max, v_max) of a set of corners (px)."""
    return (float(corners[:, 0].min()), float(corners[:, 1].min()),
            float(corners[:, 0].max()), float(corners[:, 1].max()))
