"""The UAV's visual model (illustration only: the camera sits inside it)."""

from __future__ import annotations

from pydrake.geometry import Box, Cylinder, Rgba
from pydrake.math import RigidTransform, RollPitchYaw

from drake_landing.common.geometry_util import FramePoseSource, add_visual
from drake_landing.vehicle.dynamics import STATE_SIZE, x_layout
from drake_landing.vehicle.settings import UavParams

# Magenta: the small body stands out in Meshcat views (it is not in camera images).
BODY_RGBA = Rgba(0.85, 0.05, 0.55, 1.0)
ROTOR_RGBA = Rgba(0.6, 0.6, 0.65, 0.6)


def X_WB_from_state(x) -> RigidTransform:
    """The UAV body's pose in the world from its state vector."""
    return RigidTransform(RollPitchYaw(x[3], x[4], x[5]), x[:3])


class UavGeometry(FramePoseSource):
    """Registers a box body and four rotor discs on a frame posed from the plant state.
    Its own SceneGraph source, so no download of Drake's quadrotor model is needed.

    .. pydrake_system::

        name: UavGeometry
        input_ports:
        - uav_state
        output_ports:
        - geometry_pose
    """

    def __init__(self, scene_graph, params: UavParams):
        super().__init__(scene_graph, "uav", "uav_body", "uav_state", STATE_SIZE)
        length, width, height = params.body_size_m
        add_visual(scene_graph, self._source_id, self._frame_id, "body",
                   Box(0.6 * length, 0.35 * width, height), RigidTransform(), BODY_RGBA,
                   perception=False)
        radius = 0.45 * min(params.rotor_x_m, params.rotor_y_m)
        for i, (x, y) in enumerate(x_layout(params.rotor_x_m, params.rotor_y_m)):
            add_visual(scene_graph, self._source_id, self._frame_id, f"rotor_{i}",
                       Cylinder(radius, 0.005), RigidTransform([x, y, height / 2]),
                       ROTOR_RGBA, perception=False)

    def uav_state_input_port(self):
        return self._input

    def pose_from_input(self, value) -> RigidTransform:
        """X_WB from the UAV state."""
        return X_WB_from_state(value)
