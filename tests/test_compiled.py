"""The compiled kernels against what they replace: the compiled flight lands where the
continuous reference (UavPlant, Autopilot, Wind, LandingMonitor under Drake's integrator)
lands on every shipped scenario; each kernel gives its numpy reference's numbers; the same
sources run uncompiled (DRAKE_LANDING_PURE_PYTHON=1) give the compiled run's landing."""

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from drake_landing.camera.camera_model import project
from drake_landing.cli.simulate import main as simulate
from drake_landing.common import compiled, paths
from drake_landing.common.settings import ConfigError
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose import pose_filter
from drake_landing.estimation import relative_state as rs
from drake_landing.estimation.relative_state_estimator import RelativeStateSetup
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.diagram import build_landing_diagram, make_simulator

SHIPPED = sorted(p.stem for p in paths.scenarios_dir().glob("*.yaml"))
QUICK = ["straight_2mps", "ship_ss4_5mps"]


def _land(tmp_path, name, inner_loop, extra=()):
    out = tmp_path / f"{name}_{inner_loop}"
    sets = sum((["--set", s] for s in ["camera.kind: keypoints", f"inner_loop: {inner_loop}",
                                        *extra]), [])
    assert simulate(["--scenario", name, *sets, "--output", str(out), "--quiet",
                     "--no-figures"]) == 0
    return json.loads((out / "result.json").read_text())


def _assert_same_landing(fast, reference, tolerance_m=1e-3):
    assert fast["termination"] == reference["termination"] == "touchdown"
    assert fast["touchdown_surface"] == reference["touchdown_surface"]
    assert fast["landed"] == reference["landed"]
    for key in ("landing_error_forward_m", "landing_error_side_m"):
        assert fast[key] == pytest.approx(reference[key], abs=tolerance_m), key
    assert fast["touchdown_time_s"] == pytest.approx(reference["touchdown_time_s"], abs=1e-3)
    assert [m["mode"] for m in fast["modes"]] == [m["mode"] for m in reference["modes"]]


@pytest.mark.parametrize("name", [pytest.param(n, marks=[] if n in QUICK else [
    pytest.mark.slow]) for n in SHIPPED])
def test_the_compiled_flight_lands_where_the_reference_does(tmp_path, name):
    """Within 1 mm on every shipped scenario (measured: within 2e-8 m and 3e-9 s: the same
    integration, the same witness isolation)."""
    _assert_same_landing(_land(tmp_path, name, "compiled"),
                         _land(tmp_path, name, "continuous"))


@pytest.mark.slow
def test_the_compiled_flight_flies_wind_gusts_and_turbulence_as_the_reference(tmp_path):
    weather = ["wind.speed_mps: 3.0", "wind.gust_amplitude_mps: 2.0",
               "wind.turbulence: dryden", "wind.turbulence_intensity_mps: 1.0", "seed: 4"]
    _assert_same_landing(_land(tmp_path, "circle_1mps", "compiled", weather),
                         _land(tmp_path, "circle_1mps", "continuous", weather))


@pytest.mark.slow
def test_the_uav_state_between_ticks_is_the_references():
    """Between two ticks the flight re-integrates from the step before (as Drake's
    integrator ends a step at an AdvanceTo boundary): the state at any time equals the
    continuous plant's advanced to that time."""
    states = {"compiled": [], "continuous": []}
    for t in (1.0, 1.013, 2.55, 3.0777):
        for inner_loop, seen in states.items():
            s = load_scenario(paths.scenario_path("straight_2mps"),
                              ["camera.kind: keypoints", f"inner_loop: {inner_loop}"])
            landing = build_landing_diagram(s)
            simulator = make_simulator(landing, s)
            simulator.AdvanceTo(t)
            seen.append(landing.uav_state(simulator.get_context()).copy())
    np.testing.assert_allclose(states["compiled"], states["continuous"], atol=1e-9)
    assert states["compiled"][2][2] > 0.3  # airborne: the comparison is of a flight


def test_a_compiled_inner_loop_needs_fixed_runge_kutta3_steps():
    with pytest.raises(ConfigError, match="inner_loop: compiled steps fixed runge_kutta3"):
        load_scenario(None, ["inner_loop: compiled", "simulator.use_error_control: true"])
    with pytest.raises(ConfigError, match="inner_loop: must be one of"):
        load_scenario(None, ["inner_loop: numba"])
    # auto takes Drake's integrator when the simulator section asks for error control.
    s = load_scenario(None, ["camera.kind: keypoints", "simulator.use_error_control: true"])
    assert build_landing_diagram(s).flight is None
    assert build_landing_diagram(load_scenario(None, ["camera.kind: keypoints"])).flight \
        is not None


def test_every_kernel_is_compiled():
    for name in compiled.KERNELS:
        assert compiled.is_compiled(compiled.load(name)), f"{name} is not compiled"


