"""The fault layer: lost, late and degraded frames, the occluding bar, wind, NaN guards."""

import json
import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from drake_landing.camera import camera_model, faults
from drake_landing.camera.camera_faults import CameraFaults
from drake_landing.camera.settings import FaultsConfig
from drake_landing.cli.simulate import main
from drake_landing.control import flight_modes as fm
from drake_landing.control.flight_mode_selector import FlightModeSelector
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose.layout import CUE_POSE_SIZE, CuePoseVector
from drake_landing.cues import corner_detection
from drake_landing.cues import model as cue_model
from drake_landing.cues.settings import CueConfig
from drake_landing.scenario.loading import load_scenario
from drake_landing.world.settings import WindConfig
from drake_landing.world.wind import gust_start_times, wind_speed_mps

PERIOD = 0.1


def test_constant_latency_delivers_the_frame_from_that_many_ticks_ago():
    config = FaultsConfig(latency_s=0.3)
    got = [faults.delivered_frame(config, 0, k, PERIOD) for k in range(8)]
    assert got == [None, None, None, 0, 1, 2, 3, 4]


def test_drops_blackouts_and_random_latency():
    drops = FaultsConfig(drop_probability=0.3)
    lost = [faults.delivered_frame(drops, 7, k, PERIOD) is None for k in range(2000)]
    assert np.mean(lost) == pytest.approx(0.3, abs=0.03)
    blackout = FaultsConfig(blackout_start_s=2.0, blackout_duration_s=1.5)
    delivered = [faults.delivered_frame(blackout, 0, k, PERIOD) for k in range(50)]
    assert all(d is None for d in delivered[20:35]) and delivered[19] == 19
    assert delivered[35] == 35
    # Random latency: frames arrive late, never out of order and never twice.
    jitter = FaultsConfig(latency_random_s=0.3)
    seen = [d for d in (faults.delivered_frame(jitter, 3, k, PERIOD) for k in range(500))
            if d is not None]
    assert seen == sorted(set(seen)) and len(seen) > 250
    ages = [k - faults.delivered_frame(jitter, 3, k, PERIOD) for k in range(500)
            if faults.delivered_frame(jitter, 3, k, PERIOD) is not None]
    assert min(ages) == 0 and max(ages) == 3


def test_image_degradations_measure_what_they_say():
    rgba = np.full((200, 300, 4), 120, np.uint8)
    noisy = faults.degrade_image(rgba, FaultsConfig(pixel_noise_std=8.0), 0, 5)
    assert np.std(noisy[:, :, :3].astype(float)) == pytest.approx(8.0, rel=0.05)
    assert np.all(noisy[:, :, 3] == 255)
    bright = faults.degrade_image(rgba, FaultsConfig(exposure=3.0), 0, 5)
    assert np.all(bright[:, :, :3] == 255)  # saturates, as a sensor does
    salt = faults.degrade_image(rgba, FaultsConfig(salt_pepper_fraction=0.1), 0, 5)
    flipped = np.mean(np.any(salt[:, :, :3] != 120, axis=2))
    assert flipped == pytest.approx(0.1, abs=0.01)
    edges = rgba.copy()
    edges[::8, :, :3] = 0  # fine detail is what JPEG loses
    err = {q: np.abs(faults.degrade_image(edges, FaultsConfig(jpeg_quality=q), 0, 5)
                     [:, :, :3].astype(int) - edges[:, :, :3]).mean() for q in (10, 90)}
    assert err[10] > 2 * err[90] > 0
    # The same seed and frame give the same noise; another frame another.
    again = faults.degrade_image(rgba, FaultsConfig(pixel_noise_std=8.0), 0, 5)
    other = faults.degrade_image(rgba, FaultsConfig(pixel_noise_std=8.0), 0, 6)
    assert np.array_equal(noisy, again) and not np.array_equal(noisy, other)


