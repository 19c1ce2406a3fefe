"""The ship deck: the sea-state model, the deck's 6-DoF kinematics, the stabilised cue, the
touchdown on a moving tilted deck, and a landing in sea state 4."""

import copy
import dataclasses
import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw

from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.control import flight_modes as fm
from drake_landing.control import pid
from drake_landing.cue_pose.layout import CUE_POSE_SIZE, CuePoseVector
from drake_landing.monitor.landing_monitor import (
    TouchdownGeometry,
    deck_velocity_at,
    evaluate,
    relative_to_pad,
)
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.diagram import build_landing_diagram
from drake_landing.sim.run import RunOptions, run
from drake_landing.studies.ship import cell_overrides, deck_attitude_sensitivity
from drake_landing.world.platform_path import PITCH, PLATFORM_STATE_SIZE, ROLL, PlatformPath
from drake_landing.world.platform_trajectory import X_WP_from_state, X_WQ_from_state
from drake_landing.world.sea_state import (
    SEA_STATES,
    DeckMotion,
    ShipParams,
    bretschneider,
    pad_offset,
    pad_offsets,
    significant_wave,
)

SHIP = paths.scenario_path("ship_ss4_5mps")


def ship(overrides=()):
    return load_scenario(SHIP, ["camera.kind: keypoints", *overrides])


def motion(overrides=(), seed=0):
    return DeckMotion(ShipParams.from_platform(ship(overrides).platform), seed)


def test_spectrum_components_carry_the_significant_wave_height():
    # Hs = 4 sqrt(m0): the Bretschneider form integrates to Hs^2 / 16, and the 80 sampled
    # components carry all but the spectrum's far tails.
    hs, tp = significant_wave(4, 0.25)
    assert (hs, tp) == pytest.approx((1.88 * 0.25, 8.8 * 0.5))
    omega = np.linspace(0.05, 40, 400000)
    m0 = np.trapezoid(bretschneider(omega, hs, tp), omega)
    assert 4 * math.sqrt(m0) == pytest.approx(hs, rel=1e-3)
    m = motion()
    assert 4 * math.sqrt(np.sum(m.wave_amplitude_m**2) / 2) == pytest.approx(hs, rel=0.02)
    # The peak of the spectrum at the modal period.
    w = np.linspace(0.5, 4, 20000)
    assert 2 * math.pi / w[np.argmax(bretschneider(w, hs, tp))] == pytest.approx(tp, rel=1e-3)


def test_encounter_frequency_and_froude_scaling():
    head = motion(["platform.wave_from_deg: 0"])
    k = head.wave_omega**2 / 9.81
    np.testing.assert_allclose(head.omega_e, head.wave_omega + k * 5.0)
    # Angles are kept under Froude scaling, lengths scale by lambda: the same ship and sea
    # at full scale (lambda 1: lengths x 4, periods x 2, speed x 2) pitch alike.
    model = ShipParams.from_platform(ship().platform)
    full = dataclasses.replace(
        model, froude_scale=1.0, speed_mps=2 * model.speed_mps, length_m=4 * model.length_m,
        beam_m=4 * model.beam_m, pad_aft_m=4 * model.pad_aft_m,
        deck_height_m=4 * model.deck_height_m, heave_period_s=2 * model.heave_period_s,
        pitch_period_s=2 * model.pitch_period_s, roll_period_s=2 * model.roll_period_s)
    a_full = DeckMotion(full, 0).significant_amplitudes()
    a_model = motion().significant_amplitudes()
    assert a_full["pitch_deg"] == pytest.approx(a_model["pitch_deg"], rel=1e-6)
    assert a_full["roll_deg"] == pytest.approx(a_model["roll_deg"], rel=1e-6)
    assert a_full["pad_heave_m"] == pytest.approx(4 * a_model["pad_heave_m"], rel=1e-6)


def test_sea_state_4_deck_motion_as_documented():
    # The README's numbers for the shipped ship at 5 m/s (significant single amplitudes).
    a = motion().significant_amplitudes()
    assert a["pad_heave_m"] == pytest.approx(0.27, abs=0.01)
    assert a["pad_vz_mps"] == pytest.approx(0.75, abs=0.02)
    assert a["roll_deg"] == pytest.approx(2.8, abs=0.1)
    assert a["pitch_deg"] == pytest.approx(2.8, abs=0.1)
    # Rougher seas move the deck more; calm water not at all.
    amplitudes = [motion([f"platform.sea_state: {s}"]).significant_amplitudes()["pad_heave_m"]
                  for s in sorted(SEA_STATES)]
    assert amplitudes[0] == 0 and all(np.diff(amplitudes) > 0)


