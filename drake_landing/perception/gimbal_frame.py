"""The ideal gimbal: a camera frame that follows the UAV's position and yaw only."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw

from drake_landing.common.frames import R_FLU_RDF
from drake_landing.common.geometry_util import FramePoseSource
from drake_landing.perception.settings import CameraConfig
from drake_landing.vehicle.dynamics import STATE_SIZE

# The camera's optical frame C (right-down-forward) in the gimbal frame G (forward-left-up).
R_GC = R_FLU_RDF


def X_WG_from_state(x, camera: CameraConfig) -> RigidTransform:
    """Gimbal frame G: at the camera mount point on the body (offset forward/up in B),
    rotated by the UAV's yaw only."""
    R_WB = RollPitchYaw(x[3], x[4], x[5]).ToRotationMatrix()
    p_WG = np.asarray(x[:3]) + R_WB.multiply(
        np.array([camera.offset_forward_m, 0.0, camera.offset_up_m]))
    return RigidTransform(RollPitchYaw(0.0, 0.0, x[5]), p_WG)


class GimbalFrame(FramePoseSource):
    """Poses a SceneGraph frame for the camera from the UAV state: the mount point on the
    body, the UAV's yaw, and never its roll or pitch (the gimbal keeps the camera level).

    .. pydrake_system::

        name: GimbalFrame
        input_ports:
        - uav_state
        output_ports:
        - geometry_pose
        - X_WG

    - ``geometry_pose``: to SceneGraph; mount an ``RgbdSensor`` on :attr:`frame_id`.
    - ``X_WG`` (RigidTransform): the gimbal frame in the world (ground truth).
    """

    def __init__(self, scene_graph, camera: CameraConfig):
        super().__init__(scene_graph, "gimbal", "gimbal", "uav_state", STATE_SIZE)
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
