"""Helpers to register visual/perception geometry with SceneGraph, the base of the systems
that pose one SceneGraph frame, and a model of ``models/`` parsed into a MultibodyPlant."""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass
from pathlib import Path

from pydrake.common.value import AbstractValue
from pydrake.geometry import (
    FramePoseVector,
    GeometryFrame,
    GeometryInstance,
    MakePhongIllustrationProperties,
    PerceptionProperties,
    RenderLabel,
    Rgba,
    Role,
    SceneGraph,
)
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import LeafSystem

from drake_landing.common import paths


def add_visual(scene_graph, source_id, frame_id, name: str, shape, X_FG: RigidTransform,
               rgba=None, *, perception: bool = True, label: int = 0,
               illustration: bool = True):
    """Registers one geometry on frame_id (None: anchored to the world) with, unless
    illustration=False, the illustration role (Meshcat) and, unless perception=False, the
    perception role (cameras). rgba=None keeps the shape's own material (an OBJ's MTL
    texture)."""
    instance = GeometryInstance(X_FG, shape, name)
    if illustration:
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


class FramePoseSource(LeafSystem):
    """Base of the systems that own one SceneGraph frame and pose it from a vector input:
    registers the source and the frame, declares the input and the ``geometry_pose`` output
    (connect it to SceneGraph's source pose port). Subclasses give ``pose_from_input``.

    .. pydrake_system::

        name: FramePoseSource
        input_ports:
        - <input_name>
        output_ports:
        - geometry_pose
    """

    def __init__(self, scene_graph, source_name: str, frame_name: str, input_name: str,
                 input_size: int):
        super().__init__()
        self._source_id = scene_graph.RegisterSource(source_name)
        self._frame_id = scene_graph.RegisterFrame(self._source_id, GeometryFrame(frame_name))
        self._input = self.DeclareVectorInputPort(input_name, input_size)
        self._geometry_pose = self.DeclareAbstractOutputPort(
            "geometry_pose", lambda: AbstractValue.Make(FramePoseVector()),
            self._calc_geometry_pose)

    @property
    def source_id(self):
        """The SceneGraph source this system registered."""
        return self._source_id

    @property
    def frame_id(self):
        """The SceneGraph frame this system poses."""
        return self._frame_id

    def geometry_pose_output_port(self):
        return self._geometry_pose

    def pose_from_input(self, value) -> RigidTransform:
        """The frame's pose in the world from the input vector (each subclass says how)."""
        raise NotImplementedError

    def _calc_geometry_pose(self, context, output):
        output.get_mutable_value().set_value(
            self._frame_id, self.pose_from_input(self._input.Eval(context)))


def add_model(plant, file_name: str, model_name: str, body_name: str,
              friction: float | None = None, edit=None):
    """Parses one model of ``models/`` into plant (before Finalize) as model_name (renamed
    if taken) and returns its body body_name; with friction, every collision's Coulomb
    friction (static and dynamic) is that instead of the file's; edit: a function of the
    file's text giving the text to parse (a scenario's dimensions)."""
    path = paths.models_dir() / file_name
    if friction is None and edit is None:
        parser = Parser(plant)
        parser.SetAutoRenaming(True)
        (instance,) = parser.AddModels(str(path))
    else:
        text = Path(path).read_text()
        if friction is not None:
            if not friction > 0:
                raise ValueError(f"friction must be > 0 (got {friction})")
            text = re.sub(r"<drake:mu_(static|dynamic)>[^<]*</drake:mu_\1>",
                          lambda m: f"<drake:mu_{m.group(1)}>{friction!r}"
                                    f"</drake:mu_{m.group(1)}>", text)
        return add_model_text(plant, edit(text) if edit else text, model_name, body_name)
    plant.RenameModelInstance(instance, model_name)
    return plant.GetBodyByName(body_name, instance)


def add_model_text(plant, text: str, model_name: str, body_name: str):
    """Parses one model's SDFormat text into plant (before Finalize) as model_name
    (renamed if taken) and returns its body body_name."""
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    (instance,) = parser.AddModelsFromString(text, "sdf")
    plant.RenameModelInstance(instance, model_name)
    return plant.GetBodyByName(body_name, instance)


@dataclass(frozen=True)
class ModelVisual:
    """One visual of a model's body: its name, shape, pose in the body frame and colour."""
    name: str
    shape: object
    X_BG: RigidTransform
    rgba: Rgba


@functools.lru_cache(maxsize=32)
def model_visuals(text: str, body_name: str) -> tuple[ModelVisual, ...]:
    """The visuals of body_name in a model's SDFormat text, as Drake's Parser reads them
    (shape, pose, material's diffuse colour), in the file's order: a scene geometry source
    registers them on its own frame (add_visual)."""
    plant = MultibodyPlant(0.0)
    scene_graph = SceneGraph()
    plant.RegisterAsSourceForSceneGraph(scene_graph)
    body = add_model_text(plant, text, "model", body_name)
    inspector = scene_graph.model_inspector()
    frame = plant.GetBodyFrameIdOrThrow(body.index())
    out = []
    for g in inspector.GetGeometries(frame, Role.kIllustration):
        diffuse = inspector.GetIllustrationProperties(g).GetPropertyOrDefault(
            "phong", "diffuse", Rgba(1, 1, 1, 1))
        out.append(ModelVisual(inspector.GetName(g).split("::")[-1],
                               inspector.GetShape(g).Clone(), inspector.GetPoseInFrame(g),
                               diffuse))
    return tuple(out)
