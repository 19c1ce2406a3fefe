"""Small helpers to register visual/perception geometry with SceneGraph (pure wiring)."""

from __future__ import annotations

from pydrake.geometry import (GeometryInstance, MakePhongIllustrationProperties,
                              PerceptionProperties, RenderLabel, Rgba)
from pydrake.math import RigidTransform


def add_visual(scene_graph, source_id, frame_id, name: str, shape, X_FG: RigidTransform,
               rgba=None, *, perception: bool = True, label: int = 0):
    """Registers one geometry on frame_id (None: anchored to the world) with the
    illustration role (Meshcat) and, unless perception=False, the perception role (cameras).
    rgba=None keeps the shape's own material (an OBJ's MTL texture)."""
    instance = GeometryInstance(X_FG, shape, name)
    illustration_rgba = rgba if rgba is not None else Rgba(1, 1, 1, 1)
    instance.set_illustration_properties(MakePhongIllustrationProperties(
        illustration_rgba.rgba))
    if perception:
        props = PerceptionProperties()
        if rgba is not None:
            props.AddProperty("phong", "diffuse", rgba)
        props.AddProperty("label", "id", RenderLabel(label))
        instance.set_perception_properties(props)
    if frame_id is None:
        return scene_graph.RegisterAnchoredGeometry(source_id, instance)
    return scene_graph.RegisterGeometry(source_id, frame_id, instance)
