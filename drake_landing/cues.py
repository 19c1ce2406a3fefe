"""The cue plug-in interface (issue [J]): any visual cue of known geometry.

The paper: the cue "does not have to be of any special shape or size as long as its
dimensions are known". A :class:`Cue` says what the rest of the package needs of one:

- ``points_Q``: its model points (N, 3) in the cue frame Q (origin at the pattern's centre,
  x right, y down as the approaching UAV sees it, z into the board), in a fixed order;
- ``detect(frame, prior_box, params)``: those points found in a frame (grey; RGB for a
  colour cue, ``image = "rgb"``), as (N, 2) pixel
  positions in the same order with NaN rows for points not seen (a partial view), or None;
- ``visuals()``: how to draw it, as shapes on the frame Q (SceneGraph registers them);
- its sizes: ``panel_size_m`` (the whole board) and ``pattern_width_m`` (the part that
  carries the points), for the touchdown monitor's strike check and the fault layer.

The estimator solves the pose from whatever points a detection (or the synthetic camera)
gives, at least ``min_points``; the filter, the modes and the controllers only see the pose.
``make_cue(config)`` picks the implementation from ``cue.kind``.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np
from pydrake.geometry import Box, Mesh, Rgba
from pydrake.math import RigidTransform

from . import cue_model, vision
from .config import CueConfig
from .paths import MODELS_PACKAGE, resolve_model_url

BACKING_RGBA = Rgba(0.35, 0.35, 0.35, 1.0)
PANEL_RGBA = Rgba(0.93, 0.93, 0.93, 1.0)
SQUARE_RGBA = Rgba(0.02, 0.02, 0.02, 1.0)
# The backing panel 3 cm behind the board (nearer, the depth buffer cannot separate it from
# the board at 30 m and it shows through the texture).
BACKING_GAP_M, BACKING_THICKNESS_M = 0.03, 0.01


@dataclass(frozen=True)
class Visual:
    """One shape of a cue on its frame Q: rgba None keeps a mesh's own (textured)
    material."""
    name: str
    shape: Any
    X_QG: RigidTransform
    rgba: Rgba | None = None


def backing_visual(panel_m: float) -> Visual:
    """The grey backing panel behind a board (BACKING_GAP_M behind its face)."""
    return Visual("cue_backing", Box(panel_m, panel_m, BACKING_THICKNESS_M),
                  RigidTransform([0, 0, BACKING_GAP_M + BACKING_THICKNESS_M / 2]), BACKING_RGBA)


class Cue(abc.ABC):
    """A visual cue of known geometry (see the module docstring)."""

    kind: str = ""
    min_points: int = 4

    def __init__(self, config: CueConfig):
        self.config = config

    # Subclasses set the model points in their constructor.
    _points_Q: np.ndarray

    @property
    def points_Q(self) -> np.ndarray:
        """(N, 3) model points in Q, in the fixed order of detections."""
        return self._points_Q

    @property
    def panel_size_m(self) -> float:
        """Side of the (square) board, m: the pattern's squares and a one-square margin."""
        return cue_model.panel_size_m(self.config)

    @property
    def pattern_width_m(self) -> float:
        """Width of the patterned part that carries the points, m (4 squares, the paper's
        board, unless the cue says otherwise)."""
        return cue_model.SQUARES * self.config.square_m

    # What detect() takes: "grey" (H, W) uint8, or "rgb" (H, W, 3) uint8 for a colour cue.
    image: str = "grey"

    @abc.abstractmethod
    def detect(self, frame: np.ndarray, prior_box=None,
               params: vision.DetectorParams | None = None) -> vision.Detection | None:
        """The points in a frame (grey, or RGB for a cue whose ``image`` is "rgb"): (N, 2)
        px in points_Q's order, NaN rows for unseen
        ones; None when the cue is not found. prior_box = (u_min, v_min, u_max, v_max) of
        the last detection, for a search around it first; params: the detector's crop and
        scale settings (None: the defaults)."""

    @abc.abstractmethod
    def visuals(self) -> list[Visual]:
        """The shapes that draw the board on its frame Q."""

    @property
    def n_points(self) -> int:
        return len(self.points_Q)


class CheckerboardCue(Cue):
    """The paper's cue: cue.rows x cue.cols squares (4 x 4) of cue.square_m with a
    one-square white margin, its (rows - 1) x (cols - 1) inner corners found by OpenCV's
    chessboard detector with sub-pixel refinement, tracked in a crop, in a fixed order,
    other checkerboards rejected by the margin check. The 4 x 4 board is the textured model
    in models/; other sizes are drawn square by square."""

    kind = "checkerboard"

    def __init__(self, config: CueConfig):
        super().__init__(config)
        self._points_Q = cue_model.inner_corners_Q(config)

    @property
    def pattern_width_m(self) -> float:
        return self.config.cols * self.config.square_m

    @property
    def pattern(self) -> tuple[int, int]:
        """(cols, rows) of inner corners, OpenCV's pattern size."""
        return self.config.cols - 1, self.config.rows - 1

    def detect(self, grey, prior_box=None, params=None):
        return vision.detect_corners(grey, prior_box, params or vision.DetectorParams(),
                                     self.pattern)

    def visuals(self) -> list[Visual]:
        panel = self.panel_size_m
        backing = backing_visual(panel)
        if (self.config.rows, self.config.cols) == (cue_model.SQUARES, cue_model.SQUARES):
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


