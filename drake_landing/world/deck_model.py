"""The landing deck as a Drake multibody model: ``models/deck.sdf`` (a plate whose top face
is its frame's origin, with contact and friction properties) parsed into a
``MultibodyPlant``, sized to a scenario's deck."""

from __future__ import annotations

import re

from drake_landing.common.geometry_util import add_model

DECK_MODEL_FILE = "deck.sdf"
DECK_FRICTION = 0.6  # the deck's Coulomb friction (deck.sdf; the UAV's feet have the same)
DECK_THICKNESS_M = 0.05  # the plate's (deck.sdf)


def add_deck(plant, model_name: str = "deck", friction: float | None = None,
             extent_m: tuple[float, float, float] | None = None):
    """Parses the deck into plant (before Finalize); returns its body. Weld it to the world
    (a static deck) or drive it (a moving one). friction: its Coulomb coefficient instead
    of the model's. extent_m: (rear, front, half width) of the plate in its frame (m)
    instead of the model's 2 x 2 m centred on the origin."""
    edit = None
    if extent_m is not None:
        rear, front, half_width = extent_m
        if not (front > rear and half_width > 0):
            raise ValueError(f"deck extent must have front > rear and half width > 0 "
                             f"(got {extent_m})")

        def edit(text: str) -> str:
            text = re.sub(r"<size>[^<]*</size>",
                          f"<size>{front - rear!r} {2 * half_width!r} {DECK_THICKNESS_M!r}"
                          "</size>", text)
            return re.sub(r"<pose>[^<]*</pose>", f"<pose>{(front + rear) / 2!r} 0 "
                          f"{-DECK_THICKNESS_M / 2!r} 0 0 0</pose>", text)
    return add_model(plant, DECK_MODEL_FILE, model_name, "deck", friction, edit)
