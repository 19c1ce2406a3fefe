"""Dryden turbulence (MIL-F-8785C, low altitude): the sampled series has the specified
intensity, correlation and spectrum; it is seeded; the Wind system adds it to the steady
wind; and a landing flies through it."""

import math

import numpy as np
import pytest
from scipy.signal import welch

from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.run import run_landing
from drake_landing.world.settings import WindConfig
from drake_landing.world.turbulence import (
    dryden_psd,
    dryden_series,
    sample_axis,
    scale_lengths_m,
    vertical_intensity_ratio,
)
from drake_landing.world.wind import Wind

STEP_S, N = 0.01, 400_000  # a 4000 s record


def test_the_low_altitude_scale_lengths_and_intensity_ratio():
    # At the model's 10 ft floor: L_w = h, L_u = h / (0.177 + 0.000823 h)^1.2.
    L_u, L_v, L_w = scale_lengths_m(1.0)
    assert L_w == pytest.approx(10 / 3.28084)
    assert L_u == L_v == pytest.approx(10 / (0.177 + 0.00823) ** 1.2 / 3.28084)
    assert vertical_intensity_ratio(1.0) == pytest.approx((0.177 + 0.00823) ** 0.4)
    assert scale_lengths_m(100.0)[2] == pytest.approx(100.0)  # above the floor: L_w = h


@pytest.mark.parametrize("second_order", [False, True])
@pytest.mark.slow
def test_a_sampled_axis_has_the_dryden_intensity_correlation_and_spectrum(second_order):
    L, V, sigma = 23.0, 5.0, 1.5
    x = sample_axis(L, V, sigma, second_order, STEP_S, N, np.random.default_rng(3))
    assert x.std() == pytest.approx(sigma, rel=0.05)
    lag = int(round(L / V / STEP_S))
    rho = np.corrcoef(x[:-lag], x[lag:])[0, 1]
    # rho(L / V): exp(-1) for u's first-order filter, exp(-1) / 2 for v's and w's.
    assert rho == pytest.approx(math.exp(-1) / (2 if second_order else 1), abs=0.04)
    f, psd = welch(x, fs=1 / STEP_S, nperseg=32768)
    reference = dryden_psd(2 * np.pi * f, sigma, L, V, second_order) * 2 * np.pi  # per Hz
    for low, high in ((0.1, 0.5), (0.5, 2.0), (2.0, 8.0)):
        band = (f >= low) & (f < high)
        ratio = np.trapezoid(psd[band], f[band]) / np.trapezoid(reference[band], f[band])
        assert ratio == pytest.approx(1.0, abs=0.12), (low, high)


@pytest.mark.slow
def test_the_series_is_seeded_and_the_vertical_is_weaker():
    a = dryden_series(1.0, 4.0, 1.0, STEP_S, 3000, seed=7)
    assert np.array_equal(a, dryden_series(1.0, 4.0, 1.0, STEP_S, 3000, seed=7))
    assert not np.allclose(a, dryden_series(1.0, 4.0, 1.0, STEP_S, 3000, seed=8))
    long = dryden_series(1.0, 4.0, 1.0, STEP_S, 200_000, seed=1)
    np.testing.assert_allclose(long.std(axis=0), [1.0, 1.0, vertical_intensity_ratio(1.0)],
                               rtol=0.1)


def test_the_wind_system_adds_turbulence_along_the_airspeed():
    config = WindConfig(speed_mps=2.0, direction_deg=90.0, turbulence="dryden",
                        turbulence_intensity_mps=1.0)
    wind = Wind(config, 20.0, seed=0, airspeed_mps=4.0, airspeed_heading_rad=math.pi / 2)
    context = wind.CreateDefaultContext()
    samples = []
    for t in np.arange(0.0, 20.0, 0.05):
        context.SetTime(t)
        samples.append(wind.wind_velocity_output_port().Eval(context))
    samples = np.array(samples)
    # The steady part towards +y (90 deg); u, the strongest, along the airspeed (+y too).
    turbulence = samples - [0.0, 2.0, 0.0]
    assert np.allclose(turbulence, [wind.turbulence_at(t) for t in np.arange(0.0, 20.0, 0.05)])
    assert np.all(np.abs(turbulence).max(axis=0) > 0.05)
    steady = Wind(WindConfig(speed_mps=2.0, direction_deg=90.0), 20.0, seed=0)
    c = steady.CreateDefaultContext()
    np.testing.assert_allclose(steady.wind_velocity_output_port().Eval(c), [0.0, 2.0, 0.0],
                               atol=1e-12)


def test_bad_turbulence_settings_are_one_line_errors():
    with pytest.raises(ConfigError, match=r"^wind\.turbulence: must be one of none, dryden"):
        load_scenario(None, ["wind.turbulence: von_karman"])
    with pytest.raises(ConfigError, match=r"^wind\.turbulence_intensity_mps: must be >= 0"):
        load_scenario(None, ["wind.turbulence: dryden", "wind.turbulence_intensity_mps: -1"])


def test_a_landing_flies_through_dryden_turbulence(tmp_path):
    calm = load_scenario(None, ["camera.kind: keypoints"])
    rough = load_scenario(None, ["camera.kind: keypoints", "wind.turbulence: dryden",
                                 "wind.turbulence_intensity_mps: 1.0"])
    a = run_landing(calm, tmp_path / "calm", figures=False, quiet=True)
    b = run_landing(rough, tmp_path / "rough", figures=False, quiet=True)
    assert a["landed"] and b["landed"]
    assert b["landing_error_m"] != a["landing_error_m"]  # the air moved the UAV
