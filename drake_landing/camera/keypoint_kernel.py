# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The synthetic keypoint camera's projection in one compiled call: the cue's points seen
through the gimballed pinhole camera, with the frame's pixel noise, the ones outside the
image and the whole cue beyond its range or viewing angle dropped
(:func:`drake_landing.camera.keypoint_camera.project_keypoints_at`, its reference, for
a lens without distortion and no occluding bar).

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`).
"""

import cython
import numpy as np
from cython.cimports.libc import math

if cython.compiled:
    from cython.cimports.drake_landing.common.linalg_kernel import rotation_rpy
else:  # the interpreter runs this source: the shared linear algebra's source too
    from drake_landing.common.compiled import shared_source
    rotation_rpy = shared_source("drake_landing.common.linalg_kernel").rotation_rpy

NAN = cython.declare(cython.double, float("nan"))


@cython.cfunc
@cython.exceptval(check=False)
def _cue_frame(platform: cython.const[cython.double][::1], cue_ahead_m: cython.double,
               cue_up_m: cython.double, stabilized: cython.bint, R: cython.double[:, ::1],
               RQ: cython.double[9], p_WQ: cython.double[3]) -> cython.void:
    """The cue frame Q in the world from the platform state: R_WQ (row-major) into RQ,
    p_WQ. R: (3, 3) scratch (R_WP, or its yaw alone when stabilized)."""
    j: cython.Py_ssize_t
    # R_WP = Rz(yaw) Ry(pitch) Rx(roll) of the platform state [.., yaw 3, .., roll 8,
    # pitch 9], and R_WQ = R_WP' R_PQ with R_PQ the RDF-in-FLU axes (x_Q = -y_P, y_Q = -z_P,
    # z_Q = x_P).
    roll: cython.double = platform[8]
    pitch: cython.double = platform[9]
    yaw: cython.double = platform[3]
    rotation_rpy(roll, pitch, yaw, R)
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
    # R_WQ columns: x_Q = -y_P, y_Q = -z_P, z_Q = x_P.
    for j in range(3):
        RQ[3 * j] = -R[j, 1]
        RQ[3 * j + 1] = -R[j, 2]
        RQ[3 * j + 2] = R[j, 0]


def project(f: cython.const[cython.double][::1], R_WC: cython.const[cython.double][:, ::1],
            p_WC: cython.const[cython.double][::1],
            platform: cython.const[cython.double][::1], cue_ahead_m: cython.double,
            cue_up_m: cython.double, stabilized: cython.bint,
            corners_Q: cython.const[cython.double][:, ::1], width: cython.double,
            height: cython.double, max_range_m: cython.double, cos_max_view: cython.double,
            noise: cython.const[cython.double][:, ::1], out: cython.double[:, ::1]
            ) -> cython.bint:
    """The points' pixels (N, 2) into out (NaN rows for unseen ones): f = [fx, fy, cx, cy];
    the cue frame Q from the platform state (world: its pose on the deck, cue_ahead_m ahead
    of and cue_up_m above the pad centre; stabilized: level, the platform's yaw only);
    noise (N, 2) px added to every projection. False when the whole cue is unseen (behind
    the camera or the board, beyond max_range_m, more than the viewing angle off its
    normal)."""
    n: cython.Py_ssize_t = corners_Q.shape[0]
    i: cython.Py_ssize_t
    j: cython.Py_ssize_t
    k: cython.Py_ssize_t
    for i in range(n):
        out[i, 0] = NAN
        out[i, 1] = NAN
    RQ = cython.declare(cython.double[9])
    p_WQ = cython.declare(cython.double[3])
    R_np = np.empty((3, 3))
    _cue_frame(platform, cue_ahead_m, cue_up_m, stabilized, R_np, RQ, p_WQ)
    d = cython.declare(cython.double[3])
    for j in range(3):
        d[j] = p_WQ[j] - p_WC[j]
    # The camera in the cue frame: p_QC = -R_WQ^T d.
    p_QC = cython.declare(cython.double[3])
    for j in range(3):
        p_QC[j] = -(RQ[j] * d[0] + RQ[3 + j] * d[1] + RQ[6 + j] * d[2])
    distance: cython.double = math.sqrt(p_QC[0] * p_QC[0] + p_QC[1] * p_QC[1]
                                        + p_QC[2] * p_QC[2])
    if p_QC[2] >= 0 or distance > max_range_m:
        return False
    if -p_QC[2] < distance * cos_max_view:
        return False
    # R_CQ = R_WC^T R_WQ, t = R_WC^T d.
    RCQ = cython.declare(cython.double[9])
    t = cython.declare(cython.double[3])
    for j in range(3):
        t[j] = R_WC[0, j] * d[0] + R_WC[1, j] * d[1] + R_WC[2, j] * d[2]
        for k in range(3):
            RCQ[3 * j + k] = (R_WC[0, j] * RQ[k] + R_WC[1, j] * RQ[3 + k]
                              + R_WC[2, j] * RQ[6 + k])
    x: cython.double
    y: cython.double
    z: cython.double
    u: cython.double
    v: cython.double
    qx: cython.double
    qy: cython.double
    qz: cython.double
    for i in range(n):
        qx = corners_Q[i, 0]
        qy = corners_Q[i, 1]
        qz = corners_Q[i, 2]
        x = (RCQ[0] * qx + RCQ[1] * qy + RCQ[2] * qz) + t[0]
        y = (RCQ[3] * qx + RCQ[4] * qy + RCQ[5] * qz) + t[1]
        z = (RCQ[6] * qx + RCQ[7] * qy + RCQ[8] * qz) + t[2]
        if not z > 1e-3:
            continue
        u = (x / z) * f[0] + f[2] + noise[i, 0]
        v = (y / z) * f[1] + f[3] + noise[i, 1]
        if u >= 0 and u <= width - 1 and v >= 0 and v <= height - 1:
            out[i, 0] = u
            out[i, 1] = v
    return True
