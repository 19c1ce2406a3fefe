"""Rendered views of a checkerboard from any camera pose, through any calibrated lens.

Ground truth for the calibration and real-footage tools: a SceneGraph holding
only a flat checkerboard (OpenCV's pattern: cols x rows inner corners, a one-square white
margin, the top-left square black, as the cue), rendered by Drake's VTK engine from camera
poses that need not be level, at known intrinsics, optionally supersampled and then distorted
by OpenCV's lens model (:mod:`drake_landing.camera.lens_distortion`).

Frames: the board frame B has its origin at the centre of the inner-corner grid, x right,
y down, z into the board (the cue frame Q's convention); the camera C is right-down-forward.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from pydrake.geometry import (
    Box,
    ClippingRange,
    ColorRenderCamera,
    LightParameter,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineVtkParams,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraInfo

from drake_landing.camera import camera_model
from drake_landing.camera.lens import DistortionRemap, lens_canvas
from drake_landing.common.geometry_util import add_visual
from drake_landing.cues.base import PANEL_RGBA, SQUARE_RGBA

# The black squares are this thin (m) in front of the white panel: thin enough that their
# sides, seen obliquely, stay well under a tenth of a pixel at calibration distances.
SQUARE_THICKNESS_M = 1e-4
_RENDERER = "board_vtk"


def board_corners_B(board: tuple[int, int], square_m: float) -> np.ndarray:
    """The inner corners (cols * rows, 3) in B, rows from the top, each from the left (the
    estimator's order for a level view), on the squares' faces."""
    cols, rows = board
    x = (np.arange(cols) - (cols - 1) / 2) * square_m
    y = (np.arange(rows) - (rows - 1) / 2) * square_m
    xx, yy = np.meshgrid(x, y)
    return np.c_[xx.ravel(), yy.ravel(), np.full(xx.size, -SQUARE_THICKNESS_M)]


def look_at_X_BC(p_BC: np.ndarray, target_B: np.ndarray, roll: float = 0.0) -> RigidTransform:
    """A camera at p_BC looking at target_B, rolled by roll (rad) about its optical axis;
    roll 0 keeps the camera's x axis level (in the board's x-z plane)."""
    z = np.asarray(target_B, float) - np.asarray(p_BC, float)
    z /= np.linalg.norm(z)
    x = np.cross([0.0, 1.0, 0.0], z)  # B's y is down: x = down x forward is to the right
    if np.linalg.norm(x) < 1e-9:
        x = np.array([1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    c, s = math.cos(roll), math.sin(roll)
    x, y = c * x + s * y, -s * x + c * y
    return RigidTransform(RotationMatrix(np.c_[x, y, z]), p_BC)


class BoardViewRenderer:
    """Renders RGB views (H, W, 3, uint8) of a board of (cols, rows) inner corners of
    square_m squares with a camera of OpenCV matrix K at width x height, an optional
    OpenCV distortion (of distortion_model: "opencv" or "fisheye"), rendered at supersample
    times the resolution and averaged."""

    def __init__(self, board: tuple[int, int], square_m: float, K: np.ndarray, width: int,
                 height: int, distortion: np.ndarray | None = None, supersample: int = 2,
                 near_m: float = 0.05, far_m: float = 50.0, distortion_model: str = "opencv"):
        self.board, self.square_m = tuple(board), float(square_m)
        self.K = np.asarray(K, float)
        self.width, self.height = int(width), int(height)
        self.distortion = np.zeros(5) if distortion is None else np.asarray(distortion, float)
        self.distortion_model = distortion_model
        self.lens = lens_canvas(self.K, self.distortion, self.width, self.height,
                                distortion_model)
        self._remap = DistortionRemap(self.lens) if self.lens.distorted else None
        self._factor = int(supersample)
        builder = DiagramBuilder()
        sg = builder.AddSystem(SceneGraph())
        light = LightParameter(type="directional", frame="camera", intensity=1.0,
                               direction=np.array([0.0, 0.0, 1.0]))
        sg.AddRenderer(_RENDERER, MakeRenderEngineVtk(RenderEngineVtkParams(
            lights=[light], default_clear_color=np.array([0.45, 0.5, 0.55]))))
        source = sg.RegisterSource("board")
        cols, rows = self.board
        squares_x, squares_y = cols + 1, rows + 1
        s = self.square_m
        add_visual(sg, source, None, "panel", Box((squares_x + 2) * s, (squares_y + 2) * s,
                                                  0.002),
                   RigidTransform([0, 0, 0.001]), PANEL_RGBA)
        for r in range(squares_y):
            for c in range(squares_x):
                if (r + c) % 2 == 0:
                    add_visual(sg, source, None, f"square_{r}_{c}",
                               Box(s, s, SQUARE_THICKNESS_M),
                               RigidTransform([(c - squares_x / 2 + 0.5) * s,
                                               (r - squares_y / 2 + 0.5) * s,
                                               -SQUARE_THICKNESS_M / 2]), SQUARE_RGBA)
        self._diagram = builder.Build()
        self._context = self._diagram.CreateDefaultContext()
        self._sg, self._world = sg, sg.world_frame_id()
        k, K_c = self._factor, self.lens.canvas_K
        info = CameraInfo(self.lens.canvas_width * k, self.lens.canvas_height * k,
                          K_c[0, 0] * k, K_c[1, 1] * k, K_c[0, 2] * k + (k - 1) / 2 + 0.5,
                          K_c[1, 2] * k + (k - 1) / 2 + 0.5)
        self._camera = ColorRenderCamera(RenderCameraCore(
            _RENDERER, info, ClippingRange(near_m, far_m), RigidTransform()), False)

    @property
    def corners_B(self) -> np.ndarray:
        return board_corners_B(self.board, self.square_m)

    def render(self, X_BC: RigidTransform) -> np.ndarray:
        """The RGB view from camera pose X_BC."""
        query = self._sg.get_query_output_port().Eval(
            self._sg.GetMyContextFromRoot(self._context))
        image = query.RenderColorImage(self._camera, self._world, X_BC)
        rgb = np.asarray(image.data)[:, :, :3]
        if self._factor > 1:
            rgb = cv2.resize(rgb, (self.lens.canvas_width, self.lens.canvas_height),
                             interpolation=cv2.INTER_AREA)
        return self._remap.apply(rgb) if self._remap is not None else np.ascontiguousarray(rgb)

    def project(self, X_BC: RigidTransform, p_B: np.ndarray | None = None) -> np.ndarray:
        """Where points p_B (default: the inner corners) appear in the (distorted) image."""
        p_B = self.corners_B if p_B is None else np.asarray(p_B, float)
        p_C = X_BC.inverse().multiply(p_B.T).T
        return camera_model.project_points(p_C, self.K, self.distortion, self.distortion_model)

    def in_view(self, X_BC: RigidTransform, margin_px: float = 20.0) -> bool:
        """Whether the whole board, margin included, projects inside the image."""
        cols, rows = self.board
        hx, hy = (cols + 3) / 2 * self.square_m, (rows + 3) / 2 * self.square_m
        outline = np.array([[-hx, -hy, 0], [hx, -hy, 0], [hx, hy, 0], [-hx, hy, 0],
                            [0, -hy, 0], [0, hy, 0], [-hx, 0, 0], [hx, 0, 0]])
        if (X_BC.inverse().multiply(outline.T)[2] <= 0.05).any():
            return False
        uv = self.project(X_BC, outline)
        return bool(np.all(uv >= margin_px) and np.all(uv[:, 0] <= self.width - 1 - margin_px)
                    and np.all(uv[:, 1] <= self.height - 1 - margin_px))


def calibration_poses(renderer: BoardViewRenderer, n: int, rng: np.random.Generator,
                      distance_m: tuple[float, float], max_tilt_deg: float = 40.0,
                      max_roll_deg: float = 30.0, spread: float = 0.6) -> list[RigidTransform]:
    """n camera poses seeing the whole board, as a person calibrating would take them:
    tilted up to max_tilt_deg about both axes, rolled up to max_roll_deg, the board off
    centre by up to spread of the half view (so the image's corners, where the distortion is,
    see it too)."""
    poses = []
    tries = 0
    while len(poses) < n:
        tries += 1
        if tries > 200 * n:
            raise RuntimeError("cannot place the board in view: a wider distance range?")
        d = rng.uniform(*distance_m)
        tilt_x, tilt_y = np.radians(rng.uniform(-max_tilt_deg, max_tilt_deg, 2))
        direction = np.array([math.sin(tilt_y) * math.cos(tilt_x), math.sin(tilt_x),
                              -math.cos(tilt_y) * math.cos(tilt_x)])
        p_BC = d * direction
        # Aim off the board's centre so that it lands off the image centre.
        K = renderer.K
        off = rng.uniform(-spread, spread, 2) * [renderer.width / 2 / K[0, 0],
                                                 renderer.height / 2 / K[1, 1]]
        X = look_at_X_BC(p_BC, np.zeros(3), math.radians(rng.uniform(-max_roll_deg,
                                                                      max_roll_deg)))
        R = X.rotation().matrix()
        target = d * (R[:, 2] + off[0] * R[:, 0] + off[1] * R[:, 1]) + p_BC
        X = look_at_X_BC(p_BC, target, 0.0)
        X = RigidTransform(X.rotation() @ RotationMatrix.MakeZRotation(
            math.radians(rng.uniform(-max_roll_deg, max_roll_deg))), p_BC)
        if renderer.in_view(X):
            poses.append(X)
    return poses
