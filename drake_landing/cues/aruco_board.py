"""An ArUco board cue: 2 x 2 markers of a 4 x 4 bit dictionary, each found on its own."""

from __future__ import annotations

import cv2
import numpy as np
from pydrake.geometry import Mesh
from pydrake.math import RigidTransform

from drake_landing.common.paths import MODELS_PACKAGE, resolve_model_url
from drake_landing.cues import model
from drake_landing.cues.base import Cue, Visual, backing_visual
from drake_landing.cues.corner_detection import Detection
from drake_landing.cues.settings import CueConfig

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
    square_px = model.TEXTURE_PX_PER_SQUARE
    pattern_px = model.SQUARES * square_px
    board = aruco_board(model.SQUARES * 0.12)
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
        return Detection(corners=out, method="aruco")

    def visuals(self) -> list[Visual]:
        panel = self.panel_size_m
        url = f"package://{MODELS_PACKAGE}/cue_aruco_board.obj"
        return [Visual("cue_board", Mesh(resolve_model_url(url), np.array([panel, panel, 1.0])),
                       RigidTransform()),
                backing_visual(panel)]
