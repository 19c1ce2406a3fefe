"""The touchdown's multibody diagram: the UAV's model and the platform's in one discrete
``MultibodyPlant`` (point contact with the compliance and the Kelvin-Voigt dissipation of
the UAV's feet on the pad, deck and hull, Drake's SAP solver; the models the scene draws).
The deck (the platform's body) is a free body outside gravity
whose pose and velocity the touchdown phase sets at every step from the platform's
trajectory (prescribed motion: its mass, 100 times the UAV's, keeps the UAV's loads from
moving it by more than 2 mm/s within a step). Built once a thread for each platform
model, UAV geometry and time step: a model's simulator and context fly one touchdown at a
time, so threads (a Dask worker's) each have their own."""

from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from drake_landing.touchdown.outcome import DeckExtent
from drake_landing.vehicle.multibody import add_uav
from drake_landing.vehicle.settings import UavParams
from drake_landing.world.platform_model import add_platform

DECK_MASS_KG = 30.0  # the UAV's contact impulses of one step move it by < 2 mm/s


@dataclass(frozen=True)
class ModelKey:
    """What a touchdown model is built for (the rest is set in its context per run)."""
    extent: DeckExtent
    time_step_s: float
    # the platform's model sized to the scenario (world.platform_model.platform_model_text:
    # the scene's geometry too); its pad, deck and hull are what the feet touch
    platform_sdf: str
    # the UAV's rotor hubs and body (rotor_x_m, rotor_y_m, length, width, height): its feet
    uav_geometry_m: tuple[float, ...] = (0.07, 0.095, 0.105, 0.084, 0.065)
    # Drake's discrete contact approximation: "sap" (the feet's Kelvin-Voigt dissipation;
    # chosen by the convergence check of docs/touchdown.md), "lagged" or "similar" (their
    # Hunt-Crossley one).
    approximation: str = "sap"


@dataclass
class TouchdownModel:
    """The built diagram, a simulator on it, and handles to its parts."""
    key: ModelKey
    simulator: Simulator
    plant: object
    scene_graph: object
    uav: object  # the UAV's body
    deck: object  # the deck's body
    feet: dict  # foot collision GeometryId -> foot index
    foot_points_B: np.ndarray  # (4, 3) the feet's centres in the body frame
    foot_radius_m: float
    default_context: object  # the root context as built, to reset from


_MODELS = threading.local()
MODELS_KEPT = 4  # a thread's most recently used models


def touchdown_model(key: ModelKey) -> TouchdownModel:
    """The touchdown diagram for key, built on first use in the calling thread."""
    cache = getattr(_MODELS, "cache", None)
    if cache is None:
        cache = _MODELS.cache = OrderedDict()
    if key in cache:
        cache.move_to_end(key)
        return cache[key]
    model = cache[key] = _build(key)
    while len(cache) > MODELS_KEPT:
        cache.popitem(last=False)
    return model


def _build(key: ModelKey) -> TouchdownModel:
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=key.time_step_s, contact_model="point",
        discrete_contact_approximation=key.approximation), builder)
    rotor_x, rotor_y, *body = key.uav_geometry_m
    uav = add_uav(plant, params=UavParams(rotor_x_m=rotor_x, rotor_y_m=rotor_y,
                                          body_size_m=list(body)))
    deck = add_platform(plant, key.platform_sdf, "deck")
    plant.set_gravity_enabled(deck.model_instance(), False)
    plant.Finalize()
    builder.ExportInput(plant.get_applied_generalized_force_input_port(),
                        "applied_generalized_force")
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    # Heavy and stiff, with the plate's inertia shape.
    unit = deck.CalcSpatialInertiaInBodyFrame(context).get_unit_inertia()
    deck.SetSpatialInertiaInBodyFrame(context, SpatialInertia(DECK_MASS_KG, np.zeros(3), unit))
    inspector = scene_graph.model_inspector()
    feet = sorted(plant.GetCollisionGeometriesForBody(uav), key=inspector.GetName)
    return TouchdownModel(
        key=key, simulator=simulator, plant=plant, scene_graph=scene_graph, uav=uav, deck=deck,
        feet={g: i for i, g in enumerate(feet)},
        foot_points_B=np.array([inspector.GetPoseInFrame(g).translation() for g in feet]),
        foot_radius_m=inspector.GetShape(feet[0]).radius(),
        default_context=simulator.get_context().Clone())
