# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
# cython: initializedcheck=False
"""The wind's equations, written once: a steady air velocity, 1-cosine gusts and a
turbulence series interpolated, at a time. The compiled flight cimports them and the
``Wind`` system calls them.

A Cython module in pure-Python mode (:mod:`drake_landing.common.compiled`). ``wind`` is
:func:`pack_wind`'s array; ``gusts`` (G,): the gusts' start times (s), ascending;
``turbulence`` (n, 3): world m/s every ``wind[W_TURBULENCE_STEP]`` s (n < 2: none).
"""

import cython
import numpy as np
from cython.cimports.libc import math

PI = cython.declare(cython.double, 3.141592653589793)
# the wind array
W_DIRECTION = cython.declare(cython.int, 0)  # 3: unit vector it blows towards (world)
W_SPEED = cython.declare(cython.int, 3)  # steady speed (m/s)
W_GUST_AMPLITUDE = cython.declare(cython.int, 4)
W_GUST_LENGTH = cython.declare(cython.int, 5)  # s
W_TURBULENCE_STEP = cython.declare(cython.int, 6)  # s
W_SIZE = cython.declare(cython.int, 7)


@cython.ccall
@cython.exceptval(check=False)
def wind_at(t: cython.double, wind: cython.const[cython.double][::1],
             gusts: cython.const[cython.double][::1],
             turbulence: cython.const[cython.double][:, ::1],
             out: cython.double[::1]) -> cython.void:
    """The air's velocity (world, m/s) at t into out (3): the steady wind along its
    direction, each gust's 1-cosine profile (A / 2) (1 - cos(2 pi (t - t0) / L)) for
    t0 <= t < t0 + L (the discrete gust of MIL-F-8785C, in time), and the turbulence
    series interpolated."""
    speed: cython.double = wind[W_SPEED]
    length: cython.double = wind[W_GUST_LENGTH]
    i: cython.Py_ssize_t
    t0: cython.double
    for i in range(gusts.shape[0]):
        t0 = gusts[i]
        if t0 <= t and t < t0 + length:
            speed += 0.5 * wind[W_GUST_AMPLITUDE] * (1 - math.cos(2 * PI * (t - t0) / length))
        elif t0 > t:
            break
    n: cython.Py_ssize_t = turbulence.shape[0]
    x: cython.double
    f: cython.double
    k: cython.Py_ssize_t
    j: cython.Py_ssize_t
    for j in range(3):
        out[j] = speed * wind[W_DIRECTION + j]
    if n > 1:
        x = min(max(t / wind[W_TURBULENCE_STEP], 0.0), n - 1.000001)
        k = cython.cast(cython.Py_ssize_t, x)
        f = x - k
        for j in range(3):
            out[j] = out[j] + (turbulence[k, j] + f * (turbulence[k + 1, j]
                                                        - turbulence[k, j]))


def pack_wind(direction, speed_mps, gust_amplitude_mps, gust_length_s,
              turbulence_step_s) -> np.ndarray:
    """The ``wind`` array: the unit direction it blows towards (3, world), the steady speed,
    the gusts' amplitude and length, the turbulence series' step."""
    w = np.zeros(W_SIZE)
    w[W_DIRECTION:W_DIRECTION + 3] = direction
    w[W_SPEED] = speed_mps
    w[W_GUST_AMPLITUDE] = gust_amplitude_mps
    w[W_GUST_LENGTH] = gust_length_s
    w[W_TURBULENCE_STEP] = turbulence_step_s
    return w
