"""The compiled kernels: the compiled flight lands where the continuous reference
(UavPlant, Autopilot, Wind, LandingMonitor under Drake's integrator) lands on every shipped
scenario; the estimator's kernels compute what their mathematics says (the least-squares
optimum, the closed form, the textbook filter); the same sources run uncompiled
(DRAKE_LANDING_PURE_PYTHON=1) give the compiled numbers."""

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
from drake_landing.cue_pose.settings import EstimatorConfig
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


# -- each kernel against the mathematics it implements -----------------------------------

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
        yield K, P[keep], uv[keep], prior, np.r_[yaw, R @ [side, vert, fwd]]


def _level_residuals(K, P, uv, x, prior):
    """Reprojection residuals (px) of x = [yaw, t] (p_C = Ry(yaw)^T p + t), and the yaw
    prior's (corner noise over its spread) when there is one."""
    r = (project(K, pnp.rot_y(x[0]).T, x[1:], P) - uv).ravel()
    if prior is None:
        return r
    return np.r_[r, EstimatorConfig().corner_noise_px / prior[1] * (x[0] - prior[0])]


@pytest.mark.slow
def test_the_level_solve_is_the_least_squares_optimum():
    """On 300 random views, against SciPy's Levenberg-Marquardt (MINPACK) on the same
    residuals: exact pixels give the true pose; noisy ones a pose that SciPy, started
    there, improves by less than 0.1 % in cost (the kernel's own stop: measured at most
    0.075 %, a few cm at 20-27 m where the cost is flat) and whose cost is within 5 % of
    the lower of SciPy's from there and from the truth (above it by more than 1e-6 in 9
    of 220: those early stops, and the planar ambiguity's other basin in far views)."""
    from scipy.optimize import least_squares
    rng = np.random.default_rng(0)
    solved = exact = other_basin = 0
    for K, P, uv, prior, truth in _views(rng):
        why = []
        pose = pnp.estimate_pose(K, P, uv, yaw_prior=prior, reasons=why)
        if pose is None:
            assert len(why) == 1 and why[0] in ("reprojection", "yaw_limit", "too_few_points")
            continue
        solved += 1
        p_QC = -np.array([pose.side, pose.vert, pose.fwd])
        x = np.r_[pose.yaw, -pnp.rot_y(pose.yaw).T @ p_QC]
        if np.allclose(_level_residuals(K, P, uv, truth, None)[:2 * len(P)], 0, atol=1e-9):
            exact += 1
            if prior is None:
                np.testing.assert_allclose(x, truth, atol=1e-6)
        r = _level_residuals(K, P, uv, x, prior)
        assert pose.reprojection_error_px == pytest.approx(
            math.sqrt(np.sum(r[:2 * len(P)] ** 2) / len(P)), rel=1e-9, abs=1e-12)
        cost = r @ r

        def residuals(v, K=K, P=P, uv=uv, prior=prior):
            return _level_residuals(K, P, uv, v, prior)

        fits = [least_squares(residuals, x0, method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15)
                for x0 in (x, truth)]
        assert cost - 2 * fits[0].cost <= 1e-3 * cost + 1e-12
        best = 2 * min(fit.cost for fit in fits)
        assert cost <= 1.05 * best + 1e-12
        other_basin += cost > best * (1 + 1e-6) + 1e-12
    assert solved > 200 and exact > 40 and other_basin < 0.05 * solved


def test_the_compiled_first_yaw_is_the_closed_form_one():
    kernel = compiled.load("drake_landing.cue_pose.pose_kernel")
    rng = np.random.default_rng(1)
    for K, P, uv, _, _ in _views(rng, 100):
        f = np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2]])
        xn = (uv - [K[0, 2], K[1, 2]]) / [K[0, 0], K[1, 1]]
        n = len(P)
        # x_n (s px + c pz + tz) = c px - s pz + tx, y_n (s px + c pz + tz) = py + ty
        A = np.zeros((2 * n, 5))
        A[:n, 0], A[:n, 1], A[:n, 2], A[:n, 4] = xn[:, 0] * P[:, 2] - P[:, 0], \
            xn[:, 0] * P[:, 0] + P[:, 2], -1.0, xn[:, 0]
        A[n:, 0], A[n:, 1], A[n:, 3], A[n:, 4] = xn[:, 1] * P[:, 2], xn[:, 1] * P[:, 0], \
            -1.0, xn[:, 1]
        c, s = np.linalg.lstsq(A, np.r_[np.zeros(n), P[:, 1]], rcond=None)[0][:2]
        assert kernel.first_yaw(f, np.ascontiguousarray(P), uv) == pytest.approx(
            math.atan2(s, c), abs=1e-10)


