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
from collections.abc import Iterator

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
# A group at a coarser level than the first that showed one is searched only if this share
# of the board's corners sit at its spacing (the realistic camera's texture gives groups at
# every level, each crop tens of ms to search).
BOARD_LIKE_FRACTION = 0.8


def saddle_corners(grey: np.ndarray, min_contrast: float, max_peaks: int = PRESENCE_MAX_PEAKS,
                   turned: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(points (M, 2) px, responses (M,)): the local maxima of the checkerboard-corner
    response (about the black-white contrast across the corner, grey levels) above
    min_contrast, at one scale, the max_peaks strongest (turned: also the turned blocks'
    response, for a corner turned by 45 deg), of an 8-bit grey frame: the compiled
    kernel's (:mod:`.saddle_kernel`)."""
    if grey.dtype != np.uint8 or grey.ndim != 2:
        raise TypeError(f"saddle_corners takes an 8-bit grey frame, got {grey.dtype} of "
                        f"shape {grey.shape}")
    xs, ys, strength = _saddle_kernel.saddle_peaks(np.ascontiguousarray(grey),
                                                   float(min_contrast), 65536, turned)
    if len(xs) > max_peaks:
        keep = np.argsort(strength, kind="stable")[-max_peaks:]
        xs, ys, strength = xs[keep], ys[keep], strength[keep]
    s = SADDLE_HALF_PX
    return np.c_[xs + s - 0.5, ys + s - 0.5], strength


def _distinct(points: np.ndarray, strength: np.ndarray, radius: float) -> np.ndarray:
    """The points, strongest first, without those within radius of a stronger one kept (the
    response's equal neighbours of one corner)."""
    order = np.argsort(-strength, kind="stable")
    p = points[order]
    close = (np.abs(p[:, None, 0] - p[None, :, 0]) <= radius) \
        & (np.abs(p[:, None, 1] - p[None, :, 1]) <= radius)
    np.fill_diagonal(close, False)
    keep = np.ones(len(p), bool)
    for i in np.nonzero(close.any(axis=1))[0]:  # in strength order: the few with a neighbour
        if keep[i]:
            keep[i + 1:] &= ~close[i, i + 1:]
    return p[keep].reshape(-1, 2)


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
    while True:  # each component's smallest index: neighbours' labels, then pointer jumps
        new = np.minimum(label, np.where(linked, label[None, :], n).min(axis=1))
        new = new[new]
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
    scale), the likeliest boards first (:func:`_rank`), at most max_boxes. A few ms on a
    720p frame where the whole-frame search fails in seconds on the realistic camera's
    noise: the board is then searched for in a crop around each box only. min_contrast is
    lowered in a dim frame (:func:`contrast_threshold`). Empty: no board.

    Every level is looked at and its groups ranked with the others', and a box may overlap
    another of a different square size: a real photograph's blurred board gives its corners
    only at a coarser level, where a finer one shows a patch of texture or noise over it."""
    found = [item for level in _level_groups(grey, pattern, min_contrast, full_scale)
             for item in level]
    return _distinct_boxes(sorted(found, key=lambda item: item[0]))[:max_boxes]


def board_candidate_levels(grey: np.ndarray, pattern: tuple[int, int] = (3, 3),
                           min_contrast: float = 30.0, full_scale: bool = True,
                           max_boxes: int = 3
                           ) -> Iterator[list[tuple[float, float, float, float, float]]]:
    """:func:`board_candidates` one pyramid level at a time, the finest first: each level's
    boxes (the likeliest first, at most max_boxes, none the same board as a finer level's).
    The detector asks for a level only when the finer levels' crops have not given the
    board: a real photograph's blurred board shows its corners only at a coarser level,
    under a finer level's patch of texture or noise, and the paper's cue is found at the
    first level that shows it."""
    earlier: list[tuple[float, float, float, float, float]] = []
    corners = pattern[0] * pattern[1]
    for level in _level_groups(grey, pattern, min_contrast, full_scale):
        if earlier:  # past the first level with a group: only the board-like ones
            level = [(rank, box) for rank, box in level
                     if not rank[0] and -rank[1] >= BOARD_LIKE_FRACTION * corners]
        boxes = _distinct_boxes(sorted(level, key=lambda item: item[0]), earlier)[:max_boxes]
        earlier += boxes
        yield boxes


def _level_groups(grey, pattern, min_contrast, full_scale):
    """Per pyramid level, finest first: (rank, box) for each group of enough corners."""
    need = max(4, math.ceil(0.6 * pattern[0] * pattern[1]))
    # A large board's corners all kept, beside a textured frame's strongest few hundred.
    max_peaks = max(PRESENCE_MAX_PEAKS, 2 * pattern[0] * pattern[1])
    min_contrast = contrast_threshold(grey, min_contrast)
    image, scale = grey, 1
    if not full_scale:
        # A lost cue's frames but every full_search_every-th: from half scale (boards of
        # 6 px a square and more; the full scale's far ones on the next full frame).
        image, scale = cv2.resize(grey, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA), 2
    while min(image.shape[:2]) >= PRESENCE_MIN_SIDE_PX:
        # The turned blocks from half scale on: a rolled board's corners show there (its
        # squares half as wide), and the full scale, the most pixels, costs a third less.
        points, strength = saddle_corners(image, min_contrast, max_peaks, turned=scale > 1)
        level = []
        for group in _groups(_distinct(points, strength, 2.0), need):
            full = (group + 0.5) * scale - 0.5  # in the frame's pixels
            score = _grid_score(full)
            if score > 0:
                box = tuple(float(v) for v in (*full.min(axis=0), *full.max(axis=0),
                                               _spacing(full)))
                level.append((_rank(len(full), score, pattern, scale), box))
        yield level
        image = cv2.resize(image, None, fx=0.5, fy=0.5, interpolation=cv2.INTER_AREA)
        scale *= 2


def _distinct_boxes(ranked, earlier=()) -> list[tuple[float, float, float, float, float]]:
    """The ranked boxes without those of a board already kept (here or in earlier)."""
    boxes: list[tuple[float, float, float, float, float]] = []
    for _, box in ranked:
        if not any(_same_board(box, other) for other in (*earlier, *boxes)):
            boxes.append(box)
    return boxes


def _grid_score(points: np.ndarray) -> float:
    """How many of a group's points sit in a grid: their nearest neighbour at the group's
    spacing (0.7-1.4 times its median) and two neighbours at that spacing in directions
    at least 30 deg apart (a row's and a column's). A board's corners do; the steps of an
    aliased edge or the corner of two edges (lines of points) and noise's scatter do not."""
    offsets = points[None, :, :] - points[:, None, :]
    d = np.linalg.norm(offsets, axis=2)
    np.fill_diagonal(d, np.inf)
    nearest = d.min(axis=1)
    spacing = np.median(nearest)
    # Each point's 8 nearest (a grid's row, column and diagonal neighbours).
    k = min(8, len(points) - 1)
    idx = np.argpartition(d, k - 1, axis=1)[:, :k]
    dk = np.take_along_axis(d, idx, axis=1)
    unit = np.take_along_axis(offsets, idx[..., None], axis=1) / dk[..., None]
    near = (dk > 0.7 * spacing) & (dk < 1.4 * spacing)
    # |sin| of the angle between each pair of a point's neighbours at the spacing
    sine = np.abs(unit[:, :, None, 0] * unit[:, None, :, 1]
                  - unit[:, :, None, 1] * unit[:, None, :, 0])
    crossed = (near[:, :, None] & near[:, None, :] & (sine > 0.5)).any(axis=(1, 2))
    return float(np.sum(crossed))


def _rank(n: int, score: float, pattern: tuple[int, int], level: int) -> tuple:
    """A group's place among the candidates (the lower the sooner): first those of about
    as many corners as the board has (0.6 to 2.5 times: a board's own, and a few of its
    surroundings' beside them), then the more grid-like up to the board's number of
    corners, then the finer level, then the fewer corners. A patch of texture or noise
    gives hundreds of evenly spaced corners (the response's peaks, packed), which searched
    first would cost seconds on the realistic camera's ground; a coarser level joins the
    board to what stands beside it, a larger crop to search."""
    corners = pattern[0] * pattern[1]
    return (not 0.6 * corners <= n <= 2.5 * corners, -min(score, corners), level, n)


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
