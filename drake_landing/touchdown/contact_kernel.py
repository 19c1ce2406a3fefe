# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The touchdown phase's tests on the UAV relative to the deck, written once, run at every
contact step: the UAV's state from its free body's coordinates, its pose and velocity
relative to the deck, and the verdict (tipped, off the deck's edge, bounced clear, at
rest). :mod:`drake_landing.touchdown.outcome` calls it.

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`). ``rel`` (15):
``[p_DB (3, m, the centre of mass in the deck frame D), v_DB (3, m/s, relative to the
deck's material point there, in D), w_rel (3, rad/s, world), tilt (rad, the UAV's z axis
from the deck's normal), clearance (m, the lowest foot above the deck's plane), n_D (3,
the deck's normal, world)]``; ``deck`` (12): a platform state; ``limits``:
:func:`pack_limits`'s array.
"""

import cython
import numpy as np
from cython.cimports.libc import math

if cython.compiled:
    from cython.cimports.drake_landing.common.linalg_kernel import (
        angular_velocity_rpy,
        rotation_rpy,
    )
else:  # the interpreter runs this source: the shared linear algebra's source too
    from drake_landing.common.compiled import shared_source
    _linalg = shared_source("drake_landing.common.linalg_kernel")
    rotation_rpy, angular_velocity_rpy = _linalg.rotation_rpy, _linalg.angular_velocity_rpy

REL_SIZE = 15  # (Python names: the phase reads them)
R_TILT = cython.declare(cython.int, 9)
R_CLEARANCE = cython.declare(cython.int, 10)
# limits
L_REAR = cython.declare(cython.int, 0)
L_FRONT = cython.declare(cython.int, 1)
L_HALF_WIDTH = cython.declare(cython.int, 2)
L_TIP = cython.declare(cython.int, 3)
L_BOUNCE = cython.declare(cython.int, 4)
L_REST_SPEED = cython.declare(cython.int, 5)
L_REST_RATE = cython.declare(cython.int, 6)
L_REST_THRUST = cython.declare(cython.int, 7)
L_SIZE = cython.declare(cython.int, 8)
# verdicts (Python names: the phase reads them)
NONE = 0
TIPPED = 1
SLID_OFF = 2
BOUNCED_OFF = 3
AT_REST = 8


@cython.ccall
@cython.exceptval(check=False)
def uav_state(qv: cython.const[cython.double][::1], x: cython.double[::1],
              R: cython.double[:, ::1]) -> cython.void:
    """The UAV's state x (12, UavState's layout) and R_WB (3, 3) from its free body's
    ``[quaternion w x y z, position, angular velocity (world), velocity]`` (13)."""
    n: cython.double = math.sqrt(qv[0] * qv[0] + qv[1] * qv[1] + qv[2] * qv[2]
                                 + qv[3] * qv[3])
    w: cython.double = qv[0] / n
    i: cython.double = qv[1] / n
    j: cython.double = qv[2] / n
    k: cython.double = qv[3] / n
    a: cython.int
    R[0, 0] = 1 - 2 * (j * j + k * k)
    R[0, 1] = 2 * (i * j - w * k)
    R[0, 2] = 2 * (i * k + w * j)
    R[1, 0] = 2 * (i * j + w * k)
    R[1, 1] = 1 - 2 * (i * i + k * k)
    R[1, 2] = 2 * (j * k - w * i)
    R[2, 0] = 2 * (i * k - w * j)
    R[2, 1] = 2 * (j * k + w * i)
    R[2, 2] = 1 - 2 * (i * i + j * j)
    for a in range(3):
        x[a] = qv[4 + a]
        x[6 + a] = qv[10 + a]
        # the body rates: R^T w_WB
        x[9 + a] = R[0, a] * qv[7] + R[1, a] * qv[8] + R[2, a] * qv[9]
    # Drake's RollPitchYaw (pitch within +-90 deg: the UAV has tipped long before)
    x[3] = math.atan2(R[2, 1], R[2, 2])
    x[4] = math.atan2(-R[2, 0], math.sqrt(R[0, 0] * R[0, 0] + R[1, 0] * R[1, 0]))
    x[5] = math.atan2(R[1, 0], R[0, 0])


@cython.ccall
@cython.exceptval(check=False)
def relative(deck: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
             R_WB: cython.const[cython.double][:, ::1],
             feet_B: cython.const[cython.double][:, ::1], foot_radius: cython.double,
             R_WD: cython.double[:, ::1], rel: cython.double[::1]) -> cython.void:
    """The UAV (state x, R_WB) relative to the deck (platform state deck) into rel (15);
    feet_B (n, 3): the feet's centres in the body frame; R_WD (3, 3) out: the deck's
    rotation."""
    w_D = cython.declare(cython.double[3])
    off = cython.declare(cython.double[3])
    dv = cython.declare(cython.double[3])
    wv: cython.double[::1] = w_D
    a: cython.int
    f: cython.int
    h: cython.double
    lowest: cython.double = 1e300
    rotation_rpy(deck[8], deck[9], deck[3], R_WD)
    angular_velocity_rpy(deck[8], deck[9], deck[3], deck[10], deck[11], deck[7], wv)
    for a in range(3):
        off[a] = x[a] - deck[a]
    # the deck's point under the UAV moves at v_D + w_D x offset
    dv[0] = x[6] - deck[4] - (w_D[1] * off[2] - w_D[2] * off[1])
    dv[1] = x[7] - deck[5] - (w_D[2] * off[0] - w_D[0] * off[2])
    dv[2] = x[8] - deck[6] - (w_D[0] * off[1] - w_D[1] * off[0])
    for a in range(3):
        rel[a] = R_WD[0, a] * off[0] + R_WD[1, a] * off[1] + R_WD[2, a] * off[2]
        rel[3 + a] = R_WD[0, a] * dv[0] + R_WD[1, a] * dv[1] + R_WD[2, a] * dv[2]
        rel[6 + a] = (R_WB[a, 0] * x[9] + R_WB[a, 1] * x[10] + R_WB[a, 2] * x[11]) - w_D[a]
        rel[11 + a] = R_WD[a, 2]
    for f in range(feet_B.shape[0]):
        h = rel[2] - foot_radius
        for a in range(3):
            h = h + (R_WB[0, a] * R_WD[0, 2] + R_WB[1, a] * R_WD[1, 2]
                     + R_WB[2, a] * R_WD[2, 2]) * feet_B[f, a]
        lowest = min(lowest, h)
    rel[R_CLEARANCE] = lowest
    h = R_WB[0, 2] * R_WD[0, 2] + R_WB[1, 2] * R_WD[1, 2] + R_WB[2, 2] * R_WD[2, 2]
    rel[R_TILT] = math.acos(max(-1.0, min(1.0, h)))


@cython.ccall
@cython.exceptval(check=False)
def verdict(rel: cython.const[cython.double][::1], limits: cython.const[cython.double][::1],
            thrust_n: cython.double, weight_n: cython.double) -> cython.int:
    """TIPPED (past its tip angle), SLID_OFF (the centre of mass past the deck's edge),
    BOUNCED_OFF (its feet clear of the deck), or NONE; plus AT_REST when it is still on the
    deck (speed and turn rate within the limits) with the motors spun down."""
    speed2: cython.double = rel[3] * rel[3] + rel[4] * rel[4] + rel[5] * rel[5]
    rate2: cython.double = rel[6] * rel[6] + rel[7] * rel[7] + rel[8] * rel[8]
    if rel[R_TILT] > limits[L_TIP]:
        return TIPPED
    if not (limits[L_REAR] <= rel[0] <= limits[L_FRONT]
            and math.fabs(rel[1]) <= limits[L_HALF_WIDTH]):
        return SLID_OFF
    if rel[R_CLEARANCE] > limits[L_BOUNCE]:
        return BOUNCED_OFF
    if (speed2 <= limits[L_REST_SPEED] * limits[L_REST_SPEED]
            and rate2 <= limits[L_REST_RATE] * limits[L_REST_RATE]
            and thrust_n <= limits[L_REST_THRUST] * weight_n):
        return AT_REST
    return NONE


def pack_limits(rear_m, front_m, half_width_m, tip_rad, bounce_m, rest_speed_mps,
                rest_rate_rad_s, rest_thrust_fraction) -> np.ndarray:
    """:func:`verdict`'s ``limits``: the deck's plate in its frame, the tip angle, the
    bounce clearance and the rest thresholds."""
    out = np.zeros(L_SIZE)
    out[:] = (rear_m, front_m, half_width_m, tip_rad, bounce_m, rest_speed_mps,
              rest_rate_rad_s, rest_thrust_fraction)
    return out


@cython.ccall
@cython.exceptval(check=False)
def deck_coordinates(states: cython.const[cython.double][:, ::1],
                     out: cython.double[:, ::1]) -> cython.void:
    """The deck's free-body ``[quaternion w x y z, position, angular velocity (world),
    velocity]`` (n, 13) at each platform state (n, 12): Drake's RollPitchYaw as a
    quaternion, and the angular velocity of its rates."""
    w = cython.declare(cython.double[3])
    wv: cython.double[::1] = w
    i: cython.Py_ssize_t
    a: cython.int
    cr: cython.double
    sr: cython.double
    cp: cython.double
    sp: cython.double
    cy: cython.double
    sy: cython.double
    for i in range(states.shape[0]):
        cr, sr = math.cos(states[i, 8] / 2), math.sin(states[i, 8] / 2)
        cp, sp = math.cos(states[i, 9] / 2), math.sin(states[i, 9] / 2)
        cy, sy = math.cos(states[i, 3] / 2), math.sin(states[i, 3] / 2)
        out[i, 0] = cr * cp * cy + sr * sp * sy
        out[i, 1] = sr * cp * cy - cr * sp * sy
        out[i, 2] = cr * sp * cy + sr * cp * sy
        out[i, 3] = cr * cp * sy - sr * sp * cy
        angular_velocity_rpy(states[i, 8], states[i, 9], states[i, 3], states[i, 10],
                             states[i, 11], states[i, 7], wv)
        for a in range(3):
            out[i, 4 + a] = states[i, a]
            out[i, 7 + a] = w[a]
            out[i, 10 + a] = states[i, 4 + a]
