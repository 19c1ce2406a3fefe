"""The static world: the ground."""

from __future__ import annotations

from pydrake.geometry import Box, Rgba
from pydrake.math import RigidTransform

from .geometry_util import add_visual

GROUND_SIZE_M = 600.0
GROUND_RGBA = Rgba(0.55, 0.58, 0.50, 1.0)
LABEL_GROUND = 1


def add_ground(scene_graph) -> None:
    """An anchored slab whose top face is the plane z = 0."""
    source_id = scene_graph.RegisterSource("world")
    add_visual(scene_graph, source_id, None, "ground",
               Box(GROUND_SIZE_M, GROUND_SIZE_M, 0.2), RigidTransform([0, 0, -0.1]),
               GROUND_RGBA, label=LABEL_GROUND)