# The ArUco board: 2 x 2 markers of the 4 x 4 bit dictionary (ids 0-3), a separation of a
# fifth of a marker, spanning the checkerboard's 4 squares with the same one-square white
# margin: the same panel, so the two compare at equal size.
ARUCO_DICTIONARY = cv2.aruco.DICT_4X4_50
ARUCO_GRID = (2, 2)
ARUCO_SEPARATION_FRACTION = 0.2


def aruco_marker_m(pattern_width_m: float) -> float:
    """The side of each marker (m) when the grid spans pattern_width_m."""
    cols = ARUCO_GRID[0]
    return pattern_width_m / (cols + (cols - 1) * ARUCO_SEPARATION_FRACTION)


def aruco_board(pattern_width_m: float):
    """The cv2.aruco GridBoard whose markers span pattern_width_m."""
    marker = aruco_marker_m(pattern_width_m)
    return cv2.aruco.GridBoard(ARUCO_GRID, marker, marker * ARUCO_SEPARATION_FRACTION,
                               cv2.aruco.getPredefinedDictionary(ARUCO_DICTIONARY))


def aruco_texture_image() -> np.ndarray:
    """The ArUco panel's texture (models/cue_aruco_2x2.png) for the default 0.12 m squares:
    the board drawn by OpenCV (1 bit of black border) inside a one-square white margin."""
    square_px = cue_model.TEXTURE_PX_PER_SQUARE
    pattern_px = cue_model.SQUARES * square_px
    board = aruco_board(cue_model.SQUARES * 0.12)
    image = board.generateImage((pattern_px, pattern_px), marginSize=0, borderBits=1)
    return cv2.copyMakeBorder(image, square_px, square_px, square_px, square_px,
                              cv2.BORDER_CONSTANT, value=255)