# -- each kernel against its numpy reference ----------------------------------------------

def _views(rng, n_views=300):
    """Noisy pixels of the cue's 25 points from random level poses, some partly seen."""
    from drake_landing.cues.registry import make_cue
    from drake_landing.cues.settings import CueConfig
    P = make_cue(CueConfig()).points_Q
    K = np.array([[916.0, 0, 639.5], [0, 916.0, 359.5], [0, 0, 1]])
    for trial in range(n_views):
        fwd = rng.uniform(0.8, 30)
        side, vert = rng.uniform(-0.4, 0.4) * fwd, rng.uniform(-0.3, 0.3) * fwd
        yaw = rng.uniform(-1.2, 1.2)
        R = pnp.rot_y(yaw).T
        uv = project(K, R, -R @ -np.array([side, vert, fwd]), P)
        uv += rng.normal(0, rng.choice([0.0, 0.3, 1.0, 3.0]), uv.shape)
        keep = rng.random(len(P)) > (0.3 if trial % 3 == 0 else -1)
        prior = None if trial % 2 else (yaw + rng.normal(0, 0.05), math.radians(5))
        yield K, P[keep], uv[keep], prior


@pytest.mark.slow
def test_the_compiled_level_solve_gives_the_numpy_poses():
    """Within 0.1 mm (and rad x 1e-4): the fits agree to their convergence tolerance (at
    30 m and 3 px of noise the cost is flat to 1e-12 across 20 um)."""
    rng = np.random.default_rng(0)
    solved = 0
    for K, P, uv, prior in _views(rng):
        why_fast, why_numpy = [], []
        fast = pnp.estimate_pose(K, P, uv, yaw_prior=prior, reasons=why_fast)
        numpy = pnp.estimate_pose(K, P, uv, yaw_prior=prior, reasons=why_numpy,
                                  reference=True)
        assert why_fast == why_numpy
        if fast is None:
            continue
        solved += 1
        np.testing.assert_allclose(fast.as_array(), numpy.as_array(), atol=1e-4)
        assert fast.reprojection_error_px == pytest.approx(numpy.reprojection_error_px,
                                                           abs=1e-6)
    assert solved > 200


def test_the_compiled_first_yaw_is_the_closed_form_one():
    kernel = compiled.load("drake_landing.cue_pose.pose_kernel")
    rng = np.random.default_rng(1)
    for K, P, uv, _ in _views(rng, 100):
        f = np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2]])
        xn = (uv - [K[0, 2], K[1, 2]]) / [K[0, 0], K[1, 1]]
        assert kernel.first_yaw(f, np.ascontiguousarray(P), uv) == pytest.approx(
            pnp.level_first_guess(xn, P), abs=1e-10)


