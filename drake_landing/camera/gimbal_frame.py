"""The camera's mount: the ideal gimbal, a frame that follows the UAV's position and yaw only
(the paper's), or a frame fixed to the body (``camera.mount: body``); the camera looks along
it, pitched down by ``camera.pitch_deg``."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix

from drake_landing.camera.settings import CameraConfig
from drake_landing.common.frames import R_FLU_RDF
from drake_landing.common.geometry_util import FramePoseSource
from drake_landing.vehicle.dynamics import STATE_SIZE

# The camera's optical frame C (right-down-forward) in the gimbal frame G (forward-left-up),
# the camera looking forward (camera.pitch_deg 0).
R_GC = R_FLU_RDF


def camera_R_GC(camera: CameraConfig) -> RotationMatrix:
    """The optical frame C in the mount frame G: looking along G's forward axis pitched
    down by -camera.pitch_deg (a turn about G's left axis)."""
    return RotationMatrix.MakeYRotation(-math.radians(camera.pitch_deg)) @ R_GC


def camera_R_LC(camera: CameraConfig) -> np.ndarray | None:
    """The optical frame C in the mount's level right-down-forward frame L (what the pose
    solve reports against): None when the camera looks along it (pitch 0)."""
    if camera.pitch_deg == 0:
        return None
    return (R_GC.inverse() @ camera_R_GC(camera)).matrix()


def X_WG_from_state(x, camera: CameraConfig) -> RigidTransform:
    """Mount frame G: at the camera mount point on the body (offset forward/up in B),
    rotated by the UAV's yaw only on the gimbal, by its whole attitude on the body."""
    if camera.mount == "body":
        return RigidTransform(RollPitchYaw(x[3], x[4], x[5]), p_WG_from_state(x, camera))
    c, s = math.cos(x[5]), math.sin(x[5])
    R_WG = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return RigidTransform(RotationMatrix(R_WG), p_WG_from_state(x, camera))


def p_WG_from_state(x, camera: CameraConfig) -> np.ndarray:
    """The gimbal frame's origin (world): the camera's mount point on the body."""
    cr, sr, cp, sp = math.cos(x[3]), math.sin(x[3]), math.cos(x[4]), math.sin(x[4])
    cy, sy = math.cos(x[5]), math.sin(x[5])
    f, u = camera.offset_forward_m, camera.offset_up_m
    # R_WB [f, 0, u] with R_WB = Rz(yaw) Ry(pitch) Rx(roll)
    return np.array([x[0] + cy * cp * f + (cy * sp * cr + sy * sr) * u,
                     x[1] + sy * cp * f + (sy * sp * cr - cy * sr) * u,
                     x[2] - sp * f + cp * cr * u])


class GimbalFrame(FramePoseSource):
    """Poses a SceneGraph frame for the camera from the UAV state: the mount point on the
    body, the UAV's yaw, and never its roll or pitch (the gimbal keeps the camera level);
    on a body mount (``camera.mount: body``) the body's whole attitude.

    .. pydrake_system::

        name: GimbalFrame
        input_ports:
        - uav_state
        output_ports:
        - geometry_pose
        - X_WG

    - ``geometry_pose``: to SceneGraph; mount an ``RgbdSensor`` on :attr:`frame_id` at
      :func:`camera_R_GC`.
    - ``X_WG`` (RigidTransform): the mount frame in the world (ground truth).
    """

    def __init__(self, scene_graph, camera: CameraConfig, name: str = "gimbal"):
        super().__init__(scene_graph, name, name, "uav_state", STATE_SIZE)
        self._camera = camera
        self._X_WG = self.DeclareAbstractOutputPort(
            "X_WG", lambda: AbstractValue.Make(RigidTransform()), self._calc_X_WG)

    def uav_state_input_port(self):
        return self._input

    def X_WG_output_port(self):
        return self._X_WG

    def pose_from_input(self, value) -> RigidTransform:
        """X_WG from the UAV state: its position and yaw, never its roll or pitch."""
        return X_WG_from_state(value, self._camera)

    def _calc_X_WG(self, context, output):
        output.set_value(X_WG_from_state(self._input.Eval(context), self._camera))
