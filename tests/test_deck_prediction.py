"""The deck-motion predictor (drake_landing.estimation.deck_prediction): the recursive least
squares fit recovers a known autoregressive process, its forecast's spread is the closed
form's and covers the truth as it says, a sinusoid is predicted exactly, and on the sea model
the deck is predictable about a second ahead and not three."""

import math

import numpy as np
import pytest

from drake_landing.common import paths
from drake_landing.estimation.deck_prediction import ArPredictor
from drake_landing.scenario.loading import load_scenario
from drake_landing.studies.ship import prediction_error

A1, A2, SIGMA = 1.6, -0.8, 0.1  # a resonant AR(2): poles at radius 0.89


def _ar2(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    y = np.zeros(n)
    for k in range(2, n):
        y[k] = A1 * y[k - 1] + A2 * y[k - 2] + rng.normal(0.0, SIGMA)
    return y


def test_it_recovers_a_known_autoregressive_process():
    predictor = ArPredictor(step_s=0.1, order=2, memory_s=1e4, warmup_s=0.0)
    for y in _ar2(4000):
        predictor.update(y)
    np.testing.assert_allclose(predictor.coefficients, [A1, A2], atol=0.02)
    _, std = predictor.forecast(3)
    # One step ahead: the innovations' spread; then sigma^2 (1 + psi_1^2 + ...).
    assert std[0] == pytest.approx(SIGMA, rel=0.05)
    psi1, psi2 = A1, A1 * A1 + A2
    assert std[1] == pytest.approx(SIGMA * math.sqrt(1 + psi1**2), rel=0.06)
    assert std[2] == pytest.approx(SIGMA * math.sqrt(1 + psi1**2 + psi2**2), rel=0.06)


def test_its_two_sigma_band_holds_the_truth_as_often_as_it_says():
    y = _ar2(6000, seed=1)
    predictor = ArPredictor(step_s=0.1, order=2, memory_s=1e4, warmup_s=0.0)
    inside = {1: [], 5: []}
    for k in range(len(y) - 5):
        predictor.update(y[k])
        if k > 500:
            mean, std = predictor.forecast(5)
            for h in inside:
                inside[h].append(abs(mean[h - 1] - y[k + h]) <= 2 * std[h - 1])
    for h, hits in inside.items():
        assert np.mean(hits) == pytest.approx(0.954, abs=0.015), h


def test_a_sinusoid_is_predicted_exactly():
    t = np.arange(0.0, 60.0, 0.2)
    y = np.sin(2 * math.pi * t / 2.7 + 0.3)
    predictor = ArPredictor()
    for value in y[:200]:
        predictor.update(value)
    mean, _ = predictor.forecast(15)  # 3 s ahead
    np.testing.assert_allclose(mean, y[200:215], atol=1e-3)


def test_on_the_sea_model_the_deck_is_predictable_a_second_ahead_not_three():
    """Sea state 5 at 5 m/s, the pad's heave with 2 cm of measurement noise (measured, 10
    seeds: 0.42 of its spread at 1 s against persistence's 1.79, 1.02 at 3 s)."""
    scenario = load_scenario(paths.scenario_path("ship_ss4_5mps"), ["platform.sea_state: 5"])
    table = prediction_error(scenario, (1.0, 3.0), seeds=2, duration_s=120.0)
    one, three = table["pad_heave_m"]["horizons"]
    assert one["error_rel"] < 0.5 and one["persistence_rel"] > 3 * one["error_rel"]
    assert three["error_rel"] > 0.9  # no better than the mean height: the horizon's end
    for signal in table.values():  # a band that holds the truth at least as said
        assert all(h["within_2_sigma"] >= 0.94 for h in signal["horizons"])


@pytest.mark.parametrize("kwargs", [{"step_s": 0.0}, {"order": 0}, {"memory_s": 0.1},
                                    {"warmup_s": -1.0}])
def test_bad_settings_are_one_line_errors(kwargs):
    with pytest.raises(ValueError, match="^ArPredictor: "):
        ArPredictor(**kwargs)