def test_deck_rates_and_pad_velocity_are_the_derivatives():
    m = motion()
    h = 1e-5
    for t in (0.3, 5.7, 12.1):
        values, rates = m.hull(t)
        numeric = (m.hull(t + h)[0] - m.hull(t - h)[0]) / (2 * h)
        np.testing.assert_allclose(rates, numeric, atol=1e-6)
        d0, v, att = pad_offset(m, t, 0.4)
        dp, dm = pad_offset(m, t + h, 0.4)[0], pad_offset(m, t - h, 0.4)[0]
        np.testing.assert_allclose(v, (dp - dm) / (2 * h), atol=1e-6)
    # The seed draws the phases: the same seed repeats, another differs.
    assert motion(seed=3).hull(4.0)[0] == pytest.approx(motion(seed=3).hull(4.0)[0])
    assert not np.allclose(motion(seed=3).hull(4.0)[0], motion(seed=4).hull(4.0)[0])


def test_the_hulls_surge_sway_and_yaw_move_the_pad_and_the_cues_heading():
    """With platform.hull_planar_motion the hull moves with the water's horizontal orbital
    motion: the pad's velocity is still its displacement's derivative, the path's yaw and
    yaw rate carry the hull's yaw (and the cue's heading with them), and in sea state 6 at
    5 m/s the pad sways more than the roll alone swings it (surge 0.11 against 0.08 m,
    sway 0.13 against 0.10 m rms); without it the planar motion is exactly zero."""
    planar = ship(["platform.sea_state: 6", "platform.hull_planar_motion: true"])
    m = DeckMotion(ShipParams.from_platform(planar.platform), 5)
    h = 1e-5
    for t in (0.3, 5.7, 12.1):
        _, v, att = pad_offset(m, t, 0.4)
        (dp, _, ap), (dm, _, am) = pad_offset(m, t + h, 0.4), pad_offset(m, t - h, 0.4)
        np.testing.assert_allclose(v, (dp - dm) / (2 * h), atol=1e-6)
        assert att[5] == pytest.approx((ap[4] - am[4]) / (2 * h), abs=1e-6)
    t = np.arange(0.0, 2000.0, 0.05)
    moved, _, _ = pad_offsets(m, t, np.zeros_like(t))
    rolled = DeckMotion(ShipParams.from_platform(ship(["platform.sea_state: 6"]).platform), 5)
    still, _, _ = pad_offsets(rolled, t, np.zeros_like(t))
    assert moved[:, 0].std() > 1.2 * still[:, 0].std()
    assert moved[:, 1].std() > 1.2 * still[:, 1].std()
    np.testing.assert_allclose(moved[:, 2].std(), still[:, 2].std(), rtol=0.02)
    assert np.all(rolled.planar(3.0)[0] == 0) and np.any(m.planar(3.0)[0] != 0)
    path = PlatformPath(planar.platform, 30.0, 5)
    states = np.array([path.state(ti) for ti in np.arange(0.0, 30.0, 0.05)])
    yaw = states[:, 3] - math.radians(planar.platform.heading_deg)
    assert 0.1 < math.degrees(np.abs(yaw).max()) < 5.0
    np.testing.assert_allclose(np.gradient(yaw, 0.05)[5:-5], states[5:-5, 7], atol=2e-3)
    np.testing.assert_allclose(path.states(np.arange(0.0, 30.0, 0.05)), states, atol=1e-12)


def test_ship_path_under_way_with_deck_motion():
    s = ship()
    path = PlatformPath(s.platform, s.duration_s, s.seed)
    state = path.state(0.0)
    assert len(state) == PLATFORM_STATE_SIZE
    assert state[4] == pytest.approx(5.0, abs=0.5)  # at speed from the start, plus surge
    t = np.arange(0.0, 30.0, 0.05)
    states = np.array([path.state(ti) for ti in t])
    # The pad's mean height is the deck height; its velocity is its position's derivative.
    assert np.mean(states[:, 2]) == pytest.approx(s.platform.deck_height_m, abs=0.05)
    np.testing.assert_allclose(np.gradient(states[:, 2], t)[5:-5], states[5:-5, 6], atol=0.02)
    assert np.max(np.abs(states[:, ROLL])) > math.radians(1.0)
    # Ground vehicles keep the old layout's first 8 entries, and no deck attitude.
    ground = PlatformPath(load_scenario(None).platform, 10.0).state(3.0)
    assert len(ground) == PLATFORM_STATE_SIZE and np.all(ground[8:] == 0)


