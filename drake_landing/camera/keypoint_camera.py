"""The synthetic keypoint camera: the cue's corners projected with pixel noise."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

from drake_landing.camera import camera_model, faults
from drake_landing.camera.gimbal_frame import R_GC, camera_R_GC
from drake_landing.camera.settings import CameraConfig
from drake_landing.common import compiled
from drake_landing.common.rng import StreamRng
from drake_landing.common.seeded import SeededSystem
from drake_landing.cues import model as cue_model
from drake_landing.cues.registry import make_cue
from drake_landing.cues.settings import CueConfig
from drake_landing.world.platform_path import PLATFORM_STATE_SIZE
from drake_landing.world.platform_trajectory import R_p_WQ_from_state

X_GC = RigidTransform(R_GC, [0.0, 0.0, 0.0])
_kernel = compiled.load("drake_landing.camera.keypoint_kernel")


def project_keypoints(K: np.ndarray, X_WC: RigidTransform, X_WQ: RigidTransform,
                      corners_Q: np.ndarray, width: int, height: int, max_range_m: float,
                      noise_px: float, rng: np.random.Generator | None,
                      occlusion_half_width_m: float = 0.0,
                      distortion: np.ndarray | None = None,
                      max_view_angle_deg: float = 90.0,
                      distortion_model: str = "opencv") -> np.ndarray:
    """(N, 2) pixel positions of the cue's points; NaN rows for points out of the image or
    behind the fault layer's occluding bar (half width occlusion_half_width_m, see
    faults.occluded), and all NaN if the cue is beyond max_range_m, behind the camera, seen
    from its back or more than max_view_angle_deg off its normal (the rendered detector's
    limit). distortion: OpenCV coefficients of a calibrated lens (of distortion_model),
    applied to the projections (the noise is the detector's, in the distorted image)."""
    return project_keypoints_at(K, X_WC.rotation().matrix(), X_WC.translation(),
                                X_WQ.rotation().matrix(), X_WQ.translation(), corners_Q,
                                width, height, max_range_m, noise_px, rng,
                                occlusion_half_width_m, distortion, max_view_angle_deg,
                                distortion_model)


def project_keypoints_at(K: np.ndarray, R_WC: np.ndarray, p_WC: np.ndarray,
                         R_WQ: np.ndarray, p_WQ: np.ndarray, corners_Q: np.ndarray,
                         width: int, height: int, max_range_m: float, noise_px: float,
                         rng: np.random.Generator | None, occlusion_half_width_m: float = 0.0,
                         distortion: np.ndarray | None = None,
                         max_view_angle_deg: float = 90.0,
                         distortion_model: str = "opencv") -> np.ndarray:
    """:func:`project_keypoints` with the camera's and the cue's poses as rotation matrices
    and positions (world): the per-frame path, without Drake's transform objects. The
    pinhole projection and the cue's culling are the compiled kernel's; a lens's
    distortion and the occluding bar follow it."""
    n = len(corners_Q)
    noise = rng.normal(0.0, noise_px, (n, 2)) if rng is not None and noise_px > 0 \
        else np.zeros((n, 2))
    f = np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2]])
    cos_view = math.cos(math.radians(max_view_angle_deg))
    args = (f, np.ascontiguousarray(R_WC, float), np.ascontiguousarray(p_WC, float),
            np.ascontiguousarray(R_WQ, float), np.ascontiguousarray(p_WQ, float),
            np.ascontiguousarray(corners_Q, float))
    out = np.empty((n, 2))
    distorted = distortion is not None and np.any(distortion)
    if not distorted and occlusion_half_width_m <= 0:
        _kernel.project_at(*args, width, height, max_range_m, cos_view, noise, out)
        return out
    # The pinhole pixels of the points ahead of the camera, then the lens, the detector's
    # noise (in the distorted image), the image's bounds and the bar.
    if not _kernel.project_at(*args, math.inf, math.inf, max_range_m, cos_view,
                              np.zeros((n, 2)), out):
        return out
    in_front = ~np.isnan(out[:, 0])
    if distorted and in_front.any():
        out[in_front] = camera_model.distort_points(out[in_front], K, distortion,
                                                    distortion_model)
    out += noise
    inside = in_front & (out[:, 0] >= 0) & (out[:, 0] <= width - 1) & (out[:, 1] >= 0) & (
        out[:, 1] <= height - 1)
    if occlusion_half_width_m > 0:
        p_QC = -(np.asarray(R_WQ).T @ (np.asarray(p_WQ, float) - np.asarray(p_WC, float)))
        inside &= ~faults.occluded(p_QC, corners_Q, occlusion_half_width_m,
                                   cue_model.OCCLUSION_OFFSET_M)
    out[~inside] = np.nan
    return out


