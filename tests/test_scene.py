"""The assembled scene: gimbal frame, camera geometry and a rendered frame of the cue."""

import math

import cv2
import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from drake_landing.camera.renderer import focal_length_px
from drake_landing.common import paths
from drake_landing.cues import model as cue_model
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.diagram import build_landing_diagram, initial_uav_state


@pytest.fixture(scope="module")
def stationary():
    scenario = load_scenario(paths.scenario_path("stationary_yaw45"))
    return scenario, build_landing_diagram(scenario)


def set_uav(landing, context, x):
    landing.set_uav_state(context, x)


def test_gimbal_stays_level_while_the_uav_tilts(stationary):
    scenario, landing = stationary
    context = landing.diagram.CreateDefaultContext()
    x = np.zeros(12)
    x[:3] = [-2.0, 0.5, 1.2]
    x[3], x[4], x[5] = math.radians(25), math.radians(-25), math.radians(30)
    set_uav(landing, context, x)
    query = landing.scene_graph.get_query_output_port().Eval(
        landing.scene_graph.GetMyContextFromRoot(context))
    X_WG = query.GetPoseInWorld(landing.gimbal.frame_id)
    rpy = RollPitchYaw(X_WG.rotation())
    assert rpy.roll_angle() == 0.0 and rpy.pitch_angle() == 0.0
    assert rpy.yaw_angle() == pytest.approx(math.radians(30), abs=1e-12)
    # The mount point is on the (tilted) body.
    R_WB = RollPitchYaw(x[3], x[4], x[5]).ToRotationMatrix()
    offset = [scenario.camera.offset_forward_m, 0, scenario.camera.offset_up_m]
    np.testing.assert_allclose(X_WG.translation(), x[:3] + R_WB.multiply(offset), atol=1e-12)
    # The camera's optical axis is horizontal, its image x axis level.
    X_WC = landing.camera.body_pose_in_world_output_port().Eval(
        landing.camera.GetMyContextFromRoot(context))
    R = X_WC.rotation().matrix()
    assert R[2, 2] == 0.0 and R[2, 0] == 0.0  # z (optical axis) and x have no world-z part.
    np.testing.assert_allclose(R[:, 2], [math.cos(x[5]), math.sin(x[5]), 0], atol=1e-12)


def test_initial_state_is_on_the_ground_beside_the_pad(stationary):
    scenario, _ = stationary
    x0 = initial_uav_state(scenario)
    assert x0[2] == pytest.approx(scenario.uav.body_size_m[2] / 2)
    np.testing.assert_allclose(x0[:2], [-3.0, 1.5])
    assert math.degrees(x0[5]) == pytest.approx(45.0)


def project_cue_corners(scenario, X_WC):
    """Pixel positions of the cue's 9 inner corners through an ideal pinhole camera with
    Drake's CameraInfo intrinsics (principal point at (w/2 - 0.5, h/2 - 0.5))."""
    X_WQ = RigidTransform(RollPitchYaw(0, 0, 0), [0, 0, scenario.platform.deck_height_m]) @ \
        cue_model.X_PQ(scenario.cue)
    p_CQ = (X_WC.inverse() @ X_WQ).multiply(cue_model.inner_corners_Q(scenario.cue).T)
    f = focal_length_px(scenario.camera)
    u = f * p_CQ[0] / p_CQ[2] + scenario.camera.width / 2 - 0.5
    v = f * p_CQ[1] / p_CQ[2] + scenario.camera.height / 2 - 0.5
    return np.stack([u, v], axis=1)


@pytest.mark.parametrize("distance_m,side_m", [(3.0, 0.0), (3.0, 0.6)])
def test_rendered_frame_shows_the_cue(stationary, distance_m, side_m):
    scenario, landing = stationary
    context = landing.diagram.CreateDefaultContext()
    cue_height = scenario.platform.deck_height_m + scenario.cue.height_m
    x = np.zeros(12)
    # Camera 3 m from the cue plane, level with the cue centre, facing it.
    x[:3] = [scenario.cue.forward_offset_m - distance_m - scenario.camera.offset_forward_m,
             side_m, cue_height]
    set_uav(landing, context, x)
    image = landing.diagram.GetOutputPort("color_image").Eval(context)
    rgba = np.asarray(image.data)
    assert rgba.shape == (scenario.camera.height, scenario.camera.width, 4)
    grey = cv2.cvtColor(rgba, cv2.COLOR_RGBA2GRAY)
    # Lit: not the black ground of a headlight-only scene.
    assert np.median(grey[-100:, :]) > 60
    found, corners = cv2.findChessboardCorners(
        grey, (3, 3), flags=cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
    assert found
    X_WC = landing.camera.body_pose_in_world_output_port().Eval(
        landing.camera.GetMyContextFromRoot(context))
    expected = project_cue_corners(scenario, X_WC)
    detected = corners.reshape(-1, 2)
    # Same place in the image (order aside): the centroid within 1.5 px, every corner near
    # a projected one.
    np.testing.assert_allclose(detected.mean(axis=0), expected.mean(axis=0), atol=1.5)
    nearest = np.min(np.linalg.norm(detected[:, None] - expected[None], axis=2), axis=1)
    assert nearest.max() < 2.0
    # The board's apparent size matches the pinhole model: square side f * 0.12 / 3.
    spacing = np.linalg.norm(np.diff(expected[:3], axis=0), axis=1).mean()
    assert spacing == pytest.approx(focal_length_px(scenario.camera) * 0.12 / distance_m,
                                    rel=0.02)


def test_texture_on_disk_matches_the_cue_model():
    on_disk = cv2.imread(str(paths.models_dir() / "cue_checkerboard_4x4.png"),
                         cv2.IMREAD_GRAYSCALE)
    np.testing.assert_array_equal(on_disk, cue_model.texture_image())
