"""Deck-motion prediction a few seconds ahead from the UAV's own samples of it (pure numpy).

An autoregressive model of the sampled motion (the deck's heave, or its roll or pitch where
they are seen), fitted online by recursive least squares with exponential forgetting, as
ship-motion predictors have been since Yumori (1981, "Real time prediction of ship response
to ocean waves using time series analysis", OCEANS 81) and Broome (1998, "Application of
ship motion prediction I", Trans. IMarE 110); the forecast iterates the model, and its
standard deviation is the residuals' carried through the model's impulse response (Box and
Jenkins, *Time Series Analysis*, ch. 5): the confidence grows with the horizon as the
forecast loses the sea's phase.
"""

from __future__ import annotations

import math

import numpy as np


class ArPredictor:
    """AR(order) predictor of one signal sampled every step_s, fitted online. The defaults
    (30 coefficients 0.2 s apart: 6 s of the past, two encounter periods of a small ship)
    are where longer pasts and memories stopped helping on the sea model
    (``analysis/deck_prediction.py``).

    ``update(y)`` takes each new sample (in time order); ``forecast(steps)`` gives the next
    steps samples' expected values and standard deviations. The fit forgets with time
    constant ``memory_s`` (RLS forgetting factor exp(-step_s / memory_s)), so it follows
    a sea state or a heading that changes; ``ready`` says whether it has seen enough
    (``warmup_s``) to be used."""

    def __init__(self, step_s: float = 0.2, order: int = 30, memory_s: float = 120.0,
                 warmup_s: float = 20.0):
        if not (step_s > 0 and order >= 1 and memory_s > step_s and warmup_s >= 0):
            raise ValueError(f"ArPredictor: step_s > 0, order >= 1, memory_s > step_s and "
                             f"warmup_s >= 0 (got {step_s}, {order}, {memory_s}, {warmup_s})")
        self.step_s, self.order = step_s, order
        self._forget = math.exp(-step_s / memory_s)
        self._warmup = int(math.ceil(warmup_s / step_s))
        self.coefficients = np.zeros(order)  # a_1 .. a_p: y_k = sum a_i y_(k-i) + e_k
        self._P = np.eye(order) * 1e3  # the coefficients' (scaled) covariance
        self._past = np.zeros(order)  # y_(k-1) .. y_(k-p)
        self._residual_var = 0.0
        self._weight = 0.0  # the forgetting-weighted count of residuals
        self.samples = 0

    @property
    def ready(self) -> bool:
        return self.samples >= max(self._warmup, 2 * self.order)

    def update(self, y: float) -> float:
        """Fits the model to the new sample y; returns its one-step prediction error."""
        phi = self._past
        error = float(y - self.coefficients @ phi)
        if self.samples >= self.order:
            P_phi = self._P @ phi
            gain = P_phi / (self._forget + phi @ P_phi)
            self.coefficients = self.coefficients + gain * error
            self._P = (self._P - np.outer(gain, P_phi)) / self._forget
            self._weight = self._forget * self._weight + 1.0
            self._residual_var += (error * error - self._residual_var) / self._weight
        self._past = np.r_[y, phi[:-1]]
        self.samples += 1
        return error

    def forecast(self, steps: int) -> tuple[np.ndarray, np.ndarray]:
        """(mean, std) of the next steps samples (steps,), from the samples so far."""
        a, p = self.coefficients, self.order
        history = list(self._past[::-1])  # oldest first
        mean = np.empty(steps)
        for k in range(steps):
            mean[k] = float(a @ np.asarray(history[-1:-p - 1:-1]))
            history.append(mean[k])
        # psi_j: the impulse response (psi_0 = 1, psi_j = sum_i a_i psi_(j-i)).
        psi = np.zeros(steps)
        psi[0] = 1.0
        for j in range(1, steps):
            psi[j] = sum(a[i - 1] * psi[j - i] for i in range(1, min(j, p) + 1))
        std = np.sqrt(self._residual_var * np.cumsum(psi * psi))
        return mean, std
