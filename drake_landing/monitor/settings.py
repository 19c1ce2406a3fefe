"""The landing's settings: the landing box, the judge of the touchdown and its limits, and
the touchdown phase's model (the scenario's ``landing``)."""

# No "from __future__ import annotations": Drake's YAML loader reads the field types.
from dataclasses import dataclass

from drake_landing.common.settings import require, require_nonnegative, require_positive

JUDGES = ("physics", "geometric")


@dataclass
class LandingConfig:
    """threshold_m is the half-width of the square landing box: 0.15 means |forward| and
    |side| error both <= 0.15 m (the paper's "15 x 15 cm").

    judge ``physics`` (the default) flies the touchdown on: the UAV's feet against the
    moving deck in Drake's contact solver, its motors spinning down over spin_down_s (time
    constant), until it is at rest on the deck, has slid off, tipped or bounced off, or
    max_touchdown_s has passed (:mod:`drake_landing.touchdown`). A safe touchdown is then:
    landed (first contact inside the box), closing at most max_touchdown_vz_mps (the
    landing gear's rated sink speed) and the outcome ``settled``. deck_lock: a harpoon or
    magnet that pulls the UAV onto the deck with deck_lock_force_n once its four feet are
    down and it has stopped moving on the deck.

    judge ``geometric`` ends the run at first contact and calls it safe when landed, closing
    at most max_touchdown_vz_mps and the deck within max_deck_roll_deg and
    max_deck_pitch_deg (helicopter practice's design limits for operations from ships, 5
    and 3 deg) at that instant. The sink-speed default: the 12 ft/s (3.66 m/s) limit of
    naval helicopter landing gear Froude-scaled by sqrt(1/4)."""

    threshold_m: float = 0.15  # half-width of the landing box: |fwd|, |side| <= this
    max_touchdown_vz_mps: float = 1.8  # safe: closing on the deck at most this
    max_deck_roll_deg: float = 5.0  # geometric judge: the deck's roll within this
    max_deck_pitch_deg: float = 3.0  # geometric judge: the deck's pitch within this
    judge: str = "physics"  # physics | geometric
    deck_lock: bool = False  # a harpoon or magnet holds the UAV once it is down
    deck_lock_force_n: float = 10.0  # its pull along the deck's normal
    spin_down_s: float = 0.1  # the motors' thrust decays with this time constant
    max_touchdown_s: float = 3.0  # the touchdown phase ends by this long after contact
    contact_time_step_s: float = 0.005  # the contact solver's step (docs/touchdown.md)

    def validate(self, name: str = "landing") -> None:
        require_positive(self.max_touchdown_vz_mps, f"{name}.max_touchdown_vz_mps")
        for key in ("max_deck_roll_deg", "max_deck_pitch_deg"):
            require(0 < getattr(self, key) < 90, f"{name}.{key}",
                    f"must be in (0, 90) deg (got {getattr(self, key)})")
        require(self.judge in JUDGES, f"{name}.judge",
                f"must be one of {', '.join(JUDGES)} (got {self.judge!r})")
        require_nonnegative(self.deck_lock_force_n, f"{name}.deck_lock_force_n", "N")
        require_positive(self.spin_down_s, f"{name}.spin_down_s")
        require_positive(self.max_touchdown_s, f"{name}.max_touchdown_s")
        require(0 < self.contact_time_step_s <= 0.01, f"{name}.contact_time_step_s",
                f"must be in (0, 0.01] s (got {self.contact_time_step_s})")
