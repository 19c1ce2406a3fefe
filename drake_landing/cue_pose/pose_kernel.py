# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The level-camera pose solve in one compiled call: the numeric core of
:func:`drake_landing.cue_pose.pose.estimate_pose`, its only implementation.

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`): ``pip install``
compiles it; ``DRAKE_LANDING_PURE_PYTHON=1`` runs the same source uncompiled.

:func:`solve_level` takes the camera's intrinsics, the cue points p_Q (N, 3) and their
pixels uv (N, 2) and: refuses points that fix no pose (collinear),
takes the closed-form first yaw (linear least squares in cos and sin of the yaw, by a
Jacobi SVD with numpy's rank rule), seeds it, its mirror, head-on and the prior, gives each
its linear translation, runs three Levenberg-Marquardt iterations from every seed ahead of
the camera and refines the best to convergence, then measures the fit (RMS and largest
reprojection error, the points' nearest-neighbour spacing).

Size: the solve's linear algebra (Gaussian elimination, a QR and Jacobi SVD, Jacobi
eigenvalues) must be C functions of this module to be called without Python between them.
"""

import cython
import numpy as np
from cython.cimports.libc import math

if cython.compiled:
    from cython.cimports.drake_landing.common.linalg_kernel import lstsq, solve
else:  # the interpreter runs this source: the shared linear algebra's source too
    from drake_landing.common.compiled import shared_source
    _linalg = shared_source("drake_landing.common.linalg_kernel")
    lstsq, solve = _linalg.lstsq, _linalg.solve

# solve_level's status codes (the reasons estimate_pose gives).
OK = 0
COLLINEAR = 1  # "too_few_points": the points lie on one line
NO_FIRST_GUESS = 2  # "pnp_failed": the linear first yaw is undetermined
NOT_AHEAD = 3  # "no_level_pose": no seed puts the cue in front of the camera

MAX_SEEDS = cython.declare(cython.int, 4)
LM_FEW = cython.declare(cython.int, 3)  # iterations from every seed
LM_FULL = cython.declare(cython.int, 30)  # iterations for the best


@cython.cfunc
@cython.exceptval(check=False)
def _collinear(p_Q: cython.const[cython.double][:, ::1], n: cython.int) -> cython.bint:
    """Whether the points' second singular value (about their mean) is below 5 % of the
    first: the eigenvalues of their 3 x 3 scatter by Jacobi rotations."""
    mean = cython.declare(cython.double[3])
    S = cython.declare(cython.double[9])  # row-major 3 x 3
    i: cython.int
    j: cython.int
    k: cython.int
    for j in range(3):
        mean[j] = 0.0
        for i in range(n):
            mean[j] += p_Q[i, j]
        mean[j] /= n
    for j in range(3):
        for k in range(3):
            S[3 * j + k] = 0.0
            for i in range(n):
                S[3 * j + k] += (p_Q[i, j] - mean[j]) * (p_Q[i, k] - mean[k])
    _sweep: cython.int
    p: cython.int
    q: cython.int
    r: cython.int
    theta: cython.double
    t: cython.double
    c: cython.double
    s: cython.double
    a_rp: cython.double
    a_rq: cython.double
    a_pp: cython.double
    a_qq: cython.double
    a_pq: cython.double
    for _sweep in range(50):
        if math.fabs(S[1]) + math.fabs(S[2]) + math.fabs(S[5]) <= 1e-300:
            break
        for p in range(2):
            for q in range(p + 1, 3):
                a_pq = S[3 * p + q]
                if a_pq == 0.0:
                    continue
                a_pp = S[3 * p + p]
                a_qq = S[3 * q + q]
                theta = (a_qq - a_pp) / (2.0 * a_pq)
                t = (1.0 if theta >= 0 else -1.0) / (math.fabs(theta)
                                                     + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for r in range(3):
                    if r != p and r != q:
                        a_rp = S[3 * r + p]
                        a_rq = S[3 * r + q]
                        S[3 * r + p] = c * a_rp - s * a_rq
                        S[3 * p + r] = S[3 * r + p]
                        S[3 * r + q] = s * a_rp + c * a_rq
                        S[3 * q + r] = S[3 * r + q]
                S[3 * p + p] = a_pp - t * a_pq
                S[3 * q + q] = a_qq + t * a_pq
                S[3 * p + q] = 0.0
                S[3 * q + p] = 0.0
    e0: cython.double = max(S[0], max(S[4], S[8]))
    e2: cython.double = min(S[0], min(S[4], S[8]))
    e1: cython.double = S[0] + S[4] + S[8] - e0 - e2
    return math.sqrt(max(e1, 0.0)) < 0.05 * math.sqrt(max(e0, 0.0))


@cython.cfunc
@cython.exceptval(check=False)
def _cost_and_normal(x: cython.const[cython.double][::1], f: cython.const[cython.double][::1],
                     p_Q: cython.const[cython.double][:, ::1],
                     uv: cython.const[cython.double][:, ::1], n: cython.int, has_prior: cython.bint,
                     prior_yaw: cython.double, weight: cython.double, JTJ: cython.double[:, ::1],
                     JTr: cython.double[::1]) -> cython.double:
    """The residuals' squared norm at x = [yaw, tx, ty, tz] and J^T J, J^T r
    f = [fx, fy, cx, cy]: p_C = Ry(yaw)^T p_Q + t,
    u = fx X / Z + cx, v = fy Y / Z + cy, the prior's residual weight (yaw - prior_yaw)."""
    c: cython.double = math.cos(x[0])
    s: cython.double = math.sin(x[0])
    i: cython.int
    a: cython.int
    b: cython.int
    px: cython.double
    py: cython.double
    pz: cython.double
    Xc: cython.double
    Yc: cython.double
    iz: cython.double
    u_over: cython.double
    v_over: cython.double
    dX: cython.double
    dZ: cython.double
    r: cython.double
    a0: cython.double
    a1: cython.double
    a3: cython.double
    b0: cython.double
    b2: cython.double
    b3: cython.double
    ru: cython.double
    rv: cython.double
    cost: cython.double = 0.0
    for a in range(4):
        JTr[a] = 0.0
        for b in range(4):
            JTJ[a, b] = 0.0
    for i in range(n):
        px = p_Q[i, 0]
        py = p_Q[i, 1]
        pz = p_Q[i, 2]
        Xc = c * px - s * pz + x[1]
        Yc = py + x[2]
        iz = 1.0 / (s * px + c * pz + x[3])
        dX = -s * px - c * pz
        dZ = c * px - s * pz
        u_over = Xc * iz
        v_over = Yc * iz
        # The u row's Jacobian [a0, a1, 0, a3], the v row's [b0, 0, b2, b3].
        a0 = f[0] * (dX - u_over * dZ) * iz
        a1 = f[0] * iz
        a3 = -f[0] * u_over * iz
        b0 = -f[1] * v_over * dZ * iz
        b2 = f[1] * iz
        b3 = -f[1] * v_over * iz
        ru = f[0] * u_over + (f[2] - uv[i, 0])
        rv = f[1] * v_over + (f[3] - uv[i, 1])
        cost += ru * ru + rv * rv
        JTr[0] += a0 * ru + b0 * rv
        JTr[1] += a1 * ru
        JTr[2] += b2 * rv
        JTr[3] += a3 * ru + b3 * rv
        JTJ[0, 0] += a0 * a0 + b0 * b0
        JTJ[0, 1] += a0 * a1
        JTJ[0, 2] += b0 * b2
        JTJ[0, 3] += a0 * a3 + b0 * b3
        JTJ[1, 1] += a1 * a1
        JTJ[1, 3] += a1 * a3
        JTJ[2, 2] += b2 * b2
        JTJ[2, 3] += b2 * b3
        JTJ[3, 3] += a3 * a3 + b3 * b3
    for a in range(4):
        for b in range(a):
            JTJ[a, b] = JTJ[b, a]
    if has_prior:
        r = weight * (x[0] - prior_yaw)
        cost += r * r
        JTr[0] += weight * r
        JTJ[0, 0] += weight * weight
    return cost


@cython.cfunc
@cython.exceptval(check=False)
def _refine(x: cython.double[::1], iterations: cython.int, f: cython.const[cython.double][::1],
            p_Q: cython.const[cython.double][:, ::1], uv: cython.const[cython.double][:, ::1],
            n: cython.int, has_prior: cython.bint, prior_yaw: cython.double, weight: cython.double,
            work: cython.double[:, ::1]) -> cython.double:
    """Levenberg-Marquardt from x (4, refined in place), J^T J damped by its diagonal
    (Marquardt's scaling): a step that does not lower the cost raises the damping instead;
    it stops once the cost stops falling, the step is tiny or the damping huge. Returns the cost.
    work: (16, 5) scratch."""
    JTJ: cython.double[:, ::1] = work[0:4, 0:4]
    JTJ_new: cython.double[:, ::1] = work[4:8, 0:4]
    damped: cython.double[:, ::1] = work[8:12, 0:4]
    JTr: cython.double[::1] = work[12, 0:4]
    JTr_new: cython.double[::1] = work[13, 0:4]
    step: cython.double[:, ::1] = work[12:16, 4:5]  # the damped step, solved in place
    x_new: cython.double[::1] = work[15, 0:4]
    lam: cython.double = 1e-3
    cost: cython.double = _cost_and_normal(x, f, p_Q, uv, n, has_prior, prior_yaw, weight,
                                           JTJ, JTr)
    cost_new: cython.double
    _it: cython.int
    a: cython.int
    b: cython.int
    biggest: cython.double
    better: cython.bint
    converged: cython.bint
    for _it in range(iterations):
        for a in range(4):
            for b in range(4):
                damped[a, b] = JTJ[a, b]
            damped[a, a] = JTJ[a, a] + lam * (JTJ[a, a] + 1e-12)
            step[a, 0] = -JTr[a]
        if not solve(damped, step, 4, 1):
            break
        biggest = 0.0
        for a in range(4):
            biggest = max(biggest, math.fabs(step[a, 0]))
            x_new[a] = x[a] + step[a, 0]
        cost_new = _cost_and_normal(x_new, f, p_Q, uv, n, has_prior, prior_yaw, weight,
                                    JTJ_new, JTr_new)
        better = cost_new < cost
        converged = better and (cost - cost_new) < 1e-12 * max(cost, 1e-12)
        if better:
            for a in range(4):
                x[a] = x_new[a]
                JTr[a] = JTr_new[a]
                for b in range(4):
                    JTJ[a, b] = JTJ_new[a, b]
            cost = cost_new
            lam = max(lam / 10, 1e-9)
        else:
            lam = lam * 10
        if converged or biggest < 1e-10 or lam > 1e8:
            break
    return cost


@cython.cfunc
@cython.exceptval(check=False)
def _first_yaw(f: cython.const[cython.double][::1], p_Q: cython.const[cython.double][:, ::1],
               uv: cython.const[cython.double][:, ::1], n: cython.int, work: cython.double[:, ::1],
               out: cython.double[::1]) -> cython.bint:
    """The closed-form first yaw into out[0] (pose.level_first_guess's): with c = cos(yaw),
    s = sin(yaw) independent unknowns beside t, the projections are linear; False when the
    points do not fix it. work: (16, 5) scratch."""
    m: cython.int = 2 * n
    if n < 3:
        return False
    A_np = np.zeros((m, 5))
    b_np = np.zeros(m)
    A: cython.double[:, ::1] = A_np
    b: cython.double[::1] = b_np
    V: cython.double[:, ::1] = work[0:5, 0:5]
    R: cython.double[:, ::1] = work[5:10, 0:5]
    sol: cython.double[::1] = work[10, 0:5]
    i: cython.int
    xn: cython.double
    yn: cython.double
    for i in range(n):
        xn = (uv[i, 0] - f[2]) / f[0]
        yn = (uv[i, 1] - f[3]) / f[1]
        A[i, 0] = xn * p_Q[i, 2] - p_Q[i, 0]
        A[i, 1] = xn * p_Q[i, 0] + p_Q[i, 2]
        A[i, 2] = -1.0
        A[i, 4] = xn
        A[n + i, 0] = yn * p_Q[i, 2]
        A[n + i, 1] = yn * p_Q[i, 0]
        A[n + i, 3] = -1.0
        A[n + i, 4] = yn
        b[n + i] = p_Q[i, 1]
    if lstsq(A, b, m, 5, R, V, sol) < 5:
        return False
    for i in range(5):
        if not math.isfinite(sol[i]):
            return False
    if math.hypot(sol[0], sol[1]) < 1e-9:
        return False
    out[0] = math.atan2(sol[1], sol[0])
    return True


def first_yaw(f: cython.const[cython.double][::1], p_Q: cython.const[cython.double][:, ::1],
              uv: cython.const[cython.double][:, ::1]) -> object:
    """The closed-form first yaw (rad), or None (pose.level_first_guess's contract)."""
    work_np = np.zeros((16, 5))
    out_np = np.zeros(1)
    if not _first_yaw(f, p_Q, uv, p_Q.shape[0], work_np, out_np):
        return None
    return float(out_np[0])


@cython.cfunc
@cython.exceptval(check=False)
def _seeds(yaw0: cython.double, has_prior: cython.bint, prior_yaw: cython.double,
           seeds: cython.double[4]) -> cython.int:
    """The distinct yaws to start from (the first guess, its mirror, zero and the prior),
    into seeds; returns how many."""
    candidates = cython.declare(cython.double[4])
    candidates[0] = yaw0
    candidates[1] = -yaw0
    candidates[2] = 0.0
    candidates[3] = prior_yaw
    n_candidates: cython.int = 4 if has_prior else 3
    n_seeds: cython.int = 0
    j: cython.int
    k: cython.int
    same: cython.bint
    for k in range(n_candidates):
        same = False
        for j in range(n_seeds):
            if math.fabs(candidates[k] - seeds[j]) < 0.03:
                same = True
        if not same:
            seeds[n_seeds] = candidates[k]
            n_seeds += 1
    return n_seeds


@cython.cfunc
@cython.exceptval(check=False)
def _seed_translations(f: cython.const[cython.double][::1],
                       p_Q: cython.const[cython.double][:, ::1],
                       uv: cython.const[cython.double][:, ::1], n: cython.int,
                       seeds: cython.double[4], n_seeds: cython.int,
                       X: cython.double[:, ::1]) -> cython.int:
    """Each seed's linear translation: the normal equations of
    x_n Z = X, y_n Z = Y with the rotation fixed (the matrix does not depend on the yaw).
    The seeds that put the cue ahead go into X's rows [yaw, tx, ty, tz]; returns how many."""
    fx: cython.double = f[0]
    fy: cython.double = f[1]
    cx: cython.double = f[2]
    cy: cython.double = f[3]
    M_np = np.zeros((3, 3))
    M: cython.double[:, ::1] = M_np
    rhs_np = np.zeros((3, 1))
    rhs: cython.double[:, ::1] = rhs_np  # the translation t, solved in place
    i: cython.int
    k: cython.int
    xn: cython.double
    yn: cython.double
    c: cython.double
    s: cython.double
    rx: cython.double
    rz: cython.double
    bx: cython.double
    by: cython.double
    sx: cython.double = 0.0
    sy: cython.double = 0.0
    sxy2: cython.double = 0.0
    for i in range(n):
        xn = (uv[i, 0] - cx) / fx
        yn = (uv[i, 1] - cy) / fy
        sx += xn
        sy += yn
        sxy2 += xn * xn + yn * yn
    n_ahead: cython.int = 0
    for k in range(n_seeds):
        c = math.cos(seeds[k])
        s = math.sin(seeds[k])
        rhs[0, 0] = 0.0
        rhs[1, 0] = 0.0
        rhs[2, 0] = 0.0
        for i in range(n):
            xn = (uv[i, 0] - cx) / fx
            yn = (uv[i, 1] - cy) / fy
            rx = c * p_Q[i, 0] - s * p_Q[i, 2]
            rz = s * p_Q[i, 0] + c * p_Q[i, 2]
            bx = xn * rz - rx
            by = yn * rz - p_Q[i, 1]
            rhs[0, 0] += bx
            rhs[1, 0] += by
            rhs[2, 0] += -xn * bx - yn * by
        M[0, 0] = n
        M[0, 1] = 0.0
        M[0, 2] = -sx
        M[1, 0] = 0.0
        M[1, 1] = n
        M[1, 2] = -sy
        M[2, 0] = -sx
        M[2, 1] = -sy
        M[2, 2] = sxy2
        if not solve(M, rhs, 3, 1):
            continue
        if rhs[2, 0] > 0:
            X[n_ahead, 0] = seeds[k]
            X[n_ahead, 1] = rhs[0, 0]
            X[n_ahead, 2] = rhs[1, 0]
            X[n_ahead, 3] = rhs[2, 0]
            n_ahead += 1
    return n_ahead


@cython.cfunc
@cython.exceptval(check=False)
def _fit_errors(f: cython.const[cython.double][::1], p_Q: cython.const[cython.double][:, ::1],
                uv: cython.const[cython.double][:, ::1], n: cython.int,
                x: cython.const[cython.double][::1], out: cython.double[::1]) -> cython.void:
    """The fit of pose x [yaw, tx, ty, tz] without the prior: out[4] its RMS and out[5]
    its largest point error (px)."""
    c: cython.double = math.cos(x[0])
    s: cython.double = math.sin(x[0])
    total: cython.double = 0.0
    largest: cython.double = 0.0
    du: cython.double
    dv: cython.double
    e2: cython.double
    iz: cython.double
    i: cython.int
    for i in range(n):
        iz = 1.0 / (s * p_Q[i, 0] + c * p_Q[i, 2] + x[3])
        du = f[0] * ((c * p_Q[i, 0] - s * p_Q[i, 2] + x[1]) * iz) + (f[2] - uv[i, 0])
        dv = f[1] * ((p_Q[i, 1] + x[2]) * iz) + (f[3] - uv[i, 1])
        e2 = du * du + dv * dv
        total += e2
        if e2 > largest:
            largest = e2
    out[4] = math.sqrt(total / n)
    out[5] = math.sqrt(largest)


def solve_level(f: cython.const[cython.double][::1], p_Q: cython.const[cython.double][:, ::1],
                uv: cython.const[cython.double][:, ::1], has_prior: cython.bint,
                prior_yaw: cython.double, prior_weight: cython.double,
                out: cython.double[::1]) -> cython.int:
    """The level camera's pose of the N points: f = [fx, fy, cx, cy]; prior_weight px/rad
    of the yaw prior (has_prior). Returns a status (OK, COLLINEAR, NO_FIRST_GUESS,
    NOT_AHEAD); on OK out (7) = [yaw, tx, ty, tz (t_C: p_C = Ry(yaw)^T p_Q + t), RMS
    reprojection error (px), largest point error (px), median nearest-neighbour spacing of
    uv (px)]."""
    n: cython.int = p_Q.shape[0]
    j: cython.int
    k: cython.int
    if _collinear(p_Q, n):
        return COLLINEAR
    work_np = np.zeros((16, 5))
    work: cython.double[:, ::1] = work_np
    if not _first_yaw(f, p_Q, uv, n, work, out):
        return NO_FIRST_GUESS
    seeds = cython.declare(cython.double[4])
    n_seeds: cython.int = _seeds(out[0], has_prior, prior_yaw, seeds)
    X_np = np.zeros((4, 4))
    X: cython.double[:, ::1] = X_np
    n_ahead: cython.int = _seed_translations(f, p_Q, uv, n, seeds, n_seeds, X)
    if n_ahead == 0:
        return NOT_AHEAD
    best: cython.int = 0
    best_cost: cython.double = 0.0
    cost: cython.double
    for k in range(n_ahead):
        cost = _refine(X[k], LM_FEW, f, p_Q, uv, n, has_prior, prior_yaw, prior_weight, work)
        if k == 0 or cost < best_cost:
            best = k
            best_cost = cost
    _refine(X[best], LM_FULL, f, p_Q, uv, n, has_prior, prior_yaw, prior_weight, work)
    _fit_errors(f, p_Q, uv, n, X[best], out)
    for j in range(4):
        out[j] = X[best, j]
    out[6] = _spacing(uv, n)
    return OK


@cython.cfunc
@cython.exceptval(check=False)
def _spacing(uv: cython.const[cython.double][:, ::1], n: cython.int) -> cython.double:
    """The median of each point's distance to its nearest neighbour
    (corner_detection.point_spacing_px)."""
    gaps_np = np.empty(n)
    gaps: cython.double[::1] = gaps_np
    i: cython.int
    j: cython.int
    d: cython.double
    nearest: cython.double
    key: cython.double
    for i in range(n):
        nearest = 1e300
        for j in range(n):
            if j != i:
                d = math.hypot(uv[i, 0] - uv[j, 0], uv[i, 1] - uv[j, 1])
                if d < nearest:
                    nearest = d
        gaps[i] = nearest
    # Insertion sort (a few dozen points).
    for i in range(1, n):
        key = gaps[i]
        j = i - 1
        while j >= 0 and gaps[j] > key:
            gaps[j + 1] = gaps[j]
            j -= 1
        gaps[j + 1] = key
    if n % 2 == 1:
        return gaps[n // 2]
    return 0.5 * (gaps[n // 2 - 1] + gaps[n // 2])
