"""The rendered camera: VTK render engine with a world light, and an RgbdSensor on the gimbal."""

from __future__ import annotations

import math

import numpy as np
from pydrake.geometry import (
    ClippingRange,
    ColorRenderCamera,
    DepthRange,
    DepthRenderCamera,
    LightParameter,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineVtkParams,
)
from pydrake.math import RigidTransform
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from drake_landing.camera.calibration_file import CameraCalibration, read_calibration
from drake_landing.camera.camera_model import camera_matrix_from_info
from drake_landing.camera.gimbal_frame import camera_R_GC
from drake_landing.camera.lens import LensCanvas, lens_canvas
from drake_landing.camera.settings import CameraConfig, camera_vertical_fov_rad

RENDERER_NAME = "vtk"
SKY_RGB = np.array([0.72, 0.80, 0.92])


def render_engine_params() -> RenderEngineVtkParams:
    """A sun from above and behind, a weaker sky light from the other side so that no face
    is black, and a dim headlight: with the headlight alone a level camera sees a black
    ground."""
    sun = LightParameter(type="directional", frame="world", intensity=0.8,
                         direction=np.array([0.6, 0.3, -0.75]))
    sky = LightParameter(type="directional", frame="world", intensity=0.35,
                         direction=np.array([-0.3, -0.5, -0.8]))
    fill = LightParameter(type="directional", frame="camera", intensity=0.3,
                          direction=np.array([0.0, 0.0, 1.0]))
    return RenderEngineVtkParams(lights=[sun, sky, fill], default_clear_color=SKY_RGB)


def add_renderer(scene_graph) -> None:
    """Adds the VTK renderer (world lights, see render_engine_params) to the scene graph."""
    if not scene_graph.HasRenderer(RENDERER_NAME):
        scene_graph.AddRenderer(RENDERER_NAME, MakeRenderEngineVtk(render_engine_params()))


def camera_calibration(camera: CameraConfig) -> CameraCalibration | None:
    """The calibration file's contents (camera.calibration), or None without one."""
    if not camera.calibration:
        return None
    return read_calibration(camera.calibration)


def camera_lens(camera: CameraConfig) -> LensCanvas:
    """The estimator's image (K, distortion) and the pinhole canvas the renderer draws for
    it (the image itself unless a calibration has distortion)."""
    calib = camera_calibration(camera)
    if calib is None:
        return lens_canvas(opencv_camera_matrix(camera), None, camera.width, camera.height)
    return lens_canvas(calib.camera_matrix, calib.distortion_coefficients, camera.width,
                       camera.height, calib.distortion_model)


def simulated_calibration(camera: CameraConfig) -> CameraCalibration:
    """The calibration of the simulated camera itself (its K and distortion; exact, no
    views): what python -m drake_landing.estimate needs for the simulator's footage."""
    calib = camera_calibration(camera)
    if calib is not None:
        return calib
    return CameraCalibration(image_width=camera.width, image_height=camera.height,
                             camera_matrix=opencv_camera_matrix(camera),
                             distortion_coefficients=np.zeros(5), avg_reprojection_error=0.0)


def camera_info(camera: CameraConfig, factor: int = 1) -> CameraInfo:
    """Intrinsics of the rendered image, factor times the configured resolution (with a
    calibration: its focal lengths and principal point, on the lens's pinhole canvas)."""
    if not camera.calibration:
        return CameraInfo(width=camera.width * factor, height=camera.height * factor,
                          fov_y=camera_vertical_fov_rad(camera))
    lens = camera_lens(camera)
    K = lens.canvas_K
    # The inverse of opencv_camera_matrix's averaging and Drake's half-pixel convention.
    return CameraInfo(lens.canvas_width * factor, lens.canvas_height * factor,
                      K[0, 0] * factor, K[1, 1] * factor,
                      K[0, 2] * factor + (factor - 1) / 2 + 0.5,
                      K[1, 2] * factor + (factor - 1) / 2 + 0.5)


def opencv_camera_matrix(camera: CameraConfig) -> np.ndarray:
    """K of the image the estimator sees (after any supersampling), OpenCV convention:
    the calibration's with camera.calibration, else from the field of view.
    Area-averaging factor k maps a render pixel coordinate U to (U - (k - 1) / 2) / k."""
    calib = camera_calibration(camera)
    if calib is not None:
        return np.asarray(calib.camera_matrix, float).copy()
    k = camera.supersample
    K = camera_matrix_from_info(camera_info(camera, k))
    K[0, 0] /= k
    K[1, 1] /= k
    K[0, 2] = (K[0, 2] - (k - 1) / 2) / k
    K[1, 2] = (K[1, 2] - (k - 1) / 2) / k
    return K


def render_camera_core(camera: CameraConfig, info: CameraInfo | None = None) -> RenderCameraCore:
    """The render camera (intrinsics, clipping, body pose on the gimbal) for this config."""
    return RenderCameraCore(RENDERER_NAME, info or camera_info(camera),
                            ClippingRange(camera.near_m, camera.far_m), RigidTransform())


def make_rgbd_sensor(camera: CameraConfig, gimbal_frame_id) -> RgbdSensor:
    """An RgbdSensor on the gimbal frame, looking along the gimbal's x axis (forward)
    pitched by camera.pitch_deg, at camera.supersample times the configured resolution."""
    core = render_camera_core(camera, camera_info(camera, camera.supersample))
    color = ColorRenderCamera(core, show_window=False)
    # Depth is not used by the estimator; 65 m keeps it inside a 16-bit depth image.
    depth = DepthRenderCamera(core, DepthRange(camera.near_m * 1.01,
                                               min(camera.far_m * 0.99, 65.0)))
    return RgbdSensor(gimbal_frame_id, RigidTransform(camera_R_GC(camera), [0, 0, 0]), color,
                      depth)


def focal_length_px(camera: CameraConfig) -> float:
    """Focal length in pixels from the width and the horizontal field of view (the
    calibration's fx with one)."""
    if camera.calibration:
        return float(opencv_camera_matrix(camera)[0, 0])
    return camera.width / 2 / math.tan(math.radians(camera.hfov_deg) / 2)
