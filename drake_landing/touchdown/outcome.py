"""Pure tests on the UAV's state relative to the deck: at rest, tipped, off the deck's
edge, bounced clear of it (the touchdown phase's outcome)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

OUTCOMES = ("settled", "sliding", "slid_off", "tipped", "bounced_off", "airborne",
            "missed_deck", "struck_cue")
REST_SPEED_MPS = 0.02  # at rest: the centre of mass moving at most this on the deck,
REST_RATE_RAD_S = 0.05  # turning at most this relative to it,
REST_THRUST_FRACTION = 0.05  # the rotors' thrust at most this fraction of the weight,
REST_HOLD_S = 0.1  # for this long
BOUNCE_CLEARANCE_M = 0.05  # bounced off: the feet this far above the deck
CONTACT_CLEARANCE_M = 0.002  # on the deck at the end: the lowest foot within this


@dataclass(frozen=True)
class DeckExtent:
    """The deck's plate in its frame D (origin on the pad centre's surface, x forward)."""
    rear_m: float
    front_m: float
    half_width_m: float

    def contains(self, p_DB) -> bool:
        """Whether a point's projection on the deck lies on the plate."""
        return (self.rear_m <= p_DB[0] <= self.front_m and abs(p_DB[1]) <= self.half_width_m)


def tip_angle_rad(foot_x_m: float, foot_y_m: float, com_height_m: float) -> float:
    """The smallest tilt on the deck past which the UAV falls over its feet: the centre of
    mass, com_height_m above the feet's contact points, over the line of two of them."""
    return math.atan2(min(foot_x_m, foot_y_m), com_height_m)


@dataclass(frozen=True)
class Relative:
    """The UAV relative to the deck (frame D) at one instant."""
    p_DB: np.ndarray  # centre of mass in D (m)
    v_DB: np.ndarray  # its velocity relative to the deck's material point there, in D
    w_rel: np.ndarray  # angular velocity relative to the deck's (rad/s, world)
    tilt_rad: float  # between the UAV's z axis and the deck's normal
    clearance_m: float  # the lowest foot's height above the deck's plane
    n_D: np.ndarray  # the deck's normal (world)


def _cross(a, b) -> np.ndarray:
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def relative_state(R_WD, p_WD, v_WD, w_WD, R_WB, p_WB, v_WB, w_WB, foot_points_B,
                   foot_radius_m: float) -> Relative:
    """The UAV (pose R_WB, p_WB, velocities v_WB, w_WB in the world) relative to the deck
    (R_WD, p_WD, v_WD, w_WD), its feet's centres foot_points_B (4, 3) in its body frame."""
    offset = p_WB - p_WD
    v_point = v_WD + _cross(w_WD, offset)
    n_D = R_WD[:, 2]
    heights = (foot_points_B @ (R_WB.T @ n_D)) + float(offset @ n_D) - foot_radius_m
    cos_tilt = min(max(float(R_WB[:, 2] @ n_D), -1.0), 1.0)
    return Relative(p_DB=offset @ R_WD, v_DB=(v_WB - v_point) @ R_WD, w_rel=w_WB - w_WD,
                    tilt_rad=math.acos(cos_tilt), clearance_m=float(heights.min()),
                    n_D=n_D)


def at_rest(rel: Relative, thrust_n: float, weight_n: float) -> bool:
    """Still on the deck (to REST_SPEED_MPS and REST_RATE_RAD_S), the motors spun down."""
    return (float(rel.v_DB @ rel.v_DB) <= REST_SPEED_MPS**2
            and float(rel.w_rel @ rel.w_rel) <= REST_RATE_RAD_S**2
            and thrust_n <= REST_THRUST_FRACTION * weight_n)


def failure(rel: Relative, extent: DeckExtent, tip_rad: float) -> str | None:
    """The outcome that ends the touchdown early: ``tipped`` (past its tip angle),
    ``slid_off`` (the centre of mass past the deck's edge), ``bounced_off`` (its feet
    BOUNCE_CLEARANCE_M clear of the deck); None while none holds."""
    if rel.tilt_rad > tip_rad:
        return "tipped"
    if not extent.contains(rel.p_DB):
        return "slid_off"
    if rel.clearance_m > BOUNCE_CLEARANCE_M:
        return "bounced_off"
    return None