def test_stabilised_cue_stays_level_where_the_deck_carries_it():
    s = ship()
    state = np.zeros(PLATFORM_STATE_SIZE)
    state[:4] = [10.0, 2.0, 0.9, 0.3]
    state[ROLL], state[PITCH] = math.radians(4.0), math.radians(-2.0)
    fixed_cue = copy.deepcopy(s.cue)
    fixed_cue.stabilized = False
    X_fixed = X_WQ_from_state(state, fixed_cue)
    X_stab = X_WQ_from_state(state, s.cue)
    np.testing.assert_allclose(X_stab.translation(), X_fixed.translation(), atol=1e-12)
    # The board frame Q is right-down-forward: level means its down axis is the world's.
    np.testing.assert_allclose(X_stab.rotation().matrix()[:, 1], [0, 0, -1], atol=1e-12)
    assert abs(X_fixed.rotation().matrix()[2, 1] + 1) > 1e-4  # tilted with the deck
    np.testing.assert_allclose(X_WP_from_state(state).translation(), state[:3])


def test_scene_poses_the_cue_frame_level_on_a_rolling_deck():
    s = load_scenario(SHIP, ["camera.kind: keypoints"])
    landing = build_landing_diagram(s)
    context = landing.diagram.CreateDefaultContext()
    context.SetTime(7.3)
    p = landing.platform.path.state(7.3)
    assert abs(p[ROLL]) > math.radians(0.5)
    sg_context = landing.scene_graph.GetMyContextFromRoot(context)
    query = landing.scene_graph.get_query_output_port().Eval(sg_context)
    geometry = landing.diagram.GetSubsystemByName("platform_geometry")
    X_WQ = query.GetPoseInWorld(geometry.cue_frame_id)
    assert X_WQ.IsNearlyEqualTo(X_WQ_from_state(p, s.cue), 1e-9)
    X_WP = query.GetPoseInWorld(geometry.frame_id)
    assert X_WP.IsNearlyEqualTo(X_WP_from_state(p), 1e-9)


def test_touchdown_on_a_tilted_moving_deck():
    s = ship()
    g = TouchdownGeometry.from_scenario(s)
    p = np.zeros(PLATFORM_STATE_SIZE)
    p[:3] = [0.0, 0.0, 1.0]
    p[ROLL] = math.radians(4.0)
    p[6] = 0.3  # the pad rising
    p[10] = 0.2  # roll rate: the left side rising
    # 0.2 m left of the pad centre, just above the rolled deck along its normal.
    n = RollPitchYaw(p[ROLL], 0, 0).ToRotationMatrix().matrix()
    point = p[:3] + n @ np.array([0.0, 0.2, g.half_height_m + 0.01])
    uav = np.zeros(12)
    uav[:3] = point
    uav[8] = -1.0
    assert g.clearance_m(uav, p) == pytest.approx(0.01, abs=1e-9)
    rel = relative_to_pad(uav[:3], p)
    np.testing.assert_allclose(rel[:2], [0.0, 0.2], atol=1e-9)
    # The deck's point under the UAV: the pad's 0.3 m/s plus the roll's 0.2 rad/s x 0.2 m.
    vz = deck_velocity_at(uav[:3], p)[2]
    assert vz == pytest.approx(0.3 + 0.2 * (n @ [0, 0.2, g.half_height_m + 0.01])[1], abs=1e-9)
    uav[:3] = p[:3] + n @ np.array([0.05, -0.05, g.half_height_m])
    touchdown = evaluate(g, uav, p)
    assert touchdown.kind == "pad" and touchdown.landed
    assert touchdown.deck_roll_deg == pytest.approx(4.0)
    # Closing at the sink rate plus the deck's rise there: 1.3 m/s, within the 1.8 limit;
    # 4 deg of roll is within 5: a safe touchdown.
    closing = 1.0 + deck_velocity_at(uav[:3], p)[2]
    assert -touchdown.relative_vz_mps == pytest.approx(closing)
    assert touchdown.safe


