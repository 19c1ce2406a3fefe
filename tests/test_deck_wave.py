"""A moving deck in the relative-state filter: the wave filter's resonator, the encounter
period, the mean course kept and the surge and heave split off, and the system's deck
outputs in a ship's diagram."""

import math
import warnings

import numpy as np
import pytest

from drake_landing.common import paths
from drake_landing.cue_pose.layout import CUE_POSE_SIZE, CuePoseVector
from drake_landing.estimation import relative_state as rs
from drake_landing.estimation.deck_wave import encounter_period_s, resonator
from drake_landing.estimation.relative_state_estimator import (
    KF_LOG_SIZE,
    RelativeStateEstimator,
    RelativeStateSetup,
)
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.diagram import build_landing_diagram

SHIP = paths.scenario_path("ship_ss4_5mps")


def ship(overrides=()):
    return load_scenario(SHIP, ["camera.kind: keypoints", *overrides])


def test_the_resonator_is_exact_and_keeps_its_stationary_spread():
    period, zeta, sigma, T = 2.7, 0.3, 0.1, 0.1
    A, Q = resonator(period, zeta, sigma, T)
    w = 2 * math.pi / period
    # The transition's eigenvalues are the continuous poles' exponentials.
    poles = np.linalg.eigvals(A)
    assert abs(poles[0]) == pytest.approx(math.exp(-zeta * w * T), rel=1e-12)
    assert abs(np.angle(poles[0])) == pytest.approx(w * math.sqrt(1 - zeta**2) * T,
                                                    rel=1e-12)
    # It starts as the identity plus T times the continuous system matrix.
    small, _ = resonator(period, zeta, sigma, 1e-6)
    np.testing.assert_allclose((small - np.eye(2)) / 1e-6,
                               [[0, 1], [-w * w, -2 * zeta * w]], atol=1e-4)
    P = np.diag([sigma**2, (w * sigma) ** 2])
    np.testing.assert_allclose(A @ P @ A.T + Q, P, atol=1e-15)
    assert np.all(np.linalg.eigvalsh(Q) > 0)


def test_encounter_period_of_sea_state_4_at_5_mps():
    # Tp 4.4 s at 1/4 scale: omega 1.428 rad/s, k = omega^2 / g, waves from 30 deg off the
    # bow at 5 m/s: omega_e = omega + k U cos 30 = 2.328 rad/s.
    assert encounter_period_s(4, 0.25, 5.0, 30.0) == pytest.approx(2.699, abs=2e-3)
    assert encounter_period_s(4, 0.25, 0.0, 30.0) == pytest.approx(4.4, rel=1e-9)
    # Following seas meet the waves less often.
    assert encounter_period_s(4, 0.25, 2.0, 180.0) > 4.4
    setup = RelativeStateSetup.from_scenario(ship())
    assert setup.kf.wave_period_s == pytest.approx(2.699, abs=2e-3)
    with pytest.raises(ValueError, match="kalman.deck_period_s"):
        RelativeStateSetup.from_scenario(load_scenario(None, ["controller.deck_filter_s: 2"]))


def deck_run(params, ticks=400, seed=3):
    """The UAV flies a ship's course at 5 m/s, the cue 1.42 m ahead surging 3 cm and heaving
    15 cm at the encounter period (and a second, slower component), frames with the model's
    noise: (truth [surge, heave], the mean-course pose, the wave's [z, vz]) per tick."""
    rng = np.random.default_rng(seed)
    state = rs.empty_state(params)
    T = params.period_s
    odometry = np.array([0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 1.5])

    def cue(t):
        return (0.03 * math.sin(2 * math.pi * t / 2.7),
                0.15 * math.sin(2 * math.pi * t / 2.7 + 1.0) + 0.05 * math.sin(1.7 * t))

    out = []
    for k in range(ticks):
        # The frame of the tick before, fused at its capture.
        surge, heave = cue((k - 1) * T)
        x = np.zeros(rs.N)
        x[rs.RX], x[rs.RZ] = 1.42 + params.camera_forward_m + surge, heave
        z, _ = rs.measure(params, x, 0.0)
        z = z + np.linalg.cholesky(rs.measurement_noise(params, z)) @ rng.normal(size=4)
        r = rs.step(params, state, k, odometry, z if k > 0 else None, k - 1)
        state = r.state
        mean, _ = rs.measure(params, r.x, 0.0, wave=False)
        surge, heave = cue(k * T)
        out.append((surge, heave, z[0], mean[0], mean[2], r.x[rs.WZ], r.x[rs.WVZ]))
    return np.array(out)


