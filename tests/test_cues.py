"""The cue plug-in interface: every registered cue honours the contract, and a cue that is
not the checkerboard flies the estimator through it."""

import dataclasses
import math

import numpy as np
import pytest
from pydrake.math import RollPitchYaw

from drake_landing.camera import camera_model
from drake_landing.common.settings import ConfigError
from drake_landing.cue_pose.estimator import EstimatorSetup, measure_frame
from drake_landing.cues import corner_detection, settings
from drake_landing.cues.base import Cue, Visual
from drake_landing.cues.checkerboard import CheckerboardCue
from drake_landing.cues.registry import CUES, make_cue
from drake_landing.cues.settings import CueConfig
from drake_landing.scenario.loading import load_scenario
from drake_landing.studies.vision import CueRenderer


def test_registry_matches_the_config_kinds():
    assert set(CUES) == set(settings.CUE_KINDS) | {settings.PAD_MARKER_KIND}
    assert isinstance(make_cue(CueConfig()), CheckerboardCue)
    with pytest.raises(ConfigError, match="cue.kind"):
        load_scenario(None, ["cue.kind: no_such_cue"])
    with pytest.raises(ValueError, match="no_such_cue"):
        make_cue(CueConfig(kind="no_such_cue"))


SIZED_CHECKERBOARD = ["cue.rows: 5", "cue.cols: 6", "cue.square_m: 0.08"]


# The pad marker, chosen by guidance.kind, is read from above by a camera looking down.
PAD_MARKER = ["guidance.kind: pad_marker", "camera.pitch_deg: -90", "camera.offset_forward_m: 0"]


@pytest.mark.parametrize("kind,extra", [(k, []) for k in sorted(settings.CUE_KINDS)]
                         + [("checkerboard", SIZED_CHECKERBOARD),
                            (settings.PAD_MARKER_KIND, PAD_MARKER)])
@pytest.mark.slow
def test_every_cue_honours_the_contract(kind, extra):
    assert set(CUES) == {*settings.CUE_KINDS, settings.PAD_MARKER_KIND}  # each one here
    board = kind != settings.PAD_MARKER_KIND
    renderer = CueRenderer(overrides=[f"cue.kind: {kind}"] * board + extra)
    cue = renderer.setup.cue
    assert cue.kind == kind
    p = cue.points_Q
    assert p.ndim == 2 and p.shape[1] == 3 and len(p) >= cue.min_points >= 4
    if board:
        np.testing.assert_allclose(p[:, 2], 0.0)  # on the board's plane
        np.testing.assert_allclose(p.mean(axis=0)[:2], 0.0, atol=1e-12)  # Q at the centre
    else:  # on the pad's plane, centred on the pad below the board's frame
        np.testing.assert_allclose(p[:, 1], p[0, 1])
        np.testing.assert_allclose(p.mean(axis=0)[[0, 2]], [0.0, -1.0], atol=1e-12)
    assert cue.panel_size_m >= cue.pattern_width_m > 0
    assert all(isinstance(v, Visual) for v in cue.visuals()) and cue.visuals()
    # Found where it is in a rendered frame, in the fixed order, nothing in an empty one.
    grey, truth = renderer.render(*((3.0, 0.2, -0.1, math.radians(8)) if board
                                    else (1.1, 0.1, 1.5, math.radians(8))))
    detection = cue.detect(grey)
    assert detection is not None and detection.corners.shape == (len(p), 2)
    expected = renderer.projected_corners(truth)
    np.testing.assert_allclose(detection.corners, expected, atol=1.0)
    assert cue.detect(np.full_like(grey, 200)) is None


class FiveDotCue(Cue):
    """A plug-in written outside the package: five dots (a square's corners and its
    centre), detected here from a table of where they are (a stand-in for any detector)."""

    kind = "five_dots"

    def __init__(self, config, found_px):
        super().__init__(config)
        self.found_px = found_px

    @property
    def points_Q(self):
        return np.array([[-0.2, -0.2, 0], [0.2, -0.2, 0], [0.2, 0.2, 0], [-0.2, 0.2, 0],
                         [0.0, 0.0, 0.0]])

    @property
    def panel_size_m(self):
        return 0.5

    @property
    def pattern_width_m(self):
        return 0.4

    def detect(self, grey, prior_box=None, params=None):
        return corner_detection.Detection(corners=self.found_px, method="table")

    def visuals(self):
        return []


