"""The UAV's visual model: ``models/anafi.sdf``'s visuals (the touchdown's contact model
too), sized to the scenario's UAV, posed from the plant state; illustration only (Meshcat):
the camera sits inside it."""

from __future__ import annotations

from pydrake.math import RigidTransform, RollPitchYaw

from drake_landing.common import paths
from drake_landing.common.geometry_util import FramePoseSource, add_visual, model_visuals
from drake_landing.vehicle.dynamics import STATE_SIZE
from drake_landing.vehicle.multibody import UAV_BODY, UAV_MODEL_FILE, uav_model_text
from drake_landing.vehicle.settings import UavParams


def X_WB_from_state(x) -> RigidTransform:
    """The UAV body's pose in the world from its state vector."""
    return RigidTransform(RollPitchYaw(x[3], x[4], x[5]), x[:3])


class UavGeometry(FramePoseSource):
    """Registers the UAV model's visuals (magenta body, arms, rotor discs, legs and feet)
    on a frame posed from the plant state: the body the touchdown's contact moves.

    .. pydrake_system::

        name: UavGeometry
        input_ports:
        - uav_state
        output_ports:
        - geometry_pose
    """

    def __init__(self, scene_graph, params: UavParams):
        super().__init__(scene_graph, "uav", "uav_body", "uav_state", STATE_SIZE)
        text = uav_model_text((paths.models_dir() / UAV_MODEL_FILE).read_text(), params)
        for v in model_visuals(text, UAV_BODY):
            add_visual(scene_graph, self._source_id, self._frame_id, v.name, v.shape,
                       v.X_BG, v.rgba, perception=False)

    def uav_state_input_port(self):
        return self._input

    def pose_from_input(self, value) -> RigidTransform:
        """X_WB from the UAV state."""
        return X_WB_from_state(value)
