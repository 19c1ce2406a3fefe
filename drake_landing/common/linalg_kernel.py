# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The compiled kernels' linear algebra, written once: Gaussian elimination with partial
pivoting (LAPACK's gesv) and least squares by Householder QR and a one-sided Jacobi SVD
(numpy's lstsq rank rule), for the small systems of the pose solve, the pose filter's
trend and the relative-state filter; and the rotation matrix of Drake's RollPitchYaw and the
angular velocity of its rates.

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`); the kernels
cimport its C functions (``linalg_kernel.pxd``) when compiled and call the same source
when the interpreter runs them (:func:`drake_landing.common.compiled.shared_source`).
"""

import cython
from cython.cimports.libc import math

EPS = cython.declare(cython.double, 2.220446049250313e-16)


@cython.cfunc
@cython.exceptval(check=False)
def solve(A: cython.double[:, ::1], B: cython.double[:, ::1], m: cython.int,
          cols: cython.int) -> cython.bint:
    """B <- A^-1 B for A (m, m), B (m, cols), by Gaussian elimination with partial
    pivoting (LAPACK's gesv); A is overwritten. False if singular."""
    i: cython.int
    j: cython.int
    k: cython.int
    p: cython.int
    f: cython.double
    tmp: cython.double
    for k in range(m):
        p = k
        for i in range(k + 1, m):
            if math.fabs(A[i, k]) > math.fabs(A[p, k]):
                p = i
        if A[p, k] == 0.0:
            return False
        if p != k:
            for j in range(m):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
            for j in range(cols):
                tmp = B[k, j]
                B[k, j] = B[p, j]
                B[p, j] = tmp
        for i in range(k + 1, m):
            f = A[i, k] / A[k, k]
            for j in range(k, m):
                A[i, j] -= f * A[k, j]
            for j in range(cols):
                B[i, j] -= f * B[k, j]
    for i in range(m - 1, -1, -1):
        for j in range(cols):
            f = B[i, j]
            for k in range(i + 1, m):
                f -= A[i, k] * B[k, j]
            B[i, j] = f / A[i, i]
    return True


@cython.cfunc
@cython.exceptval(check=False)
def _householder_qr(A: cython.double[:, ::1], b: cython.double[::1], m: cython.int,
                    k: cython.int, R: cython.double[:, ::1]) -> cython.void:
    """A (m, k) = Q R by Householder reflections: R (k, k) out, b <- Q^T b; A is
    overwritten with the reflectors."""
    i: cython.int
    j: cython.int
    col: cython.int
    norm: cython.double
    alpha: cython.double
    vnorm2: cython.double
    dot: cython.double
    for j in range(k):
        for col in range(k):
            R[j, col] = 0.0
    for j in range(k):
        norm = 0.0
        for i in range(j, m):
            norm += A[i, j] * A[i, j]
        norm = math.sqrt(norm)
        if norm == 0.0:
            continue
        alpha = -norm if A[j, j] > 0 else norm
        A[j, j] -= alpha  # the reflector v = A[j:, j] now
        vnorm2 = 0.0
        for i in range(j, m):
            vnorm2 += A[i, j] * A[i, j]
        for col in range(j + 1, k):
            dot = 0.0
            for i in range(j, m):
                dot += A[i, j] * A[i, col]
            dot = 2.0 * dot / vnorm2
            for i in range(j, m):
                A[i, col] -= dot * A[i, j]
        dot = 0.0
        for i in range(j, m):
            dot += A[i, j] * b[i]
        dot = 2.0 * dot / vnorm2
        for i in range(j, m):
            b[i] -= dot * A[i, j]
        R[j, j] = alpha
        for col in range(j + 1, k):
            R[j, col] = A[j, col]


@cython.cfunc
@cython.exceptval(check=False)
def _jacobi_svd(R: cython.double[:, ::1], V: cython.double[:, ::1], k: cython.int
                ) -> cython.void:
    """R V = U S (one-sided Jacobi): R's columns rotated until they are orthogonal, the
    rotations accumulated in V (k, k)."""
    i: cython.int
    j: cython.int
    p: cython.int
    q: cython.int
    _sweep: cython.int
    alpha: cython.double
    beta: cython.double
    gamma: cython.double
    zeta: cython.double
    t: cython.double
    c: cython.double
    s: cython.double
    u: cython.double
    w: cython.double
    rotated: cython.bint
    for i in range(k):
        for j in range(k):
            V[i, j] = 1.0 if i == j else 0.0
    for _sweep in range(60):
        rotated = False
        for p in range(k - 1):
            for q in range(p + 1, k):
                alpha = 0.0
                beta = 0.0
                gamma = 0.0
                for i in range(k):
                    alpha += R[i, p] * R[i, p]
                    beta += R[i, q] * R[i, q]
                    gamma += R[i, p] * R[i, q]
                if gamma == 0.0 or math.fabs(gamma) <= EPS * math.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = (1.0 if zeta >= 0 else -1.0) / (math.fabs(zeta)
                                                    + math.sqrt(1.0 + zeta * zeta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                s = c * t
                for i in range(k):
                    u = R[i, p]
                    w = R[i, q]
                    R[i, p] = c * u - s * w
                    R[i, q] = s * u + c * w
                    u = V[i, p]
                    w = V[i, q]
                    V[i, p] = c * u - s * w
                    V[i, q] = s * u + c * w
        if not rotated:
            break


@cython.cfunc
@cython.exceptval(check=False)
def lstsq(A: cython.double[:, ::1], b: cython.double[::1], m: cython.int, k: cython.int,
          R: cython.double[:, ::1], V: cython.double[:, ::1], x: cython.double[::1]
          ) -> cython.int:
    """Least squares x (k) minimizing |A x - b| for A (m, k), k <= 5 (A and b are
    overwritten; R, V (k, k) scratch): Householder QR, then a one-sided Jacobi SVD of R;
    numpy's lstsq rank rule (singular values above eps max(m, k) times the largest).
    Returns the rank."""
    i: cython.int
    j: cython.int
    alpha: cython.double
    u: cython.double
    _householder_qr(A, b, m, k, R)
    _jacobi_svd(R, V, k)
    sigma = cython.declare(cython.double[5])
    largest: cython.double = 0.0
    for j in range(k):
        alpha = 0.0
        for i in range(k):
            alpha += R[i, j] * R[i, j]
        sigma[j] = math.sqrt(alpha)
        largest = max(largest, sigma[j])
    tol: cython.double = EPS * (m if m > k else k) * largest
    rank: cython.int = 0
    for j in range(k):
        x[j] = 0.0
    for j in range(k):
        if sigma[j] > tol:
            rank += 1
            # x += V_j (u_j . Q^T b) / sigma_j, u_j = (R V)_j / sigma_j
            u = 0.0
            for i in range(k):
                u += R[i, j] * b[i]
            u = u / (sigma[j] * sigma[j])
            for i in range(k):
                x[i] += V[i, j] * u
    return rank


@cython.ccall
@cython.exceptval(check=False)
def rotation_rpy(roll: cython.double, pitch: cython.double, yaw: cython.double,
                 R: cython.double[:, ::1]) -> cython.void:
    """R (3, 3) = Rz(yaw) Ry(pitch) Rx(roll), Drake's RollPitchYaw."""
    cr: cython.double = math.cos(roll)
    sr: cython.double = math.sin(roll)
    cp: cython.double = math.cos(pitch)
    sp: cython.double = math.sin(pitch)
    cy: cython.double = math.cos(yaw)
    sy: cython.double = math.sin(yaw)
    R[0, 0] = cy * cp
    R[0, 1] = cy * sp * sr - sy * cr
    R[0, 2] = cy * sp * cr + sy * sr
    R[1, 0] = sy * cp
    R[1, 1] = sy * sp * sr + cy * cr
    R[1, 2] = sy * sp * cr - cy * sr
    R[2, 0] = -sp
    R[2, 1] = cp * sr
    R[2, 2] = cp * cr


@cython.ccall
@cython.exceptval(check=False)
def angular_velocity_rpy(roll: cython.double, pitch: cython.double, yaw: cython.double,
                         roll_rate: cython.double, pitch_rate: cython.double,
                         yaw_rate: cython.double, w: cython.double[::1]) -> cython.void:
    """The world angular velocity w (3) of Drake's RollPitchYaw frame from the angles'
    rates: yaw_rate z + pitch_rate Rz(yaw) y + roll_rate Rz(yaw) Ry(pitch) x."""
    cy: cython.double = math.cos(yaw)
    sy: cython.double = math.sin(yaw)
    cp: cython.double = math.cos(pitch)
    sp: cython.double = math.sin(pitch)
    w[0] = -sy * pitch_rate + cy * cp * roll_rate
    w[1] = cy * pitch_rate + sy * cp * roll_rate
    w[2] = yaw_rate - sp * roll_rate
