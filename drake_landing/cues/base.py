"""The cue plug-in interface: any visual cue of known geometry.

The paper: the cue "does not have to be of any special shape or size as long as its
dimensions are known". A :class:`Cue` says what the rest of the package needs of one:

- ``points_Q``: its model points (N, 3) in the cue frame Q (origin at the pattern's centre,
  x right, y down as the approaching UAV sees it, z into the board), in a fixed order;
- ``detect(frame, prior_box, params)``: those points found in a frame (grey; RGB for a
  colour cue, ``image = "rgb"``), as (N, 2) pixel
  positions in the same order with NaN rows for points not seen (a partial view), or None;
  ``prior_box`` is the box of the first ``n_track_points`` of the last detection;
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
from pydrake.geometry import Box, Rgba
from pydrake.math import RigidTransform

from drake_landing.cues import model
from drake_landing.cues.corner_detection import Detection, DetectorParams
from drake_landing.cues.settings import CueConfig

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
        return model.panel_size_m(self.config)

    @property
    def pattern_width_m(self) -> float:
        """Width of the patterned part that carries the points, m (4 squares, the paper's
        board, unless the cue says otherwise)."""
        return model.SQUARES * self.config.square_m

    # What detect() takes: "grey" (H, W) uint8, or "rgb" (H, W, 3) uint8 for a colour cue.
    image: str = "grey"
    # A board is seen from its front (the camera behind its plane, within the yaw limit:
    # the pose solve refuses the rest); a marker on the pad is seen from above, from
    # either side of that plane and at any heading.
    seen_from_front: bool = True

    @abc.abstractmethod
    def detect(self, frame: np.ndarray, prior_box=None,
               params: DetectorParams | None = None) -> Detection | None:
        """The points in a frame (grey, or RGB for a cue whose ``image`` is "rgb"): (N, 2)
        px in points_Q's order, NaN rows for unseen
        ones; None when the cue is not found. prior_box = (u_min, v_min, u_max, v_max) of
        the last detection, for a search around it first; params: the detector's crop and
        scale settings (None: the defaults)."""

    def why_not_found(self, frame: np.ndarray, params: DetectorParams | None = None) -> str:
        """Why detect() finds no cue in this frame (a short snake_case reason for
        ``poses.csv``); plug-ins that know more override it."""
        return "not_found"

    @abc.abstractmethod
    def visuals(self) -> list[Visual]:
        """The shapes that draw the board on its frame Q."""

    @property
    def max_view_angle_deg(self) -> float | None:
        """The angle off its normal beyond which the synthetic camera culls the whole cue
        (None: ``camera.keypoint_max_view_angle_deg``, the checkerboard detector's limit)."""
        return None

    @property
    def n_points(self) -> int:
        return len(self.points_Q)

    def visible_points(self, points: np.ndarray) -> np.ndarray:
        """Of the points a synthetic camera projects into the image (N, 2), NaN rows for the
        others, those the detector would report: all of them unless the plug-in's detector
        needs some to find others."""
        return points

    @property
    def n_track_points(self) -> int:
        """How many of the leading points frame the tracking box (``prior_box``, the
        estimator's ``cue_box``) and the pixel offset: all unless the plug-in says
        otherwise."""
        return self.n_points


def frame_for(cue: Cue, rgba: np.ndarray) -> np.ndarray:
    """A camera frame (RGBA) in what the cue's detector takes: grey, or RGB (cue.image)."""
    if cue.image == "rgb":
        return cv2.cvtColor(rgba, cv2.COLOR_RGBA2RGB)
    return cv2.cvtColor(rgba, cv2.COLOR_RGBA2GRAY)