def test_safe_touchdown_limits():
    s = ship()
    g = TouchdownGeometry.from_scenario(s)
    uav = np.zeros(12)
    p = np.zeros(PLATFORM_STATE_SIZE)
    p[2] = 1.0
    uav[:3] = [0.02, 0.01, 1.0 + g.half_height_m]
    uav[8] = -1.0
    assert evaluate(g, uav, p).safe
    for index, value in ((PITCH, math.radians(3.5)), (ROLL, math.radians(5.5))):
        tilted = p.copy()
        tilted[index] = value
        assert evaluate(g, uav, tilted).landed and not evaluate(g, uav, tilted).safe
    fast = uav.copy()
    fast[8] = -1.9  # closing faster than 1.8 m/s
    assert evaluate(g, fast, p).landed and not evaluate(g, fast, p).safe
    rising = p.copy()
    rising[6] = 1.0  # the deck rises into a UAV sinking at 1 m/s: 2 m/s closing
    assert evaluate(g, uav, rising).relative_vz_mps == pytest.approx(-2.0)
    assert not evaluate(g, uav, rising).safe


def test_descent_profile_and_quiet_deck():
    # Thrust cut (-100 %): free fall, the paper's drop; a 1 m/s descent takes longer.
    t, s2 = fm.descent_profile(0.1175, -4.0, 4.0)
    assert t == pytest.approx(math.sqrt(2 * 0.1175 / 9.81), abs=2e-3)
    assert s2 == pytest.approx(t**2 / 2, rel=0.02)
    t_slow, _ = fm.descent_profile(0.5675, -1.0, 4.0)
    assert t_slow == pytest.approx(0.5675 / 1.0 + 0.25, abs=0.05)
    params = fm.ModeParams.from_scenario(ship(["controller.landing_quiet_heave_m: 0.15"]))
    h, r = params.quiet_heave_m, params.controller.landing_quiet_rate_mps
    assert fm.deck_quiet(params, (0.5 * h, -0.5 * r))
    assert not fm.deck_quiet(params, (h + 0.01, 0.0))
    assert not fm.deck_quiet(params, (0.0, r + 0.05))
    assert not fm.deck_quiet(params, None)
    assert fm.deck_quiet(fm.ModeParams.from_scenario(load_scenario(None)), None)


def test_heave_following_moves_the_setpoint_and_feeds_the_rate_forward():
    params = fm.ModeParams.from_scenario(load_scenario(paths.scenario_path("ship_ss6_5mps")))
    assert params.controller.heave_follow_fraction == 0.8
    assert params.max_vertical_speed_mps == 4.0
    # 0.8 of 0.2 m up; 0.8 of 0.5 m/s is 0.4 m/s, 10 % of the autopilot's 4 m/s.
    assert fm.heave_follow(params, (0.2, 0.5)) == pytest.approx((0.16, 10.0))
    assert fm.landing_throttle_pct(params, (0.2, 0.5)) == pytest.approx(-25.0 + 10.0)
    assert fm.heave_follow(params, (math.nan, 0.5)) == (0.0, 0.0)  # unknown: the mean
    assert fm.heave_follow(params, None) == (0.0, 0.0)
    held = fm.ModeParams.from_scenario(ship(["controller.heave_follow_fraction: 0"]))
    assert fm.heave_follow(held, (0.2, 0.5)) == (0.0, 0.0)
    with pytest.raises(ConfigError, match="controller.heave_follow_fraction"):
        load_scenario(None, ["controller.heave_follow_fraction: 0.5"])  # no heave model
    with pytest.raises(ConfigError, match="controller.heave_follow_fraction"):
        load_scenario(SHIP, ["controller.heave_follow_fraction: 1.5"])