def test_the_estimator_solves_any_plug_in_from_the_points_it_sees():
    scenario = load_scenario(None, ["camera.kind: rendered"])
    K = camera_model.camera_matrix(1280, 720, 933.0, 933.0, 639.5, 359.5)
    setup = EstimatorSetup.from_scenario(scenario, K)
    truth = (2.5, 0.1, -0.05, math.radians(5))
    fwd, side, vert, yaw = truth
    R_CQ = RollPitchYaw(0.0, yaw, 0.0).ToRotationMatrix().matrix().T
    t_C = -R_CQ @ np.array([-side, -vert, -fwd])
    dots = FiveDotCue(scenario.cue, None)
    uv = camera_model.project(K, R_CQ, t_C, dots.points_Q)
    dots.found_px = uv
    plugged = dataclasses.replace(setup, cue=dots)
    pose, corners = measure_frame(plugged, np.zeros((720, 1280), np.uint8), None, None)
    assert pose is not None
    np.testing.assert_allclose(pose.as_array(), truth, atol=1e-6)
    # A partial view (a NaN row, an occluded dot): solved from the four it sees.
    hidden = uv.copy()
    hidden[1] = np.nan
    dots.found_px = hidden
    pose, corners = measure_frame(plugged, np.zeros((720, 1280), np.uint8), None, None)
    np.testing.assert_allclose(pose.as_array(), truth, atol=1e-6)
    assert len(corners) == 4
    # Two hidden: three points are below min_points, no pose.
    hidden[2] = np.nan
    assert measure_frame(plugged, np.zeros((720, 1280), np.uint8), None, None) == (None, None)


def test_aruco_points_are_the_boards_and_the_texture_is_shipped():
    import cv2

    from drake_landing.common import paths
    from drake_landing.cues.aruco_board import ArucoBoardCue, aruco_texture_image
    cue = ArucoBoardCue(CueConfig(kind="aruco_board"))
    board = np.array(cue._board.getObjPoints(), float).reshape(-1, 3)
    np.testing.assert_allclose(cue.points_Q + [0.24, 0.24, 0], board, atol=1e-6)
    on_disk = cv2.imread(str(paths.models_dir() / "cue_aruco_2x2.png"), cv2.IMREAD_GRAYSCALE)
    np.testing.assert_array_equal(on_disk, aruco_texture_image())


@pytest.mark.slow
def test_aruco_board_keeps_a_pose_with_a_quarter_occluded_the_checkerboard_does_not():
    from drake_landing.studies.vision import occlusion_trial
    pose = (3.0, 0.15, -0.1, math.radians(6))
    aruco = CueRenderer(overrides=["cue.kind: aruco_board"])
    estimate, truth, corners = occlusion_trial(aruco, pose)
    assert estimate is not None and len(corners) == 12  # three markers of four
    # Forward and vertical within 3 cm; the side couples with the yaw in one frame without
    # the tracker's yaw prior (median 1.3 cm at 3 m with all four markers, 4.5 cm here).
    np.testing.assert_allclose(estimate.as_array()[[0, 2]], truth[[0, 2]], atol=0.03)
    assert abs(estimate.side - truth[1]) < 0.06
    checkerboard = CueRenderer()
    assert occlusion_trial(checkerboard, pose)[0] is None


def test_green_bar_needs_colour():
    cue = make_cue(CueConfig(kind="green_bar"))
    assert cue.image == "rgb" and len(cue.points_Q) == 4
    renderer = CueRenderer(overrides=["cue.kind: green_bar"])
    rgb, _ = renderer.render(4.0, 0.0, 0.0, 0.0)
    assert rgb.ndim == 3 and cue.detect(rgb) is not None
    assert cue.detect(rgb[:, :, 0].copy()) is None  # a grey frame: no colour to filter


@pytest.mark.parametrize("kind", ["green_bar", "aruco_board"])
@pytest.mark.slow
def test_rendered_landing_at_2mps_with_each_cue(kind, tmp_path):
    from drake_landing.common import paths
    from drake_landing.sim.run import RunOptions, run
    scenario = load_scenario(paths.scenario_path("straight_2mps"), [f"cue.kind: {kind}"])
    result = run(scenario, RunOptions(output_dir=tmp_path, figures=False, quiet=True))
    assert result["landed"] and result["landing_error_m"] < 0.15, result


def test_keypoint_faults_carry_any_cues_points(tmp_path):
    # The fault layer's frame buffer holds the cue's own number of points (16 for ArUco).
    from drake_landing.common import paths
    from drake_landing.sim.run import RunOptions, run
    scenario = load_scenario(paths.scenario_path("straight_2mps"), [
        "cue.kind: aruco_board", "camera.kind: keypoints", "faults.drop_probability: 0.1"])
    result = run(scenario, RunOptions(output_dir=tmp_path, figures=False, quiet=True))
    assert result["landed"], result


def test_checkerboard_sizes():
    cue = make_cue(load_scenario(None, SIZED_CHECKERBOARD).cue)
    # 5 x 4 inner corners, then the outer ones: 7 along the top and the bottom, 4 down
    # each side; the inner ones frame the tracking box.
    assert len(cue.points_Q) == 5 * 4 + 2 * 7 + 2 * 4 and cue.pattern == (5, 4)
    assert cue.n_track_points == 20
    assert cue.pattern_width_m == pytest.approx(0.48)
    assert cue.panel_size_m == pytest.approx(8 * 0.08)
    # Drawn square by square: 15 black squares of 30, a white panel and the backing.
    assert len(cue.visuals()) == 15 + 2
    with pytest.raises(ConfigError, match="cue.rows"):
        load_scenario(None, ["cue.rows: 2"])
    with pytest.raises(ConfigError, match="cue.cols"):
        load_scenario(None, ["cue.kind: aruco_board", "cue.cols: 5"])