def test_motion_blur_spreads_an_edge_over_the_motion():
    assert faults.motion_blur_kernel((0.2, 0.1)) is None
    kernel = faults.motion_blur_kernel((9.0, 0.0))
    assert kernel.sum() == pytest.approx(1.0) and kernel.shape == (9, 9)
    rgba = np.zeros((50, 80, 4), np.uint8)
    rgba[:, 40:, :3] = 255
    blurred = faults.degrade_image(rgba, FaultsConfig(motion_blur=True), 0, 0, (9.0, 0.0))
    ramp = blurred[25, 30:50, 0].astype(int)
    assert np.all(np.diff(ramp) >= 0) and 0 < ramp[10] < 255
    assert np.count_nonzero((ramp > 0) & (ramp < 255)) >= 7  # ~9 px wide


def test_the_bar_hides_the_middle_column_from_a_head_on_camera():
    corners = cue_model.inner_corners_Q(CueConfig())
    camera = np.array([0.0, 0.0, -4.0])  # 4 m in front of the board, head on
    half = 0.5 * 0.25 * 4 * 0.12  # occlusion_fraction 0.25 of the 4 squares
    hidden = faults.occluded(camera, corners, half, cue_model.OCCLUSION_OFFSET_M)
    assert hidden.tolist() == [False, True, False] * 3
    # From far to the side the bar's shadow moves off the middle column.
    oblique = faults.occluded(np.array([3.0, 0.0, -1.0]), corners, half,
                              cue_model.OCCLUSION_OFFSET_M)
    assert oblique.sum() <= 3 and not np.array_equal(oblique, hidden)


class Ramp(LeafSystem):
    """Keypoints whose value is the time (to see which frame arrives when)."""

    def __init__(self):
        super().__init__()
        self.DeclareAbstractOutputPort(
            "keypoints", lambda: AbstractValue.Make(np.zeros((9, 2))),
            lambda context, out: out.set_value(np.full((9, 2), context.get_time())))