def test_the_predicted_touchdown_is_the_closed_form_descents():
    """The descent the window predicts, against closed forms: onto a still deck from hover,
    the first-order vertical loop's gap g0 + v (t - (1 - exp(-k t)) / k); at its rate onto
    an undamped swell, g0 + v t - A sin(w t), its closing speed then A w cos(w t) - v."""
    from scipy.optimize import brentq

    from drake_landing.control.deck_window import DescentModel, predicted_touchdown
    v, k, g0 = -1.0, 4.0, 0.5
    still = DescentModel(v, k, 0.0, 2.6, 0.0)
    t, closing = predicted_touchdown(still, g0, 0.0, 0.0, 0.0, dt_s=1e-4)
    t_exact = brentq(lambda t: g0 + v * (t - (1 - math.exp(-k * t)) / k), 0.01, 5.0)
    assert t == pytest.approx(t_exact, abs=2e-4)
    assert closing == pytest.approx(-v * (1 - math.exp(-k * t_exact)), abs=1e-3)
    a, w = 0.3, 2 * math.pi / 2.6
    t, closing = predicted_touchdown(still, g0, v, 0.0, a * w, dt_s=1e-4)
    t_exact = brentq(lambda t: g0 + v * t - a * math.sin(w * t), 0.01, 0.9)
    assert t == pytest.approx(t_exact, abs=2e-4)
    assert closing == pytest.approx(a * w * math.cos(w * t_exact) - v, abs=2e-3)
    # A deck falling away faster than the descent is not reached within the horizon.
    assert math.isnan(predicted_touchdown(still, 0.5, v, 0.0, -3.0, horizon_s=0.3)[1])


def test_a_descent_into_a_rising_deck_waits_or_waves_off():
    """The window keeps the landing from latching while the deck would rise into the
    descent; a latched descent the prediction turns against is waved off (back to tracking,
    counted), not within the commit gap and not past max_waveoffs."""
    def params_at(limit_mps):
        return fm.ModeParams.from_scenario(load_scenario(
            paths.scenario_path("ship_ss6_5mps"), [f"controller.waveoff_closing_mps: {limit_mps}"]))

    # From the hover at rest riding 0.8 of the heave: 0.96 m/s onto a calm deck (the loop's
    # lag), 1.18 m/s onto one rising at 2 m/s from 0.4 m below its mean.
    window = params_at(1.0)
    assert window.descent is not None and window.descent.follow_fraction == 0.8
    hover = pose_at(window, gap_m=window.hover_gap_m)
    calm, rising = (0.0, 0.0), (-0.4, 2.0)
    assert fm.touchdown_closing_mps(window, hover, uav(), calm)[1] == pytest.approx(0.96, abs=0.01)
    assert fm.window_open(window, hover, uav(), calm)
    assert not fm.window_open(window, hover, uav(), rising)
    assert not fm.window_open(window, hover, uav(), None)  # unknown heave: no window
    off = fm.ModeParams.from_scenario(ship())  # no window configured: always open
    assert off.descent is None and fm.window_open(off, hover, uav(), rising)
    params = params_at(1.4)

    def latched_step(gap_m, heave, waveoffs=0):
        state = fm.SelectorState(fm.initial_state())
        state.mode, state.landing_latched, state.last_valid_t = fm.LANDING, 1.0, 0.0
        state.waveoffs = waveoffs
        new = fm.step(params, np.asarray(state), 0.1, pose_at(params, gap_m), uav(vz=-1.0),
                      deck_heave=heave)
        return fm.SelectorState(new)

    # Descending at 1 m/s 0.4 m above the deck: 1.0 m/s onto a calm deck, 1.65 m/s onto one
    # at its mean rising at 1.6 m/s.
    rising = (0.0, 1.6)
    assert latched_step(0.4, calm).landing_latched == 1.0
    waved = latched_step(0.4, rising)
    assert waved.landing_latched == 0.0 and waved.waveoffs == 1 and waved.mode != fm.LANDING
    assert latched_step(0.1, rising).landing_latched == 1.0  # committed: within 0.15 m
    assert latched_step(0.4, rising, waveoffs=3).landing_latched == 1.0  # no more retries


def pose_at(params, gap_m):
    """A valid, filtered estimate of the cue at the hover's range with the UAV's underside
    gap_m above the pad."""
    p = CuePoseVector(np.zeros(CUE_POSE_SIZE))
    p.valid, p.filter_active, p.corner_count = 1.0, 1.0, 9
    p.fwd, p.vert = params.fwd_setpoint_m, params.vert_setpoint_m + gap_m - params.hover_gap_m
    return np.asarray(p)


def uav(vz=0.0):
    x = np.zeros(12)
    x[2], x[8] = 1.0, vz
    return x


