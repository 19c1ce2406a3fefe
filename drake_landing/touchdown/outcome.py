"""The touchdown's outcome tests on the UAV's state relative to the deck: at rest, tipped,
off the deck's edge, bounced clear of it (their equations: :mod:`.contact_kernel`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_landing.common import compiled

contact_kernel = compiled.load("drake_landing.touchdown.contact_kernel")

OUTCOMES = ("settled", "sliding", "slid_off", "tipped", "bounced_off", "airborne",
            "missed_deck", "struck_cue")
REST_SPEED_MPS = 0.02  # at rest: the centre of mass moving at most this on the deck,
REST_RATE_RAD_S = 0.05  # turning at most this relative to it,
REST_THRUST_FRACTION = 0.05  # the rotors' thrust at most this fraction of the weight,
REST_HOLD_S = 0.1  # for this long
BOUNCE_CLEARANCE_M = 0.05  # bounced off: the feet this far above the deck
CONTACT_CLEARANCE_M = 0.002  # on the deck at the end: the lowest foot within this
_FAILURES = {contact_kernel.TIPPED: "tipped", contact_kernel.SLID_OFF: "slid_off",
             contact_kernel.BOUNCED_OFF: "bounced_off"}


@dataclass(frozen=True)
class DeckExtent:
    """The deck's plate in its frame D (origin on the pad centre's surface, x forward)."""
    rear_m: float
    front_m: float
    half_width_m: float


def tip_angle_rad(foot_x_m: float, foot_y_m: float, com_height_m: float) -> float:
    """The smallest tilt on the deck past which the UAV falls over its feet: the centre of
    mass, com_height_m above the feet's contact points, over the line of two of them."""
    return math.atan2(min(foot_x_m, foot_y_m), com_height_m)


def limits(extent: DeckExtent, tip_rad: float) -> np.ndarray:
    """The contact kernel's ``limits`` for this deck and tip angle."""
    return contact_kernel.pack_limits(extent.rear_m, extent.front_m, extent.half_width_m,
                                      tip_rad, BOUNCE_CLEARANCE_M, REST_SPEED_MPS,
                                      REST_RATE_RAD_S, REST_THRUST_FRACTION)


@dataclass(frozen=True)
class Relative:
    """The UAV relative to the deck (frame D) at one instant."""
    p_DB: np.ndarray  # centre of mass in D (m)
    v_DB: np.ndarray  # its velocity relative to the deck's material point there, in D
    w_rel: np.ndarray  # angular velocity relative to the deck's (rad/s, world)
    tilt_rad: float  # between the UAV's z axis and the deck's normal
    clearance_m: float  # the lowest foot's height above the deck's plane
    n_D: np.ndarray  # the deck's normal (world)

    @classmethod
    def from_array(cls, rel: np.ndarray) -> Relative:
        """From the contact kernel's ``rel``."""
        return cls(p_DB=rel[0:3].copy(), v_DB=rel[3:6].copy(), w_rel=rel[6:9].copy(),
                   tilt_rad=float(rel[9]), clearance_m=float(rel[10]), n_D=rel[11:14].copy())

    def array(self) -> np.ndarray:
        """As the contact kernel's ``rel``."""
        return np.r_[self.p_DB, self.v_DB, self.w_rel, self.tilt_rad, self.clearance_m,
                     self.n_D, 0.0]


def relative_state(platform_state, x, R_WB, feet_B, foot_radius_m: float) -> Relative:
    """The UAV (state x (12), rotation R_WB) relative to the deck of a platform state; its
    feet's centres feet_B (n, 3) in its body frame."""
    rel = np.zeros(contact_kernel.REL_SIZE)
    contact_kernel.relative(np.ascontiguousarray(platform_state, float),
                            np.ascontiguousarray(x, float), np.ascontiguousarray(R_WB, float),
                            np.ascontiguousarray(feet_B, float), foot_radius_m,
                            np.zeros((3, 3)), rel)
    return Relative.from_array(rel)


def at_rest(rel: Relative, thrust_n: float, weight_n: float,
            extent: DeckExtent = DeckExtent(-math.inf, math.inf, math.inf)) -> bool:
    """Still on the deck (to REST_SPEED_MPS and REST_RATE_RAD_S), the motors spun down."""
    return contact_kernel.verdict(rel.array(), limits(extent, math.pi), thrust_n,
                                  weight_n) == contact_kernel.AT_REST


def failure(rel: Relative, extent: DeckExtent, tip_rad: float) -> str | None:
    """The outcome that ends the touchdown early: ``tipped`` (past its tip angle),
    ``slid_off`` (the centre of mass past the deck's edge), ``bounced_off`` (its feet
    BOUNCE_CLEARANCE_M clear of the deck); None while none holds."""
    return _FAILURES.get(contact_kernel.verdict(rel.array(), limits(extent, tip_rad), 0.0,
                                                1.0))


def failure_of(verdict: int) -> str | None:
    """The outcome name of a contact kernel verdict's failure (None: none)."""
    return _FAILURES.get(verdict)
