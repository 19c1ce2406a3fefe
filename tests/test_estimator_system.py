"""The CuePoseEstimator and KeypointCamera systems: fixed inputs, periodic updates, and
rendered frames against ground truth."""

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.sensors import ImageRgba8U
from test_vision import synthetic_board_image

from drake_landing.camera import camera_model
from drake_landing.camera.gimbal_frame import X_WG_from_state
from drake_landing.camera.keypoint_camera import X_GC, KeypointCamera
from drake_landing.camera.renderer import opencv_camera_matrix
from drake_landing.common import paths
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose.estimator import CUE_POSE_SIZE, CuePoseEstimator, EstimatorSetup
from drake_landing.cue_pose.layout import CuePoseVector
from drake_landing.cues import model as cue_model
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.diagram import build_landing_diagram


def setup_for(overrides=()):
    scenario = load_scenario(None, list(overrides))
    return scenario, EstimatorSetup.from_scenario(scenario, opencv_camera_matrix(scenario.camera))


def image_value(grey):
    image = ImageRgba8U(grey.shape[1], grey.shape[0])
    image.mutable_data[:, :, :3] = grey[:, :, None]
    image.mutable_data[:, :, 3] = 255
    return image


def test_estimator_update_with_a_fixed_image():
    scenario, setup = setup_for()
    truth = (3.0, 0.25, -0.1, math.radians(8))
    estimator = CuePoseEstimator(setup, source="image")
    context = estimator.CreateDefaultContext()
    estimator.color_image_input_port().FixValue(context, image_value(
        synthetic_board_image(*truth)))
    before = CuePoseVector(estimator.cue_pose_output_port().Eval(context))
    assert before.valid == 0  # Before a tick.
    state = estimator.EvalUniquePeriodicDiscreteUpdate(context)
    context.SetDiscreteState(state)
    pose = estimator.cue_pose_output_port().Eval(context)
    assert pose.shape == (CUE_POSE_SIZE,)
    assert CuePoseVector(pose).valid == 1 and CuePoseVector(pose).filter_active == 0
    err = CuePoseVector(pose).pose - truth
    assert abs(err[0]) < 0.01 and abs(err[2]) < 0.01  # fwd and vert within 1 cm at 3 m.
    assert abs(err[1]) < 0.05 and abs(math.degrees(err[3])) < 1.0  # side, yaw: see README.
    # The 9 inner corners and the 16 outer ones.
    view = CuePoseVector(pose)
    assert view.corner_count == 25 and view.reprojection_error_px < 0.5
    # The pixel offset of the cue centre, as a fraction of the width: the cue is 4.8 deg to
    # the right of the camera but the camera looks 8 deg right, so it shows left of centre.
    bearing = math.atan2(truth[1], truth[0]) - truth[3]
    expected = setup.K[0, 0] * math.tan(bearing) / scenario.camera.width
    assert CuePoseVector(pose).px_offset_x == pytest.approx(expected, abs=0.002)
    assert CuePoseVector(pose).px_offset_y < 0  # vert = -0.1: the cue is above the camera.
    raw = estimator.raw_cue_pose_output_port().Eval(context)
    np.testing.assert_allclose(CuePoseVector(raw).pose, CuePoseVector(pose).pose)

    # A blank frame: invalid, and the last valid estimate is kept.
    estimator.color_image_input_port().FixValue(
        context, image_value(np.full((720, 1280), 120, np.uint8)))
    context.SetDiscreteState(estimator.EvalUniquePeriodicDiscreteUpdate(context))
    blank = estimator.cue_pose_output_port().Eval(context)
    assert CuePoseVector(blank).valid == 0
    np.testing.assert_array_equal(CuePoseVector(blank).pose, CuePoseVector(pose).pose)


