# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The cue's mount, written once: the cue frame Q in the world from the platform's state,
fixed to the deck or on a stabilised mount. The keypoint camera's kernel cimports it; the
scene's geometry and the camera's general path call it
(:func:`drake_landing.world.platform_trajectory.R_p_WQ_from_state`).

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`).
"""

import cython
from cython.cimports.libc import math

if cython.compiled:
    from cython.cimports.drake_landing.common.linalg_kernel import rotation_rpy
else:  # the interpreter runs this source: the shared linear algebra's source too
    from drake_landing.common.compiled import shared_source
    rotation_rpy = shared_source("drake_landing.common.linalg_kernel").rotation_rpy


@cython.ccall
@cython.exceptval(check=False)
def cue_frame(platform: cython.const[cython.double][::1], cue_ahead_m: cython.double,
              cue_up_m: cython.double, stabilized: cython.bint, R_WQ: cython.double[:, ::1],
              p_WQ: cython.double[::1]) -> cython.void:
    """R_WQ (3, 3) and p_WQ (3) from the platform state [x, y, z, yaw, .., roll 8, pitch 9]:
    the cue cue_ahead_m ahead of and cue_up_m above the pad centre on the deck; stabilized:
    there, but level (the platform's yaw only). R_WQ = R_WP R_PQ with R_PQ the RDF-in-FLU
    axes (x_Q = -y_P, y_Q = -z_P, z_Q = x_P). R_WQ's memory is scratch for R_WP."""
    j: cython.Py_ssize_t
    yaw: cython.double = platform[3]
    R = R_WQ  # R_WP first, then turned into R_WQ in place
    rotation_rpy(platform[8], platform[9], yaw, R)
    for j in range(3):
        p_WQ[j] = platform[j] + (R[j, 0] * cue_ahead_m + R[j, 2] * cue_up_m)
    cy: cython.double
    sy: cython.double
    if stabilized:
        cy = math.cos(yaw)
        sy = math.sin(yaw)
        R[0, 0] = cy
        R[0, 1] = -sy
        R[0, 2] = 0.0
        R[1, 0] = sy
        R[1, 1] = cy
        R[1, 2] = 0.0
        R[2, 0] = 0.0
        R[2, 1] = 0.0
        R[2, 2] = 1.0
    x: cython.double
    y: cython.double
    z: cython.double
    for j in range(3):
        x = R[j, 0]
        y = R[j, 1]
        z = R[j, 2]
        R_WQ[j, 0] = -y
        R_WQ[j, 1] = -z
        R_WQ[j, 2] = x
