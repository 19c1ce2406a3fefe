"""Scalar helpers for the per-tick and per-frame code (numpy's array functions cost
microseconds a call on a single number or a few)."""

from __future__ import annotations

import numpy as np


def clip(value: float, low: float, high: float) -> float:
    """``float(np.clip(value, low, high))`` for one number (NaN stays NaN)."""
    return float(min(max(value, low), high))


def median_1d(values: np.ndarray) -> float:
    """np.median of a short 1-D array without its general machinery (a tenth of the time
    on the detector's few samples)."""
    v = np.sort(values)
    n = len(v)
    return float(0.5 * (v[(n - 1) // 2] + v[n // 2]))
