"""The static world: the ground, or the sea's still surface."""

from __future__ import annotations

from pydrake.geometry import Box, Mesh, Rgba
from pydrake.math import RigidTransform

from drake_landing.common.geometry_util import add_visual
from drake_landing.common.paths import MODELS_PACKAGE, resolve_model_url

GROUND_SIZE_M = 600.0
GROUND_RGBA = Rgba(0.55, 0.58, 0.50, 1.0)
SEA_RGBA = Rgba(0.16, 0.30, 0.42, 1.0)
SEA_DRAWN_BELOW_M = 2.5  # below sea state 7's highest troughs at the model scale
LABEL_GROUND = 1


# The textured ground (camera.realism: realistic): a tileable grass-and-soil texture of the
# plain ground's mean colour, mirrored tile by tile every 8 m (models/ground.obj).
GROUND_MESH_URL = f"package://{MODELS_PACKAGE}/ground.obj"


def add_ground(scene_graph, sea: bool = False, textured: bool = False) -> None:
    """An anchored slab whose top face is the plane z = 0 (sea=True: coloured as water; the
    cameras see it still, Meshcat below the waves it draws about the hull). textured: the
    cameras see the land's texture instead of its plain colour; Meshcat keeps the plain
    slab (the textured mesh would add 11k triangles to every replay, and its texture under
    Meshcat's grid reads as a checkerboard)."""
    source_id = scene_graph.RegisterSource("world")
    textured = textured and not sea
    if textured:
        add_visual(scene_graph, source_id, None, "ground_textured",
                   Mesh(resolve_model_url(GROUND_MESH_URL)), RigidTransform(), None,
                   label=LABEL_GROUND, illustration=False)
    add_visual(scene_graph, source_id, None, "ground",
               Box(GROUND_SIZE_M, GROUND_SIZE_M, 0.2), RigidTransform([0, 0, -0.1]),
               SEA_RGBA if sea else GROUND_RGBA, label=LABEL_GROUND,
               perception=not textured, illustration=not sea)
    if sea:
        # Meshcat draws the still sea below the troughs, the moving surface about the hull
        # above it (drake_landing.world.sea_surface).
        add_visual(scene_graph, source_id, None, "sea_below",
                   Box(GROUND_SIZE_M, GROUND_SIZE_M, 0.2),
                   RigidTransform([0, 0, -SEA_DRAWN_BELOW_M - 0.1]), SEA_RGBA,
                   perception=False)
