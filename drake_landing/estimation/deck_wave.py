"""The deck's oscillation as the relative-state filter models it (pure numpy): the wave
filter of dynamic positioning (Fossen, *Handbook of Marine Craft Hydrodynamics and Motion
Control*, 2011, ch. 10): each axis of the cue's displacement about its mean course a
second-order resonator driven by white noise at the deck's encounter period, so that the
filter splits each frame into the mean course (which the controllers fly) and the surge,
sway and heave (which they do not follow, and which time the landing in a lull).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from drake_landing.world.sea_state import (
    DeckMotion,
    ShipParams,
    encounter_frequency,
    point_spread_m,
    significant_wave,
)


@lru_cache(maxsize=32)
def resonator(period_s: float, damping: float, sigma: float, step_s: float
              ) -> tuple[np.ndarray, np.ndarray]:
    """(A, Q) of the discrete resonator [displacement (m), rate (m/s)] over step_s:
    x'' + 2 zeta w x' + w^2 x = noise, w = 2 pi / period_s, its stationary displacement
    spread sigma (m). A is the exact transition; Q = P - A P A^T with P the stationary
    covariance diag(sigma^2, (w sigma)^2), exact for the stationary process."""
    w = 2.0 * math.pi / period_s
    wd = w * math.sqrt(1.0 - damping * damping)
    e = math.exp(-damping * w * step_s)
    c, s = math.cos(wd * step_s), math.sin(wd * step_s)
    k = damping * w / wd
    A = e * np.array([[c + k * s, s / wd], [-w * w / wd * s, c - k * s]])
    P = np.diag([sigma * sigma, (w * sigma) ** 2])
    Q = P - A @ P @ A.T
    A.setflags(write=False)
    Q.setflags(write=False)
    return A, Q


def encounter_period_s(sea_state: int, froude_scale: float, speed_mps: float,
                       wave_from_deg: float) -> float:
    """The period at which a ship under way meets the sea state's modal wave
    (:func:`drake_landing.world.sea_state.encounter_frequency`): what an operator knows
    from the sea state, the ship's speed and its heading to the waves."""
    _, tp = significant_wave(sea_state, froude_scale)
    w = 2.0 * math.pi / tp
    we = float(encounter_frequency(w, speed_mps, wave_from_deg))
    if abs(we) < 0.1 * w:
        # Following seas at the waves' own speed: the deck barely oscillates; the modal
        # period keeps the resonator finite.
        we = w
    return 2.0 * math.pi / abs(we)


def deck_period_s(kalman, platform) -> float:
    """The wave filter's period: ``kalman.deck_period_s``, or by default (0) the
    encounter period of a ship's sea state at its speed and heading."""
    if kalman.deck_period_s > 0:
        return kalman.deck_period_s
    if platform.kind != "ship":
        raise ValueError("kalman.deck_period_s must be set (> 0) for a deck model "
                         f"(controller.deck_filter_s) on a platform of kind {platform.kind!r}")
    return encounter_period_s(platform.sea_state, platform.froude_scale, platform.speed_mps,
                              platform.wave_from_deg)


def cue_spread_m(platform, cue) -> tuple[float, float]:
    """(horizontal, heave) standard deviations (m) of the cue's oscillation on a ship: the
    ship's motion model in the sea state at its speed and heading (its response to the
    sea, which its operator knows as the encounter period above) carried to the cue's
    mount; horizontal is the rms of surge and sway. The record of seed 0: any other's is
    within 3 %."""
    surge, sway, heave = point_spread_m(DeckMotion(ShipParams.from_platform(platform), 0),
                                        cue.forward_offset_m, cue.height_m)
    return math.sqrt(0.5 * (surge * surge + sway * sway)), heave


def wave_covariance(period_s: float, sigma) -> np.ndarray:
    """The stationary covariance of three resonators (displacements, then rates) with
    spreads sigma (m; 0 or period_s 0: not modelled)."""
    sigma = np.asarray(sigma, float)
    w = 2.0 * math.pi / period_s if period_s > 0 else 0.0
    return np.diag(np.r_[sigma, w * sigma] ** 2)
