# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The relative-state filter's numeric core compiled: the prediction, the camera frame's
innovation and the Kalman update of :mod:`drake_landing.estimation.relative_state`, whose
functions of the same names call them: the filter's equations, written once.

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`): ``pip install``
compiles it; ``DRAKE_LANDING_PURE_PYTHON=1`` runs the same source uncompiled.

``params`` is :func:`pack_params` of a KfParams: its model numbers, then for each wave axis
(x, y, z of frame O) whether it is modelled and its resonator's transition A and noise Q
over a period (2 x 2 each, :func:`drake_landing.estimation.deck_wave.resonator`).
"""

import cython
import numpy as np
from cython.cimports.libc import math

if cython.compiled:
    from cython.cimports.drake_landing.common.linalg_kernel import solve
else:  # the interpreter runs this source: the shared linear algebra's source too
    from drake_landing.common.compiled import shared_source
    solve = shared_source("drake_landing.common.linalg_kernel").solve

N = cython.declare(cython.int, 18)  # relative_state.N, in relative_state.STATE_FIELDS order
RX = cython.declare(cython.int, 0)
RY = cython.declare(cython.int, 1)
RZ = cython.declare(cython.int, 2)
SPEED = cython.declare(cython.int, 3)
ACCEL = cython.declare(cython.int, 4)
HEADING = cython.declare(cython.int, 5)
TURN = cython.declare(cython.int, 6)
PVZ = cython.declare(cython.int, 7)
UVX = cython.declare(cython.int, 8)
UVY = cython.declare(cython.int, 9)
DX = cython.declare(cython.int, 10)
DY = cython.declare(cython.int, 11)
WX = cython.declare(cython.int, 12)
WVX = cython.declare(cython.int, 15)
PI = cython.declare(cython.double, 3.141592653589793)
NAN = cython.declare(cython.double, float("nan"))
TAU = cython.declare(cython.double, 6.283185307179586)

# params
K_PERIOD = cython.declare(cython.int, 0)
K_CAMERA_FORWARD = cython.declare(cython.int, 1)
K_CAMERA_UP = cython.declare(cython.int, 2)
K_CUE_AHEAD = cython.declare(cython.int, 3)
K_ACCEL_SIGMA = cython.declare(cython.int, 4)
K_ACCEL_TIME = cython.declare(cython.int, 5)
K_TURN_SIGMA = cython.declare(cython.int, 6)
K_TURN_TIME = cython.declare(cython.int, 7)
K_HEADING_SIGMA = cython.declare(cython.int, 8)
K_VERTICAL_SIGMA = cython.declare(cython.int, 9)
K_VERTICAL_TIME = cython.declare(cython.int, 10)
K_UAV_ACCEL_SIGMA = cython.declare(cython.int, 11)
K_DISTURBANCE_SIGMA = cython.declare(cython.int, 12)
K_ODOMETRY_SIGMA = cython.declare(cython.int, 13)
K_RANGE_NOISE = cython.declare(cython.int, 14)
K_RANGE_NOISE_PER_M2 = cython.declare(cython.int, 15)
K_BEARING_NOISE = cython.declare(cython.int, 16)
K_VERT_NOISE = cython.declare(cython.int, 17)
K_VERT_NOISE_PER_M2 = cython.declare(cython.int, 18)
K_YAW_NOISE = cython.declare(cython.int, 19)
K_YAW_NOISE_PER_M = cython.declare(cython.int, 20)
K_ODOMETRY_YAW_SIGMA = cython.declare(cython.int, 21)
K_WAVE = cython.declare(cython.int, 22)  # 3 x [on, A (4, row-major), Q (4)]
K_SIZE = cython.declare(cython.int, 49)


@cython.cfunc
@cython.exceptval(check=False)
def _wrap(angle: cython.double) -> cython.double:
    """An angle in [-pi, pi), as camera_noise.wrap (Python's floored modulo)."""
    r: cython.double = math.fmod(angle + PI, TAU)
    if r != 0.0 and r < 0:
        r += TAU
    return r - PI


@cython.cfunc
@cython.exceptval(check=False)
def _sandwich(F: cython.const[cython.double][:, ::1], P: cython.const[cython.double][:, ::1],
              tmp: cython.double[:, ::1], out: cython.double[:, ::1]) -> cython.void:
    """out = F P F^T (N x N)."""
    i: cython.int
    j: cython.int
    k: cython.int
    acc: cython.double
    for i in range(N):
        for j in range(N):
            acc = 0.0
            for k in range(N):
                acc += F[i, k] * P[k, j]
            tmp[i, j] = acc
    for i in range(N):
        for j in range(N):
            acc = 0.0
            for k in range(N):
                acc += tmp[i, k] * F[j, k]
            out[i, j] = acc


@cython.cfunc
@cython.exceptval(check=False)
def _wave_transition(params: cython.const[cython.double][::1],
                     x: cython.const[cython.double][::1], x_out: cython.double[::1],
                     F: cython.double[:, ::1]) -> cython.void:
    """The deck waves' states (each axis's [height, rate], A of its period) one period on,
    into x_out and F; an axis without a wave is held at zero."""
    axis: cython.int
    base: cython.int
    p0: cython.int
    p1: cython.int
    for axis in range(3):
        base = K_WAVE + 9 * axis
        p0 = WX + axis
        p1 = WVX + axis
        if params[base] > 0.5:
            x_out[p0] = params[base + 1] * x[p0] + params[base + 2] * x[p1]
            x_out[p1] = params[base + 3] * x[p0] + params[base + 4] * x[p1]
            F[p0, p0] = params[base + 1]
            F[p0, p1] = params[base + 2]
            F[p1, p0] = params[base + 3]
            F[p1, p1] = params[base + 4]
        else:
            x_out[p0] = 0.0
            x_out[p1] = 0.0
            F[p0, p0] = 0.0
            F[p1, p1] = 0.0


@cython.cfunc
@cython.exceptval(check=False)
def _add_process_noise(params: cython.const[cython.double][::1], decay: cython.double,
                       turn_decay: cython.double, vz_decay: cython.double,
                       P_out: cython.double[:, ::1]) -> cython.void:
    """P_out += Q, one period's process noise (decays: the acceleration's, the turn's and
    the platform's vertical speed's over the period)."""
    T: cython.double = params[K_PERIOD]
    axis: cython.int
    base: cython.int
    p0: cython.int
    p1: cython.int
    uav: cython.double = params[K_UAV_ACCEL_SIGMA]
    P_out[ACCEL, ACCEL] += params[K_ACCEL_SIGMA] ** 2 * (1.0 - decay * decay)
    P_out[TURN, TURN] += params[K_TURN_SIGMA] ** 2 * (1.0 - turn_decay * turn_decay)
    P_out[HEADING, HEADING] += params[K_HEADING_SIGMA] ** 2 * T
    P_out[PVZ, PVZ] += params[K_VERTICAL_SIGMA] ** 2 * (1.0 - vz_decay * vz_decay)
    P_out[UVX, UVX] += (uav * T) ** 2
    P_out[UVY, UVY] += (uav * T) ** 2
    P_out[DX, DX] += params[K_DISTURBANCE_SIGMA] ** 2 * T
    P_out[DY, DY] += params[K_DISTURBANCE_SIGMA] ** 2 * T
    P_out[RX, RX] += (0.5 * uav * T * T) ** 2
    P_out[RY, RY] += (0.5 * uav * T * T) ** 2
    cross: cython.double = -0.5 * uav ** 2 * T ** 3
    P_out[RX, UVX] += cross
    P_out[UVX, RX] += cross
    P_out[RY, UVY] += cross
    P_out[UVY, RY] += cross
    for axis in range(3):
        base = K_WAVE + 9 * axis
        if params[base] > 0.5:
            p0 = WX + axis
            p1 = WVX + axis
            P_out[p0, p0] += params[base + 5]
            P_out[p0, p1] += params[base + 6]
            P_out[p1, p0] += params[base + 7]
            P_out[p1, p1] += params[base + 8]


def propagate(params: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
              P: cython.const[cython.double][:, ::1], u: cython.const[cython.double][::1],
              x_out: cython.double[::1], P_out: cython.double[:, ::1], work: cython.double[:, ::1]):
    """One period's prediction (relative_state.propagate): x_out, P_out from x, P and the
    input u = [amx, amy, uav vz]. work: (2 N, N) scratch."""
    F: cython.double[:, ::1] = work[0:N]
    tmp: cython.double[:, ::1] = work[N:2 * N]
    T: cython.double = params[K_PERIOD]
    c: cython.double = math.cos(x[HEADING])
    s: cython.double = math.sin(x[HEADING])
    v: cython.double = x[SPEED]
    a: cython.double = x[ACCEL]
    w: cython.double = x[TURN]
    L: cython.double = params[K_CUE_AHEAD]
    ax_u: cython.double = u[0] + x[DX]
    ay_u: cython.double = u[1] + x[DY]
    along: cython.double = a - w * w * L
    across: cython.double = v * w
    vpx: cython.double = v * c - w * L * s
    vpy: cython.double = v * s + w * L * c
    apx: cython.double = along * c - across * s
    apy: cython.double = along * s + across * c
    decay: cython.double = math.exp(-T / params[K_ACCEL_TIME])
    turn_decay: cython.double = math.exp(-T / params[K_TURN_TIME])
    vz_decay: cython.double = math.exp(-T / params[K_VERTICAL_TIME])
    h2: cython.double = 0.5 * T * T
    i: cython.int
    j: cython.int
    for i in range(N):
        x_out[i] = x[i]
        for j in range(N):
            F[i, j] = 1.0 if i == j else 0.0
            P_out[i, j] = 0.0
    x_out[RX] += T * (vpx - x[UVX]) + h2 * (apx - ax_u)
    x_out[RY] += T * (vpy - x[UVY]) + h2 * (apy - ay_u)
    x_out[RZ] += T * (x[PVZ] - u[2])
    x_out[SPEED] += T * a
    x_out[ACCEL] *= decay
    x_out[HEADING] = _wrap(x[HEADING] + T * w)
    x_out[TURN] *= turn_decay
    x_out[PVZ] *= vz_decay
    x_out[UVX] += T * ax_u
    x_out[UVY] += T * ay_u
    F[RX, SPEED] = T * c - h2 * w * s
    F[RX, ACCEL] = h2 * c
    F[RX, HEADING] = -T * vpy - h2 * apy
    F[RX, TURN] = -T * L * s + h2 * (-2.0 * w * L * c - v * s)
    F[RX, UVX] = -T
    F[RX, DX] = -h2
    F[RY, SPEED] = T * s + h2 * w * c
    F[RY, ACCEL] = h2 * s
    F[RY, HEADING] = T * vpx + h2 * apx
    F[RY, TURN] = T * L * c + h2 * (-2.0 * w * L * s + v * c)
    F[RY, UVY] = -T
    F[RY, DY] = -h2
    F[RZ, PVZ] = T
    F[SPEED, ACCEL] = T
    F[ACCEL, ACCEL] = decay
    F[HEADING, TURN] = T
    F[TURN, TURN] = turn_decay
    F[PVZ, PVZ] = vz_decay
    F[UVX, DX] = T
    F[UVY, DY] = T
    _wave_transition(params, x, x_out, F)
    _sandwich(F, P, tmp, P_out)
    _add_process_noise(params, decay, turn_decay, vz_decay, P_out)


@cython.cfunc
@cython.exceptval(check=False)
def _measure(params: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
             uav_yaw: cython.double, wave: cython.double, z: cython.double[::1],
             H: cython.double[:, ::1]) -> cython.void:
    """The predicted [fwd, side, vert, yaw] of a frame at uav_yaw and its Jacobian H (4, N)
    (relative_state.measure; wave 1: the cue where it is, 0: its mean course)."""
    cu: cython.double = math.cos(uav_yaw)
    su: cython.double = math.sin(uav_yaw)
    dx: cython.double = x[RX] + wave * x[WX] - params[K_CAMERA_FORWARD] * cu
    dy: cython.double = x[RY] + wave * x[WX + 1] - params[K_CAMERA_FORWARD] * su
    c: cython.double = math.cos(x[HEADING])
    s: cython.double = math.sin(x[HEADING])
    i: cython.int
    j: cython.int
    z[0] = dx * c + dy * s
    z[1] = dx * s - dy * c
    z[2] = params[K_CAMERA_UP] - x[RZ] - wave * x[WX + 2]
    z[3] = _wrap(x[HEADING] - uav_yaw)
    for i in range(4):
        for j in range(N):
            H[i, j] = 0.0
    H[0, RX] = c
    H[0, RY] = s
    H[0, HEADING] = -dx * s + dy * c
    H[1, RX] = s
    H[1, RY] = -c
    H[1, HEADING] = dx * c + dy * s
    H[2, RZ] = -1.0
    H[3, HEADING] = 1.0
    for i in range(3):
        H[i, WX] = wave * H[i, RX]
        H[i, WX + 1] = wave * H[i, RY]
        H[i, WX + 2] = wave * H[i, RZ]


def measure(params: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
            uav_yaw: cython.double, wave: cython.bint, z: cython.double[::1],
            H: cython.double[:, ::1]):
    """relative_state.measure into z (4) and H (4, N)."""
    _measure(params, x, uav_yaw, 1.0 if wave else 0.0, z, H)


@cython.cfunc
@cython.exceptval(check=False)
def _measurement_noise(params: cython.const[cython.double][::1],
                       z: cython.const[cython.double][::1],
                       R: cython.double[:, ::1]) -> cython.void:
    """relative_state.measurement_noise: R (4, 4) of a measured [fwd, side, vert, yaw]."""
    fwd: cython.double = z[0]
    side: cython.double = z[1]
    r: cython.double = math.hypot(fwd, side)
    phi: cython.double = math.atan2(side, fwd)
    s_r: cython.double = params[K_RANGE_NOISE] + params[K_RANGE_NOISE_PER_M2] * r * r
    s_b: cython.double = params[K_BEARING_NOISE]
    s_v: cython.double = params[K_VERT_NOISE] + params[K_VERT_NOISE_PER_M2] * r * r
    s_y: cython.double = params[K_YAW_NOISE] + params[K_YAW_NOISE_PER_M] * r
    cphi: cython.double = math.cos(phi)
    sphi: cython.double = math.sin(phi)
    J = cython.declare(cython.double[16])
    d = cython.declare(cython.double[4])
    i: cython.int
    j: cython.int
    k: cython.int
    acc: cython.double
    J[0] = cphi
    J[1] = r * sphi
    J[2] = 0.0
    J[3] = -r * sphi
    J[4] = sphi
    J[5] = -r * cphi
    J[6] = 0.0
    J[7] = r * cphi
    J[8] = 0.0
    J[9] = 0.0
    J[10] = 1.0
    J[11] = 0.0
    J[12] = 0.0
    J[13] = 0.0
    J[14] = 0.0
    J[15] = 1.0
    d[0] = s_r * s_r
    d[1] = s_b * s_b
    d[2] = s_v * s_v
    d[3] = s_y * s_y
    for i in range(4):
        for j in range(4):
            acc = 0.0
            for k in range(4):
                acc += J[4 * i + k] * d[k] * J[4 * j + k]
            R[i, j] = acc
    R[3, 3] += params[K_ODOMETRY_YAW_SIGMA] ** 2


def measurement_noise(params: cython.const[cython.double][::1], z: cython.const[cython.double][::1],
                      R: cython.double[:, ::1]):
    """relative_state.measurement_noise into R (4, 4)."""
    _measurement_noise(params, z, R)


def innovation(params: cython.const[cython.double][::1], x: cython.const[cython.double][::1],
               P: cython.const[cython.double][:, ::1], z: cython.const[cython.double][::1],
               uav_yaw: cython.double, nu: cython.double[::1], S: cython.double[:, ::1],
               H: cython.double[:, ::1], work: cython.double[:, ::1]) -> cython.double:
    """relative_state.innovation: nu (4), S (4, 4), H (4, N) of a frame z against the
    prediction; returns its normalized innovation squared (NaN if S is singular).
    work: (N + 8, N) scratch."""
    zp: cython.double[::1] = work[0, 0:4]
    HP: cython.double[:, ::1] = work[1:5]
    Sc: cython.double[:, ::1] = work[5:9, 0:4]
    b: cython.double[:, ::1] = work[9:13, 0:1]
    i: cython.int
    j: cython.int
    k: cython.int
    acc: cython.double
    _measure(params, x, uav_yaw, 1.0, zp, H)
    for i in range(4):
        nu[i] = z[i] - zp[i]
    nu[3] = _wrap(nu[3])
    _measurement_noise(params, z, S)
    for i in range(4):
        for j in range(N):
            acc = 0.0
            for k in range(N):
                acc += H[i, k] * P[k, j]
            HP[i, j] = acc
    for i in range(4):
        for j in range(4):
            acc = 0.0
            for k in range(N):
                acc += HP[i, k] * H[j, k]
            S[i, j] = acc + S[i, j]
    for i in range(4):
        for j in range(4):
            Sc[i, j] = S[i, j]
        b[i, 0] = nu[i]
    if not solve(Sc, b, 4, 1):
        return NAN
    acc = 0.0
    for i in range(4):
        acc += nu[i] * b[i, 0]
    return acc


def kalman_update(x: cython.const[cython.double][::1], P: cython.const[cython.double][:, ::1],
                  nu: cython.const[cython.double][::1], S: cython.const[cython.double][:, ::1],
                  H: cython.const[cython.double][:, ::1], m: cython.int, x_out: cython.double[::1],
                  P_out: cython.double[:, ::1], work: cython.double[:, ::1]) -> cython.bint:
    """relative_state.kalman_update (Joseph form) for m <= 4 rows of nu, S, H: x_out,
    P_out. False if S is singular. work: (3 N + 8, N) scratch."""
    HP: cython.double[:, ::1] = work[0:4]  # then K^T = S^-1 H P
    IKH: cython.double[:, ::1] = work[4:4 + N]
    tmp: cython.double[:, ::1] = work[4 + N:4 + 2 * N]
    Sc: cython.double[:, ::1] = work[4 + 2 * N:8 + 2 * N, 0:4]
    R: cython.double[:, ::1] = work[8 + 2 * N:12 + 2 * N, 0:4]
    i: cython.int
    j: cython.int
    k: cython.int
    acc: cython.double
    for i in range(m):
        for j in range(N):
            acc = 0.0
            for k in range(N):
                acc += H[i, k] * P[k, j]
            HP[i, j] = acc
    # R = S - H P H^T (what the innovation's noise was)
    for i in range(m):
        for j in range(m):
            acc = 0.0
            for k in range(N):
                acc += HP[i, k] * H[j, k]
            R[i, j] = S[i, j] - acc
            Sc[i, j] = S[i, j]
    if not solve(Sc, HP, m, N):
        return False
    # K = HP^T now (N, m)
    for i in range(N):
        acc = 0.0
        for k in range(m):
            acc += HP[k, i] * nu[k]
        x_out[i] = x[i] + acc
    x_out[HEADING] = _wrap(x_out[HEADING])
    for i in range(N):
        for j in range(N):
            acc = 0.0
            for k in range(m):
                acc += HP[k, i] * H[k, j]
            IKH[i, j] = (1.0 if i == j else 0.0) - acc
    _sandwich(IKH, P, tmp, P_out)
    # + K R K^T
    for i in range(N):
        for j in range(m):
            acc = 0.0
            for k in range(m):
                acc += HP[k, i] * R[k, j]
            tmp[i, j] = acc
    for i in range(N):
        for j in range(N):
            acc = 0.0
            for k in range(m):
                acc += tmp[i, k] * HP[k, j]
            P_out[i, j] += acc
    return True


def pack_params(period_s, camera_forward_m, camera_up_m, cue_ahead_m, accel_sigma_mps2,
                accel_time_s, turn_rate_sigma_rad_s, turn_time_s, heading_sigma_rad_per_sqrt_s,
                vertical_sigma_mps, vertical_time_s, uav_accel_sigma_mps2,
                disturbance_sigma_mps2_per_sqrt_s, odometry_velocity_sigma_mps, range_noise_m,
                range_noise_per_m2, bearing_noise_rad, vert_noise_m, vert_noise_per_m2,
                yaw_noise_rad, yaw_noise_rad_per_m, odometry_yaw_sigma_rad, waves) -> np.ndarray:
    """The ``params`` array; waves: three (A, Q) 2 x 2 resonators, or None where an axis is
    not modelled."""
    p = np.zeros(K_SIZE)
    p[K_PERIOD:K_WAVE] = [
        period_s, camera_forward_m, camera_up_m, cue_ahead_m, accel_sigma_mps2, accel_time_s,
        turn_rate_sigma_rad_s, turn_time_s, heading_sigma_rad_per_sqrt_s, vertical_sigma_mps,
        vertical_time_s, uav_accel_sigma_mps2, disturbance_sigma_mps2_per_sqrt_s,
        odometry_velocity_sigma_mps, range_noise_m, range_noise_per_m2, bearing_noise_rad,
        vert_noise_m, vert_noise_per_m2, yaw_noise_rad, yaw_noise_rad_per_m,
        odometry_yaw_sigma_rad]
    for axis, wave in enumerate(waves):
        if wave is not None:
            base = K_WAVE + 9 * axis
            p[base] = 1.0
            p[base + 1:base + 5] = np.asarray(wave[0], float).ravel()
            p[base + 5:base + 9] = np.asarray(wave[1], float).ravel()
    return p
