"""Ground-truth touchdown detection: ends the simulation when the UAV touches down."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import (
    EventStatus,
    LeafSystem,
    PublishEvent,
    WitnessFunctionDirection,
)

from .config import Scenario, deck_x_range_m
from .platform_path import PLATFORM_STATE_SIZE
from .uav_dynamics import STATE_SIZE

# The witness fires this far below first contact, so a UAV resting on the ground at the start
# (exactly at contact) is "above" until it really sinks.
CONTACT_TOLERANCE_M = 0.005


def relative_to_pad(uav_xyz, platform_state) -> np.ndarray:
    """UAV centre relative to the pad centre in the platform frame P: [forward, side (left),
    up] (m)."""
    # R_WP is a rotation about z by the platform heading; R_PW d in plain floats (the
    # witness functions evaluate this at every integrator step).
    c, s = math.cos(platform_state[3]), math.sin(platform_state[3])
    dx = uav_xyz[0] - platform_state[0]
    dy = uav_xyz[1] - platform_state[1]
    return np.array([c * dx + s * dy, -s * dx + c * dy, uav_xyz[2] - platform_state[2]])


@dataclass(frozen=True)
class TouchdownGeometry:
    """Where the UAV can touch down: pad, deck, cue and ground, in the platform frame."""
    half_height_m: float  # UAV centre to its underside
    pad_half_m: float
    deck_x_range_m: tuple[float, float]  # in P
    deck_half_width_m: float
    has_deck: bool
    deck_height_m: float
    cue_plane_m: float  # cue plane's x in P
    cue_half_m: float  # half the panel
    cue_centre_up_m: float
    uav_half_length_m: float
    threshold_m: float

    @classmethod
    def from_scenario(cls, s: Scenario) -> TouchdownGeometry:
        """The touchdown surfaces of a scenario's platform and cue."""
        p = s.platform
        return cls(half_height_m=s.uav.body_size_m[2] / 2, pad_half_m=p.pad_size_m / 2,
                   deck_x_range_m=deck_x_range_m(p),
                   deck_half_width_m=p.vehicle_width_m / 2,
                   has_deck=p.show_vehicle and p.deck_height_m > 0,
                   deck_height_m=p.deck_height_m, cue_plane_m=s.cue.forward_offset_m,
                   cue_half_m=3 * s.cue.square_m, cue_centre_up_m=s.cue.height_m,
                   uav_half_length_m=s.uav.body_size_m[0] / 2,
                   threshold_m=s.landing.threshold_m)

    def over_deck(self, rel) -> bool:
        """Whether a point (platform frame, m) is over the vehicle's deck."""
        return self.has_deck and (self.deck_x_range_m[0] <= rel[0] <= self.deck_x_range_m[1]
                                  and abs(rel[1]) <= self.deck_half_width_m)

    def clearance_m(self, uav_state, platform_state) -> float:
        """Height of the UAV's underside above the surface below it (deck or ground)."""
        rel = relative_to_pad(uav_state[:3], platform_state)
        underside = uav_state[2] - self.half_height_m
        surface = platform_state[2] if self.over_deck(rel) else 0.0
        return underside - surface

    def cue_clearance_m(self, uav_state, platform_state) -> float:
        """Distance of the UAV's nose behind the cue plane, where it is level with the
        panel; +1 m elsewhere (no board to hit)."""
        rel = relative_to_pad(uav_state[:3], platform_state)
        if abs(rel[1]) > self.cue_half_m or abs(rel[2] - self.cue_centre_up_m) > self.cue_half_m:
            return 1.0
        return self.cue_plane_m - (rel[0] + self.uav_half_length_m)


@dataclass
class Touchdown:
    """Where and how the UAV touched down (the result's touchdown fields)."""
    kind: str  # "pad", "deck" (off the pad), "ground", "cue" (hit the board)
    forward_m: float  # UAV centre relative to the pad centre, platform frame
    side_m: float  # positive to the left
    error_m: float  # horizontal distance to the pad centre
    relative_vz_mps: float
    landed: bool  # on the pad, within the landing threshold in both axes


def evaluate(geometry: TouchdownGeometry, uav_state, platform_state) -> Touchdown:
    """The touchdown record for the UAV and platform states at first contact."""
    rel = relative_to_pad(uav_state[:3], platform_state)
    if geometry.cue_clearance_m(uav_state, platform_state) <= 0:
        kind = "cue"
    elif geometry.over_deck(rel):
        kind = "pad" if max(abs(rel[0]), abs(rel[1])) <= geometry.pad_half_m else "deck"
    else:
        kind = "ground"
    landed = (kind == "pad" and abs(rel[0]) <= geometry.threshold_m
              and abs(rel[1]) <= geometry.threshold_m)
    return Touchdown(kind=kind, forward_m=float(rel[0]), side_m=float(rel[1]),
                     error_m=float(math.hypot(rel[0], rel[1])),
                     relative_vz_mps=float(uav_state[8] - platform_state[6]), landed=landed)


class LandingMonitor(LeafSystem):
    """Ends the simulation when the UAV's underside reaches the surface below it (the pad or
    deck, moving with the platform, or the ground), or its nose reaches the cue board, using
    witness functions so the instant is located accurately between steps. Judge the
    touchdown with :func:`evaluate` on the final context.

    .. pydrake_system::

        name: LandingMonitor
        input_ports:
        - uav_state
        - platform_state
    """

    def __init__(self, geometry: TouchdownGeometry):
        super().__init__()
        self._geometry = geometry
        self._uav = self.DeclareVectorInputPort("uav_state", STATE_SIZE)
        self._platform = self.DeclareVectorInputPort("platform_state", PLATFORM_STATE_SIZE)
        self._touchdown = self.MakeWitnessFunction(
            "touchdown", WitnessFunctionDirection.kPositiveThenNonPositive,
            self._clearance, PublishEvent(self._terminate))
        self._strike = self.MakeWitnessFunction(
            "cue strike", WitnessFunctionDirection.kPositiveThenNonPositive,
            self._cue_clearance, PublishEvent(self._terminate))

    @property
    def geometry(self) -> TouchdownGeometry:
        """The touchdown surfaces this monitor checks."""
        return self._geometry

    def uav_state_input_port(self):
        return self._uav

    def platform_state_input_port(self):
        return self._platform

    def DoGetWitnessFunctions(self, context):
        """The witness functions that locate the first contact in time."""
        return [self._touchdown, self._strike]

    def _clearance(self, context):
        return self._geometry.clearance_m(self._uav.Eval(context), self._platform.Eval(context)) \
            + CONTACT_TOLERANCE_M

    def _cue_clearance(self, context):
        return self._geometry.cue_clearance_m(self._uav.Eval(context),
                                              self._platform.Eval(context))

    def _terminate(self, context, event):
        return EventStatus.ReachedTermination(self, "touchdown")

    def evaluate(self, context) -> Touchdown:
        """The touchdown as of this (the final) context."""
        return evaluate(self._geometry, self._uav.Eval(context), self._platform.Eval(context))
