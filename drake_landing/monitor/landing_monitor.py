"""Ground-truth touchdown detection: ends the simulation when the UAV touches down (the
geometry's equations in :mod:`drake_landing.monitor.touchdown_kernel`)."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import (
    EventStatus,
    LeafSystem,
    PublishEvent,
    WitnessFunctionDirection,
)

from drake_landing.common import compiled
from drake_landing.cues.registry import make_cue
from drake_landing.vehicle.dynamics import STATE_SIZE, UavState
from drake_landing.world.platform_path import (
    PITCH,
    PITCH_RATE,
    PLATFORM_STATE_SIZE,
    ROLL,
    ROLL_RATE,
    VX,
    VZ,
    YAW,
    YAW_RATE,
    X,
    Y,
    Z,
)
from drake_landing.world.sea_state import angular_velocity
from drake_landing.world.settings import deck_x_range_m

if TYPE_CHECKING:
    from drake_landing.scenario.schema import Scenario

# The witness fires this far below first contact, so a UAV resting on the ground at the start
# (exactly at contact) is "above" until it really sinks.
CONTACT_TOLERANCE_M = 0.005


touchdown_kernel = compiled.load("drake_landing.monitor.touchdown_kernel")


def platform_pose(platform_state) -> np.ndarray:
    """The touchdown kernel's ``pose``: the platform's [x, y, z, yaw, roll, pitch]."""
    tilts = len(platform_state) > PITCH
    return np.array([platform_state[X], platform_state[Y], platform_state[Z],
                     platform_state[YAW], platform_state[ROLL] if tilts else 0.0,
                     platform_state[PITCH] if tilts else 0.0])


def relative_to_pad(uav_xyz, platform_state) -> np.ndarray:
    """UAV centre relative to the pad centre in the platform frame P: [forward, side (left),
    up] (m); on a rolling and pitching deck, along the deck's axes (up: its normal)."""
    rel = np.zeros(3)
    touchdown_kernel.relative_to_pad(np.asarray(uav_xyz[:3], float),
                                     platform_pose(platform_state), np.zeros((3, 3)), rel)
    return rel


def deck_velocity_at(point_xyz, platform_state) -> np.ndarray:
    """The world velocity (m/s) of the deck's material point at point_xyz (world): the pad
    centre's plus the deck's angular velocity crossed with the offset."""
    w = angular_velocity(platform_state[ROLL], platform_state[PITCH], platform_state[YAW],
                         platform_state[ROLL_RATE], platform_state[PITCH_RATE],
                         platform_state[YAW_RATE])
    offset = np.asarray(point_xyz[:3], float) - np.asarray(platform_state[:3], float)
    return np.asarray(platform_state[VX:VZ + 1], float) + np.cross(w, offset)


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
    cue_stabilized: bool = True
    max_touchdown_vz_mps: float = math.inf
    max_deck_roll_deg: float = 90.0
    max_deck_pitch_deg: float = 90.0

    @classmethod
    def from_scenario(cls, s: Scenario) -> TouchdownGeometry:
        """The touchdown surfaces of a scenario's platform and cue."""
        p = s.platform
        deck_range, deck_half_width = deck_x_range_m(p), p.vehicle_width_m / 2
        if p.kind == "ship":
            # The whole hull's top is deck (the flight deck is its aft part), not the sea.
            deck_range = (p.pad_aft_m - p.ship_length_m / 2, p.pad_aft_m + p.ship_length_m / 2)
            deck_half_width = p.ship_beam_m / 2
        return cls(half_height_m=s.uav.body_size_m[2] / 2, pad_half_m=p.pad_size_m / 2,
                   deck_x_range_m=deck_range, deck_half_width_m=deck_half_width,
                   has_deck=p.show_vehicle and p.deck_height_m > 0,
                   deck_height_m=p.deck_height_m, cue_plane_m=s.cue.forward_offset_m,
                   cue_half_m=make_cue(s.cue).panel_size_m / 2, cue_centre_up_m=s.cue.height_m,
                   uav_half_length_m=s.uav.body_size_m[0] / 2,
                   threshold_m=s.landing.threshold_m, cue_stabilized=s.cue.stabilized,
                   max_touchdown_vz_mps=s.landing.max_touchdown_vz_mps,
                   max_deck_roll_deg=s.landing.max_deck_roll_deg,
                   max_deck_pitch_deg=s.landing.max_deck_pitch_deg)

    def over_deck(self, rel) -> bool:
        """Whether a point (platform frame, m) is over the vehicle's deck."""
        return self.has_deck and (self.deck_x_range_m[0] <= rel[0] <= self.deck_x_range_m[1]
                                  and abs(rel[1]) <= self.deck_half_width_m)

    def kernel_params(self, contact_tolerance_m: float = 0.0) -> np.ndarray:
        """The touchdown kernel's ``geometry`` of these surfaces."""
        return touchdown_kernel.pack_geometry(
            True, self.half_height_m, self.deck_x_range_m, self.deck_half_width_m,
            self.has_deck, self.cue_plane_m, self.cue_half_m, self.cue_centre_up_m,
            self.uav_half_length_m, self.cue_stabilized, contact_tolerance_m)

    @functools.cached_property
    def _exact(self) -> np.ndarray:
        return self.kernel_params()

    def clearances(self, uav_state, platform_state, geometry: np.ndarray | None = None
                   ) -> np.ndarray:
        """[the UAV's underside above the surface below it: the deck (along its normal when
        it rolls or pitches) or the ground (the sea's still surface) (m), its nose behind
        the cue plane where it is level with the panel (m; +1 elsewhere: no board to hit)],
        with geometry's contact tolerance (default none)."""
        out = np.zeros(2)
        touchdown_kernel.clearances(np.asarray(uav_state, float), platform_pose(platform_state),
                                    self._exact if geometry is None else geometry,
                                    np.zeros((4, 12)), out)
        return out

    def clearance_m(self, uav_state, platform_state) -> float:
        """Height of the UAV's underside above the surface below it."""
        return float(self.clearances(uav_state, platform_state)[0])

    def cue_clearance_m(self, uav_state, platform_state) -> float:
        """Distance of the UAV's nose behind the cue plane, where it is level with the
        panel; +1 m elsewhere (no board to hit)."""
        return float(self.clearances(uav_state, platform_state)[1])


