"""The checkerboard's outer corners: where its outer squares meet the white margin. Pure
functions, no Drake systems.

The inner corners are X-junctions, found to a small fraction of a pixel by ``cornerSubPix``.
The outer ones are L-corners of black squares on white (and, at the two corners whose
square is white, not even that), where gradient-based refinement is biased inward by the
optics' blur. Straight edges are not: under any symmetric blur an edge's half-way grey
level lies on the edge itself. So each of the board's four sides is measured as a line
through half-way crossings sampled across the outer edges of its black squares (away from
their ends), and each outer corner is where a side line meets the grid line through the
inner corners of that row or column (the grid lines beyond the outermost inner corners:
the other sides). That doubles the baseline of the points (4 squares instead of 2 on the
cue), which is what makes yaw, and with it the side distance, observable at range.

Board coordinates are in squares from the centre of the inner-corner grid (x right, y down
as seen from the front, the top-left square black); a board of pattern = (cols, rows)
inner corners spans -(cols + 1) / 2 .. (cols + 1) / 2 across.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from drake_landing.cues.board_checks import board_samples, square_px

# Along each black square's outer edge, the crossings are sampled over this span of its
# length (away from its ends, where the neighbouring edge's blur mixes in), one a pixel
# and at least _MIN_ALONG: many crossings average the sensor's noise and keep any one
# pixel's weight in the line small.
_ALONG_SPAN = (0.25, 0.75)
_MIN_ALONG = 5
# Across the edge: from the margin's middle to the square's middle, or this many pixels
# either side of the edge if less (flat enough for the levels beyond any plausible blur),
# sampled every _STEP_PX.
_ACROSS_MAX_PX = 8.0
_STEP_PX = 0.25
# A side is used only if its line explains every crossing to within this many pixels and
# this fraction of a square (a bent or occluded edge, a margin that is not white).
_MAX_LINE_RESIDUAL_PX = 0.35
_MAX_LINE_RESIDUAL_SQUARES = 0.05
# The margin must be lighter than the black squares by this fraction of the board's contrast.
_MIN_MARGIN_CONTRAST = 0.5
# An outer corner further than this (squares) from where the inner corners' homography puts
# it is not used (a lens whose distortion the straight lines do not describe, a wrong edge).
_MAX_CORNER_OFFSET_SQUARES = 0.2


def outer_corners_board(pattern: tuple[int, int]) -> np.ndarray:
    """(M, 2) outer corners in board coordinates, in their fixed order: the top side left to
    right, the bottom side left to right, then the left and the right sides top to bottom
    (without the four board corners, already listed)."""
    cols, rows = pattern
    hx, hy = (cols + 1) / 2, (rows + 1) / 2
    xs = np.arange(cols + 2) - hx
    ys = np.arange(1, rows + 1) - hy
    return np.array([(x, -hy) for x in xs] + [(x, hy) for x in xs]
                    + [(-hx, y) for y in ys] + [(hx, y) for y in ys], float)


def _sides(pattern: tuple[int, int]):
    """Per side (top, bottom, left, right): (axis, coordinate, [(start, end) of each black
    square's outer edge along the side], outward normal sign)."""
    cols, rows = pattern
    n_x, n_y = cols + 1, rows + 1  # squares
    hx, hy = n_x / 2, n_y / 2
    out = []
    for name, r in (("top", 0), ("bottom", n_y - 1)):
        spans = [(c - hx, c + 1 - hx) for c in range(n_x) if (r + c) % 2 == 0]
        out.append((name, "y", -hy if r == 0 else hy, spans, -1.0 if r == 0 else 1.0))
    for name, c in (("left", 0), ("right", n_x - 1)):
        spans = [(r - hy, r + 1 - hy) for r in range(n_y) if (r + c) % 2 == 0]
        out.append((name, "x", -hx if c == 0 else hx, spans, -1.0 if c == 0 else 1.0))
    return out


def _fit_lines(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Total least squares lines through each set of points (L, K, 2): (unit normals (L, 2),
    offsets (L,) with normal . p = offset on the line, RMS distances of the points (L,))."""
    centre = points.mean(axis=1)
    d = points - centre[:, None, :]
    sxx, syy = np.sum(d[..., 0] ** 2, axis=1), np.sum(d[..., 1] ** 2, axis=1)
    sxy = np.sum(d[..., 0] * d[..., 1], axis=1)
    theta = 0.5 * np.arctan2(2.0 * sxy, sxx - syy)  # the direction of largest spread
    normal = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    distance = np.einsum("lkj,lj->lk", d, normal)
    return normal, np.einsum("lj,lj->l", normal, centre), np.sqrt(np.mean(distance**2, axis=1))


def _intersections(n1, c1, n2, c2) -> np.ndarray:
    """Where lines n1 . p = c1 meet lines n2 . p = c2 (pairwise, (P, 2)); NaN if parallel."""
    det = n1[:, 0] * n2[:, 1] - n1[:, 1] * n2[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        x = (c1 * n2[:, 1] - c2 * n1[:, 1]) / det
        y = (n1[:, 0] * c2 - n2[:, 0] * c1) / det
    out = np.stack([x, y], axis=1)
    out[np.abs(det) < 1e-9] = math.nan
    return out


def _square_centres(pattern: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """The middles of all the board's squares (board coordinates) and which are black."""
    n_x, n_y = pattern[0] + 1, pattern[1] + 1
    r, c = np.divmod(np.arange(n_x * n_y), n_x)
    return np.c_[c - n_x / 2 + 0.5, r - n_y / 2 + 0.5], (r + c) % 2 == 0


def _apply(H: np.ndarray, board: np.ndarray) -> np.ndarray:
    """Board points (..., 2) through the homography H to pixels (..., 2)."""
    return cv2.perspectiveTransform(board.reshape(-1, 1, 2), H).reshape(board.shape)


def _side_samples(pattern: tuple[int, int], square_px: float):
    """Every side's board sample grid (rows along its black squares' edges, columns across
    them from the margin inward), stacked: (side index of each row (R,), board (R, C, 2))."""
    lo, hi = _ALONG_SPAN
    fractions = np.linspace(lo, hi, max(_MIN_ALONG, int(round((hi - lo) * square_px)) + 1))
    reach = min(0.5, _ACROSS_MAX_PX / square_px)  # squares
    across = np.linspace(-reach, reach, 2 * int(math.ceil(reach * square_px / _STEP_PX)) + 1)
    ids, grids = [], []
    for i, (_, axis, coord, spans, outward) in enumerate(_sides(pattern)):
        along = np.concatenate([a + (b - a) * fractions for a, b in spans])
        grid = np.empty((len(along), len(across), 2))
        grid[..., 0 if axis == "y" else 1] = along[:, None]
        grid[..., 1 if axis == "y" else 0] = coord - outward * across[None, :]
        ids.append(np.full(len(along), i))
        grids.append(grid)
    return np.concatenate(ids), np.concatenate(grids)


def _side_lines(grey: np.ndarray, H: np.ndarray, pattern: tuple[int, int],
                square_px: float) -> tuple[np.ndarray, np.ndarray]:
    """The four sides (top, bottom, left, right) as lines normal . p = offset: (unit
    normals (4, 2), offsets (4,)), NaN for a side whose edge is not measurable: out of the
    image, a margin not lighter than the squares, not one clean half-way crossing on every
    sample row (an occluder, a shadow or clutter across it), or no straight line through
    them. All four at once: a few array operations, whatever the board's size."""
    side, board = _side_samples(pattern, square_px)
    uv = _apply(H, board)
    h, w = grey.shape
    uv32 = uv.astype(np.float32)
    p = cv2.remap(grey, uv32[..., 0], uv32[..., 1], cv2.INTER_LINEAR).astype(float)
    count = np.bincount(side, minlength=4).astype(float)
    # The board's own contrast, from its squares' middles.
    centres, black_square = _square_centres(pattern)
    c32 = _apply(H, centres).astype(np.float32)
    levels = cv2.remap(grey, c32[:, 0], c32[:, 1], cv2.INTER_LINEAR).ravel().astype(float)
    contrast = float(np.median(levels[~black_square]) - np.median(levels[black_square]))

    def per_side(values):
        return np.bincount(side, weights=values, minlength=4) / count

    white, black = per_side(p[:, :2].mean(axis=1)), per_side(p[:, -2:].mean(axis=1))
    half = (0.5 * (white + black))[side]
    above = p > half[:, None]
    flips = above[:, :-1] != above[:, 1:]
    row_ok = ((flips.sum(axis=1) == 1) & above[:, 0] & ~above[:, -1]
              & np.all((uv[..., 0] >= 0) & (uv[..., 0] <= w - 1)
                       & (uv[..., 1] >= 0) & (uv[..., 1] <= h - 1), axis=1))
    k = np.argmax(flips, axis=1)
    r = np.arange(len(p))
    a, b = p[r, k], p[r, k + 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        points = uv[r, k] + ((a - half) / (a - b))[:, None] * (uv[r, k + 1] - uv[r, k])
    points[~row_ok] = 0.0
    # Total least squares per side.
    centre = np.stack([per_side(points[:, 0]), per_side(points[:, 1])], axis=1)
    d = points - centre[side]
    sxx, syy, sxy = (np.bincount(side, weights=v, minlength=4)
                     for v in (d[:, 0] ** 2, d[:, 1] ** 2, d[:, 0] * d[:, 1]))
    theta = 0.5 * np.arctan2(2.0 * sxy, sxx - syy)  # the direction of largest spread
    normal = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    rms = np.sqrt(per_side(np.sum(d * normal[side], axis=1) ** 2))
    limit = min(_MAX_LINE_RESIDUAL_PX, _MAX_LINE_RESIDUAL_SQUARES * square_px) + 0.05
    ok = (np.bincount(side, weights=row_ok, minlength=4) == count) & (rms <= limit) \
        & (white - black >= max(20.0, _MIN_MARGIN_CONTRAST * contrast))
    offset = np.sum(normal * centre, axis=1)
    normal[~ok], offset[~ok] = math.nan, math.nan
    return normal, offset


def outer_corners(grey: np.ndarray, corners: np.ndarray,
                  pattern: tuple[int, int]) -> np.ndarray:
    """The board's outer corners (M, 2) px in :func:`outer_corners_board`'s order, NaN rows
    where a side cannot be measured; corners: the ordered inner corners (px)."""
    cols, rows = pattern
    board_out = outer_corners_board(pattern)
    result = np.full((len(board_out), 2), math.nan)
    g = np.asarray(corners, float).reshape(rows, cols, 2)
    grid = board_samples(pattern)[0]
    H, _ = cv2.findHomography(grid, g.reshape(-1, 2))
    if H is None:
        return result
    square = square_px(g.reshape(-1, 2), pattern)
    side_n, side_c = _side_lines(grey, H, pattern, square)
    if np.all(np.isnan(side_c)):
        return result
    # Lines x = -hx, the inner columns, x = hx (likewise y): the sides (NaN where not
    # measured) and the grid lines through the inner corners.
    col_n, col_c, _ = _fit_lines(g.transpose(1, 0, 2))
    row_n, row_c, _ = _fit_lines(g)
    col_n = np.vstack([side_n[2], col_n, side_n[3]])
    col_c = np.r_[side_c[2], col_c, side_c[3]]
    row_n = np.vstack([side_n[0], row_n, side_n[1]])
    row_c = np.r_[side_c[0], row_c, side_c[1]]
    # Each outer corner's column and row among those lines.
    ci = np.rint(board_out[:, 0] + (cols + 1) / 2).astype(int)
    ri = np.rint(board_out[:, 1] + (rows + 1) / 2).astype(int)
    points = _intersections(col_n[ci], col_c[ci], row_n[ri], row_c[ri])
    with np.errstate(invalid="ignore"):
        near = np.linalg.norm(points - _apply(H, board_out), axis=1) \
            <= _MAX_CORNER_OFFSET_SQUARES * square
    result[near] = points[near]
    return result
