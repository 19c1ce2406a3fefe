"""The sea about a ship, for the Meshcat view and its replays: a patch of water tiles around
the hull that rise, fall and tilt with the waves that move it (the sea model's own,
:meth:`drake_landing.world.sea_state.DeckMotion.surface`). Illustration only: the cameras
see the still surface (:func:`drake_landing.world.ground.add_ground`), as before."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, FramePoseVector, GeometryFrame, Rgba
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import LeafSystem

from drake_landing.common.geometry_util import add_visual
from drake_landing.world.platform_path import PLATFORM_STATE_SIZE, PlatformState
from drake_landing.world.sea_state import DeckMotion

# A tile's side and the patch (length, breadth) about the hull: four tiles a wavelength in
# sea state 4 (30 m at the model scale), eight in sea state 6; twelve tiles add about 4 MB
# to a 60 s replay (every tile's pose in every frame).
TILE_M = 7.5
PATCH_M = (30.0, 22.5)
TILE_DEPTH_M = 1.0
TILE_RGBA = Rgba(0.18, 0.36, 0.50, 1.0)


def tile_centres_S() -> np.ndarray:
    """(n, 2) the tiles' centres in the ship's mean frame (from the centre of motion): a
    grid over PATCH_M (the hull stands in the water through them)."""
    xs = np.arange(-PATCH_M[0] / 2 + TILE_M / 2, PATCH_M[0] / 2, TILE_M)
    ys = np.arange(-PATCH_M[1] / 2 + TILE_M / 2, PATCH_M[1] / 2, TILE_M)
    return np.array([(x, y) for x in xs for y in ys])


class SeaSurface(LeafSystem):
    """Poses the sea's tiles about the ship at each instant: each tile at the surface's
    elevation and slope at its centre, the patch following the ship's mean course.

    .. pydrake_system::

        name: SeaSurface
        input_ports:
        - platform_state
        output_ports:
        - geometry_pose

    - ``platform_state`` (12): from :class:`PlatformTrajectory` (the pad's; the centre of
      motion is ``pad_aft_m`` ahead of it).
    - ``geometry_pose``: connect to SceneGraph's source pose input.

    The waves are those of ``motion`` (the trajectory's own seed: a diagram reseeded for
    another run would draw the first run's sea).
    """

    def __init__(self, scene_graph, motion: DeckMotion):
        super().__init__()
        self._motion = motion
        self._p_S = tile_centres_S()
        self._source_id = scene_graph.RegisterSource("sea_surface")
        self._frames = []
        for i in range(len(self._p_S)):
            frame = scene_graph.RegisterFrame(self._source_id, GeometryFrame(f"sea_{i}"))
            # A block of water whose top face is the frame's (the surface there).
            add_visual(scene_graph, self._source_id, frame, f"sea_tile_{i}",
                       Box(TILE_M, TILE_M, TILE_DEPTH_M), RigidTransform(
                           [0.0, 0.0, -TILE_DEPTH_M / 2]), TILE_RGBA, perception=False)
            self._frames.append(frame)
        self._input = self.DeclareVectorInputPort("platform_state", PLATFORM_STATE_SIZE)
        self._geometry_pose = self.DeclareAbstractOutputPort(
            "geometry_pose", lambda: AbstractValue.Make(FramePoseVector()), self._calc)

    @property
    def source_id(self):
        return self._source_id

    def platform_state_input_port(self):
        return self._input

    def geometry_pose_output_port(self):
        return self._geometry_pose

    def _calc(self, context, output):
        state = PlatformState(self._input.Eval(context))
        yaw = float(state.yaw)
        c, s = math.cos(yaw), math.sin(yaw)
        aft = self._motion.params.pad_aft_m
        centre = np.array([float(state.x) + aft * c, float(state.y) + aft * s])
        eta, slope = self._motion.surface(self._p_S, context.get_time())
        xy = centre + self._p_S @ np.array([[c, s], [-s, c]])
        poses = output.get_mutable_value()
        for i, frame in enumerate(self._frames):
            rpy = RollPitchYaw(math.atan(slope[i, 1]), -math.atan(slope[i, 0]), yaw)
            poses.set_value(frame, RigidTransform(rpy, [xy[i, 0], xy[i, 1], eta[i]]))
