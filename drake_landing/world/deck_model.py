"""The landing deck as a Drake multibody model: ``models/deck.sdf`` (a plate whose top face
is its frame's origin, with contact and friction properties) parsed into a
``MultibodyPlant``."""

from __future__ import annotations

from drake_landing.common.geometry_util import add_model

DECK_MODEL_FILE = "deck.sdf"
DECK_FRICTION = 0.6  # the deck's Coulomb friction (deck.sdf; the UAV's feet have the same)


def add_deck(plant, model_name: str = "deck", friction: float | None = None):
    """Parses the deck into plant (before Finalize); returns its body. Weld it to the world
    (a static deck) or drive it (a moving one). friction: its Coulomb coefficient instead
    of the model's."""
    return add_model(plant, DECK_MODEL_FILE, model_name, "deck", friction)
