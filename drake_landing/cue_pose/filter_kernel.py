# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The moving-window filter's numeric core compiled: the window's trend (np.polyfit's
least-squares polynomial) and :func:`drake_landing.cue_pose.pose_filter.filter_step` on
its state layout: the filter's one implementation.

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`).
"""

import cython
import numpy as np
from cython.cimports.libc import math

if cython.compiled:
    from cython.cimports.drake_landing.common.linalg_kernel import solve
else:  # the interpreter runs this source: the shared linear algebra's source too
    from drake_landing.common.compiled import shared_source
    solve = shared_source("drake_landing.common.linalg_kernel").solve


@cython.cfunc
@cython.exceptval(check=False)
def _trend(k: cython.const[cython.double][::1], samples: cython.const[cython.double][:, ::1],
          degree: cython.int, at: cython.double, out: cython.double[::1]) -> cython.bint:
    """The least-squares polynomial of the given degree (<= 3) through samples (n, q) at
    times k (n), evaluated at `at`, into out (q): np.polyfit's fit, by its normal
    equations about the mean time. False if they are singular."""
    n: cython.int = k.shape[0]
    q: cython.int = samples.shape[1]
    m: cython.int = degree + 1
    i: cython.int
    j: cython.int
    r: cython.int
    centre: cython.double = 0.0
    for i in range(n):
        centre += k[i]
    centre /= n
    moments = cython.declare(cython.double[7])  # sum of (k - centre)^p, p = 0 .. 6
    for j in range(2 * m - 1):
        moments[j] = 0.0
    d: cython.double
    power: cython.double
    normal_np = np.zeros((4, 4))
    rhs_np = np.zeros((4, q))
    normal: cython.double[:, ::1] = normal_np
    rhs: cython.double[:, ::1] = rhs_np
    for i in range(n):
        d = k[i] - centre
        power = 1.0
        for j in range(2 * m - 1):
            moments[j] += power
            if j < m:
                for r in range(q):
                    rhs[j, r] += power * samples[i, r]
            power *= d
    for i in range(m):
        for j in range(m):
            normal[i, j] = moments[i + j]
    if not solve(normal, rhs, m, q):
        return False
    d = at - centre
    for r in range(q):
        out[r] = 0.0
        power = 1.0
        for j in range(m):
            out[r] += rhs[j, r] * power
            power *= d
    return True


def trend(k: cython.const[cython.double][::1],
          samples: cython.const[cython.double][:, ::1], degree: cython.int,
          at: cython.double, out: cython.double[::1]) -> cython.bint:
    """The least-squares polynomial of the given degree (<= 3) through samples (n, q) at
    times k (n), evaluated at `at`, into out (q): np.polyfit's fit, by its normal
    equations about the mean time. False if they are singular."""
    return _trend(k, samples, degree, at, out)


@cython.cfunc
@cython.exceptval(check=False)
def _window_value(window: cython.const[cython.double][:, ::1],
                  times: cython.const[cython.double][::1], first: cython.int,
                  use_trend: cython.bint, degree: cython.int, t_eval: cython.double,
                  k_work: cython.double[::1], out: cython.double[::1]) -> cython.void:
    """pose_filter._prediction of the window's rows first.. (times in frames) at t_eval:
    the rows' mean, or their trend once there are degree + 2 of them."""
    n: cython.int = window.shape[0]
    m: cython.int = n - first
    i: cython.int
    j: cython.int
    if not use_trend or m < degree + 2:
        for j in range(4):
            out[j] = 0.0
            for i in range(first, n):
                out[j] += window[i, j]
            out[j] = out[j] / m
        return
    last: cython.double = times[n - 1]
    for i in range(m):
        k_work[i] = times[first + i] - last + (m - 1)
    at: cython.double = k_work[m - 1] + (t_eval - last)
    if not _trend(k_work[:m], window[first:], degree, at, out):
        # Repeated capture times fix no trend: the rows' mean.
        _window_value(window, times, first, False, degree, t_eval, k_work, out)


@cython.cfunc
@cython.exceptval(check=False)
def _restart(sample: cython.const[cython.double][::1], n: cython.int, t: cython.double,
             new_state: cython.double[::1], result: cython.double[::1]) -> cython.void:
    """Persistent disagreement: the filter restarts from this sample (inactive)."""
    i: cython.int
    j: cython.int
    for i in range(2 + 5 * n):
        new_state[i] = 0.0
    new_state[0] = 1.0
    for j in range(4):
        new_state[2 + 4 * (n - 1) + j] = sample[j]
        result[j] = sample[j]
        result[5 + j] = 0.0
    new_state[2 + 4 * n + n - 1] = t
    result[4] = 0.0


@cython.cfunc
@cython.exceptval(check=False)
def _store_window(window: cython.const[cython.double][:, ::1],
                  times: cython.const[cython.double][::1], n: cython.int,
                  new_state: cython.double[::1]) -> cython.void:
    """The window's samples and times into the state layout."""
    i: cython.int
    j: cython.int
    for i in range(n):
        new_state[2 + 4 * n + i] = times[i]
        for j in range(4):
            new_state[2 + 4 * i + j] = window[i, j]


def filter_step(state: cython.const[cython.double][::1],
                sample: cython.const[cython.double][::1], window_size: cython.int,
                bands: cython.const[cython.double][::1], use_trend: cython.bint,
                degree: cython.int, max_rejections: cython.int, t: cython.double,
                t_eval: cython.double, new_state: cython.double[::1],
                result: cython.double[::1]):
    """pose_filter.filter_step on its state layout ([count, rejections, samples (N x 4,
    oldest first), times (N)]): new_state, and result (9) = [value (4), active,
    rejected (4)]."""
    n: cython.int = window_size
    count: cython.int = cython.cast(cython.int, state[0])
    rejections: cython.int = cython.cast(cython.int, state[1])
    i: cython.int
    j: cython.int
    any_rejected: cython.bint = False
    base: cython.int = 2
    tbase: cython.int = 2 + 4 * n
    window_np = np.empty((n, 4))
    window: cython.double[:, ::1] = window_np
    times_np = np.empty(n)
    times: cython.double[::1] = times_np
    k_np = np.empty(n)
    k_work: cython.double[::1] = k_np
    predicted = cython.declare(cython.double[4])
    pred_np = np.empty(4)  # the window's value (mean or trend)
    pred: cython.double[::1] = pred_np
    value = cython.declare(cython.double[4])
    for i in range(n):
        times[i] = state[tbase + i]
        for j in range(4):
            window[i, j] = state[base + 4 * i + j]
    for j in range(4):
        value[j] = sample[j]
        result[5 + j] = 0.0
    if count == n:
        # The sample against the window's value a frame before it.
        _window_value(window, times, n - count, use_trend, degree, t - 1.0, k_work, pred)
        for j in range(4):
            predicted[j] = pred[j]
            if math.fabs(sample[j] - predicted[j]) > bands[j]:
                result[5 + j] = 1.0
                any_rejected = True
        if any_rejected:
            rejections += 1
            if rejections > max_rejections:
                _restart(sample, n, t, new_state, result)
                return
            for j in range(4):
                if result[5 + j] > 0.5:
                    value[j] = predicted[j]
        else:
            rejections = 0
    for i in range(n - 1):
        times[i] = times[i + 1]
        for j in range(4):
            window[i, j] = window[i + 1, j]
    times[n - 1] = t
    for j in range(4):
        window[n - 1, j] = value[j]
    count = min(count + 1, n)
    active: cython.bint = count == n
    if active:
        _window_value(window, times, 0, use_trend, degree, t_eval, k_work, pred)
        for j in range(4):
            result[j] = pred[j]
    else:
        for j in range(4):
            result[j] = value[j]
    result[4] = 1.0 if active else 0.0
    new_state[0] = count
    new_state[1] = rejections
    _store_window(window, times, n, new_state)
