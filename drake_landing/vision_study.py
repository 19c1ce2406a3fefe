"""Rendering the cue from chosen relative poses, for validation studies, benchmarks and
notebooks: the same diagram the simulator flies, with a stationary platform shown as the cue
on its post alone (the paper's motion-capture set-up; the vehicle would hide the board from
below its deck), and the UAV placed so that its gimballed camera has the requested pose
relative to the cue."""

from __future__ import annotations

import math

import cv2
import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw

from . import cue_model
from .config import Scenario, load_scenario
from .diagram import build_landing_diagram
from .keypoint_camera import X_GC
from .platform_trajectory import X_WP_from_state
from .vision import project


class CueRenderer:
    """Renders grey frames of the cue seen from relative poses (fwd, side, vert, yaw) in the
    estimator's convention (drake_landing.vision)."""

    def __init__(self, scenario: Scenario | None = None, overrides: list[str] = ()):
        base = ["platform.kind: stationary", "platform.speed_mps: 0", "camera.kind: rendered",
                "platform.show_vehicle: false"]
        if scenario is None:
            scenario = load_scenario(None, [*base, *overrides])
        self.scenario = scenario
        self.landing = build_landing_diagram(scenario)
        self.context = self.landing.diagram.CreateDefaultContext()
        platform = X_WP_from_state(self.landing.platform.path.state(0.0))
        self.X_WQ = platform @ cue_model.X_PQ(scenario.cue)
        self.setup = self.landing.estimator.setup
        self._image_port = self.landing.diagram.GetOutputPort("color_image")

    def uav_state_for(self, fwd: float, side: float, vert: float, yaw: float) -> np.ndarray:
        X_QC = RigidTransform(RollPitchYaw(0.0, yaw, 0.0), [-side, -vert, -fwd])
        X_WG = self.X_WQ @ X_QC @ X_GC.inverse()
        yaw_W = RollPitchYaw(X_WG.rotation()).yaw_angle()
        cam = self.scenario.camera
        offset_W = np.array([math.cos(yaw_W) * cam.offset_forward_m,
                             math.sin(yaw_W) * cam.offset_forward_m, cam.offset_up_m])
        x = np.zeros(12)
        x[:3] = X_WG.translation() - offset_W
        x[5] = yaw_W
        return x

    def truth(self) -> np.ndarray:
        X_WC = self.landing.camera.body_pose_in_world_output_port().Eval(
            self.landing.camera.GetMyContextFromRoot(self.context))
        return cue_model.relative_pose(X_WC, self.X_WQ)

    def render(self, fwd: float, side: float, vert: float, yaw: float):
        """(grey image, ground truth [fwd, side, vert, yaw]) for that relative pose."""
        x = self.uav_state_for(fwd, side, vert, yaw)
        self.landing.plant.GetMyMutableContextFromRoot(self.context).SetContinuousState(x)
        rgba = np.asarray(self._image_port.Eval(self.context).data)
        return cv2.cvtColor(rgba, cv2.COLOR_RGBA2GRAY), self.truth()

    def board_in_view(self, fwd: float, side: float, vert: float, yaw: float,
                      margin_px: float = 10.0) -> bool:
        """Whether the 4 x 4 squares (not just the inner corners) project inside the image."""
        s = 2 * self.scenario.cue.square_m
        outline = np.array([[-s, -s, 0], [s, -s, 0], [s, s, 0], [-s, s, 0]])
        R_QC = RollPitchYaw(0.0, yaw, 0.0).ToRotationMatrix().matrix()
        p_QC = np.array([-side, -vert, -fwd])
        p_C = (outline - p_QC) @ R_QC  # R_CQ (p_Q - p_QC), row form
        if np.any(p_C[:, 2] <= 0.1):
            return False
        K = self.setup.K
        uv = p_C[:, :2] / p_C[:, 2:] * [K[0, 0], K[1, 1]] + K[:2, 2]
        w, h = self.scenario.camera.width, self.scenario.camera.height
        return bool(np.all((uv[:, 0] > margin_px) & (uv[:, 0] < w - 1 - margin_px)
                           & (uv[:, 1] > margin_px) & (uv[:, 1] < h - 1 - margin_px)))

    def projected_corners(self, truth: np.ndarray) -> np.ndarray:
        """Where the 9 inner corners really are in the image, for a ground-truth pose."""
        fwd, side, vert, yaw = truth
        R_CQ = RollPitchYaw(0.0, yaw, 0.0).ToRotationMatrix().matrix().T
        t_C = -R_CQ @ np.array([-side, -vert, -fwd])
        return project(self.setup.K, R_CQ, t_C, self.setup.corners_Q)