@pytest.mark.slow
def test_the_compiled_window_filter_is_the_numpy_one():
    rng = np.random.default_rng(2)
    for _ in range(200):
        params = pose_filter.FilterParams(
            window=int(rng.integers(4, 15)), trend=bool(rng.random() < 0.8),
            trend_degree=int(rng.integers(1, 3)), max_rejections=int(rng.integers(1, 4)))
        state, t = pose_filter.initial_state(params.window), 0.0
        for k in range(40):
            t += rng.choice([1.0, 1.0, 2.0, 3.0])  # frames lost and late
            sample = np.array([5 - 0.1 * k, 0.2, -0.3, 0.05]) + rng.normal(0, 0.05, 4) \
                + (rng.random() < 0.1) * rng.normal(0, 2, 4)  # outliers
            t_eval = t + rng.integers(0, 3)
            fast, out = pose_filter.filter_step(state, sample, params, t, t_eval)
            numpy, ref = pose_filter.filter_step_numpy(state, sample, params, t, t_eval)
            np.testing.assert_allclose(fast, numpy, rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(out.value, ref.value, rtol=1e-12, atol=1e-12)
            assert out.active == ref.active and np.array_equal(out.rejected, ref.rejected)
            state = fast


@pytest.mark.parametrize("name", ["straight_2mps", "ship_ss4_5mps"])
def test_the_compiled_relative_state_filter_is_the_numpy_one(name):
    """Predict, innovation and update (Joseph form) on random states, with and without the
    deck's wave states."""
    kf = RelativeStateSetup.from_scenario(load_scenario(paths.scenario_path(name))).kf
    rng = np.random.default_rng(3)
    for _ in range(100):
        x = rng.normal(size=rs.N) * 0.5
        A = rng.normal(size=(rs.N, rs.N)) * 0.1
        P = A @ A.T + np.eye(rs.N) * 0.01
        u, yaw = rng.normal(size=3), rng.uniform(-3, 3)
        z = np.array([rng.uniform(1, 20), rng.normal(), rng.normal(), rng.normal() * 0.3])
        for fast, numpy in zip(rs.propagate(kf, x, P, u), rs.propagate_numpy(kf, x, P, u)):
            np.testing.assert_allclose(fast, numpy, rtol=1e-12, atol=1e-13)
        innovation = rs.innovation(kf, x, P, z, yaw)
        for fast, numpy in zip(innovation, rs.innovation_numpy(kf, x, P, z, yaw)):
            np.testing.assert_allclose(fast, numpy, rtol=1e-10, atol=1e-12)
        for fast, numpy in zip(rs.kalman_update(x, P, *innovation[:3]),
                               rs.kalman_update_numpy(x, P, *innovation[:3])):
            np.testing.assert_allclose(fast, numpy, rtol=1e-10, atol=1e-12)


def test_the_fast_seeding_draws_what_default_rng_draws():
    from drake_landing.common.rng import StreamRng
    streams, rng = StreamRng(), np.random.default_rng(7)
    for trial in range(500):
        k = int(rng.integers(1, 6))
        entropy = [int(v) for v in rng.integers(0, 2**63 if trial % 2 else 1000, size=k)]
        if trial % 7 == 0:
            entropy = [0] * k
        np.testing.assert_array_equal(streams.seeded(entropy).normal(size=8),
                                      np.random.default_rng(entropy).normal(size=8))
    with pytest.raises(ValueError, match="entropy must be in"):
        streams.seeded([-1])


# -- the same sources, uncompiled ---------------------------------------------------------

def test_the_kernels_sources_run_uncompiled_to_the_same_numbers():
    """Each kernel's source, loaded beside its compiled module, gives bit for bit its
    numbers on the same inputs (C and Python do the same IEEE operations)."""
    flight_c = compiled.load("drake_landing.flight.kernel")
    flight_py = compiled.load_source("drake_landing.flight.kernel", "_flight_kernel_py")
    pose_c = compiled.load("drake_landing.cue_pose.pose_kernel")
    pose_py = compiled.load_source("drake_landing.cue_pose.pose_kernel", "_pose_kernel_py")
    assert compiled.is_compiled(flight_c) and not compiled.is_compiled(flight_py)
    from drake_landing.flight.uav_flight import FlightSetup, UavFlight
    s = load_scenario(None, ["wind.speed_mps: 2", "wind.gust_amplitude_mps: 1.5",
                             "wind.turbulence: dryden", "wind.turbulence_intensity_mps: 1"])
    flight = UavFlight(FlightSetup.from_scenario(s), seed=3)
    drawn = flight.default_drawn()
    x0 = np.zeros(12)
    x0[2], x0[6] = s.platform.deck_height_m + 0.4, 0.5
    outs = []
    for kernel in (flight_c, flight_py):
        knot_t, knot_x = np.zeros(64), np.zeros((64, 12))
        n, touchdown = kernel.fly(
            x0, 0.0, 0.5, 0.02, 2e-9, np.array([10.0, -20.0, 5.0, -80.0]), np.zeros(3),
            flight._params, flight._wind, drawn.gusts, drawn.turbulence, flight._geometry,
            drawn.platform, 0.02, np.zeros((11, 12)), knot_t, knot_x)
        outs.append((n, touchdown, knot_t[:n].copy(), knot_x[:n].copy()))
    assert outs[0][0] == outs[1][0] and outs[0][1] == outs[1][1] > 0  # it touched down
    np.testing.assert_array_equal(outs[0][2], outs[1][2])
    np.testing.assert_array_equal(outs[0][3], outs[1][3])
    rng = np.random.default_rng(4)
    for K, P, uv, _ in _views(rng, 40):
        f = np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2]])
        results = []
        for kernel in (pose_c, pose_py):
            out = np.zeros(7)
            results.append((kernel.solve_level(f, np.ascontiguousarray(P), uv, False, 0.0,
                                               0.0, out), out))
        assert results[0][0] == results[1][0]
        np.testing.assert_array_equal(results[0][1], results[1][1])


@pytest.mark.slow
def test_a_landing_without_the_compiler_is_the_compiled_landing(tmp_path):
    """DRAKE_LANDING_PURE_PYTHON=1 runs every kernel's source: the whole landing comes out
    the same to the last digit (measured: about 25 times slower)."""
    results = {}
    for label, pure in (("compiled", "0"), ("pure", "1")):
        out = tmp_path / label
        subprocess.run([sys.executable, "-m", "drake_landing.simulate", "--scenario",
                        "straight_0.5mps", "--set", "camera.kind: keypoints", "--output",
                        str(out), "--quiet", "--no-figures"], check=True, timeout=600,
                       env={**os.environ, compiled.PURE_PYTHON_ENV: pure})
        results[label] = json.loads((out / "result.json").read_text())
    for key in ("landing_error_forward_m", "landing_error_side_m", "touchdown_time_s",
                "time_to_threshold_s"):
        assert results["pure"][key] == results["compiled"][key], key
