"""The whole-board checks of a set of checkerboard corners: pure functions, no Drake systems.

The corners found are a whole board of the pattern, not a patch of a larger checkerboard nor
a grid that skips a line: the squares they enclose alternate black and white with contrast,
each is one colour across its middle, and no side continues the checker pattern one square
beyond (:func:`board_problem`); which way round a board's colours read (:func:`square_contrast`,
for ordering a rolled board). With a calibrated lens (:class:`PointLens`) the board is sampled
through the homography of where an ideal pinhole camera sees its corners, each sample bent
back into the image.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple, Protocol

import cv2
import numpy as np

from drake_landing.common.numeric import median_1d

PATTERN = (3, 3)  # the cue's inner corners (cols, rows)


class PointLens(Protocol):
    """A calibrated lens, for the detector: image pixels to where an ideal pinhole camera of
    the same K sees them, and back (``drake_landing.camera.camera_model.Lens``)."""

    def to_ideal(self, uv: np.ndarray) -> np.ndarray: ...

    def to_image(self, uv_ideal: np.ndarray) -> np.ndarray: ...


def square_px(corners: np.ndarray, pattern: tuple[int, int] = PATTERN) -> float:
    """The median side of a square of the ordered corners' grid (px)."""
    g = np.asarray(corners, float).reshape(pattern[1], pattern[0], 2)  # ordered corners
    return float(np.median(np.concatenate([
        np.linalg.norm(np.diff(g, axis=1), axis=2).ravel(),
        np.linalg.norm(np.diff(g, axis=0), axis=2).ravel()])))


def to_ideal(lens: PointLens | None, uv: np.ndarray) -> np.ndarray:
    """Where an ideal camera sees image points uv through lens (None: uv itself)."""
    return uv if lens is None else lens.to_ideal(uv)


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


class _BoardView:
    """The image seen through the homography of one set of corners (computed once for all
    the samples a check takes); with a lens, the homography of where an ideal camera sees
    them, each sample then bent into the image."""

    def __init__(self, grey: np.ndarray, corners: np.ndarray, pattern: tuple[int, int],
                 lens: PointLens | None = None):
        grid = board_samples(pattern)[0]
        self.H, _ = cv2.findHomography(grid.astype(np.float32),
                                       np.asarray(to_ideal(lens, corners), np.float32))
        self.grey, self.lens = grey, lens

    def sample(self, points: np.ndarray) -> np.ndarray:
        """Grey levels (3 x 3 median) at board points (squares from the grid's centre); NaN
        outside the image or without a homography."""
        if self.H is None:
            return np.full(len(points), math.nan)
        h, w = self.grey.shape
        uv = cv2.perspectiveTransform(np.asarray(points, np.float32).reshape(-1, 1, 2),
                                      self.H).reshape(-1, 2)
        if self.lens is not None:
            uv = self.lens.to_image(uv.astype(float))
        out = np.full(len(uv), math.nan)
        x, y = np.rint(uv[:, 0]), np.rint(uv[:, 1])
        inside = (x >= 1) & (x < w - 1) & (y >= 1) & (y < h - 1)
        if inside.any():
            xi, yi = x[inside].astype(int), y[inside].astype(int)
            d = np.arange(-1, 2)
            patches = self.grey[(yi[:, None, None] + d[None, :, None]),
                                (xi[:, None, None] + d[None, None, :])]
            out[inside] = np.partition(patches.reshape(len(xi), 9), 4, axis=1)[:, 4]
        return out


