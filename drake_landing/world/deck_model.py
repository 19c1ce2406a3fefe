"""The landing deck as a Drake multibody model: ``models/deck.sdf`` (a plate whose top face
is its frame's origin, with contact and friction properties) parsed into a
``MultibodyPlant``."""

from __future__ import annotations

from pydrake.multibody.parsing import Parser

from drake_landing.common import paths
from drake_landing.common.geometry_util import parse_with_friction

DECK_MODEL_FILE = "deck.sdf"
DECK_FRICTION = 0.6  # the deck's Coulomb friction (deck.sdf; the UAV's feet have the same)


def add_deck(plant, model_name: str = "deck", friction: float | None = None):
    """Parses the deck into plant (before Finalize); returns its body. Weld it to the world
    (a static deck) or drive it (a moving one). friction: its Coulomb coefficient instead
    of the model's."""
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    (instance,) = parse_with_friction(parser, paths.models_dir() / DECK_MODEL_FILE, friction)
    plant.RenameModelInstance(instance, model_name)
    return plant.GetBodyByName("deck", instance)
