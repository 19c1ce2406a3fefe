"""The board-presence test: is there a checkerboard in this frame, and where? Pure
functions, no Drake systems.

A lost cue's frame was searched whole by OpenCV's chessboard detector, which on the
realistic camera's noisy, textured frames takes seconds to fail. Instead the frame's
checkerboard corners are found by a response that only a black-white X-junction gives
(:func:`saddle_corners`, a compiled pass), grouped by spacing, and the detector searches a
crop around each group of enough of them (:func:`board_candidates`): a few ms a frame, and
boards from a few px a square (at full scale) to the whole frame (the area pyramid's
coarser levels).
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from drake_landing.common import compiled

_saddle_kernel = compiled.load("drake_landing.cues.saddle_kernel")


# The board-presence test's corner: of the four SADDLE_HALF_PX-square quadrants around a
# point, the opposite ones agree and the pairs differ (black meets white across it); an
# edge, an L-shaped corner or a T-junction of a square with the margin gives nothing.
SADDLE_HALF_PX = 2
PRESENCE_MIN_SIDE_PX = 48  # the pyramid's smallest level
PRESENCE_MAX_PEAKS = 400  # the strongest corners a level keeps (a textured frame's noise)
# An under-exposed frame's board has less contrast: below a brightness of min_contrast /
# this fraction (the frame's 99th percentile of grey) the threshold is this fraction of it.
PRESENCE_BRIGHTNESS_FRACTION = 0.2
PRESENCE_MIN_CONTRAST_FLOOR = 8.0  # grey levels: the sensor's noise stays below it


def saddle_corners(grey: np.ndarray, min_contrast: float, max_peaks: int = PRESENCE_MAX_PEAKS
                   ) -> tuple[np.ndarray, np.ndarray]:
    """(points (M, 2) px, responses (M,)): the local maxima of the checkerboard-corner
    response (about the black-white contrast across the corner, grey levels) above
    min_contrast, at one scale, the max_peaks strongest; the compiled kernel's for a uint8
    frame (:func:`saddle_corners_numpy` is its reference)."""
    if grey.dtype != np.uint8:
        return saddle_corners_numpy(grey, min_contrast, max_peaks)
    xs, ys, strength = _saddle_kernel.saddle_peaks(np.ascontiguousarray(grey),
                                                   float(min_contrast), 65536)
    if len(xs) > max_peaks:
        keep = np.argsort(strength, kind="stable")[-max_peaks:]
        xs, ys, strength = xs[keep], ys[keep], strength[keep]
    s = SADDLE_HALF_PX
    return np.c_[xs + s - 0.5, ys + s - 0.5], strength


def saddle_corners_numpy(grey: np.ndarray, min_contrast: float,
                         max_peaks: int = PRESENCE_MAX_PEAKS) -> tuple[np.ndarray, np.ndarray]:
    """:func:`saddle_corners` in numpy (any dtype): the compiled kernel's reference."""
    s = SADDLE_HALF_PX
    g = grey.astype(np.float32)
    m = cv2.boxFilter(g, -1, (s, s), anchor=(0, 0), borderType=cv2.BORDER_REPLICATE)
    h, w = g.shape
    # Blocks wholly inside the frame (the last row and column of m reach past it).
    tl, tr = m[:h - s - 1, :w - s - 1], m[:h - s - 1, s:w - 1]
    bl, br = m[s:h - 1, :w - s - 1], m[s:h - 1, s:w - 1]
    response = _saddle(tl, br, tr, bl)
    # The blocks 2 px above, below, left and right of each point (a corner turned by
    # 45 deg), where all four lie in the frame.
    rh, rw = response.shape
    n, so = m[0:rh - 3, 2:rw - 1], m[4:rh + 1, 2:rw - 1]
    we, ea = m[2:rh - 1, 0:rw - 3], m[2:rh - 1, 4:rw + 1]
    inner = response[1:rh - 2, 1:rw - 2]
    np.maximum(inner, _saddle(n, so, we, ea), out=inner)
    peaks = (response > min_contrast) & (response >= cv2.dilate(response, np.ones((5, 5))))
    ys, xs = np.nonzero(peaks)
    strength = response[ys, xs]
    if len(xs) > max_peaks:
        keep = np.argsort(strength, kind="stable")[-max_peaks:]
        xs, ys, strength = xs[keep], ys[keep], strength[keep]
    # The point between the four quadrants (pixel centres at integers).
    return np.c_[xs + s - 0.5, ys + s - 0.5], strength


def _saddle(p, q, s, t):
    return 0.5 * (np.abs((p + q) - (s + t)) - np.abs(p - q) - np.abs(s - t))


def _distinct(points: np.ndarray, strength: np.ndarray, radius: float) -> np.ndarray:
    """The points, strongest first, without those within radius of a stronger one (the
    response's equal neighbours of one corner)."""
    kept: list[np.ndarray] = []
    for i in np.argsort(-strength, kind="stable"):
        if all(abs(points[i, 0] - k[0]) > radius or abs(points[i, 1] - k[1]) > radius
               for k in kept):
            kept.append(points[i])
    return np.array(kept).reshape(-1, 2)