def _paper_filter(params, samples, times):
    """The moving-window filter as its docstring states it, with NumPy's polyfit: the
    window's values and times after each (sample, t, t_eval), and each step's (output,
    active, rejected)."""
    window, stamps, rejections, outputs = [], [], 0, []
    bands = np.array([params.band_fwd_m, params.band_side_m, params.band_vert_m,
                      math.radians(params.band_yaw_deg)])

    def trend(values, at):
        values, k = np.array(values), np.array(stamps, float)
        if not params.filter_trend or len(values) < params.filter_trend_degree + 2:
            return values.mean(axis=0)
        c = np.polyfit(k - k[-1], values, params.filter_trend_degree)
        return np.array([np.polyval(c[:, j], at - k[-1]) for j in range(values.shape[1])])

    for sample, t, t_eval in zip(samples, *times):
        rejected, value = np.zeros(4, bool), sample.copy()
        if len(window) == params.filter_window:
            predicted = trend(window, t - 1.0)
            rejected = np.abs(sample - predicted) > bands
            rejections = rejections + 1 if rejected.any() else 0
            if rejections > params.max_filter_rejections:
                window, stamps, rejections = [sample.copy()], [t], 0
                outputs.append((sample.copy(), False, np.zeros(4, bool)))
                continue
            value = np.where(rejected, predicted, sample)
        n = params.filter_window
        window, stamps = (window + [value])[-n:], (stamps + [t])[-n:]
        active = len(window) == n
        outputs.append((trend(window, t_eval) if active else value, active, rejected))
    return outputs


@pytest.mark.slow
def test_the_window_filter_is_the_papers_with_a_least_squares_trend():
    """Against the filter written from its description with np.polyfit: 200 random
    settings, frames lost and late, outliers."""
    rng = np.random.default_rng(2)
    for _ in range(200):
        params = EstimatorConfig(
            filter_window=int(rng.integers(4, 15)), filter_trend=bool(rng.random() < 0.8),
            filter_trend_degree=int(rng.integers(1, 3)),
            max_filter_rejections=int(rng.integers(1, 4)), band_fwd_m=0.5, band_side_m=0.3,
            band_vert_m=0.3, band_yaw_deg=10.0)
        state, t, samples, times, evals = pose_filter.initial_state(params.filter_window), \
            0.0, [], [], []
        for k in range(40):
            t += rng.choice([1.0, 1.0, 2.0, 3.0])  # frames lost and late
            samples.append(np.array([5 - 0.1 * k, 0.2, -0.3, 0.05]) + rng.normal(0, 0.05, 4)
                           + (rng.random() < 0.1) * rng.normal(0, 2, 4))  # outliers
            times.append(t)
            evals.append(t + rng.integers(0, 3))
        expected = _paper_filter(params, samples, (times, evals))
        for sample, t, t_eval, (value, active, rejected) in zip(samples, times, evals,
                                                                expected):
            state, out = pose_filter.filter_step(state, sample, params, t, t_eval)
            np.testing.assert_allclose(out.value, value, rtol=1e-9, atol=1e-9)
            assert out.active == active and np.array_equal(out.rejected, rejected)


def _jacobian_fd(f, x, wrapped=(), h=1e-6):
    """Central differences of f at x (angle outputs in wrapped taken modulo 2 pi)."""
    columns = []
    for j in range(len(x)):
        dx = np.zeros(len(x))
        dx[j] = h
        d = f(x + dx) - f(x - dx)
        for i in wrapped:
            d[i] = rs.wrap(d[i])
        columns.append(d / (2 * h))
    return np.array(columns).T