@pytest.mark.parametrize("fraction", [0.0, 0.8])
def test_riding_the_heave_in_the_hover_keeps_the_deck_away(fraction, tmp_path):
    """Sea state 6, holding station (no landing) from 10 s to 30 s: riding 0.8 of the
    heave, the UAV moves with the pad (its height's spread over 0.6 of the pad's, against
    0.15 holding the mean) and the pad's spread relative to it falls by about a third
    (measured: 0.31 m holding the mean, 0.20 riding it); the deck stays 10 cm clear."""
    import csv
    s = load_scenario(paths.scenario_path("ship_ss6_5mps"), [
        "camera.kind: keypoints", f"controller.heave_follow_fraction: {fraction}",
        "controller.landing_dwell_s: 1000", "duration_s: 30"])
    run(s, RunOptions(output_dir=tmp_path, figures=False, quiet=True))
    rows = [r for r in csv.DictReader(open(tmp_path / "log.csv")) if float(r["t"]) > 10]
    up, pad, uav = (np.array([float(r[k]) for r in rows])
                    for k in ("rel_up", "platform_z", "uav_z"))
    if fraction == 0.0:
        assert uav.std() < 0.15 * pad.std() and up.std() > 0.28
    else:
        assert uav.std() > 0.6 * pad.std() and up.std() < 0.7 * 0.31
        assert up.min() > 0.1


def test_integral_unwinds_under_a_cap_but_holds_when_replaced():
    schedule = pid.AxisSchedule(levels=(pid.Gains(20, 6, 50),), switch_at=())
    state = pid.initial_axis_state()
    state, _ = pid.pid_step(schedule, state, -0.2, 0.1)  # steady: integrating allowed
    state[0] = 8.0  # a wound-up integral (%)
    state[3] = 40.0  # the law's last output (%)
    capped, _ = pid.pid_step(schedule, state.copy(), -0.2, 0.1, applied=18.0, capped=True)
    replaced, _ = pid.pid_step(schedule, state.copy(), -0.2, 0.1, applied=18.0)
    assert capped[0] == pytest.approx(8.0 - 6 * 0.2 * 0.1)
    assert replaced[0] == pytest.approx(8.0)


def test_ship_validation():
    with pytest.raises(ConfigError, match="initial.altitude_m"):
        load_scenario(SHIP, ["initial.altitude_m: 0"])
    with pytest.raises(ConfigError, match="platform.sea_state"):
        load_scenario(SHIP, ["platform.sea_state: 8"])  # the table ends at 7
    with pytest.raises(ConfigError, match="platform.vehicle_length_m"):
        load_scenario(SHIP, ["platform.vehicle_length_m: 3.0"])
    with pytest.raises(ConfigError, match="controller.landing_quiet_heave_m"):
        load_scenario(None, ["controller.landing_quiet_heave_m: 0.05"])
    with pytest.raises(ConfigError, match="landing.max_deck_pitch_deg"):
        load_scenario(SHIP, ["landing.max_deck_pitch_deg: 0"])


def test_deck_fixed_cue_is_lost_when_the_deck_rolls():
    # One frame at the hover point: the level-camera PnP fits the stabilised board at any
    # attitude, the deck-fixed one only while it rolls less than 2 degrees.
    s = ship()
    result = {(r["stabilized"], r["roll_deg"], r["pitch_deg"]): r for r in
              deck_attitude_sensitivity(s, [(0, 0), (1, 0), (3, 0), (0, 3)], frames=5)}
    assert all(result[(True, *a)]["accepted_share"] == 1.0 for a in [(0, 0), (3, 0), (0, 3)])
    assert result[(False, 0, 0)]["accepted_share"] == 1.0
    assert result[(False, 3, 0)]["accepted_share"] == 0.0
    assert result[(False, 0, 3)]["vert_error_m"] < 0.01  # pitch hardly matters


def test_the_six_dof_solve_reads_the_deck_fixed_cue_at_sea_state_5s_roll():
    # The same frame solved in 6 DoF (estimator.level_camera: false, as the ship study
    # reads the deck-fixed cue): accepted at 7 deg of roll, within a centimetre and half a
    # degree of the level truth.
    s = ship(["estimator.level_camera: false"])
    (rolled,) = [r for r in deck_attitude_sensitivity(s, [(7, 0)], frames=5)
                 if not r["stabilized"]]
    assert rolled["accepted_share"] == 1.0
    assert rolled["side_error_m"] < 0.01 and rolled["vert_error_m"] < 0.01
    assert rolled["yaw_error_deg"] < 0.5
    assert "estimator.level_camera: false" in cell_overrides(5, 5.0, stabilized=False)
    assert "estimator.level_camera: false" not in cell_overrides(5, 5.0, stabilized=True)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.slow
