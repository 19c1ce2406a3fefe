"""Escaping a braking platform: the stopping-distance prediction, the mode selector's
escape (full brake, climb over the board) and a landing behind a platform braking harder
than the UAV can."""

import math

import numpy as np
import pytest

from drake_landing.common import paths
from drake_landing.control import flight_modes as fm
from drake_landing.control.collision import (
    EscapeParams,
    escape_throttle_pct,
    least_gap_m,
    must_escape,
)
from drake_landing.cue_pose.layout import CUE_POSE_SIZE, CuePoseVector
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.run import RunOptions, run

ESCAPE = EscapeParams(margin_m=0.1, brake_mps2=4.0, reaction_s=0.2, front_m=0.0,
                      clear_vert_m=0.5)


def test_the_least_gap_is_the_stopping_distance():
    # Platform at rest, the UAV at 2 m/s: 0.2 s at 2 m/s, then 2^2 / (2 x 4) to rest.
    assert least_gap_m(1.5, 0.0, 0.0, 2.0, 4.0, 0.2) == pytest.approx(1.5 - 0.4 - 0.5,
                                                                         abs=1e-9)
    # Already pitched back to the full deceleration: no reaction to wait for.
    assert least_gap_m(1.5, 0.0, 0.0, 2.0, 4.0, 0.2, uav_decel_mps2=4.0) == pytest.approx(
        1.0, abs=1e-9)
    # Pacing the platform: nothing closes, whatever the gap.
    assert least_gap_m(0.5, 4.0, 0.0, 4.0, 4.0, 0.2) == pytest.approx(0.5)
    # A platform braking at 5 m/s^2 from 4 m/s (stopped after 0.8 s, 1.6 m on): the UAV at
    # 4 m/s, braking at 4 m/s^2 after 0.2 s, covers 0.8 + 2 = 2.8 m; 1.2 m of the gap go.
    assert least_gap_m(1.0, 4.0, -5.0, 4.0, 4.0, 0.2) == pytest.approx(-0.2, abs=1e-3)
    # The platform accelerating away: the gap only shrinks by what the UAV's lead closes.
    assert least_gap_m(1.0, 2.0, 1.0, 2.2, 4.0, 0.2) > 0.9


def test_must_escape_needs_the_filters_motion_and_a_margin():
    braking = np.array([4.0, 0.0, 0.0, -5.0, 0.0, 0.0, 0.0])
    assert must_escape(ESCAPE, 1.0, braking, 4.0)
    assert not must_escape(ESCAPE, 3.0, braking, 4.0)  # room to stop
    assert not must_escape(ESCAPE, 1.0, np.full(7, math.nan), 4.0)
    assert not must_escape(ESCAPE, 1.0, None, 4.0)
    off = EscapeParams(0.0, 4.0, 0.2, 0.0, 0.5)
    assert not must_escape(off, 1.0, braking, 4.0)
    assert escape_throttle_pct(ESCAPE, 0.2) == 100.0
    assert escape_throttle_pct(ESCAPE, 0.6) == 0.0


def tracking_step(params, state, motion, fwd=1.0, vert=0.0):
    pose = np.zeros(CUE_POSE_SIZE)
    CuePoseVector(pose).valid = CuePoseVector(pose).filter_active = 1.0
    CuePoseVector(pose).fwd, CuePoseVector(pose).vert = fwd, vert
    uav = np.zeros(12)
    uav[2], uav[6] = 1.0, float(motion[0]) - float(motion[5])
    return fm.step(params, state, 10.0, pose, uav, platform_motion=motion)


def test_the_selector_brakes_and_climbs_while_the_board_closes():
    params = fm.ModeParams.from_scenario(load_scenario(None, ["camera.kind: keypoints"]))
    assert params.escape is not None and params.escape.on
    state = fm.initial_state()
    view = fm.SelectorState(state)
    view.mode, view.last_valid_t = fm.TRACKING, 9.9
    # The platform braking at 5 m/s^2 from 4 m/s, the UAV at 4 m/s (closing at 0).
    braking = np.array([4.0, 0.0, 0.0, -5.0, 0.0, 0.0, 0.0])
    s = tracking_step(params, state, braking)
    assert fm.mode_of(s) == fm.COLLISION
    view = fm.SelectorState(s)
    assert view.override_pitch == -100.0 and view.how_pitch == fm.SET
    assert view.override_throttle == 100.0 and view.how_throttle == fm.SET
    # Above the board the climb stops; while the board still closes the escape holds.
    closing = np.array([1.0, 0.0, 0.0, -5.0, 0.0, -0.5, 0.0])
    s = tracking_step(params, s, closing, fwd=1.5, vert=params.escape.clear_vert_m + 0.1)
    assert fm.mode_of(s) == fm.COLLISION and fm.SelectorState(s).override_throttle == 0.0
    # The platform at rest and the UAV stopped: back to tracking, no landing on the way.
    rest = np.zeros(7)
    s = tracking_step(params, s, rest, fwd=1.5)
    assert fm.mode_of(s) == fm.TRACKING
    # The paper's chain has no platform estimate: no escape.
    paper = fm.ModeParams.from_scenario(load_scenario(
        None, ["camera.kind: keypoints", "estimator.filter: moving_average"]))
    assert paper.escape is None


def test_behind_a_platform_braking_at_5_mps2_the_uav_climbs_over_the_board(tmp_path):
    s = load_scenario(paths.scenario_path("straight_2mps"), [
        "camera.kind: keypoints", "duration_s: 12", "platform.speed_mps: 4.0",
        "platform.speed_step_time_s: 6.0", "platform.speed_step_mps: 0.0",
        "platform.speed_step_accel_mps2: 5.0", "initial.forward_m: -3.0",
        "initial.side_m: 1.0"])
    result = run(s, RunOptions(output_dir=tmp_path, figures=False, quiet=True))
    assert result["touchdown_surface"] != "cue", result
    log = np.genfromtxt(tmp_path / "log.csv", delimiter=",", names=True)
    braking = (log["t"] > 6.0) & (log["t"] < 7.5)
    # It climbed: the UAV's centre above the board's top (0.61 m over the pad).
    assert np.max(log["uav_z"][braking] - log["platform_z"][braking]) > 0.61