@pytest.mark.parametrize("name", ["straight_2mps", "ship_ss4_5mps"])
def test_the_relative_state_filter_is_the_textbook_extended_kalman_filter(name):
    """On random states, with and without the deck's wave states: the prediction's
    covariance is F P F^T + Q with F the central-difference Jacobian of its mean and Q
    the discretised Ornstein-Uhlenbeck and random-walk noises; the innovation is z - h(x)
    with S = H P H^T + R, H the Jacobian of h; the update is the Joseph form."""
    kf = RelativeStateSetup.from_scenario(load_scenario(paths.scenario_path(name))).kf
    T, rng = kf.period_s, np.random.default_rng(3)
    for _ in range(40):
        x = rng.normal(size=rs.N) * 0.5
        A = rng.normal(size=(rs.N, rs.N)) * 0.1
        P = A @ A.T + np.eye(rs.N) * 0.01
        u, yaw = rng.normal(size=3), rng.uniform(-3, 3)
        z = np.array([rng.uniform(1, 20), rng.normal(), rng.normal(), rng.normal() * 0.3])
        F = _jacobian_fd(lambda v, P=P, u=u: rs.propagate(kf, v, P, u)[0], x, [rs.HEADING])
        _, Q = rs.propagate(kf, x, np.zeros((rs.N, rs.N)), u)
        np.testing.assert_allclose(rs.propagate(kf, x, P, u)[1], F @ P @ F.T + Q,
                                   rtol=1e-7, atol=1e-9)
        for i, sigma, tau in ((rs.ACCEL, kf.kalman.accel_sigma_mps2, kf.course_accel_time_s),
                              (rs.TURN, kf.kalman.turn_rate_sigma_rad_s, kf.kalman.turn_time_s),
                              (rs.PVZ, kf.kalman.vertical_sigma_mps, kf.course_vertical_time_s)):
            assert Q[i, i] == pytest.approx(sigma**2 * (1 - math.exp(-2 * T / tau)), rel=1e-12)
        assert Q[rs.HEADING, rs.HEADING] == pytest.approx(
            kf.kalman.heading_sigma_rad_per_sqrt_s**2 * T, rel=1e-12)
        assert np.all(np.linalg.eigvalsh(Q) > -1e-15)
        nu, S, H, nis = rs.innovation(kf, x, P, z, yaw)
        zp, _ = rs.measure(kf, x, yaw)
        np.testing.assert_allclose(H, _jacobian_fd(lambda v, yaw=yaw: rs.measure(kf, v, yaw)[0],
                                                   x, [3]), rtol=1e-6, atol=1e-7)
        expected_nu = z - zp
        expected_nu[3] = rs.wrap(expected_nu[3])
        R = rs.measurement_noise(kf, z)
        np.testing.assert_allclose(nu, expected_nu, atol=1e-12)
        np.testing.assert_allclose(S, H @ P @ H.T + R, rtol=1e-12, atol=1e-12)
        assert nis == pytest.approx(nu @ np.linalg.solve(S, nu), rel=1e-10)
        x_new, P_new = rs.kalman_update(x, P, nu, S, H)
        K = P @ H.T @ np.linalg.inv(S)
        expected_x = x + K @ nu
        expected_x[rs.HEADING] = rs.wrap(expected_x[rs.HEADING])
        IKH = np.eye(rs.N) - K @ H
        np.testing.assert_allclose(x_new, expected_x, rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(P_new, IKH @ P @ IKH.T + K @ R @ K.T, rtol=1e-9,
                                   atol=1e-12)


def test_the_measurement_noise_is_range_bearing_and_yaw_noise_through_the_geometry():
    """R = J diag(range, bearing, vertical, board yaw variances) J^T with J the Jacobian of
    (fwd, side) = r (cos phi, sin phi), phi = board yaw - bearing, at any frame."""
    kf = RelativeStateSetup.from_scenario(load_scenario(paths.scenario_path(
        "straight_2mps"))).kf
    for fwd, side in ((5.0, 0.0), (12.0, -3.0), (2.0, 1.5)):
        r, phi = math.hypot(fwd, side), math.atan2(side, fwd)
        # q = (range, bearing, vertical, board yaw)
        J = _jacobian_fd(lambda q: np.array([q[0] * math.cos(q[3] - q[1]),
                                             q[0] * math.sin(q[3] - q[1]), q[2], q[3]]),
                         np.array([r, -phi, 0.0, 0.0]))
        k = kf.kalman
        sigma = [k.range_noise_m + k.range_noise_per_m2 * r * r, k.bearing_noise_rad,
                 k.vert_noise_m + k.vert_noise_per_m2 * r * r,
                 math.radians(k.yaw_noise_deg + k.yaw_noise_deg_per_m * r)]
        expected = J @ np.diag(np.square(sigma)) @ J.T
        expected[3, 3] += kf.odometry_yaw_sigma_rad**2
        np.testing.assert_allclose(rs.measurement_noise(kf, [fwd, side, 0.3, 0.1]),
                                   expected, rtol=1e-8, atol=1e-14)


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
    for K, P, uv, _, _ in _views(rng, 40):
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


@pytest.mark.parametrize("stabilized", [False, True])
def test_the_cue_mount_is_drakes_transform(stabilized):
    """The cue frame from the platform state, as Drake composes it: X_WP (RollPitchYaw of
    the deck) times the mount's offset, and the cue's axes R_PQ (level on a stabilised
    mount: the platform's yaw only)."""
    from pydrake.math import RigidTransform, RollPitchYaw

    from drake_landing.cues import model as cue_model
    from drake_landing.cues.settings import CueConfig
    from drake_landing.world.platform_trajectory import R_p_WQ_from_state
    cue = CueConfig(forward_offset_m=1.3, height_m=0.7, stabilized=stabilized)
    rng = np.random.default_rng(5)
    for _ in range(50):
        state = rng.normal(size=12)
        X_WP = RigidTransform(RollPitchYaw(state[8], state[9], state[3]), state[:3])
        p_WQ = X_WP @ np.array([cue.forward_offset_m, 0.0, cue.height_m])
        R_WP = RollPitchYaw(0.0, 0.0, state[3]).ToRotationMatrix() if stabilized \
            else X_WP.rotation()
        R_WQ, p = R_p_WQ_from_state(state, cue)
        np.testing.assert_allclose(p, p_WQ, atol=1e-14)
        np.testing.assert_allclose(R_WQ, (R_WP @ cue_model.R_PQ).matrix(), atol=1e-15)
