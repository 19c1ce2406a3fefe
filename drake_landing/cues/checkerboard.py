"""The paper's cue: a checkerboard of any size, found by OpenCV's chessboard detector."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Box, Mesh
from pydrake.math import RigidTransform

from drake_landing.common.paths import MODELS_PACKAGE, resolve_model_url
from drake_landing.cues import board_edges, corner_detection, model
from drake_landing.cues.base import PANEL_RGBA, SQUARE_RGBA, Cue, Visual, backing_visual
from drake_landing.cues.settings import CueConfig


class CheckerboardCue(Cue):
    """The paper's cue: cue.rows x cue.cols squares (4 x 4) of cue.square_m with a
    one-square white margin, its (rows - 1) x (cols - 1) inner corners found by OpenCV's
    chessboard detector with sub-pixel refinement, tracked in a crop, in a fixed order,
    other checkerboards rejected by the whole-board checks (corner_detection.board_problem).
    The 4 x 4 board is the textured model in models/; other sizes are drawn square by
    square.

    Its points: the inner corners, then (``cue.outer_corners``) the corners where its outer
    squares meet the margin (:mod:`drake_landing.cues.board_edges`; NaN rows for a side
    that cannot be measured). The inner corners frame the tracking box."""

    kind = "checkerboard"

    def __init__(self, config: CueConfig):
        super().__init__(config)
        inner = model.inner_corners_Q(config)
        self._n_inner = len(inner)
        # Each outer corner's sides (M, 4: top, bottom, left, right), for visible_points.
        board = board_edges.outer_corners_board(self.pattern)
        self._outer_sides = np.stack([board[:, 1] == board[:, 1].min(),
                                      board[:, 1] == board[:, 1].max(),
                                      board[:, 0] == board[:, 0].min(),
                                      board[:, 0] == board[:, 0].max()], axis=1)
        if config.outer_corners:
            inner = np.vstack([inner, np.c_[board * config.square_m, np.zeros(len(board))]])
        self._points_Q = inner

    @property
    def n_track_points(self) -> int:
        return self._n_inner

    def visible_points(self, points):
        """The outer corners are measured from the inner ones' grid: none without all of
        those, and a side's only with its whole edge in view (the rendered detector's
        rule)."""
        out = np.array(points, float)
        outer = out[self._n_inner:]
        if outer.size == 0 or np.isfinite(out).all():
            return out  # none outer, or every point in view
        if not np.all(np.isfinite(out[:self._n_inner])):
            outer[:] = np.nan
            return out
        seen = np.all(np.isfinite(outer), axis=1)
        # A side is measured only whole; a corner of the board needs both its sides.
        whole = np.all(seen[:, None] | ~self._outer_sides, axis=0)
        keep = ~np.any(self._outer_sides & ~whole, axis=1)
        outer[~keep] = np.nan
        return out

    @property
    def pattern_width_m(self) -> float:
        return self.config.cols * self.config.square_m

    @property
    def pattern(self) -> tuple[int, int]:
        """(cols, rows) of inner corners, OpenCV's pattern size."""
        return self.config.cols - 1, self.config.rows - 1

    def detect(self, grey, prior_box=None, params=None):
        found = corner_detection.detect_corners(
            grey, prior_box, params or corner_detection.DetectorParams(), self.pattern)
        if found is None or not self.config.outer_corners:
            return found
        outer = board_edges.outer_corners(grey, found.corners, self.pattern)
        return corner_detection.Detection(np.vstack([found.corners, outer]), found.method)

    def why_not_found(self, grey, params=None):
        """The most specific reason of the whole-frame search: a grid found but refused
        (``grid_folded``, ``grid_spacing``, ``grid_not_planar``, ``no_contrast``,
        ``larger_board``) before ``not_found``."""
        reasons = []
        corner_detection.detect_corners(grey, None, params or corner_detection.DetectorParams(),
                                        self.pattern, reasons)
        refused = [r for r in reasons if r != "not_found"]
        return refused[-1] if refused else "not_found"

    def visuals(self) -> list[Visual]:
        panel = self.panel_size_m
        backing = backing_visual(panel)
        if (self.config.rows, self.config.cols) == (model.SQUARES, model.SQUARES):
            url = f"package://{MODELS_PACKAGE}/cue_board.obj"
            return [Visual("cue_board", Mesh(resolve_model_url(url),
                                             np.array([panel, panel, 1.0])),
                           RigidTransform()), backing]
        # Any other size: a white panel and each black square a thin box just in front.
        s, rows, cols = self.config.square_m, self.config.rows, self.config.cols
        thickness = 0.002
        out = [Visual("cue_board", Box(panel, panel, thickness),
                      RigidTransform([0, 0, thickness / 2]), PANEL_RGBA)]
        for r in range(rows):
            for c in range(cols):
                if (r + c) % 2 == 0:  # the top-left square black, as on the 4 x 4 board
                    x, y = (c - cols / 2 + 0.5) * s, (r - rows / 2 + 0.5) * s
                    out.append(Visual(f"cue_square_{r}_{c}", Box(s, s, thickness),
                                      RigidTransform([x, y, -thickness / 2]), SQUARE_RGBA))
        return [*out, backing]
