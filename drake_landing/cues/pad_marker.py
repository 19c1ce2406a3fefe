"""The pad marker: an AprilTag 36h11 lying on the landing pad, single or nested (a small tag
inside the large one's centre, for the last metre), as PX4's and ArduPilot's precision
landing read it with a downward camera.

Its points are given in the standard cue frame Q (:mod:`drake_landing.cues.model`: the
vertical board's frame, forward_offset_m ahead of the pad centre and height_m above it,
whether or not a board stands there), so its pose is the relative pose every block below
already reads. Q is fixed to the deck for this cue (a marker printed on the pad rolls and
pitches with it).
"""

from __future__ import annotations

import cv2
import numpy as np
from pydrake.common import MemoryFile
from pydrake.geometry import InMemoryMesh, Mesh
from pydrake.math import RigidTransform, RotationMatrix

from drake_landing.cues.base import Cue, Visual
from drake_landing.cues.corner_detection import Detection
from drake_landing.cues.settings import CueConfig

TAG_DICTIONARY = cv2.aruco.DICT_APRILTAG_36h11
# A single marker is tag 0. Nested, the small one is tag 0 and the large one tag 77, one
# whose central 2 x 2 cells are white, where the small one lies: with the small one's square
# painted white again it reads without a bit error.
SINGLE_ID, OUTER_ID, INNER_ID = 0, 77, 0
TAG_CELLS = 8  # 6 x 6 data cells inside a one-cell black border
QUIET_CELLS = 1  # the white margin printed around each tag, in its cells
# The nested tag sits on the large tag's central 2 x 2 cells (its own white margin
# included): at most a fifth of the large tag's side.
NESTED_MAX_FRACTION = 2 / (TAG_CELLS + 2 * QUIET_CELLS)
TEXTURE_PX_PER_CELL = 40
# The tag's face above the pad surface (m): in front of it for the depth buffer.
PRINT_HEIGHT_M = 0.002
# The keypoint camera's stand-in for the detector: a tag is read when each side spans at
# least this many pixels (3 px a cell) and it is seen at most this far off its normal.
MIN_TAG_SIDE_PX = 3.0 * TAG_CELLS
MAX_VIEW_ANGLE_DEG = 70.0
# R_QM: the marker's texture frame M (x right, y down as the downward camera sees it with the
# platform's forward at the image top, z into the pad) in Q.
R_QM = RotationMatrix(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]))


def tag_corners_M(side_m: float) -> np.ndarray:
    """(4, 3) corners of a tag centred in the marker frame M (x right, y down as the camera
    looking down sees it, the platform's forward at the image top), in OpenCV's order:
    top-left, top-right, bottom-right, bottom-left."""
    a = side_m / 2
    return np.array([[-a, -a, 0.0], [a, -a, 0.0], [a, a, 0.0], [-a, a, 0.0]])


def X_QM(cue: CueConfig) -> RigidTransform:
    """The marker's frame M (its face's centre on the pad, z into the pad) in the cue
    frame Q."""
    return RigidTransform(R_QM, [0.0, cue.height_m - PRINT_HEIGHT_M, -cue.forward_offset_m])


def marker_texture(outer_m: float, nested_m: float) -> np.ndarray:
    """The printed marker (grey, uint8): the large tag with its white margin, and the nested
    tag (if nested_m > 0) on its white square at the centre."""
    dictionary = cv2.aruco.getPredefinedDictionary(TAG_DICTIONARY)
    cell = TEXTURE_PX_PER_CELL
    tag = cv2.aruco.generateImageMarker(dictionary, OUTER_ID if nested_m > 0 else SINGLE_ID,
                                        TAG_CELLS * cell, borderBits=1)
    image = cv2.copyMakeBorder(tag, QUIET_CELLS * cell, QUIET_CELLS * cell, QUIET_CELLS * cell,
                               QUIET_CELLS * cell, cv2.BORDER_CONSTANT, value=255)
    if nested_m > 0:
        px_per_m = TAG_CELLS * cell / outer_m
        inner_px = int(round(nested_m * px_per_m))
        white_px = int(round(nested_m * px_per_m * (TAG_CELLS + 2 * QUIET_CELLS) / TAG_CELLS))
        centre = image.shape[0] // 2
        w0 = centre - white_px // 2
        image[w0:w0 + white_px, w0:w0 + white_px] = 255
        inner = cv2.aruco.generateImageMarker(dictionary, INNER_ID, inner_px, borderBits=1)
        i0 = centre - inner_px // 2
        image[i0:i0 + inner_px, i0:i0 + inner_px] = inner
    return image


def _marker_mesh(outer_m: float, nested_m: float) -> InMemoryMesh:
    """A unit square (x right, y down, facing -z) textured with the marker, in memory."""
    ok, png = cv2.imencode(".png", marker_texture(outer_m, nested_m))
    assert ok
    obj = ("mtllib pad_marker.mtl\nv -0.5 -0.5 0\nv 0.5 -0.5 0\nv 0.5 0.5 0\nv -0.5 0.5 0\n"
           "vt 0 1\nvt 1 1\nvt 1 0\nvt 0 0\nvn 0 0 -1\nusemtl pad_marker\n"
           "f 1/1/1 3/3/1 2/2/1\nf 1/1/1 4/4/1 3/3/1\n")
    mtl = ("newmtl pad_marker\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1\n"
           "map_Kd pad_marker.png\n")
    return InMemoryMesh(mesh_file=MemoryFile(obj, ".obj", "pad_marker.obj"), supporting_files={
        "pad_marker.mtl": MemoryFile(mtl, ".mtl", "pad_marker.mtl"),
        "pad_marker.png": MemoryFile(png.tobytes(), ".png", "pad_marker.png")})