class ArucoBoardCue(Cue):
    """A cv2.aruco GridBoard (2 x 2 markers, 4 x 4 bits) the size of the checkerboard's
    squares, on the same panel: its 16 marker corners, ordered by marker id then corner
    (top-left, top-right, bottom-right, bottom-left as the UAV sees them). Each marker is
    found on its own, so a partly occluded board still gives the corners of the markers in
    view (one is enough for a pose); a marker id that is not the board's is ignored."""

    kind = "aruco_board"

    def __init__(self, config: CueConfig):
        super().__init__(config)
        self._board = aruco_board(self.pattern_width_m)
        self._ids = [int(i) for i in self._board.getIds().ravel()]
        # The board's object points (x right, y down from its top-left), in float64 here
        # (OpenCV keeps float32), centred: marker k at row k // cols, column k % cols.
        cols = ARUCO_GRID[0]
        m = aruco_marker_m(self.pattern_width_m)
        pitch = m * (1.0 + ARUCO_SEPARATION_FRACTION)
        square = np.array([[0, 0], [m, 0], [m, m], [0, m]])
        points = [square + [(k % cols) * pitch, (k // cols) * pitch]
                  for k in range(len(self._ids))]
        xy = np.concatenate(points) - self.pattern_width_m / 2
        self._points_Q = np.column_stack([xy, np.zeros(len(xy))])
        parameters = cv2.aruco.DetectorParameters()
        parameters.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        self._detector = cv2.aruco.ArucoDetector(
            cv2.aruco.getPredefinedDictionary(ARUCO_DICTIONARY), parameters)

    def detect(self, grey, prior_box=None, params=None):
        corners, ids, _ = self._detector.detectMarkers(grey)
        if ids is None:
            return None
        out = np.full((len(self._points_Q), 2), np.nan)
        for marker, marker_id in zip(corners, ids.ravel()):
            if int(marker_id) in self._ids:
                k = self._ids.index(int(marker_id))
                out[4 * k:4 * k + 4] = np.asarray(marker, float).reshape(4, 2)
        if not np.isfinite(out).any():
            return None
        return vision.Detection(corners=out, method="aruco")

    def visuals(self) -> list[Visual]:
        panel = self.panel_size_m
        url = f"package://{MODELS_PACKAGE}/cue_aruco_board.obj"
        return [Visual("cue_board", Mesh(resolve_model_url(url), np.array([panel, panel, 1.0])),
                       RigidTransform()),
                backing_visual(panel)]


# The paper's first cue, a scaled horizon reference bar: a green bar 4 squares long and one
# high on a white panel the checkerboard's size.
GREEN_BAR_RGBA = Rgba(0.10, 0.62, 0.22, 1.0)
# HSV band of the bar (OpenCV's H in 0-180): green hues, saturated, not dark.
GREEN_HSV_LOW, GREEN_HSV_HIGH = (40, 90, 50), (85, 255, 255)
MIN_BAR_PX = 60  # blobs smaller than this (px of area) are not the bar


def order_quad(points: np.ndarray) -> np.ndarray:
    """Four corners as top-left, top-right, bottom-right, bottom-left in the image (a level
    camera: the bar's long edges stay near horizontal)."""
    pts = np.asarray(points, float).reshape(4, 2)
    by_y = pts[np.argsort(pts[:, 1], kind="stable")]
    top = by_y[:2][np.argsort(by_y[:2, 0])]
    bottom = by_y[2:][np.argsort(by_y[2:, 0])]
    return np.array([top[0], top[1], bottom[1], bottom[0]])


class GreenBarCue(Cue):
    """The paper's green bar, found as the paper describes: an HSV filter separates the bar
    from its surroundings, Harris corners mark candidate corners, and the bounding-rectangle
    step (the paper's fix for the false corners the filter's ragged edges give) takes the
    blob's minimum-area rectangle and keeps, for each of its corners, the nearest Harris
    corner (the rectangle's own corner when none is near), refined to sub-pixel. Four points:
    the bar's corners, top-left, top-right, bottom-right, bottom-left. Its weaknesses are
    measured, not hidden (``analysis/cue_comparison.py``): four points, colour thresholds
    that lighting shifts, and corners that only the bar's edges define."""

    kind = "green_bar"
    image = "rgb"

    def __init__(self, config: CueConfig):
        super().__init__(config)
        w, h = self.pattern_width_m / 2, self.config.square_m / 2
        self._points_Q = np.array([[-w, -h, 0.0], [w, -h, 0.0], [w, h, 0.0], [-w, h, 0.0]])

    def detect(self, frame, prior_box=None, params=None):
        if frame.ndim != 3:
            return None  # the HSV filter needs colour
        hsv = cv2.cvtColor(frame, cv2.COLOR_RGB2HSV)
        mask = cv2.inRange(hsv, GREEN_HSV_LOW, GREEN_HSV_HIGH)
        mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        if not contours:
            return None
        blob = max(contours, key=cv2.contourArea)
        if cv2.contourArea(blob) < MIN_BAR_PX:
            return None
        box = order_quad(cv2.boxPoints(cv2.minAreaRect(blob)))
        # Harris corners of the bar's mask, near each of the rectangle's corners.
        response = cv2.cornerHarris(np.float32(mask), 3, 3, 0.04)
        ys, xs = np.nonzero(response > 0.05 * response.max())
        candidates = np.column_stack([xs, ys]).astype(float)
        side = max(min(np.linalg.norm(box[1] - box[0]), np.linalg.norm(box[3] - box[0])), 1.0)
        corners = box.copy()
        if len(candidates):
            for i, c in enumerate(box):
                d = np.linalg.norm(candidates - c, axis=1)
                near = d < 0.25 * side
                if near.any():
                    corners[i] = candidates[near][np.argmin(d[near])]
        g = cv2.cvtColor(frame, cv2.COLOR_RGB2GRAY)
        half = int(np.clip(round(0.15 * side), 2, 8))
        pts = corners.reshape(-1, 1, 2).astype(np.float32)
        cv2.cornerSubPix(g, pts, (half, half), (-1, -1),
                         (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.01))
        return vision.Detection(corners=order_quad(pts.reshape(4, 2)), method="green_bar")

    def visuals(self) -> list[Visual]:
        panel = self.panel_size_m
        bar_thickness = 0.005
        return [Visual("cue_board", Box(self.pattern_width_m, self.config.square_m,
                                        bar_thickness),
                       RigidTransform([0, 0, -bar_thickness / 2]), GREEN_BAR_RGBA),
                Visual("cue_panel", Box(panel, panel, BACKING_THICKNESS_M),
                       RigidTransform([0, 0, BACKING_THICKNESS_M / 2]), PANEL_RGBA)]


def frame_for(cue: Cue, rgba: np.ndarray) -> np.ndarray:
    """A camera frame (RGBA) in what the cue's detector takes: grey, or RGB (cue.image)."""
    if cue.image == "rgb":
        return cv2.cvtColor(rgba, cv2.COLOR_RGBA2RGB)
    return cv2.cvtColor(rgba, cv2.COLOR_RGBA2GRAY)


CUES: dict[str, type[Cue]] = {CheckerboardCue.kind: CheckerboardCue,
                              ArucoBoardCue.kind: ArucoBoardCue,
                              GreenBarCue.kind: GreenBarCue}


def make_cue(config: CueConfig) -> Cue:
    """The cue plug-in for a scenario's cue section (``cue.kind``)."""
    try:
        return CUES[config.kind](config)
    except KeyError:
        raise ValueError(f"unknown cue.kind {config.kind!r} (known: "
                         f"{', '.join(CUES)})") from None
