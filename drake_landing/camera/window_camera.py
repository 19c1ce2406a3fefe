"""The rendered camera with a render window: only the pixels around the tracked cue."""

from __future__ import annotations

import math

import cv2
import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import ColorRenderCamera, QueryObject
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem
from pydrake.systems.sensors import CameraInfo, ImageRgba8U

from drake_landing.camera import renderer as camera_lib
from drake_landing.camera.gimbal_frame import camera_R_GC
from drake_landing.camera.settings import CameraConfig

# The estimator's track state: [has_box, u_min, v_min, u_max, v_max, frames missed].
CUE_BOX_SIZE = 6
SKY_RGBA8 = np.r_[np.round(camera_lib.SKY_RGB * 255), 255].astype(np.uint8)
_SKY_WORD = SKY_RGBA8.view(np.uint32)[0]  # one RGBA pixel as a 32-bit word


def render_window(cue_box, width: int, height: int, center_x: float, center_y: float,
                  margin_squares: float, factor: int = 1) -> tuple[int, int, int, int]:
    """The window (x0, y0, x1, y1) to render, in pixels of the rendered image (factor times
    the estimator's), for the estimator's last corner box cue_box (estimator pixels, see
    CUE_BOX_SIZE). The box grown by margin_squares squares (the inner corners span two), and
    the principal point (center_x, center_y, render pixels; Drake's CameraInfo requires it
    strictly inside the image) with a pixel to spare. Edges are multiples of factor, so that
    area averaging by factor sees the blocks of the full frame. The whole image without a
    box."""
    full = (0, 0, width * factor, height * factor)
    if cue_box[0] < 0.5:
        return full
    u0, v0, u1, v1 = (float(v) for v in cue_box[1:5])
    if not all(math.isfinite(v) for v in (u0, v0, u1, v1)):
        return full
    square = max(u1 - u0, v1 - v0) / 2.0
    margin = margin_squares * square + 4
    cx, cy = center_x / factor, center_y / factor
    x0 = max(0, math.floor(min(u0 - margin, cx - 1)))
    y0 = max(0, math.floor(min(v0 - margin, cy - 1)))
    x1 = min(width, math.ceil(max(u1 + margin, cx + 1)))
    y1 = min(height, math.ceil(max(v1 + margin, cy + 1)))
    return x0 * factor, y0 * factor, x1 * factor, y1 * factor


def density_divisor(cue_box, factor: int, *, supersample_while_lost: bool = False) -> int:
    """How many render pixels a side one ray of the window's render covers: 1 (every pixel
    of the supersampled image) while the cue is tracked (a finite cue_box); the supersample
    factor (one ray an estimator pixel, as without supersampling) while it is lost, unless
    supersample_while_lost. Tracked windows keep every ray: VTK samples a point a ray, and a
    quarter of them moved the pose at 1-2 m by 2-4 mm (docs/vision_accuracy.md)."""
    box = np.asarray(cue_box, float)
    if supersample_while_lost or (box[0] > 0.5 and np.all(np.isfinite(box[1:5]))):
        return 1
    return factor


