# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The touchdown's geometry, written once: where the UAV is relative to the pad and how far
its underside is above the surface below it (pad, deck along its normal, or the ground)
and its nose behind the cue board. The compiled flight cimports it (its witness values at
each step) and the ``LandingMonitor`` calls it (its witness functions and the touchdown's
record).

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`). ``pose`` (6):
the platform's ``[x, y, z, yaw, roll, pitch]`` (world, m and rad); ``geometry`` is
:func:`pack_geometry`'s array (inactive: no touchdown is looked for).
"""

import cython
import numpy as np
from cython.cimports.libc import math

if cython.compiled:
    from cython.cimports.drake_landing.common.linalg_kernel import rotation_rpy
else:  # the interpreter runs this source: the shared linear algebra's source too
    from drake_landing.common.compiled import shared_source
    rotation_rpy = shared_source("drake_landing.common.linalg_kernel").rotation_rpy

# the geometry array (drake_landing.monitor.landing_monitor.TouchdownGeometry)
T_ACTIVE = cython.declare(cython.int, 0)
T_HALF_HEIGHT = cython.declare(cython.int, 1)
T_DECK_X_MIN = cython.declare(cython.int, 2)
T_DECK_X_MAX = cython.declare(cython.int, 3)
T_DECK_HALF_WIDTH = cython.declare(cython.int, 4)
T_HAS_DECK = cython.declare(cython.int, 5)
T_CUE_PLANE = cython.declare(cython.int, 6)
T_CUE_HALF = cython.declare(cython.int, 7)
T_CUE_CENTRE_UP = cython.declare(cython.int, 8)
T_UAV_HALF_LENGTH = cython.declare(cython.int, 9)
T_CUE_STABILIZED = cython.declare(cython.int, 10)
T_CONTACT_TOLERANCE = cython.declare(cython.int, 11)
T_SIZE = cython.declare(cython.int, 12)


@cython.ccall
@cython.exceptval(check=False)
def relative_to_pad(x: cython.const[cython.double][::1], pose: cython.const[cython.double][::1],
                    R: cython.double[:, ::1], rel: cython.double[::1]) -> cython.bint:
    """The UAV's centre relative to the pad's centre in the platform frame, [forward, side
    (left), up] (m; on a rolling or pitching deck along the deck's axes) into rel; R (3, 3)
    out: R_WP when the deck is tilted. Returns whether it is."""
    dx: cython.double = x[0] - pose[0]
    dy: cython.double = x[1] - pose[1]
    dz: cython.double = x[2] - pose[2]
    tilted: cython.bint = pose[4] != 0.0 or pose[5] != 0.0
    c: cython.double
    s: cython.double
    i: cython.int
    if tilted:
        rotation_rpy(pose[4], pose[5], pose[3], R)
        for i in range(3):
            rel[i] = R[0, i] * dx + R[1, i] * dy + R[2, i] * dz
    else:
        # A rotation about z by the heading, in plain floats.
        c = math.cos(pose[3])
        s = math.sin(pose[3])
        rel[0] = c * dx + s * dy
        rel[1] = -s * dx + c * dy
        rel[2] = dz
    return tilted


@cython.ccall
@cython.exceptval(check=False)
def clearances(x: cython.const[cython.double][::1], pose: cython.const[cython.double][::1],
               geometry: cython.const[cython.double][::1], work: cython.double[:, ::1],
               out: cython.double[::1]) -> cython.void:
    """[touchdown, cue strike] into out: the clearance of the UAV's underside above the
    surface below it plus the contact tolerance; the nose's distance behind the cue plane
    where it is level with the panel, else 1 m. work: (4, 12) scratch."""
    rel: cython.double[::1] = work[0]
    R: cython.double[:, ::1] = work[1:4]
    tilted: cython.bint = relative_to_pad(x, pose, R, rel)
    c: cython.double
    s: cython.double
    i: cython.int
    half_height: cython.double = geometry[T_HALF_HEIGHT]
    over_deck: cython.bint = (geometry[T_HAS_DECK] > 0.5 and geometry[T_DECK_X_MIN] <= rel[0]
                              and rel[0] <= geometry[T_DECK_X_MAX]
                              and math.fabs(rel[1]) <= geometry[T_DECK_HALF_WIDTH])
    if over_deck:
        out[0] = rel[2] - half_height + geometry[T_CONTACT_TOLERANCE]
    else:
        out[0] = x[2] - half_height + geometry[T_CONTACT_TOLERANCE]
    plane: cython.double = geometry[T_CUE_PLANE]
    up: cython.double = geometry[T_CUE_CENTRE_UP]
    pw = cython.declare(cython.double[3])
    if geometry[T_CUE_STABILIZED] > 0.5 and tilted:
        # The board stands level about its centre: the UAV in the yaw-only frame there.
        for i in range(3):
            pw[i] = (R[i, 0] * rel[0] + R[i, 1] * rel[1] + R[i, 2] * rel[2]) - (
                R[i, 0] * plane + R[i, 2] * up)
        c = math.cos(pose[3])
        s = math.sin(pose[3])
        rel[0] = (c * pw[0] + s * pw[1]) + plane
        rel[1] = -s * pw[0] + c * pw[1]
        rel[2] = pw[2] + up
    half: cython.double = geometry[T_CUE_HALF]
    if math.fabs(rel[1]) > half or math.fabs(rel[2] - up) > half:
        out[1] = 1.0
    else:
        out[1] = plane - (rel[0] + geometry[T_UAV_HALF_LENGTH])


def pack_geometry(active, half_height_m=0.0, deck_x_range_m=(0.0, 0.0), deck_half_width_m=0.0,
                  has_deck=False, cue_plane_m=0.0, cue_half_m=0.0, cue_centre_up_m=0.0,
                  uav_half_length_m=0.0, cue_stabilized=True,
                  contact_tolerance_m=0.0) -> np.ndarray:
    """The ``geometry`` array: TouchdownGeometry's surfaces and the touchdown witness's
    contact tolerance (active False: no touchdown is looked for)."""
    g = np.zeros(T_SIZE)
    g[T_ACTIVE] = float(bool(active))
    g[T_HALF_HEIGHT] = half_height_m
    g[T_DECK_X_MIN], g[T_DECK_X_MAX] = deck_x_range_m
    g[T_DECK_HALF_WIDTH] = deck_half_width_m
    g[T_HAS_DECK] = float(bool(has_deck))
    g[T_CUE_PLANE] = cue_plane_m
    g[T_CUE_HALF] = cue_half_m
    g[T_CUE_CENTRE_UP] = cue_centre_up_m
    g[T_UAV_HALF_LENGTH] = uav_half_length_m
    g[T_CUE_STABILIZED] = float(bool(cue_stabilized))
    g[T_CONTACT_TOLERANCE] = contact_tolerance_m
    return g
