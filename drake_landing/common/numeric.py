"""Scalar helpers for the outer loop's per-tick code (numpy's array functions cost
microseconds a call on a single number)."""

from __future__ import annotations


def clip(value: float, low: float, high: float) -> float:
    """``float(np.clip(value, low, high))`` for one number (NaN stays NaN)."""
    return float(min(max(value, low), high))
