"""A real lens's distortion applied to a rendered (pinhole) image: the pure part.

Drake's renderer draws an ideal pinhole image. A calibrated camera (``camera.calibration``)
also bends rays: OpenCV's model maps the ideal normalized point to the distorted one. To
give the estimator what that camera would see, the renderer draws a pinhole *canvas* of the
same focal length, large enough to hold every ray the distorted image sees (barrel distortion
sees beyond the pinhole frame's corners), and each pixel of the distorted image samples the
canvas where its ray lands (``cv2.undistortPoints`` once per pixel, then ``cv2.remap``).

:func:`lens_canvas` sizes the canvas; :class:`DistortionRemap` is the image mapping; the
Drake system between the render and the estimator is
:class:`drake_landing.camera.lens_distortion.LensDistortion`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from drake_landing.camera import camera_model

# A canvas beyond this many times the image's pixels is refused: the pinhole model cannot
# hold a field of view near 180 degrees (a fisheye's 150 deg diagonal needs about 8 times).
MAX_CANVAS_AREA_FACTOR = 12.0
# A fisheye's rays beyond this angle from the axis (its border's) cannot be rendered: the
# canvas would be infinite at 90 degrees.
MAX_FISHEYE_HALF_ANGLE_DEG = 80.0


@dataclass(frozen=True)
class LensCanvas:
    """The image (width x height, K, distortion) and the pinhole canvas rendered for it:
    the same focal lengths, the principal point moved by (offset_x, offset_y) px."""
    width: int
    height: int
    K: np.ndarray
    distortion: np.ndarray
    canvas_width: int
    canvas_height: int
    offset_x: int
    offset_y: int
    distortion_model: str = "opencv"  # camera_model.LENS_MODELS

    @property
    def canvas_K(self) -> np.ndarray:
        K = self.K.copy()
        K[0, 2] += self.offset_x
        K[1, 2] += self.offset_y
        return K

    @property
    def distorted(self) -> bool:
        return bool(np.any(self.distortion != 0))

    def ideal_canvas_points(self, uv: np.ndarray) -> np.ndarray:
        """Distorted image pixels (N, 2) -> canvas pixels that show the same rays."""
        return camera_model.undistort_points(uv, self.K, self.distortion,
                                             self.distortion_model) + [self.offset_x,
                                                                       self.offset_y]


def _border(width: int, height: int, step: int = 4) -> np.ndarray:
    us, vs = np.arange(0, width, step, float), np.arange(0, height, step, float)
    us, vs = np.r_[us, width - 1.0], np.r_[vs, height - 1.0]
    return np.concatenate([np.c_[us, np.zeros_like(us)], np.c_[us, np.full_like(us, height - 1)],
                           np.c_[np.zeros_like(vs), vs], np.c_[np.full_like(vs, width - 1), vs]])


def lens_canvas(K: np.ndarray, distortion: np.ndarray | None, width: int, height: int,
                model: str = "opencv") -> LensCanvas:
    """The canvas that holds every ray of a width x height distorted image (3 px to spare
    for the bilinear lookup) of OpenCV's lens model (camera_model.LENS_MODELS); the image
    itself when there is no distortion. ValueError when the distortion maps the image's
    border outside any finite canvas (a field of view too wide for a pinhole canvas)."""
    K = np.asarray(K, float)
    D = np.zeros(5) if distortion is None else np.asarray(distortion, float).ravel()
    if not np.any(D):
        return LensCanvas(width, height, K, D, width, height, 0, 0, model)
    # The ideal positions of the distorted border (its extreme rays). The border of a
    # physical lens's image maps monotonically; a model fitted beyond its data may fold
    # back, which the round trip below catches.
    border = _border(width, height)
    if model == "fisheye":
        _check_fisheye_field(border, K, D)
    ideal = camera_model.undistort_points(border, K, D, model)
    back = camera_model.distort_points(ideal, K, D, model) if np.all(np.isfinite(ideal)) \
        else ideal
    if not np.all(np.isfinite(ideal)) or np.abs(back - border).max() > 0.05:
        raise ValueError("the distortion model does not invert over the image (a field "
                         "of view of 180 deg or more, or a model fitted beyond its views): "
                         "cannot render it")
    x0, y0 = np.floor(ideal.min(axis=0)) - 3
    x1, y1 = np.ceil(ideal.max(axis=0)) + 3
    x0, y0 = min(x0, 0.0), min(y0, 0.0)
    x1, y1 = max(x1, width - 1.0), max(y1, height - 1.0)
    cw, ch = int(x1 - x0 + 1), int(y1 - y0 + 1)
    if cw * ch > MAX_CANVAS_AREA_FACTOR * width * height:
        raise ValueError(f"the distortion needs a {cw}x{ch} pinhole canvas for a {width}x"
                         f"{height} image (more than {MAX_CANVAS_AREA_FACTOR:g} times its "
                         "pixels): too wide a field of view to render")
    return LensCanvas(width, height, K, D, cw, ch, int(-x0), int(-y0), model)


def _check_fisheye_field(border: np.ndarray, K: np.ndarray, D: np.ndarray) -> None:
    theta = camera_model.fisheye_theta(border, K, D)
    widest = float(np.degrees(np.nanmax(theta)))
    if not widest <= MAX_FISHEYE_HALF_ANGLE_DEG:
        raise ValueError(f"the fisheye sees {widest:.0f} deg from its axis at the image's "
                         f"border: at most {MAX_FISHEYE_HALF_ANGLE_DEG:g} can be rendered "
                         "through a pinhole canvas")


class DistortionRemap:
    """canvas image -> distorted image, through per-pixel maps computed once."""

    def __init__(self, lens: LensCanvas):
        self.lens = lens
        u, v = np.meshgrid(np.arange(lens.width, dtype=float),
                           np.arange(lens.height, dtype=float))
        canvas = lens.ideal_canvas_points(np.c_[u.ravel(), v.ravel()])
        self._map_x, self._map_y = cv2.convertMaps(
            canvas[:, 0].reshape(u.shape).astype(np.float32),
            canvas[:, 1].reshape(u.shape).astype(np.float32), cv2.CV_16SC2)

    def apply(self, canvas: np.ndarray) -> np.ndarray:
        if canvas.shape[:2] != (self.lens.canvas_height, self.lens.canvas_width):
            raise ValueError(f"expected a {self.lens.canvas_width}x{self.lens.canvas_height} "
                             f"canvas, got {canvas.shape[1]}x{canvas.shape[0]}")
        return cv2.remap(canvas, self._map_x, self._map_y, cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)


def horizontal_fov_deg(K: np.ndarray, width: int) -> float:
    """The pinhole horizontal field of view of K over width pixels (about the centre)."""
    return math.degrees(2 * math.atan(width / 2 / K[0, 0]))