class WindowedCamera(LeafSystem):
    """Renders the gimballed camera's colour image, but while the estimator tracks the cue
    only a window around its last corners (:func:`render_window`), at the full frame's
    pixel density: the same camera with its principal point shifted by the window's
    offset. While the cue is lost, a supersampled camera renders the whole frame at one ray
    an estimator pixel, interpolated up (:func:`density_divisor`): the search needs no
    more. The rest of the frame is sky. The cost of a render scales with its rays, so a far
    cue costs a few percent of a frame and a lost one a quarter.

    .. pydrake_system::

        name: WindowedCamera
        input_ports:
        - query_object
        - cue_box
        output_ports:
        - color_image
        - render_window

    - ``query_object``: the SceneGraph's query object.
    - ``cue_box`` (6): the estimator's ``cue_box`` (``[has_box, u_min, v_min, u_max, v_max,
      frames missed]``, estimator pixels); unconnected: always the full frame.
    - ``color_image``: ImageRgba8U at supersample times the configured resolution, like the
      RgbdSensor's (with a distorting ``camera.calibration``: of the lens's pinhole canvas,
      and the cue box is first mapped to the canvas through the lens model).
    - ``render_window`` (4): ``[x0, y0, x1, y1]`` of the pixels rendered, in that image.
    - ``render_divisor`` (1): how many of those pixels a side one ray covered (1: every
      pixel rendered; 2: a quarter of the rays, interpolated up: a lost cue's frame).
    """

    def __init__(self, camera: CameraConfig, parent_frame_id):
        super().__init__()
        self._camera = camera
        self._factor = camera.supersample
        self._info = camera_lib.camera_info(camera, self._factor)
        self._lens = camera_lib.camera_lens(camera)
        self._width, self._height = self._lens.canvas_width, self._lens.canvas_height
        self._parent = parent_frame_id
        self._X_PC = RigidTransform(camera_R_GC(camera), [0, 0, 0])
        self._query = self.DeclareAbstractInputPort(
            "query_object", AbstractValue.Make(QueryObject()))
        self._box = self.DeclareVectorInputPort("cue_box", CUE_BOX_SIZE)
        w, h = self._info.width(), self._info.height()
        self._image = self.DeclareAbstractOutputPort(
            "color_image", lambda: AbstractValue.Make(ImageRgba8U(w, h)), self._calc_image)
        self._window = self.DeclareVectorOutputPort("render_window", 4, self._calc_window)
        self._divisor = self.DeclareVectorOutputPort("render_divisor", 1, self._calc_divisor)

    def query_object_input_port(self):
        return self._query

    def cue_box_input_port(self):
        return self._box

    def color_image_output_port(self):
        return self._image

    def render_window_output_port(self):
        return self._window

    def render_divisor_output_port(self):
        return self._divisor

    def _cue_box(self, context) -> np.ndarray:
        return self._box.Eval(context) if self._box.HasValue(context) else np.zeros(CUE_BOX_SIZE)

    def divisor(self, context) -> int:
        """How many render pixels a side one ray of this context's render covers."""
        if not self._box.HasValue(context):
            return 1  # no estimator: every frame whole, at the full density
        return density_divisor(self._cue_box(context), self._factor,
                               supersample_while_lost=self._camera.supersample_while_lost)

    def window(self, context) -> tuple[int, int, int, int]:
        """The window this context renders (render pixels; edges on whole estimator
        pixels, so on whole rays of any divisor of the supersample factor)."""
        box = self._cue_box(context)
        if self._lens.distorted and box[0] > 0.5 and np.all(np.isfinite(box[1:5])):
            # The box is in the distorted image: the canvas rays of its outline.
            u0, v0, u1, v1 = box[1:5]
            us, vs = np.linspace(u0, u1, 5), np.linspace(v0, v1, 5)
            outline = np.concatenate([np.c_[us, np.full(5, v0)], np.c_[us, np.full(5, v1)],
                                      np.c_[np.full(5, u0), vs], np.c_[np.full(5, u1), vs]])
            canvas = self._lens.ideal_canvas_points(outline)
            box = np.r_[1.0, canvas.min(axis=0), canvas.max(axis=0), box[5]]
        return render_window(box, self._width, self._height,
                             self._info.center_x(), self._info.center_y(),
                             self._camera.render_window_margin_squares, self._factor)

    def _calc_window(self, context, output):
        output.SetFromVector(np.array(self.window(context), float))

    def _calc_divisor(self, context, output):
        output.SetAtIndex(0, float(self.divisor(context)))

    def _calc_image(self, context, output):
        x0, y0, x1, y1 = self.window(context)
        d = self.divisor(context)
        info = self._info
        if (x0, y0, x1, y1, d) != (0, 0, info.width(), info.height(), 1):
            # A ray of the coarse render is d pixels a side. Drake's renderer puts the optical
            # axis at (c - 0.5) in OpenCV's pixel convention and the interpolation maps a
            # coarse pixel U to d U + (d - 1) / 2: the principal point scales with the focal
            # length, c / d.
            info = CameraInfo((x1 - x0) // d, (y1 - y0) // d, info.focal_x() / d,
                              info.focal_y() / d, (info.center_x() - x0) / d,
                              (info.center_y() - y0) / d)
        core = camera_lib.render_camera_core(self._camera, info)
        query = self._query.Eval(context)
        rendered = query.RenderColorImage(ColorRenderCamera(core, False), self._parent,
                                          self._X_PC)
        data = rendered.data
        if d > 1:
            data = cv2.resize(data, (x1 - x0, y1 - y0), interpolation=cv2.INTER_LINEAR)
        pixels = output.get_mutable_value().mutable_data
        if (x0, y0, x1, y1) == (0, 0, self._info.width(), self._info.height()):
            pixels[:] = data
        else:
            # Filled as 32-bit words: broadcasting 4 bytes over the frame cost 6 ms.
            pixels.view(np.uint32)[:] = _SKY_WORD
            pixels[y0:y1, x0:x1] = data