@dataclass
class Touchdown:
    """Where and how the UAV touched down (the result's touchdown fields)."""
    kind: str  # "pad", "deck" (off the pad), "ground", "cue" (hit the board)
    forward_m: float  # UAV centre relative to the pad centre, platform frame
    side_m: float  # positive to the left
    error_m: float  # horizontal distance to the pad centre
    relative_vz_mps: float  # UAV minus the deck's point under it (< 0: closing)
    landed: bool  # on the pad, within the landing threshold in both axes
    deck_roll_deg: float = 0.0
    deck_pitch_deg: float = 0.0
    safe: bool = False  # landed, closing and deck attitude within the landing limits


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
    surface_vz = deck_velocity_at(uav_state[:3], platform_state)[2] if kind in (
        "pad", "deck", "cue") else 0.0
    relative_vz = float(UavState(uav_state).vz - surface_vz)
    roll = math.degrees(platform_state[ROLL]) if len(platform_state) > PITCH else 0.0
    pitch = math.degrees(platform_state[PITCH]) if len(platform_state) > PITCH else 0.0
    safe = (landed and -relative_vz <= geometry.max_touchdown_vz_mps
            and abs(roll) <= geometry.max_deck_roll_deg
            and abs(pitch) <= geometry.max_deck_pitch_deg)
    return Touchdown(kind=kind, forward_m=float(rel[0]), side_m=float(rel[1]),
                     error_m=float(math.hypot(rel[0], rel[1])), relative_vz_mps=relative_vz,
                     landed=landed, deck_roll_deg=roll, deck_pitch_deg=pitch, safe=bool(safe))


class LandingMonitor(LeafSystem):
    """Ends the simulation when the UAV's underside reaches the surface below it (the pad or
    deck, moving with the platform, or the ground), or its nose reaches the cue board, using
    witness functions so the instant is located accurately between steps. Judge the
    touchdown with :func:`evaluate` on the final context. With ``witnesses=False`` it only
    judges: the compiled flight (:mod:`drake_landing.flight`) finds the touchdown itself.

    .. pydrake_system::

        name: LandingMonitor
        input_ports:
        - uav_state
        - platform_state
    """

    def __init__(self, geometry: TouchdownGeometry, witnesses: bool = True):
        super().__init__()
        self._geometry = geometry
        self._witness_geometry = geometry.kernel_params(CONTACT_TOLERANCE_M)
        self._witnesses_on = witnesses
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
        return [self._touchdown, self._strike] if self._witnesses_on else []

    def _clearance(self, context):
        return self._geometry.clearances(self._uav.Eval(context), self._platform.Eval(context),
                                         self._witness_geometry)[0]

    def _cue_clearance(self, context):
        return self._geometry.clearances(self._uav.Eval(context), self._platform.Eval(context),
                                         self._witness_geometry)[1]

    def _terminate(self, context, event):
        return EventStatus.ReachedTermination(self, "touchdown")

    def evaluate(self, context) -> Touchdown:
        """The touchdown as of this (the final) context."""
        return evaluate(self._geometry, self._uav.Eval(context), self._platform.Eval(context))