def _inner_squares(pattern: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """(black, white) centres of the squares the inner corners enclose on every side, in
    squares from the grid's centre (the board's top-left square black): these are whole
    on any board, however narrow its outer squares and margin."""
    if tuple(pattern) == PATTERN:
        return _BLACK_SAMPLES, _WHITE_SAMPLES  # the cue's 4 x 4, whole
    cols, rows = pattern
    centres = [(x + 0.5 - (cols - 1) / 2, y + 0.5 - (rows - 1) / 2, (x + y) % 2 == 0)
               for y in range(rows - 1) for x in range(cols - 1)]
    return (np.array([(x, y) for x, y, b in centres if b]),
            np.array([(x, y) for x, y, b in centres if not b]))


def _contrast(black: np.ndarray, white: np.ndarray) -> float:
    black, white = black[np.isfinite(black)], white[np.isfinite(white)]
    if len(black) < 2 or len(white) < 2:
        return math.nan
    return median_1d(white) - median_1d(black)


def square_contrast(grey: np.ndarray, corners: np.ndarray,
                    pattern: tuple[int, int] = PATTERN, lens: PointLens | None = None) -> float:
    """Median grey of the board's white squares less that of its black ones, with the
    corners' order putting a black square at the top left (negative: that order sees the
    board's colours swapped; NaN: too few squares in view)."""
    view = _BoardView(grey, corners, pattern, lens)
    black_points, white_points = _inner_squares(pattern)
    return _contrast(view.sample(black_points), view.sample(white_points))


def _ring_sides(pattern: tuple[int, int]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per side of the board, (centres, black?) of the squares one beyond its outer ones
    where a larger checkerboard would continue (squares from the grid's centre)."""
    cols, rows = pattern  # inner corners; the squares' centres lie at -cols/2 .. cols/2
    half_x, half_y = cols / 2, rows / 2
    xs = np.arange(cols + 1) - half_x  # the board's square columns' centres
    ys = np.arange(rows + 1) - half_y
    sides = []
    for y, j in ((-half_y - 1, -1), (half_y + 1, rows + 1)):
        sides.append((np.array([(x, y) for x in xs]),
                      np.array([(i + j) % 2 == 0 for i in range(cols + 1)])))
    for x, i in ((-half_x - 1, -1), (half_x + 1, cols + 1)):
        sides.append((np.array([(x, y) for y in ys]),
                      np.array([(i + j) % 2 == 0 for j in range(rows + 1)])))
    return sides


# Squares smaller than this (px) are not judged for one colour across their middle: the
# 3 x 3 pixel samples a quarter of a square from the middle reach the blur of its edges
# (the cue at 25 m).
MIN_JUDGED_SQUARE_PX = 8.0


def board_problem(grey: np.ndarray, corners: np.ndarray,
                  pattern: tuple[int, int] = PATTERN, lens: PointLens | None = None
                  ) -> str | None:
    """Why the ordered corners are not a whole board of this pattern, or None. The squares
    they enclose must alternate black and white with contrast ("no_contrast"), each of one
    colour across its middle ("mixed_squares"), and no side may continue the checker
    pattern one square beyond the board ("larger_board": a patch of a larger checkerboard,
    the fault layer's distractor). A white margin is required only of the cue's own 4 x 4
    board, whose design has one ("no_margin"): other boards are printed with narrow ones,
    and beyond lies anything. Samples beyond the image's edge are not judged; lens: the
    image's calibrated lens."""
    view = _BoardView(grey, corners, pattern, lens)
    groups = _problem_samples(tuple(pattern))
    # Every sample the checks may need in one transform (the checks stop at the first
    # problem; sampling all costs less than sampling each group apart).
    values = view.sample(groups.points)
    black, white = values[groups.black], values[groups.white]
    contrast = _contrast(black, white)
    if not contrast >= 20:  # (NaN: too few squares in view to judge)
        return "no_contrast"
    middle = 0.5 * (np.nanmedian(black) + np.nanmedian(white))
    if square_px(corners, pattern) >= MIN_JUDGED_SQUARE_PX:
        # A grid that skips a line (a detector's wrong 3 x 3 on a larger board) has two
        # colours in some of its cells.
        quarter = values[groups.quarters]  # (4, squares): a quarter square off each way
        wrong = int(np.sum(np.isfinite(quarter) & ((quarter < middle) != groups.is_black)))
        if wrong > 0.1 * quarter.size:
            return "mixed_squares"
    for ring, black_ring in groups.rings:
        ring_values = values[ring]
        seen = np.isfinite(ring_values)
        dark, light = ring_values[seen & black_ring], ring_values[seen & ~black_ring]
        # A larger board continues along the whole side: every square beyond it alternates
        # (a few squares' worth of texture or of another board beside it do not).
        wrong = np.sum(dark > middle) + np.sum(light < middle)
        if len(dark) >= 2 and len(light) >= 2 and wrong <= 0.1 * (len(dark) + len(light)) \
                and median_1d(light) - median_1d(dark) > 0.5 * contrast:
            return "larger_board"
    if groups.margin is not None:
        # The cue's white margin, where in view; fewer than 8 samples in view pass (the
        # board at the image's edge).
        margin = values[groups.margin]
        seen = margin[np.isfinite(margin)]
        if len(seen) >= 8 and not np.all(seen > middle):
            return "no_margin"
    return None


class _ProblemSamples(NamedTuple):
    """board_problem's sample points (squares from the grid's centre), each check's part."""
    points: np.ndarray
    black: slice
    white: slice
    quarters: np.ndarray  # (4, squares) indices
    is_black: np.ndarray
    rings: tuple
    margin: slice | None


@functools.lru_cache(maxsize=16)
def _problem_samples(pattern: tuple[int, int]) -> _ProblemSamples:
    black_points, white_points = _inner_squares(pattern)
    centres, sides, cue = np.concatenate([black_points, white_points]), \
        _ring_sides(pattern), pattern == PATTERN
    groups = [black_points, white_points, *(centres + d for d in (
        (-0.25, -0.25), (0.25, -0.25), (-0.25, 0.25), (0.25, 0.25))),
        *(points for points, _ in sides), *([_MARGIN_SAMPLES] if cue else [])]
    starts = np.cumsum([0] + [len(g) for g in groups])
    spans = [slice(int(a), int(b)) for a, b in zip(starts[:-1], starts[1:])]
    quarters = np.stack([np.arange(sp.start, sp.stop) for sp in spans[2:6]])
    rings = tuple((spans[6 + i], black) for i, (_, black) in enumerate(sides))
    is_black = np.r_[np.ones(len(black_points), bool), np.zeros(len(white_points), bool)]
    return _ProblemSamples(np.concatenate(groups), spans[0], spans[1], quarters, is_black,
                           rings, spans[-1] if cue else None)


def has_cue_margin(grey: np.ndarray, corners: np.ndarray,
                   pattern: tuple[int, int] = PATTERN) -> bool:
    """Whether the corners are a whole board of the pattern (:func:`board_problem`)."""
    return board_problem(grey, corners, pattern) is None
