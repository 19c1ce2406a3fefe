# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The synthetic keypoint camera's projection in one compiled call: the cue's points seen
through the gimballed pinhole camera, with the frame's pixel noise, the ones outside the
image and the whole cue beyond its range or viewing angle dropped
(:func:`drake_landing.camera.keypoint_camera.project_keypoints_at` adds a lens's
distortion and an occluding bar to it).

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`).
"""

import cython
from cython.cimports.libc import math

if cython.compiled:
    from cython.cimports.drake_landing.world.cue_mount_kernel import cue_frame
else:  # the interpreter runs this source: the cue mount's source too
    from drake_landing.common.compiled import shared_source
    cue_frame = shared_source("drake_landing.world.cue_mount_kernel").cue_frame

NAN = cython.declare(cython.double, float("nan"))


def project(f: cython.const[cython.double][::1], R_WC: cython.const[cython.double][:, ::1],
            p_WC: cython.const[cython.double][::1],
            platform: cython.const[cython.double][::1], cue_ahead_m: cython.double,
            cue_up_m: cython.double, stabilized: cython.bint,
            corners_Q: cython.const[cython.double][:, ::1], width: cython.double,
            height: cython.double, max_range_m: cython.double, cos_max_view: cython.double,
            noise: cython.const[cython.double][:, ::1], out: cython.double[:, ::1],
            R_WQ: cython.double[:, ::1], p_WQ: cython.double[::1]) -> cython.bint:
    """:func:`project_at` with the cue frame from the platform state
    (:func:`drake_landing.world.cue_mount_kernel.cue_frame`, into R_WQ (3, 3) and p_WQ
    (3): the caller's, so that a frame allocates nothing)."""
    cue_frame(platform, cue_ahead_m, cue_up_m, stabilized, R_WQ, p_WQ)
    return _project(f, R_WC, p_WC, R_WQ, p_WQ, corners_Q, width, height, max_range_m,
                    cos_max_view, noise, out)


def project_at(f: cython.const[cython.double][::1], R_WC: cython.const[cython.double][:, ::1],
               p_WC: cython.const[cython.double][::1],
               R_WQ: cython.const[cython.double][:, ::1],
               p_WQ: cython.const[cython.double][::1],
               corners_Q: cython.const[cython.double][:, ::1], width: cython.double,
               height: cython.double, max_range_m: cython.double, cos_max_view: cython.double,
               noise: cython.const[cython.double][:, ::1], out: cython.double[:, ::1]
               ) -> cython.bint:
    """The points' pixels (N, 2) into out (NaN rows for unseen ones): f = [fx, fy, cx, cy];
    the camera C and the cue frame Q in the world; noise (N, 2) px added to every
    projection. False when the whole cue is unseen (behind the camera or the board, beyond
    max_range_m, more than the viewing angle off its normal)."""
    return _project(f, R_WC, p_WC, R_WQ, p_WQ, corners_Q, width, height, max_range_m,
                    cos_max_view, noise, out)


@cython.cfunc
@cython.exceptval(check=False)
def _project(f: cython.const[cython.double][::1], R_WC: cython.const[cython.double][:, ::1],
             p_WC: cython.const[cython.double][::1], R_WQ: cython.const[cython.double][:, ::1],
             p_WQ: cython.const[cython.double][::1], corners_Q: cython.const[cython.double][:, ::1],
             width: cython.double, height: cython.double, max_range_m: cython.double,
             cos_max_view: cython.double, noise: cython.const[cython.double][:, ::1],
             out: cython.double[:, ::1]) -> cython.bint:
    """:func:`project_at`'s work."""
    n: cython.Py_ssize_t = corners_Q.shape[0]
    i: cython.Py_ssize_t
    j: cython.Py_ssize_t
    k: cython.Py_ssize_t
    for i in range(n):
        out[i, 0] = NAN
        out[i, 1] = NAN
    d = cython.declare(cython.double[3])
    for j in range(3):
        d[j] = p_WQ[j] - p_WC[j]
    # The camera in the cue frame: p_QC = -R_WQ^T d.
    p_QC = cython.declare(cython.double[3])
    for j in range(3):
        p_QC[j] = -(R_WQ[0, j] * d[0] + R_WQ[1, j] * d[1] + R_WQ[2, j] * d[2])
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
            RCQ[3 * j + k] = (R_WC[0, j] * R_WQ[0, k] + R_WC[1, j] * R_WQ[1, k]
                              + R_WC[2, j] * R_WQ[2, k])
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