class PadMarkerCue(Cue):
    """An AprilTag 36h11 (tag 0, ``cue.pad_marker_m`` a side) on the pad centre, or with
    ``cue.pad_nested_marker_m`` > 0 a large one (tag 77) with a small one (tag 0) at its
    centre: their corners, the large tag's first, each tag in OpenCV's order (top-left,
    top-right, bottom-right, bottom-left seen from above, the platform's forward up). A tag
    is read whole or not at all; either alone gives a pose."""

    kind = "pad_marker"
    seen_from_front = False

    def __init__(self, config: CueConfig):
        super().__init__(config)
        self._sizes = [config.pad_marker_m]
        self._ids = [SINGLE_ID]
        if config.pad_nested_marker_m > 0:
            self._sizes.append(config.pad_nested_marker_m)
            self._ids = [OUTER_ID, INNER_ID]
        self._points_M = np.concatenate([tag_corners_M(m) for m in self._sizes])
        self._points_Q = X_QM(config).multiply(self._points_M.T).T
        parameters = cv2.aruco.DetectorParameters()
        # The AprilTag library's own quad fit: its corners on real photographs to 0.14 px
        # (cornerSubPix, made for saddle points, pulls a tag's outer corners in: 9 cm of
        # height at 7 m).
        parameters.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_APRILTAG
        self._detector = cv2.aruco.ArucoDetector(
            cv2.aruco.getPredefinedDictionary(TAG_DICTIONARY), parameters)

    @property
    def panel_size_m(self) -> float:
        """The printed marker's side with its white margin, m."""
        return self.config.pad_marker_m * (TAG_CELLS + 2 * QUIET_CELLS) / TAG_CELLS

    @property
    def pattern_width_m(self) -> float:
        return self.config.pad_marker_m

    @property
    def max_view_angle_deg(self) -> float | None:
        return 90.0  # visible_points judges each tag's view

    def detect(self, grey, prior_box=None, params=None):
        out = np.full((len(self._points_Q), 2), np.nan)
        self._read(grey, out)
        nested = len(self._sizes) > 1
        if nested and np.isfinite(out[4:]).all() and not np.isfinite(out[:4]).all():
            # OpenCV drops a candidate that holds another: with the nested tag seen, read
            # the large one again with the nested one's white square painted over.
            self._read(self._without_nested(grey, out[4:]), out, only=0)
        if not np.isfinite(out).any():
            return None
        return Detection(corners=out, method="apriltag")

    def _read(self, grey, out: np.ndarray, only: int | None = None) -> None:
        """The marker's tags found in grey (only: that one of them), into out's rows (the
        large tag's first). Another tag of the family is ignored."""
        corners, found, _ = self._detector.detectMarkers(grey)
        if found is None:
            return
        for marker, marker_id in zip(corners, found.ravel()):
            if int(marker_id) not in self._ids:
                continue
            k = self._ids.index(int(marker_id))
            if only is None or k == only:
                out[4 * k:4 * k + 4] = np.asarray(marker, float).reshape(4, 2)

    def _without_nested(self, grey: np.ndarray, inner: np.ndarray) -> np.ndarray:
        """grey with the nested tag's white square (its corners inner, grown by its
        margin) painted white."""
        centre = inner.mean(axis=0)
        grow = (TAG_CELLS + 2 * QUIET_CELLS) / TAG_CELLS
        square = centre + (inner - centre) * grow
        image = grey.copy()
        cv2.fillConvexPoly(image, np.round(square).astype(np.int32), 255)
        return image

    def visible_points(self, points: np.ndarray) -> np.ndarray:
        """Each tag whole or not at all: all four corners in the image, each side at least
        MIN_TAG_SIDE_PX long, and not foreshortened past MAX_VIEW_ANGLE_DEG (its shortest
        side over its longest)."""
        out = np.array(points, float)
        for k in range(len(self._sizes)):
            quad = out[4 * k:4 * k + 4]
            sides = np.linalg.norm(quad - np.roll(quad, 1, axis=0), axis=1)
            if not (np.all(np.isfinite(quad)) and sides.min() >= MIN_TAG_SIDE_PX
                    and sides.min() >= np.cos(np.radians(MAX_VIEW_ANGLE_DEG)) * sides.max()):
                out[4 * k:4 * k + 4] = np.nan
        return out

    @property
    def X_QM(self) -> RigidTransform:
        """The marker's frame M in the cue frame Q (:func:`X_QM`)."""
        return X_QM(self.config)

    @property
    def points_M(self) -> np.ndarray:
        """The points in M (the synthetic camera culls by the marker's own face)."""
        return self._points_M

    def visuals(self) -> list[Visual]:
        side = self.panel_size_m
        X_QM = self.X_QM
        mesh = Mesh(_marker_mesh(self.config.pad_marker_m, self.config.pad_nested_marker_m),
                    np.array([side, side, 1.0]))
        return [Visual("pad_marker", mesh, X_QM)]
