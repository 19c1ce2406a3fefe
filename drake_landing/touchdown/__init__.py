"""Touchdown: the landing's last seconds as contact physics. From first contact the UAV is a
Drake ``MultibodyPlant`` free body (``models/anafi.sdf``) on its four feet, under its
spinning-down rotors, drag and gravity, against the platform's pad, deck and hull
(``models/ground_vehicle.sdf`` or ``models/ship.sdf``: the models the scene draws), a free
body set to the platform's trajectory at every step, until it is at rest on the deck, has
slid off, tipped or bounced off.

- ``model`` (:func:`touchdown_model`): the plant and its diagram, built once a thread for
  a deck and a UAV and reused by every run in it.
- ``phase`` (:func:`simulate_touchdown`): one touchdown from the flight's state at first
  contact: its :class:`TouchdownRecord` (outcome, peak foot load, slide, time to rest, the
  histories).
- ``outcome`` and ``contact_kernel`` (compiled): the rest, tip, slide-off and bounce
  tests on the state relative to the deck.

May import: drake_landing.monitor, drake_landing.world, drake_landing.vehicle,
drake_landing.common.
"""

from drake_landing.touchdown.phase import TouchdownRecord, simulate_touchdown

__all__ = ["TouchdownRecord", "simulate_touchdown"]
