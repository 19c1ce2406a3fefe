"""The paper's first cue, a green bar: an HSV filter, Harris corners, a bounding rectangle."""

from __future__ import annotations

import cv2
import numpy as np
from pydrake.geometry import Box, Rgba
from pydrake.math import RigidTransform

from drake_landing.cues.base import BACKING_THICKNESS_M, PANEL_RGBA, Cue, Visual
from drake_landing.cues.corner_detection import Detection
from drake_landing.cues.settings import CueConfig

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
        return Detection(corners=order_quad(pts.reshape(4, 2)), method="green_bar")

    def visuals(self) -> list[Visual]:
        panel = self.panel_size_m
        bar_thickness = 0.005
        return [Visual("cue_board", Box(self.pattern_width_m, self.config.square_m,
                                        bar_thickness),
                       RigidTransform([0, 0, -bar_thickness / 2]), GREEN_BAR_RGBA),
                Visual("cue_panel", Box(panel, panel, BACKING_THICKNESS_M),
                       RigidTransform([0, 0, BACKING_THICKNESS_M / 2]), PANEL_RGBA)]
