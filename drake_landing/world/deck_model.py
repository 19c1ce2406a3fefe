"""The landing deck as a Drake multibody model: ``models/deck.sdf`` (a plate whose top face
is its frame's origin, with contact and friction properties) parsed into a
``MultibodyPlant``."""

from __future__ import annotations

from pydrake.multibody.parsing import Parser

from drake_landing.common import paths

DECK_MODEL_FILE = "deck.sdf"
DECK_FRICTION = 0.6  # the deck's Coulomb friction (deck.sdf; the UAV's feet have the same)


def add_deck(plant, model_name: str = "deck"):
    """Parses the deck into plant (before Finalize); returns its body. Weld it to the world
    (a static deck) or drive it (a moving one)."""
    parser = Parser(plant)
    parser.SetAutoRenaming(True)
    (instance,) = parser.AddModels(str(paths.models_dir() / DECK_MODEL_FILE))
    plant.RenameModelInstance(instance, model_name)
    return plant.GetBodyByName("deck", instance)
