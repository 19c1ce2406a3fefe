"""The environment's reward: a pure function of one step's outcome (no simulator)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from drake_landing.gym.settings import RewardConfig

TOUCHDOWN_KINDS = ("pad", "deck", "ground", "cue")  # LandingMonitor's surfaces


@dataclass(frozen=True)
class StepOutcome:
    """What one 0.1 s step did, from the simulator's ground truth and the estimate."""

    distance_before_m: float  # horizontal distance, UAV to pad centre, at the step's start
    distance_after_m: float  # ... at its end
    duration_s: float  # the step's length (the last one may be shorter)
    cue_valid: bool  # the estimate at the step's end is valid
    touchdown: str | None = None  # the surface touched at the step's end (TOUCHDOWN_KINDS)
    landed: bool = False  # touchdown inside the landing box


def step_reward(config: RewardConfig, outcome: StepOutcome) -> float:
    """progress_per_m x (distance before - after) + time_per_s x duration
    + cue_lost_per_s x duration (estimate invalid) + the touchdown's term: landed (inside
    the box), pad (outside it), deck, ground or cue_strike."""
    reward = config.progress_per_m * (outcome.distance_before_m - outcome.distance_after_m)
    reward += config.time_per_s * outcome.duration_s
    if not outcome.cue_valid:
        reward += config.cue_lost_per_s * outcome.duration_s
    if outcome.touchdown is not None:
        if outcome.touchdown not in TOUCHDOWN_KINDS:
            raise ValueError(f"unknown touchdown surface {outcome.touchdown!r} (known: "
                             f"{', '.join(TOUCHDOWN_KINDS)})")
        if outcome.landed:
            reward += config.landed
        else:
            reward += {"pad": config.pad, "deck": config.deck, "ground": config.ground,
                       "cue": config.cue_strike}[outcome.touchdown]
    if not math.isfinite(reward):
        raise ValueError(f"the reward is not finite ({reward}): {outcome}")
    return float(reward)
