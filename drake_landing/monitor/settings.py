"""The landing's settings: the landing box and the safe-touchdown limits (the scenario's
``landing``)."""

# No "from __future__ import annotations": Drake's YAML loader reads the field types.
from dataclasses import dataclass

from drake_landing.common.settings import require, require_positive


@dataclass
class LandingConfig:
    """threshold_m is the half-width of the square landing box: 0.15 means |forward| and
    |side| error both <= 0.15 m (the paper's "15 x 15 cm"). A safe touchdown: landed,
    closing on the deck at most max_touchdown_vz_mps, the deck within max_deck_roll_deg and
    max_deck_pitch_deg. Their defaults: the 12 ft/s (3.66 m/s) limit sink rate of naval
    helicopter landing gear Froude-scaled by sqrt(1/4), and the 5 deg roll / 3 deg pitch
    design limits for helicopter operations from ships."""

    threshold_m: float = 0.15  # half-width of the landing box: |fwd|, |side| <= this
    max_touchdown_vz_mps: float = 1.8  # safe: closing on the deck at most this
    max_deck_roll_deg: float = 5.0  # safe: the deck's roll within this at touchdown
    max_deck_pitch_deg: float = 3.0  # safe: the deck's pitch within this at touchdown

    def validate(self, name: str = "landing") -> None:
        require_positive(self.max_touchdown_vz_mps, f"{name}.max_touchdown_vz_mps")
        for key in ("max_deck_roll_deg", "max_deck_pitch_deg"):
            require(0 < getattr(self, key) < 90, f"{name}.{key}",
                    f"must be in (0, 90) deg (got {getattr(self, key)})")