def test_filter_activates_after_the_window_in_a_simulation():
    scenario, setup = setup_for()
    estimator = CuePoseEstimator(setup, source="keypoints")
    context = estimator.CreateDefaultContext()
    p_C = setup.corners_Q + [0.2, 0.1, 4.0]
    uv = p_C[:, :2] / p_C[:, 2:] * [setup.K[0, 0], setup.K[1, 1]] + setup.K[:2, 2]
    estimator.keypoints_input_port().FixValue(context, uv)
    simulator = Simulator(estimator, context)
    simulator.AdvanceTo(0.85)  # Ticks at 0, 0.1, ..., 0.8: nine samples.
    assert CuePoseVector(estimator.cue_pose_output_port().Eval(context)).filter_active == 0
    simulator.AdvanceTo(0.95)  # The tenth.
    pose = estimator.cue_pose_output_port().Eval(context)
    assert CuePoseVector(pose).filter_active == 1
    # Cue origin 0.2 m right of and 0.1 m below the camera, 4 m ahead, head-on.
    np.testing.assert_allclose(CuePoseVector(pose).pose, [4.0, 0.2, 0.1, 0.0], atol=1e-9)


def test_keypoint_camera_matches_the_rendered_geometry():
    scenario, setup = setup_for(["camera.keypoint_noise_px: 0"])
    camera = KeypointCamera(setup.K, scenario.camera, scenario.cue, 0.1, seed=1)
    context = camera.CreateDefaultContext()
    x = np.zeros(12)
    x[:3] = [-3.0, 0.4, 1.1]
    x[5] = math.radians(5)
    platform = np.array([0, 0, scenario.platform.deck_height_m, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    camera.X_WG_input_port().FixValue(context, X_WG_from_state(x, scenario.camera))
    camera.platform_state_input_port().FixValue(context, platform)
    uv = camera.keypoints_output_port().Eval(context)
    pose = pnp.estimate_pose(setup.K, setup.corners_Q, uv)
    X_WQ = RigidTransform(RollPitchYaw(0, 0, 0), platform[:3]) @ cue_model.X_PQ(scenario.cue)
    truth = cue_model.relative_pose(X_WG_from_state(x, scenario.camera) @ X_GC, X_WQ)
    np.testing.assert_allclose(pose.as_array(), truth, atol=1e-6)
    # Out of range: nothing seen.
    far = scenario.camera.keypoint_max_range_m + 1
    x[0] = -far
    camera.X_WG_input_port().FixValue(context, X_WG_from_state(x, scenario.camera))
    assert np.all(np.isnan(camera.keypoints_output_port().Eval(context)))


def test_keypoint_noise_is_seeded_per_frame():
    scenario, setup = setup_for()
    camera = KeypointCamera(setup.K, scenario.camera, scenario.cue, 0.1, seed=4)
    context = camera.CreateDefaultContext()
    x = np.zeros(12)
    x[:3] = [-3.0, 0.0, 1.15]
    camera.X_WG_input_port().FixValue(context, X_WG_from_state(x, scenario.camera))
    camera.platform_state_input_port().FixValue(
        context, np.array([0, 0, 0.9, 0, 0, 0, 0, 0, 0, 0, 0, 0]))
    context.SetTime(0.3)
    a = camera.keypoints_output_port().Eval(context).copy()
    context.SetTime(0.3)
    b = camera.keypoints_output_port().Eval(context)
    np.testing.assert_array_equal(a, b)
    context.SetTime(0.4)
    c = camera.keypoints_output_port().Eval(context)
    noise = (c - a).ravel()
    assert 0.2 < np.std(noise) / math.sqrt(2) < 0.45  # 0.3 px per corner.


@pytest.fixture(scope="module")
def rendered():
    scenario = load_scenario(paths.scenario_path("stationary_yaw45"),
                             ["camera.supersample: 2"])
    landing = build_landing_diagram(scenario)
    return scenario, landing


def render_and_estimate(rendered, x, prior_steps=()):
    """Runs the estimator's update on frames rendered from x (after rendering the prior
    states, so the crop path has a track)."""
    scenario, landing = rendered
    context = landing.diagram.CreateDefaultContext()
    estimator = landing.estimator
    est_context = estimator.GetMyMutableContextFromRoot(context)
    for xs in [*prior_steps, x]:
        landing.set_uav_state(context, xs)
        est_context.SetDiscreteState(estimator.EvalUniquePeriodicDiscreteUpdate(est_context))
    pose = estimator.raw_cue_pose_output_port().Eval(est_context)
    X_WQ = RigidTransform(RollPitchYaw(0, 0, 0), [0, 0, scenario.platform.deck_height_m]) @ \
        cue_model.X_PQ(scenario.cue)
    truth = cue_model.relative_pose(X_WG_from_state(x, scenario.camera) @ X_GC, X_WQ)
    return pose, truth


def uav_at(scenario, fwd, side, vert, yaw_deg):
    x = np.zeros(12)
    cue_z = scenario.platform.deck_height_m + scenario.cue.height_m
    x[:3] = [scenario.cue.forward_offset_m - fwd - scenario.camera.offset_forward_m, -side,
             cue_z - vert]
    x[5] = math.radians(yaw_deg)
    return x


def test_rendered_estimate_at_3m(rendered):
    scenario, _ = rendered
    pose, truth = render_and_estimate(rendered, uav_at(scenario, 3.0, 0.3, 0.1, 0.0))
    assert CuePoseVector(pose).valid == 1
    err = CuePoseVector(pose).pose - truth
    assert abs(err[0]) < 0.01 and abs(err[2]) < 0.01  # fwd, vert within 1 cm
    assert abs(err[1]) < 0.05 and abs(math.degrees(err[3])) < 1.0


@pytest.mark.slow
def test_rendered_estimate_at_15m_tracked(rendered):
    """Tracked from 10 m out to 15 m, in the 12 views of a grid of side and height offsets
    that keep the board whole in the frame: forward within 1 % of range at the median and
    2.5 % at worst (the corner noise of a 7 px square: 0.145 m and 0.30 m measured; a single
    view's error is that noise), vertical within 5 cm."""
    scenario, _ = rendered
    errors = []
    for side in (-0.6, -0.3, 0.0, 0.2, 0.4, 0.7):
        for vert in (-0.2, 0.0, 0.3):
            approach = [uav_at(scenario, d, side, vert, 0.0) for d in (10.0, 12.0, 13.5)]
            pose, truth = render_and_estimate(rendered, uav_at(scenario, 15.0, side, vert, 0.0),
                                              approach)
            if CuePoseVector(pose).valid == 1:
                errors.append(CuePoseVector(pose).pose - truth)
    errors = np.abs(np.array(errors))
    assert len(errors) >= 12
    assert np.median(errors[:, 0]) < 0.01 * 15.0 and errors[:, 0].max() < 0.025 * 15.0
    assert errors[:, 2].max() < 0.05


def test_yaw_prior_holds_the_branch_while_the_filter_fills():
    """At eye level with the cue, 4.5 m ahead and 1.2 m to the side, the planar ambiguity's
    mirror branch (yaw and side flipped) wins some frames when each frame is solved alone.
    The estimator carries the last estimate's yaw as a prior from the first frame in
    sight, so no frame of the window that fills after acquisition flips. That is with the
    9 inner corners (the paper's points); the outer corners' wider baseline alone removes the
    mirror branch here (0 of 200 frames flip, against 10 of 200 with the inner ones)."""
    truth = np.array([4.5, 1.17, -0.05, 0.15])  # fwd, side, vert (m), yaw (rad)
    R_CQ = RollPitchYaw(0.0, truth[3], 0.0).ToRotationMatrix().matrix().T
    t_C = -R_CQ @ np.array([-truth[1], -truth[2], -truth[0]])
    _, setup = setup_for()
    clean = camera_model.project(setup.K, R_CQ, t_C, setup.corners_Q)
    rng = np.random.default_rng(18)
    every = [pnp.estimate_pose(setup.K, setup.corners_Q, clean + rng.normal(0, 0.3, clean.shape),
                               setup.estimator) for _ in range(200)]
    assert all(abs(p.yaw - truth[3]) < 0.1 for p in every)
    scenario, setup = setup_for(["cue.outer_corners: false"])
    clean = camera_model.project(setup.K, R_CQ, t_C, setup.corners_Q)
    rng = np.random.default_rng(18)
    noisy = [clean + rng.normal(0, 0.3, clean.shape) for _ in range(200)]
    alone = [pnp.estimate_pose(setup.K, setup.corners_Q, uv, setup.estimator) for uv in noisy]
    flips = [k for k, p in enumerate(alone) if abs(p.yaw - truth[3]) > 0.1]
    right = [k for k, p in enumerate(alone) if abs(p.yaw - truth[3]) < 0.05]
    # The ambiguity is real at this pose (measured: 10 of 200 frames flip alone). A track
    # that starts right (acquisition happens below eye level, where the solve is
    # unambiguous, see the take-off) and meets four of those frames while the filter's
    # window fills (frames 1-8), where the filter is not active yet:
    assert len(flips) >= 4
    order = [right[0]] + [k for pair in zip(flips[:4], right[1:5]) for k in pair] + right[5:36]
    assert any(k in flips for k in order[:setup.estimator.filter_window])
    frames = [noisy[k] for k in order]
    first = 0
    estimator = CuePoseEstimator(setup, source="keypoints")
    context = estimator.CreateDefaultContext()
    flipped = 0
    for uv in frames[first:]:
        estimator.keypoints_input_port().FixValue(context, uv)
        context.SetDiscreteState(estimator.EvalUniquePeriodicDiscreteUpdate(context))
        raw = estimator.raw_cue_pose_output_port().Eval(context)
        flipped += abs(CuePoseVector(raw).yaw - truth[3]) > 0.1
    assert flipped == 0


def test_yaw_prior_is_carried_over_the_uavs_own_turn():
    """Two frames 12 m out (where the corners barely fix the yaw and the prior matters): the
    UAV turns 6 deg left between them, so the relative yaw drops by 6 deg. With the heading
    connected the prior follows the turn and the second estimate is right; the sign is the
    scene's (the UAV state giving relative yaw y + d has heading h - d)."""
    from drake_landing.studies.vision import CueRenderer
    renderer = CueRenderer(overrides=["camera.width: 64", "camera.height: 36"])
    yaw0, turn = 0.10, math.radians(6)
    x0 = renderer.uav_state_for(12.0, 0.5, -0.1, yaw0)
    x1 = renderer.uav_state_for(12.0, 0.5, -0.1, yaw0 - turn)
    assert math.remainder(x1[5] - x0[5], math.tau) == pytest.approx(turn, abs=1e-9)

    scenario, setup = setup_for()

    def keypoints(yaw, noise_px):
        R_CQ = RollPitchYaw(0.0, yaw, 0.0).ToRotationMatrix().matrix().T
        t_C = -R_CQ @ np.array([-0.5, 0.1, -12.0])
        uv = camera_model.project(setup.K, R_CQ, t_C, setup.corners_Q)
        return uv + np.random.default_rng(3).normal(0, noise_px, uv.shape)

    def second_yaw(connect_heading):
        estimator = CuePoseEstimator(setup, source="keypoints")
        context = estimator.CreateDefaultContext()
        # An exact first frame, then a noisy one (at 12 m 0.3 px moves the yaw of a frame
        # solved alone by about 0.1 rad).
        for yaw, x, noise in ((yaw0, x0, 0.0), (yaw0 - turn, x1, 0.3)):
            estimator.keypoints_input_port().FixValue(context, keypoints(yaw, noise))
            if connect_heading:
                estimator.uav_state_input_port().FixValue(context, x)
            context.SetDiscreteState(estimator.EvalUniquePeriodicDiscreteUpdate(context))
        return CuePoseVector(estimator.raw_cue_pose_output_port().Eval(context)).yaw

    with_heading = abs(second_yaw(True) - (yaw0 - turn))
    without = abs(second_yaw(False) - (yaw0 - turn))
    assert with_heading < math.radians(1.5)
    assert without > 1.5 * with_heading  # the stale prior holds the solve back


def test_a_lost_cue_is_searched_at_full_scale_every_few_frames():
    s = load_scenario(None, ["estimator.full_search_every: 4"])
    setup = EstimatorSetup.from_scenario(s, opencv_camera_matrix(s.camera))
    full = [setup.lost_search(missed).detector.full_search for missed in range(9)]
    assert full == [True, False, False, False, True, False, False, False, True]
    assert setup.lost_search(3).detector.coarse_scale == 0.5  # the coarse one every frame
    every = load_scenario(None, ["estimator.full_search_every: 1"])
    assert EstimatorSetup.from_scenario(every, setup.K).lost_search(3).detector.full_search
