"""The moving vehicle's trajectory as a Drake source system."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_landing.common import compiled
from drake_landing.common.seeded import SeededSystem
from drake_landing.cues.settings import CueConfig
from drake_landing.world.platform_path import PITCH, PLATFORM_STATE_SIZE, ROLL, YAW, PlatformPath
from drake_landing.world.settings import PlatformConfig

_cue_mount = compiled.load("drake_landing.world.cue_mount_kernel")


class PlatformTrajectory(SeededSystem, LeafSystem):
    """Pose and velocity of the pad centre (on the pad surface) as functions of time.

    .. pydrake_system::

        name: PlatformTrajectory
        output_ports:
        - platform_state
        - X_WP

    - ``platform_state`` (12): ``[x, y, z (m), yaw (rad), vx, vy, vz (m/s), yaw_rate
      (rad/s), roll, pitch (rad), roll_rate, pitch_rate (rad/s)]`` in the world frame (the
      deck's roll and pitch zero but on a ship).
    - ``X_WP`` (RigidTransform): the platform frame P (x forward, z up) in the world.

    The path (a ship's seas, a random course) is drawn from the seed, a context parameter
    (:class:`SeededSystem`).
    """

    def __init__(self, config: PlatformConfig, duration_s: float, seed: int = 0):
        super().__init__()
        self._declare_seed(seed, lambda s: PlatformPath(config, duration_s, s))
        prerequisites = {self.time_ticket(), self.seed_ticket()}
        self._state = self.DeclareVectorOutputPort(
            "platform_state", BasicVector(PLATFORM_STATE_SIZE), self._calc_state,
            prerequisites_of_calc=prerequisites)
        self._pose = self.DeclareAbstractOutputPort(
            "X_WP", lambda: AbstractValue.Make(RigidTransform()), self._calc_pose,
            prerequisites_of_calc=prerequisites)

    @property
    def path(self) -> PlatformPath:
        """The path of the constructor's seed (a context's own: ``path_in(context)``)."""
        return self.default_drawn()

    def path_in(self, context) -> PlatformPath:
        """The path of the seed in this system's context."""
        return self.drawn(context)

    def platform_state_output_port(self):
        return self._state

    def X_WP_output_port(self):
        return self._pose

    def _calc_state(self, context, output):
        output.SetFromVector(self.drawn(context).state(context.get_time()))

    def _calc_pose(self, context, output):
        output.set_value(X_WP_from_state(self.drawn(context).state(context.get_time())))


def X_WP_from_state(platform_state) -> RigidTransform:
    """The pad centre's pose in the world from a platform state vector (the deck's roll and
    pitch included)."""
    return RigidTransform(RollPitchYaw(platform_state[ROLL], platform_state[PITCH],
                                       platform_state[YAW]), platform_state[:3])


def X_WQ_from_state(platform_state, cue: CueConfig) -> RigidTransform:
    """The cue frame Q in the world: fixed to the deck, or on its stabilised mount (centred
    where the deck carries it, vertical and level: only the platform's yaw)."""
    R_WQ, p_WQ = R_p_WQ_from_state(platform_state, cue)
    return RigidTransform(RotationMatrix(R_WQ), p_WQ)


def R_p_WQ_from_state(platform_state, cue: CueConfig) -> tuple[np.ndarray, np.ndarray]:
    """:func:`X_WQ_from_state` as (R_WQ (3, 3), p_WQ (3)) arrays (the per-frame path): the
    cue mount's kernel (:mod:`.cue_mount_kernel`)."""
    R_WQ, p_WQ = np.empty((3, 3)), np.empty(3)
    _cue_mount.cue_frame(np.ascontiguousarray(platform_state, float), cue.forward_offset_m,
                         cue.height_m, cue.stabilized, R_WQ, p_WQ)
    return R_WQ, p_WQ
