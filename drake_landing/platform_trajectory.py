"""The moving vehicle's trajectory as a Drake source system."""

from __future__ import annotations

from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import BasicVector, LeafSystem

from .config import PlatformConfig
from .platform_path import PLATFORM_STATE_SIZE, PlatformPath


class PlatformTrajectory(LeafSystem):
    """Pose and velocity of the pad centre (on the pad surface) as functions of time.

    .. pydrake_system::

        name: PlatformTrajectory
        output_ports:
        - platform_state
        - X_WP

    - ``platform_state`` (8): ``[x, y, z (m), yaw (rad), vx, vy, vz (m/s), yaw_rate
      (rad/s)]`` in the world frame.
    - ``X_WP`` (RigidTransform): the platform frame P (x forward, z up) in the world.
    """

    def __init__(self, config: PlatformConfig, duration_s: float):
        super().__init__()
        self._path = PlatformPath(config, duration_s)
        self._state = self.DeclareVectorOutputPort(
            "platform_state", BasicVector(PLATFORM_STATE_SIZE), self._calc_state,
            prerequisites_of_calc={self.time_ticket()})
        self._pose = self.DeclareAbstractOutputPort(
            "X_WP", lambda: AbstractValue.Make(RigidTransform()), self._calc_pose,
            prerequisites_of_calc={self.time_ticket()})

    @property
    def path(self) -> PlatformPath:
        return self._path

    def platform_state_output_port(self):
        return self._state

    def X_WP_output_port(self):
        return self._pose

    def _calc_state(self, context, output):
        output.SetFromVector(self._path.state(context.get_time()))

    def _calc_pose(self, context, output):
        output.set_value(X_WP_from_state(self._path.state(context.get_time())))


def X_WP_from_state(platform_state) -> RigidTransform:
    """The pad centre's pose in the world from a platform state vector."""
    return RigidTransform(RollPitchYaw(0.0, 0.0, platform_state[3]), platform_state[:3])