def test_landing_on_a_ship_in_sea_state_4(seed, tmp_path):
    # The relative-state filter's deck model (the paper's chain has none: it follows the
    # deck's surge and heave).
    s = ship([f"seed: {seed}"])
    result = run(s, RunOptions(output_dir=tmp_path, figures=True, quiet=True))
    assert result["safe_touchdown"], result
    assert result["landing_error_m"] < s.landing.threshold_m * math.sqrt(2)
    assert -result["touchdown_relative_vz_mps"] <= s.landing.max_touchdown_vz_mps
    assert abs(result["touchdown_deck_pitch_deg"]) <= s.landing.max_deck_pitch_deg
    assert (tmp_path / "deck_motion.png").is_file()


def test_landing_in_a_lull_or_riding_the_heave_is_safer_on_the_sea_model():
    """Descents started at every instant of six records: in a lull (the scenario's
    former 15 cm, 0.4 m/s) fewer close too fast than at any instant; riding 0.8 of the
    heave, still fewer, at any instant (measured in sea state 6: 26 %, 6 % of the lull's
    14 % of the instants, 1.3 %)."""
    from drake_landing.studies.ship import lull_benefit
    result = lull_benefit(ship(), seeds=6, duration_s=80.0)
    assert result["lull"]["starts"] > 0.05 * result["all"]["starts"]
    assert result["lull"]["unsafe_share"] < 0.5 * result["all"]["unsafe_share"]
    assert result["lull"]["closing_share"] <= result["all"]["closing_share"]
    rough = lull_benefit(ship(["platform.sea_state: 6"]), seeds=6, duration_s=80.0)
    assert rough["ride"]["starts"] == rough["all"]["starts"]
    assert rough["ride"]["closing_share"] < 0.1 * rough["all"]["closing_share"]
    assert rough["ride"]["closing_share"] < 0.5 * rough["lull"]["closing_share"]


def test_the_sea_drawn_about_the_hull_is_the_sea_that_moves_it():
    """The replay's water tiles stand at the sea model's elevation and slope at their
    centres, about the ship's mean course; at the centre of motion the elevation is the
    waves' the hull's heave responds to (its coefficients before the hull's filters)."""
    from pydrake.geometry import SceneGraph
    from pydrake.systems.framework import DiagramBuilder

    from drake_landing.world.sea_surface import SeaSurface, tile_centres_S
    s = load_scenario(paths.scenario_path("ship_ss6_5mps"))
    motion = DeckMotion(ShipParams.from_platform(s.platform), 2)
    builder = DiagramBuilder()
    scene_graph = builder.AddSystem(SceneGraph())
    sea = builder.AddSystem(SeaSurface(scene_graph, motion))
    builder.ExportInput(sea.platform_state_input_port(), "platform_state")
    builder.Connect(sea.geometry_pose_output_port(),
                    scene_graph.get_source_pose_port(sea.source_id))
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    context.SetTime(7.3)
    yaw, pad = 0.4, np.array([30.0, -4.0])
    state = np.zeros(PLATFORM_STATE_SIZE)
    state[[0, 1, 3]] = pad[0], pad[1], yaw
    diagram.get_input_port(0).FixValue(context, state)
    poses = sea.geometry_pose_output_port().Eval(sea.GetMyContextFromRoot(context))
    p_S = tile_centres_S()
    eta, slope = motion.surface(p_S, 7.3)
    R = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    centre = pad + s.platform.pad_aft_m * R[:, 0]
    assert len(poses.ids()) == len(p_S) == 12
    for i, frame in enumerate(sorted(poses.ids(), key=lambda f: f.get_value())):
        X = poses.value(frame)
        np.testing.assert_allclose(X.translation(), [*(centre + R @ p_S[i]), eta[i]],
                                   atol=1e-9)
        normal_S = np.array([-slope[i, 0], -slope[i, 1], 1.0]) / math.hypot(*slope[i], 1.0)
        normal_W = X.rotation().matrix()[:, 2]
        np.testing.assert_allclose(normal_W[:2], R @ normal_S[:2], atol=2e-3)
    assert 0.2 < np.abs(eta).max() < 3.0  # sea state 6 at the model scale: Hs 1.25 m
    heave_waves = motion._surface.sum()  # at t = 0, the centre of motion
    assert motion.surface(np.zeros((1, 2)), 0.0)[0][0] == pytest.approx(heave_waves.real)