@pytest.mark.parametrize("latency_s,expected_age", [(0.0, 0), (0.2, 2)])
def test_camera_faults_system_delays_frames(latency_s, expected_age):
    builder = DiagramBuilder()
    ramp = builder.AddSystem(Ramp())
    layer = builder.AddSystem(CameraFaults("keypoints", FaultsConfig(latency_s=latency_s), 0,
                                           PERIOD))
    builder.Connect(ramp.get_output_port(), layer.frame_in_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    layer_context = layer.GetMyContextFromRoot(context)
    simulator.Initialize()
    for k in range(1, 8):
        simulator.AdvanceTo(k * PERIOD)
        out = layer.frame_out_output_port().Eval(layer_context)
        info = layer.frame_delivered_output_port().Eval(layer_context)
        if k >= expected_age:
            assert out[0, 0] == pytest.approx((k - expected_age) * PERIOD)
            assert info.tolist() == [1.0, k - expected_age]


def test_wind_gusts_are_one_minus_cosine_and_seeded():
    config = WindConfig(speed_mps=5.0, gust_amplitude_mps=3.0, gust_length_s=2.0,
                        gust_interval_s=5.0)
    starts = gust_start_times(config, 60.0, seed=4)
    assert np.array_equal(starts, gust_start_times(config, 60.0, seed=4))
    assert 5 <= len(starts) <= 25
    t0 = starts[0]
    assert wind_speed_mps(config, starts, t0 - 1e-6) == pytest.approx(5.0)
    assert wind_speed_mps(config, starts, t0 + 1.0) >= 8.0 - 1e-9  # the peak (+ overlaps)


def test_a_drifting_uav_goes_with_the_wind(tmp_path):
    """Level, zero commands, 3 m/s wind along +y: the drag, acting on the air-relative
    velocity, carries the UAV downwind until it moves with the air."""
    status = main(["--set", "camera.kind: keypoints", "--set", "control: script",
                   "--set", "commands: [{t_s: 0, throttle_pct: 40}, {t_s: 1, throttle_pct: 0}]",
                   "--set", "wind.speed_mps: 3", "--set", "wind.direction_deg: 90",
                   "--set", "duration_s: 60", "--output", str(tmp_path), "--quiet",
                   "--no-figures"])
    assert status == 0
    import csv
    rows = list(csv.DictReader((tmp_path / "log.csv").open()))
    last = rows[-1]
    assert float(last["uav_vy"]) == pytest.approx(3.0, abs=0.15)
    assert abs(float(last["uav_vx"])) < 0.05


def _pose(valid=True, fwd=3.0, side=0.1):
    p = np.zeros(CUE_POSE_SIZE)
    CuePoseVector(p).valid, CuePoseVector(p).fwd, CuePoseVector(p).side = float(valid), fwd, side
    CuePoseVector(p).filter_active, CuePoseVector(p).corner_count = 1.0, 9
    return p


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_no_nan_reaches_the_commands(bad):
    scenario = load_scenario(None)
    params = fm.ModeParams.from_scenario(scenario)
    selector = FlightModeSelector(params, PERIOD)
    context = selector.CreateDefaultContext()
    x = np.zeros(12)
    x[2] = scenario.controller.takeoff_altitude_m
    selector.uav_state_input_port().FixValue(context, x)
    # A non-finite PID command and a "valid" estimate with a non-finite field.
    selector.pid_command_input_port().FixValue(context, np.array([bad, 10.0, bad, 0.0]))
    pose = _pose()
    CuePoseVector(pose).side = bad
    selector.cue_pose_input_port().FixValue(context, pose)
    for k in range(1, 20):
        context.SetTime(k * PERIOD)
        state = context.get_mutable_discrete_state()
        selector.CalcForcedDiscreteVariableUpdate(context, state)
        context.SetDiscreteState(state.value())
        command = selector.command_output_port().Eval(context)
        assert np.all(np.isfinite(command))
    # And the pure estimator rejects non-finite corners outright.
    K = camera_model.camera_matrix(1280, 720, 931.0, 931.0, 639.5, 359.5)
    corners = np.full((9, 2), 600.0)
    corners[4, 0] = bad
    assert pnp.estimate_pose(K, cue_model.inner_corners_Q(CueConfig()), corners) is None


@pytest.mark.parametrize("chain", ["kalman", "moving_average"])
def test_a_two_second_blackout_while_tracking_ends_in_a_landing(tmp_path, chain):
    """The cue vanishes for 2 s in the final approach, half a metre before the pad: bridged
    for a moment (the moving average's trend, the relative-state filter's coasting), then
    the loss is declared; the UAV stays clear of the cue while blind, climbs (lost in the
    final approach), reacquires and lands within the threshold; the loss is counted in
    result.json and logged with its time in log.csv."""
    start = 5.0  # the UAV 1.6 m from the cue, 0.6 m before its hover point (lands by 5.5 s)
    assert main(["--scenario", "straight_2mps", "--set", "camera.kind: keypoints",
                 "--set", f"faults.blackout_start_s: {start}",
                 "--set", "faults.blackout_duration_s: 2",
                 "--set", f"estimator.filter: {chain}",
                 "--output", str(tmp_path), "--quiet", "--no-figures"]) == 0
    result = json.loads((tmp_path / "result.json").read_text())
    assert result["landed"] and result["landing_error_m"] <= 0.15 * math.sqrt(2)
    from drake_landing.cue_pose.estimator import FILTER_STALE_FRAMES
    from drake_landing.scenario.schema import Scenario
    # Frames stop at the start; the last (0.1 s old when fused) is bridged this long.
    bridged = Scenario().kalman.coast_s + PERIOD if chain == "kalman" \
        else FILTER_STALE_FRAMES * PERIOD
    assert result["cue_lost_events"] >= 1 and result["max_cue_lost_s"] >= 2.0 - bridged
    assert result["climb_events"] >= 1
    import csv
    rows = list(csv.DictReader((tmp_path / "log.csv").open()))
    lost = [float(r["t"]) for r in rows if r["event"] == "cue_lost"]
    assert lost and start <= lost[0] <= start + bridged + PERIOD + 1e-9
    blind = [r for r in rows if start < float(r["t"]) < start + 2.0]
    # Clear of the cue (the hover point is 1.1 m from it; measured at closest 0.98 m with
    # the filter, 0.97 m on the paper's chain).
    assert min(float(r["true_fwd"]) for r in blind) > 0.5
    during = [float(r["uav_z"]) for r in rows if start < float(r["t"]) < start + 5.0]
    if chain == "moving_average":
        # Lost and scanning from 0.3 s after the start: climbed clear, not blind and low.
        assert max(during) == pytest.approx(2.5, abs=0.1)
    else:
        # Re-acquisition flies to the predicted pad first and climbs only after: found again
        # as the frames return, on the way up.
        assert max(during) > 1.5


@pytest.mark.parametrize("realism", ["ideal", "realistic"])
@pytest.mark.slow
def test_the_distractor_board_never_passes_for_the_cue(monkeypatch, realism):
    """With the search crop on the 5 x 5 distractor (a tracker that strayed), OpenCV finds
    3 x 3 inner corners on it (plain or SB detector; with the ideal camera at every
    distance, with the realistic one at some); the whole-board check rejects them as a
    patch of a larger board: at 1.6 m, the cue out of view, the estimator reports no pose;
    from 3-6 m the cue, beside it, is the one found."""
    from drake_landing.cue_pose.estimator import measure_frame
    from drake_landing.studies.vision import CueRenderer
    renderer = CueRenderer(overrides=["camera.width: 1280", "camera.height: 720",
                                      "faults.distractor: true", "camera.render_window: false",
                                      f"camera.realism: {realism}"])
    setup = renderer.setup
    offset = -cue_model.DISTRACTOR_OFFSET_Q[0]  # the camera in front of the distractor
    check = corner_detection.board_problem
    for fwd in (1.6, 3.0, 6.0):
        grey, truth = renderer.render(fwd, offset, 0.0, 0.0)
        half = 0.12 * setup.K[0, 0] / fwd  # a square, px: the crop on the distractor
        box = (639.5 - half, 359.5 - half, 639.5 + half, 359.5 + half)
        monkeypatch.setattr(corner_detection, "board_problem", lambda *args: None)
        fooled = corner_detection.detect_corners(grey, box, setup.detector)
        monkeypatch.setattr(corner_detection, "board_problem", check)
        # (the realistic camera's detector is not always fooled: it may find nothing, or
        # the cue itself in the whole frame beside the crop)
        on_distractor = fooled is not None and abs(
            fooled.corners[:, 0].mean() - 639.5) < 2 * half
        assert on_distractor or realism == "realistic"
        if on_distractor and fwd < 2:  # the distractor alone in the crop: refused as such
            assert check(grey, fooled.corners) == "larger_board"
        pose, _ = measure_frame(setup, grey, None, box, (truth[3], setup.yaw_prior_sigma_rad))
        if fwd < 2:
            assert pose is None
        else:
            assert pose is not None and abs(pose.side - truth[1]) < 0.2


def test_loss_columns_cover_the_whole_run_to_the_last_row():
    """Two losses: one reacquired (0.3 s), one lasting to the final row (0.45 s, touchdown
    between ticks); take-off misses and the committed landing's are not counted."""
    from drake_landing.sim.log import LOG_COLUMNS, add_loss_columns
    ticks = [(0.0, 0, "takeoff"), (0.1, 1, "tracking"), (0.2, 0, "tracking"),
             (0.3, 0, "tracking"), (0.4, 1, "tracking"), (0.5, 1, "tracking"),
             (0.6, 0, "scanning"), (0.7, 0, "scanning"), (0.95, 0, "scanning")]
    rows = []
    for t, valid, mode in ticks:
        row = [0.0] * len(LOG_COLUMNS)
        row[LOG_COLUMNS.index("t")], row[LOG_COLUMNS.index("est_valid")] = t, valid
        row[LOG_COLUMNS.index("mode")], row[LOG_COLUMNS.index("event")] = mode, ""
        rows.append(row)
    loss = add_loss_columns(rows)
    assert loss["cue_lost_events"] == 2
    assert loss["max_cue_lost_s"] == pytest.approx(0.45)
    events = [r[LOG_COLUMNS.index("event")] for r in rows]
    assert events == ["", "", "cue_lost", "", "cue_reacquired", "", "cue_lost", "", ""]
    assert rows[-1][LOG_COLUMNS.index("cue_lost_s")] == pytest.approx(0.45)
