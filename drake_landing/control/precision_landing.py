"""Precision landing on a pad marker (``guidance.kind`` pad_marker or fused), as PX4's
PrecLand navigator mode and ArduPilot's AC_PrecLand fly it: pure decisions the flight mode
selector takes once per tick (:mod:`drake_landing.control.flight_modes`).

- Approach: the PIDs close the horizontal error to the pad centre at the altitude the UAV
  has (throttle 0: the autopilot holds it), climbing first to ``approach_height_m`` above
  the pad if lower (clear of the deck's edge and the board).
- Descend above the target: once within ``acceptance_radius_m`` of the pad centre (PX4's
  PLD_HACC_RAD; by default half the landing box's half side, the margin the paper's
  predictive trigger keeps) descend at ``descent_speed_mps``, on while within the landing
  box's half side; further off, hold the altitude while the PIDs close in (ArduPilot's
  PLND_XY_DIST_MAX).
- Final approach: centred and below ``final_approach_height_m`` (PX4's PLD_FAPPR_ALT), the
  landing is latched: the descent goes on at its speed to the touchdown (PX4's land speed;
  not the paper's drop), the PIDs still correcting while the marker is seen. Lost below
  it, land anyway.
- Search: the marker unseen for ``target_timeout_s`` (PLD_BTOUT): climb to
  ``search_height_m`` (PLD_SRCH_ALT) and wait ``search_timeout_s`` (PLD_SRCH_TOUT) over the
  platform's last known course, or fly above the pad the relative-state filter predicts
  (ArduPilot's PLND_RET_BEHAVE 1); after ``max_searches`` (PLD_MAX_SRCH), land where it
  is (PX4's fall-back to a normal landing).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from drake_landing.common.numeric import clip
from drake_landing.cues import model

if TYPE_CHECKING:
    from drake_landing.scenario.schema import Scenario

# What a tick of precision landing decides.
HOLD, CLIMB, DESCEND, LAND = "hold", "climb", "descend", "land"
BOARD_CLEARANCE_M = 0.1  # the UAV's underside this far above the board's top: clear of it
SEARCH, LAND_BLIND = "search", "land_blind"


@dataclass(frozen=True)
class PrecisionLanding:
    """The precision landing's parameters (guidance section) and what it derives."""
    acceptance_radius_m: float
    hold_radius_m: float  # off centre by more, a descent begun holds its altitude
    descent_throttle_pct: float  # the descent's command: -speed / the autopilot's at 100 %
    final_approach_height_m: float
    approach_height_m: float
    target_timeout_s: float
    search_height_m: float
    search_timeout_s: float
    max_searches: int
    climb_gain_pct_per_m: float  # the search's climb, on the UAV's own altitude
    # The UAV centre's height above the pad from the estimate's vert: height_offset + vert.
    height_offset_m: float
    # Above this height over the pad the UAV clears the board (its top, the UAV's half
    # height and a margin): no collision mode.
    board_clear_height_m: float = 0.0

    @classmethod
    def from_scenario(cls, s: Scenario) -> PrecisionLanding | None:
        """The parameters for a scenario whose guidance flies it, else None."""
        g = s.guidance
        if not g.uses_pad_marker:
            return None
        return cls(
            acceptance_radius_m=g.acceptance_radius_m or 0.5 * s.landing.threshold_m,
            hold_radius_m=max(g.acceptance_radius_m, s.landing.threshold_m),
            descent_throttle_pct=clip(-100.0 * g.descent_speed_mps
                                      / s.autopilot.max_vertical_speed_mps, -100, 0),
            final_approach_height_m=g.final_approach_height_m,
            approach_height_m=g.approach_height_m,
            target_timeout_s=g.target_timeout_s, search_height_m=g.search_height_m,
            search_timeout_s=g.search_timeout_s, max_searches=g.max_searches,
            climb_gain_pct_per_m=s.controller.takeoff_gain_pct_per_m,
            height_offset_m=s.cue.height_m - s.camera.offset_up_m,
            board_clear_height_m=s.cue.height_m + model.panel_size_m(s.cue) / 2
            + s.uav.body_size_m[2] / 2 + BOARD_CLEARANCE_M)

    def height_m(self, vert_m: float) -> float:
        """The UAV centre's height above the pad from the estimate's vert (the cue origin
        below the camera)."""
        return self.height_offset_m + vert_m

    def clear_of_board(self, vert_m: float) -> bool:
        """Whether the UAV flies above the board (no collision with it to guard)."""
        return self.height_m(vert_m) > self.board_clear_height_m


def tracking_decision(p: PrecisionLanding, horizontal_error_m: float, height_m: float,
                      filter_active: bool, descending: bool = False) -> str:
    """With the marker in view: DESCEND once within the acceptance radius, and on while
    within the hold radius; HOLD the altitude further off (or with the filter not yet
    active), and at the final approach height until within the acceptance radius; then
    LAND. Before the descent has begun, off centre below the approach height: CLIMB to it
    (tracking_throttle_pct)."""
    if not filter_active:
        return HOLD
    accepted = horizontal_error_m <= p.acceptance_radius_m
    if accepted and height_m <= p.final_approach_height_m:
        return LAND
    if accepted or (descending and horizontal_error_m <= p.hold_radius_m):
        return DESCEND if height_m > p.final_approach_height_m else HOLD
    return HOLD if descending or height_m >= p.approach_height_m else CLIMB


def tracking_throttle_pct(p: PrecisionLanding, decision: str, height_m: float) -> float:
    """The throttle of a HOLD, CLIMB or DESCEND tick (a climb on the vision's height)."""
    if decision == DESCEND:
        return p.descent_throttle_pct
    if decision == CLIMB:
        return clip(p.climb_gain_pct_per_m * (p.approach_height_m - height_m), 0, 100)
    return 0.0


def search_decision(p: PrecisionLanding, t: float, last_height_m: float,
                    search_start_t: float, searches: int) -> tuple[str, float, int]:
    """The marker lost: (SEARCH or LAND_BLIND, the current search's start, searches begun).
    Lost below the final approach height, or out of searches: land where it is."""
    if last_height_m <= p.final_approach_height_m:
        return LAND_BLIND, search_start_t, searches
    if math.isnan(search_start_t):
        if searches >= p.max_searches:
            return LAND_BLIND, search_start_t, searches
        return SEARCH, t, searches + 1
    if t - search_start_t > p.search_timeout_s + 1e-9:
        if searches >= p.max_searches:
            return LAND_BLIND, search_start_t, searches
        return SEARCH, t, searches + 1
    return SEARCH, search_start_t, searches


def search_throttle_pct(p: PrecisionLanding, altitude_m: float) -> float:
    """The climb to (or hold at) the search altitude, on the UAV's own altitude."""
    return clip(p.climb_gain_pct_per_m * (p.search_height_m - altitude_m), -100, 100)