class KeypointCamera(SeededSystem, LeafSystem):
    """Projects the cue's points (the checkerboard's inner and outer corners) through the same
    intrinsics and gimbal pose as the rendered camera, adds Gaussian pixel noise, and drops
    points outside the image (and those the plug-in's detector could not see without
    others, ``Cue.visible_points``),
    and the whole cue beyond the configured range or viewing angle (where the rendered
    detector stops finding it). Noise is drawn from (seed, frame index), so a run is
    reproducible and the output is a pure function of time and inputs.

    .. pydrake_system::

        name: KeypointCamera
        input_ports:
        - X_WG
        - platform_state
        output_ports:
        - keypoints

    - ``X_WG`` (RigidTransform): the gimbal frame (from :class:`GimbalFrame`).
    - ``platform_state`` (12): from :class:`PlatformTrajectory`.
    - ``keypoints``: (N, 2) array in the plug-in's ``points_Q`` order, NaN rows for unseen
      points.
    """

    def __init__(self, K: np.ndarray, camera: CameraConfig, cue: CueConfig, period_s: float,
                 seed: int, occlusion_fraction: float = 0.0,
                 distortion: np.ndarray | None = None, distortion_model: str = "opencv"):
        super().__init__()
        self._distortion = None if distortion is None else np.asarray(distortion, float)
        self._distortion_model = distortion_model
        plugin = make_cue(cue)
        self._occlusion_half_width = 0.5 * occlusion_fraction * plugin.pattern_width_m
        self._K = np.asarray(K, float)
        self._camera = camera
        self._corners_Q = np.ascontiguousarray(plugin.points_Q, float)
        self._f = np.array([self._K[0, 0], self._K[1, 1], self._K[0, 2], self._K[1, 2]])
        self._R_GC = camera_R_GC(camera).matrix()
        # A plug-in that judges its own view (a marker on the pad, seen from above) culls
        # nothing by angle here.
        view_deg = plugin.max_view_angle_deg or camera.keypoint_max_view_angle_deg
        self._view_deg = view_deg
        self._cos_view = math.cos(math.radians(view_deg))
        self._R_WQ, self._p_WQ = np.empty((3, 3)), np.empty(3)  # the kernel's cue frame
        # The compiled projection: a pinhole lens, no occluding bar (else project_keypoints_at).
        self._compiled = self._occlusion_half_width <= 0 and (
            self._distortion is None or not np.any(self._distortion))
        self._plugin = plugin
        if not plugin.seen_from_front:
            self._points_M = np.ascontiguousarray(plugin.points_M, float)
        self._cue = cue
        self._period = period_s
        self._declare_seed(seed)
        self._rng = StreamRng()  # the frame's noise: default_rng([seed, frame])'s
        self._X_WG = self.DeclareAbstractInputPort("X_WG", AbstractValue.Make(RigidTransform()))
        self._platform = self.DeclareVectorInputPort("platform_state", PLATFORM_STATE_SIZE)
        self._output = self.DeclareAbstractOutputPort(
            "keypoints", lambda: AbstractValue.Make(np.full((len(self._corners_Q), 2), np.nan)),
            self._calc)

    def X_WG_input_port(self):
        return self._X_WG

    def platform_state_input_port(self):
        return self._platform

    def keypoints_output_port(self):
        return self._output

    def _calc(self, context, output):
        frame = int(round(context.get_time() / self._period))
        rng = self._rng.seeded([self.seed(context), frame])
        X_WG = self._X_WG.Eval(context)
        platform = self._platform.Eval(context)
        cam = self._camera
        R_WC = X_WG.rotation().matrix() @ self._R_GC
        if not self._plugin.seen_from_front:
            points = self._project_on_face(X_WG, R_WC, platform, rng)
        elif self._compiled:
            points = np.empty((len(self._corners_Q), 2))
            noise = rng.normal(0.0, cam.keypoint_noise_px, points.shape) \
                if cam.keypoint_noise_px > 0 else np.zeros(points.shape)
            _kernel.project(self._f, R_WC, np.ascontiguousarray(X_WG.translation()),
                            np.ascontiguousarray(platform, float), self._cue.forward_offset_m,
                            self._cue.height_m, self._cue.stabilized, self._corners_Q,
                            cam.width, cam.height, cam.keypoint_max_range_m, self._cos_view,
                            noise, points, self._R_WQ, self._p_WQ)
        else:
            R_WQ, p_WQ = R_p_WQ_from_state(platform, self._cue)
            points = project_keypoints_at(
                self._K, R_WC, X_WG.translation(), R_WQ, p_WQ, self._corners_Q, cam.width,
                cam.height, cam.keypoint_max_range_m, cam.keypoint_noise_px, rng,
                self._occlusion_half_width, self._distortion, self._view_deg,
                self._distortion_model)
        output.set_value(self._plugin.visible_points(points))

    def _project_on_face(self, X_WG, R_WC, platform, rng) -> np.ndarray:
        """A marker on the pad (not a board seen from its front): projected in its own frame
        M, so the whole is culled only with the camera below its face or past the range."""
        cam = self._camera
        R_WQ, p_WQ = R_p_WQ_from_state(platform, self._cue)
        X_QM = self._plugin.X_QM
        R_WM = R_WQ @ X_QM.rotation().matrix()
        p_WM = p_WQ + R_WQ @ X_QM.translation()
        return project_keypoints_at(
            self._K, R_WC, X_WG.translation(), R_WM, p_WM, self._points_M, cam.width,
            cam.height, cam.keypoint_max_range_m, cam.keypoint_noise_px, rng, 0.0,
            self._distortion, self._view_deg, self._distortion_model)
