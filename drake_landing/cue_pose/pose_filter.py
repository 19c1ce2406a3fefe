"""The paper's moving-average filter with outlier rejection, as a pure function of a state
array (so a Drake system can keep it in discrete state).

Each of the four quantities (fwd, side, vert, yaw) is filtered over a window of the last N
accepted samples. A new sample further than its band from the window's prediction is an
outlier: the prediction replaces it (the paper: "rejects that value and takes an average
value"). The filter is *active* once the window is full; the mode selector waits for that.
Until then samples pass through unfiltered.

Beyond the paper, the prediction is the window's least-squares line evaluated at the newest
sample (``trend=True``, the default), not the plain mean: a plain mean lags a closing UAV by
(N - 1) / 2 samples (0.9 m at 2 m/s and N = 10) and, with a fixed band, then rejects every
true sample. After ``max_rejections`` outliers in a row the window restarts from the current
sample, so a real jump (re-acquisition after a loss) is accepted rather than locked out.

Samples carry their capture times (in frames): with frames lost or late the trend is fitted
against when each sample was seen, not its place in the window, and evaluated at the time
asked for (the current frame: latency compensation). With every frame on time that is the
newest sample, as above.

State layout (``state_size(N)``): ``[count, rejections, samples (N x 4, oldest first),
times (N, frames)]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_landing.common import compiled
from drake_landing.cue_pose.settings import EstimatorConfig

_kernel = compiled.load("drake_landing.cue_pose.filter_kernel")
N_QUANTITIES = 4


def bands(params: EstimatorConfig) -> np.ndarray:
    """The outlier bands [fwd, side, vert (m), yaw (rad)] of the estimator section."""
    return np.array([params.band_fwd_m, params.band_side_m, params.band_vert_m,
                     math.radians(params.band_yaw_deg)])


def state_size(window: int) -> int:
    """The filter state's length for a window of N samples."""
    return 2 + (N_QUANTITIES + 1) * window


def initial_state(window: int) -> np.ndarray:
    """An empty filter state."""
    return np.zeros(state_size(window))


def _unpack(state: np.ndarray, window: int):
    end = 2 + N_QUANTITIES * window
    return (int(state[0]), int(state[1]), state[2:end].reshape(window, N_QUANTITIES),
            state[end:end + window])


def _prediction(samples: np.ndarray, trend: bool, degree: int = 1, times=None,
                t_eval: float | None = None) -> np.ndarray:
    """The window's mean, or its least-squares polynomial in time evaluated at t_eval
    (default: the newest sample). times None: one frame apart."""
    if not trend or len(samples) < degree + 2:
        return samples.mean(axis=0)
    if times is None:
        k = np.arange(len(samples), dtype=float)
    else:
        k = np.asarray(times, float) - times[-1] + (len(samples) - 1)
    at = k[-1] if t_eval is None else k[-1] + (t_eval - (times[-1] if times is not None
                                                         else k[-1]))
    # np.polyfit's least-squares polynomial, by its normal equations about the window's
    # mean time (well conditioned for a few frames), compiled.
    out = np.empty(samples.shape[1])
    if degree <= 3 and _kernel.trend(np.ascontiguousarray(k, float),
                                     np.ascontiguousarray(samples, float), degree,
                                     float(at), out):
        return out
    coefficients = np.polyfit(k, samples, degree)
    return np.array([np.polyval(coefficients[:, j], at) for j in range(samples.shape[1])])


@dataclass
class FilterOutput:
    """One step's filtered value, whether the window is full, and which samples were replaced."""
    value: np.ndarray  # (4,) filtered fwd, side, vert, yaw
    active: bool  # window full
    rejected: np.ndarray  # (4,) bool: which quantities were replaced by the prediction


def filter_step(state: np.ndarray, sample: np.ndarray, params: EstimatorConfig,
                t: float | None = None, t_eval: float | None = None
                ) -> tuple[np.ndarray, FilterOutput]:
    """Feeds one valid sample captured at frame t (None: one frame after the previous
    sample); returns the new state and the filtered value at frame t_eval (None: t). The
    compiled kernel's equations (:mod:`.filter_kernel`)."""
    n = params.filter_window
    state = np.ascontiguousarray(state, float)
    if t is None:
        t = state[1 + (N_QUANTITIES + 1) * n] + 1.0 if state[0] else 0.0
    if t_eval is None:
        t_eval = t
    new_state, result = np.empty(state_size(n)), np.empty(2 * N_QUANTITIES + 1)
    _kernel.filter_step(state, np.ascontiguousarray(sample, float), n, bands(params),
                        params.filter_trend, params.filter_trend_degree,
                        params.max_filter_rejections, float(t), float(t_eval), new_state,
                        result)
    return new_state, FilterOutput(result[:N_QUANTITIES], bool(result[N_QUANTITIES]),
                                   result[N_QUANTITIES + 1:] > 0.5)


def predict(state: np.ndarray, params: EstimatorConfig, t_eval: float) -> np.ndarray | None:
    """The window's trend at frame t_eval without a new sample (a frame that never came):
    None unless the filter is active."""
    n = params.filter_window
    count, _, window, times = _unpack(state, n)
    if count < n:
        return None
    return _prediction(window, params.filter_trend, params.filter_trend_degree, times, t_eval)


def fir_taps(window: int, trend: bool = True, trend_degree: int = 1) -> np.ndarray:
    """The filter's output (window full, no outlier) as weights on the window, oldest
    first: the prediction is linear in the samples, so feeding it unit samples gives the
    taps of the FIR it is (for the frequency-domain analysis)."""
    eye = np.eye(window)
    return np.array([_prediction(eye[:, [j]], trend, trend_degree)[0] for j in range(window)])
