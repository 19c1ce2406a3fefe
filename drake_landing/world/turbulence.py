"""Dryden turbulence (MIL-F-8785C, the low-altitude form): pure functions, no Drake systems.

The turbulence is a frozen random field swept past the UAV at its mean airspeed V, so its
time history has the Dryden spectra::

    H_u(s) = sigma_u sqrt(2 L_u / (pi V)) / (1 + (L_u / V) s)
    H_v(s) = sigma_v sqrt(L_v / (pi V)) (1 + sqrt(3) (L_v / V) s) / (1 + (L_v / V) s)^2

(w like v with L_w, sigma_w), u along the mean airspeed, v across it, w up. Low altitude
(h below 1000 ft, in feet): L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2, and
sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4. The specification starts at h =
10 ft; a UAV landing on a deck flies lower, so h is held at that floor (the scale lengths
and the intensity ratio of 10 ft: L_u = 26 m, L_w = 3 m, sigma_w = 0.51 sigma_u).

Each axis is the shaping filter's state space driven by white noise, sampled exactly at a
fixed step (a zero-order hold of the noise: the discrete covariance of each step from Van
Loan's method), and scaled so that its stationary standard deviation is exactly sigma.
"""

from __future__ import annotations

import math

import numpy as np

FT_PER_M = 3.28084
MIN_ALTITUDE_FT = 10.0  # the specification's floor of the low-altitude model
MIN_AIRSPEED_MPS = 1.0  # below it the frozen field would barely change: hold this


def scale_lengths_m(altitude_m: float) -> tuple[float, float, float]:
    """(L_u, L_v, L_w) in m at this altitude (held at 10 ft and above)."""
    h_ft = max(altitude_m * FT_PER_M, MIN_ALTITUDE_FT)
    horizontal = h_ft / (0.177 + 0.000823 * h_ft) ** 1.2
    return horizontal / FT_PER_M, horizontal / FT_PER_M, h_ft / FT_PER_M


def vertical_intensity_ratio(altitude_m: float) -> float:
    """sigma_w / sigma_u at this altitude (held at 10 ft and above)."""
    h_ft = max(altitude_m * FT_PER_M, MIN_ALTITUDE_FT)
    return (0.177 + 0.000823 * h_ft) ** 0.4


def shaping_filter(length_m: float, airspeed_mps: float, second_order: bool
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C) of the Dryden filter of unit intensity: u's first-order, v's and w's
    second-order (a double pole at V / L and a zero at V / (sqrt(3) L))."""
    a = max(airspeed_mps, MIN_AIRSPEED_MPS) / length_m  # the pole, 1/s
    if not second_order:
        return np.array([[-a]]), np.array([[1.0]]), np.array([[1.0]])
    # (1 + sqrt(3) s / a) / (1 + s / a)^2 = a (a + sqrt(3) s) / (s + a)^2, controllable form.
    A = np.array([[0.0, 1.0], [-a * a, -2.0 * a]])
    B = np.array([[0.0], [1.0]])
    C = np.array([[a * a, math.sqrt(3.0) * a]])
    return A, B, C


def sample_axis(length_m: float, airspeed_mps: float, sigma: float, second_order: bool,
                step_s: float, n: int, rng: np.random.Generator) -> np.ndarray:
    """n samples, step_s apart, of one axis: stationary from the first (the filter's state
    drawn from its stationary covariance), standard deviation sigma."""
    import scipy.linalg  # on first use: SciPy costs a run without turbulence 0.2 s to import
    A, B, C = shaping_filter(length_m, airspeed_mps, second_order)
    k = A.shape[0]
    # Van Loan: the exact discretization of dx = A x dt + B dW (unit white noise).
    M = np.zeros((2 * k, 2 * k))
    M[:k, :k], M[:k, k:], M[k:, k:] = -A, B @ B.T, A.T
    E = scipy.linalg.expm(M * step_s)
    Ad = E[k:, k:].T
    Qd = Ad @ E[:k, k:]
    Qd = (Qd + Qd.T) / 2
    P = scipy.linalg.solve_discrete_lyapunov(Ad, Qd)  # the stationary state covariance
    scale = sigma / math.sqrt((C @ P @ C.T).item())
    L = np.linalg.cholesky(Qd + 1e-18 * np.eye(k))
    x = np.linalg.cholesky(P + 1e-18 * np.eye(k)) @ rng.standard_normal(k)
    out = np.empty(n)
    for i in range(n):
        out[i] = (C @ x).item()
        x = Ad @ x + L @ rng.standard_normal(k)
    return scale * out


def dryden_series(sigma_u: float, airspeed_mps: float, altitude_m: float, step_s: float,
                  n: int, seed: int) -> np.ndarray:
    """(n, 3) turbulence velocities [u, v, w] (m/s), step_s apart, seeded: u along the mean
    airspeed, v across it (to the left), w up."""
    rng = np.random.default_rng([seed, 0x44525944])  # "DRYD"
    L_u, L_v, L_w = scale_lengths_m(altitude_m)
    sigma_w = sigma_u * vertical_intensity_ratio(altitude_m)
    return np.column_stack([
        sample_axis(L_u, airspeed_mps, sigma_u, False, step_s, n, rng),
        sample_axis(L_v, airspeed_mps, sigma_u, True, step_s, n, rng),
        sample_axis(L_w, airspeed_mps, sigma_w, True, step_s, n, rng)])


def dryden_psd(omega: np.ndarray, sigma: float, length_m: float, airspeed_mps: float,
               second_order: bool) -> np.ndarray:
    """The Dryden power spectral density (one-sided, over omega in rad/s, integrating to
    sigma^2): what a long record of sample_axis shows."""
    V = max(airspeed_mps, MIN_AIRSPEED_MPS)
    x = length_m * omega / V
    if not second_order:
        return sigma**2 * 2 * length_m / (math.pi * V) / (1 + x**2)
    return sigma**2 * length_m / (math.pi * V) * (1 + 3 * x**2) / (1 + x**2) ** 2