def test_on_a_deck_the_filter_keeps_the_course_and_splits_off_the_surge_and_heave():
    params = RelativeStateSetup.from_scenario(ship()).kf
    a = deck_run(params)[150:]
    heave, raw_fwd, fwd, vert, wave_z = a[:, 1], a[:, 2], a[:, 3], a[:, 4], a[:, 5]
    # The ship's steady 5 m/s passes without lag (the mean is kept), the surge is cut.
    assert np.mean(fwd) == pytest.approx(1.42, abs=0.01)
    assert np.std(fwd) < 0.5 * np.std(raw_fwd)
    # The heave is the wave's, not the mean course's: the controllers' vert stays still.
    assert np.std(vert) < 0.2 * np.std(heave)
    assert np.corrcoef(wave_z, heave)[0, 1] > 0.95
    assert np.sqrt(np.mean((wave_z - heave) ** 2)) < 0.2 * np.std(heave)
    # The heave rate too (what the lull is timed with).
    rate = np.gradient(heave, 0.1)
    assert np.corrcoef(a[:, 6], rate)[0, 1] > 0.9


def test_off_a_deck_the_wave_states_are_not_estimated():
    params = RelativeStateSetup.from_scenario(load_scenario(None)).kf
    assert params.wave_sigma() == (0.0, 0.0, 0.0)
    a = deck_run(params, ticks=60)
    np.testing.assert_array_equal(a[:, 5:], 0.0)
    # The filter then follows the cue itself: its surge stays in the pose.
    assert np.std(a[10:, 3]) > 0.8 * np.std(a[10:, 0])


def test_the_estimator_gives_the_deck_heave_on_a_ship_only():
    for scenario, on_deck in ((ship(), True), (load_scenario(None), False)):
        system = RelativeStateEstimator(RelativeStateSetup.from_scenario(scenario))
        context = system.CreateDefaultContext()
        pose = np.zeros(CUE_POSE_SIZE)
        view = CuePoseVector(pose)
        view.valid, view.fwd, view.vert = 1.0, 1.4, -0.05
        system.measurement_input_port().FixValue(context, np.zeros(CUE_POSE_SIZE))
        system.measurement_time_input_port().FixValue(context, [math.nan])
        system.odometry_input_port().FixValue(context, [0, 0, 0, 5.0, 0, 0, 1.5])
        # The first tick stores the odometry; the frame captured then arrives on the next.
        context.SetDiscreteState(system.EvalUniquePeriodicDiscreteUpdate(context).value())
        context.SetTime(0.1)
        system.measurement_input_port().FixValue(context, pose)
        system.measurement_time_input_port().FixValue(context, [0.0])
        heave = system.deck_heave_output_port().Eval(context)
        assert np.all(np.isfinite(heave)) == on_deck
        if on_deck:  # one frame: the wave still near its mean, the cue 5 cm up mostly mean
            assert abs(heave[0]) < 0.05
        assert CuePoseVector(system.cue_pose_output_port().Eval(context)).valid == 1.0
        assert len(system.kf_log_output_port().Eval(context)) == KF_LOG_SIZE == 2 * rs.N + 2


def test_a_ships_diagram_has_one_estimator_and_the_paper_chain_is_warned():
    d = build_landing_diagram(ship())
    names = {s.get_name() for s in d.diagram.GetSystems()}
    assert "relative_state_estimator" in names and "deck_motion_filter" not in names
    with pytest.warns(UserWarning, match="ignored on the paper's chain"):
        s = ship(["estimator.filter: moving_average"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from drake_landing.control.flight_modes import ModeParams
        assert ModeParams.from_scenario(s).quiet_heave_m == 0.0


def test_the_filters_deck_spreads_are_the_sea_models_at_the_cue():
    """By default the wave filter's spreads are the ship model's at the cue: in sea state 4
    at 5 m/s the 4 and 12 cm this scenario was once tuned to by hand, three times that in
    sea state 6; the first-order spread is the record's own, sampled with the full
    kinematics, to 5 %."""
    from drake_landing.world.sea_state import DeckMotion, ShipParams, pad_offsets, point_spread_m
    sigma = RelativeStateSetup.from_scenario(ship()).kf.wave_sigma()
    np.testing.assert_allclose(sigma, [0.037, 0.037, 0.118], atol=0.003)
    rough = RelativeStateSetup.from_scenario(ship(["platform.sea_state: 6"])).kf.wave_sigma()
    assert rough[2] == pytest.approx(0.348, abs=0.005) and rough[0] > 2 * sigma[0]
    # Set by hand, a spread is kept.
    kept = ship(["kalman.deck_heave_sigma_m: 0.2"])
    assert RelativeStateSetup.from_scenario(kept).kf.wave_sigma()[2] == 0.2
    motion = DeckMotion(ShipParams.from_platform(ship(["platform.sea_state: 6"]).platform), 4)
    times = np.arange(0.0, 4000.0, 0.05)
    displacement, _, _ = pad_offsets(motion, times, np.zeros_like(times))
    np.testing.assert_allclose(point_spread_m(motion, 0.0, 0.0), displacement.std(axis=0),
                               rtol=0.05)
