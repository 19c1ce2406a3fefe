"""The static world: the ground, or the sea's still surface."""

from __future__ import annotations

from pydrake.geometry import Box, Rgba
from pydrake.math import RigidTransform

from drake_landing.common.geometry_util import add_visual

GROUND_SIZE_M = 600.0
GROUND_RGBA = Rgba(0.55, 0.58, 0.50, 1.0)
SEA_RGBA = Rgba(0.16, 0.30, 0.42, 1.0)
LABEL_GROUND = 1


def add_ground(scene_graph, sea: bool = False) -> None:
    """An anchored slab whose top face is the plane z = 0 (sea=True: coloured as water; the
    waves move the ship, they are not drawn)."""
    source_id = scene_graph.RegisterSource("world")
    add_visual(scene_graph, source_id, None, "ground",
               Box(GROUND_SIZE_M, GROUND_SIZE_M, 0.2), RigidTransform([0, 0, -0.1]),
               SEA_RGBA if sea else GROUND_RGBA, label=LABEL_GROUND)