def _groups(points: np.ndarray, min_size: int) -> list[np.ndarray]:
    """Groups of points (single linkage at 1.8 times each point's nearest-neighbour
    distance: a grid's rows, columns and diagonals join, a stray corner stays alone), the
    largest first, of at least min_size points."""
    n = len(points)
    if n < min_size:
        return []
    d = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    nearest = d.min(axis=1)
    linked = d < 1.8 * np.maximum(nearest[:, None], nearest[None, :])
    label = np.arange(n)
    for _ in range(n):  # label propagation to the smallest index in each component
        new = np.minimum(label, np.where(linked, label[None, :], n).min(axis=1))
        if np.array_equal(new, label):
            break
        label = new
    groups = [points[label == k] for k in np.unique(label)]
    return sorted((g for g in groups if len(g) >= min_size), key=len, reverse=True)


def board_candidates(grey: np.ndarray, pattern: tuple[int, int] = (3, 3),
                     min_contrast: float = 30.0, full_scale: bool = True, max_boxes: int = 3
                     ) -> list[tuple[float, float, float, float, float]]:
    """The board-presence test: (u_min, v_min, u_max, v_max, square) px, the box around a
    group of checkerboard corners and their spacing, for each group at least 60 % as many
    as the pattern's inner corners (:func:`saddle_corners` at every level of an area
    pyramid, for boards of a few to hundreds of px a square; full_scale False: from half
    scale), the most grid-like first (:func:`_grid_score`). A few ms on a 720p frame where
    the whole-frame search fails in seconds on the realistic camera's noise: the board is
    then searched for in a crop around each box only. min_contrast is lowered in a dim
    frame (:func:`contrast_threshold`). Empty: no board.

    Every level is looked at, and a box may overlap another of a different square size: a
    real photograph's blurred board gives its corners only at a coarser level, where a
    finer one shows a patch of texture or noise over it."""
    need = max(4, math.ceil(0.6 * pattern[0] * pattern[1]))
    # A large board's corners all kept, beside a textured frame's strongest few hundred.
    max_peaks = max(PRESENCE_MAX_PEAKS, 2 * pattern[0] * pattern[1])
    min_contrast = contrast_threshold(grey, min_contrast)
    found: list[tuple[float, tuple[float, ...]]] = []
    image, scale = grey, 1
    if not full_scale:
        # A lost cue's frames but every full_search_every-th: from half scale (boards of
        # 6 px a square and more; the full scale's far ones on the next full frame).
        image, scale = cv2.resize(grey, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA), 2
    while min(image.shape[:2]) >= PRESENCE_MIN_SIDE_PX:
        points, strength = saddle_corners(image, min_contrast, max_peaks)
        for group in _groups(_distinct(points, strength, 2.0), need):
            full = (group + 0.5) * scale - 0.5  # in the frame's pixels
            box = tuple(float(v) for v in (*full.min(axis=0), *full.max(axis=0),
                                           _spacing(full)))
            score = _grid_score(full)
            if score > 0:
                found.append((score, box))
        image = cv2.resize(image, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
        scale *= 2
    boxes: list[tuple[float, float, float, float, float]] = []
    for _, box in sorted(found, key=lambda item: -item[0]):
        if not any(_same_board(box, other) for other in boxes):
            boxes.append(box)
    return boxes[:max_boxes]


def _grid_score(points: np.ndarray) -> float:
    """How many of a group's points have their nearest neighbour at the group's spacing
    (within 0.7-1.4 times its median): a grid's corners do, noise's and texture's
    scatter. 0 for points along a line (an aliased edge's steps), which no board is."""
    d = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    nearest = d.min(axis=1)
    spacing = np.median(nearest)
    across = np.linalg.svd(points - points.mean(axis=0), compute_uv=False)[-1]
    if across / math.sqrt(len(points)) < 0.3 * spacing:
        return 0.0
    ratio = nearest / spacing
    return float(np.sum((ratio > 0.7) & (ratio < 1.4)))


def _same_board(a, b) -> bool:
    """Two boxes that overlap at about the same square size (within 1.5 times)."""
    return _overlap(a, b) and max(a[4], b[4]) < 1.5 * min(a[4], b[4])


def contrast_threshold(grey: np.ndarray, min_contrast: float) -> float:
    """The corner response's threshold for this frame: min_contrast, or less in an
    under-exposed frame (its board's black and white a few tens of grey levels apart),
    never below PRESENCE_MIN_CONTRAST_FLOOR. A frame as bright as the rendered ones (the
    sky, a white panel: 99th percentile above 150) keeps min_contrast."""
    bright = float(np.percentile(grey[::4, ::4], 99))
    return max(PRESENCE_MIN_CONTRAST_FLOOR,
               min(min_contrast, PRESENCE_BRIGHTNESS_FRACTION * bright))


def _spacing(points: np.ndarray) -> float:
    """The median distance from each point to its nearest neighbour (px)."""
    d = np.linalg.norm(points[:, None, :] - points[None, :, :], axis=2)
    np.fill_diagonal(d, np.inf)
    return float(np.median(d.min(axis=1)))


def _overlap(a, b) -> bool:
    return a[0] <= b[2] and b[0] <= a[2] and a[1] <= b[3] and b[1] <= a[3]
