"""The industry's way beside the paper's: the camera's mount and pitch, the pad marker cue
(AprilTag 36h11, single or nested), the pitched camera's level pose solve, the fused frame,
the precision landing's decisions and the landings each guidance flies."""

from __future__ import annotations

import dataclasses
import glob
import json
import math
import re
from pathlib import Path

import cv2
import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from drake_landing.camera.calibration_file import CameraCalibration, write_calibration
from drake_landing.camera.camera_model import camera_matrix
from drake_landing.camera.gimbal_frame import R_GC, camera_R_GC, camera_R_LC
from drake_landing.camera.keypoint_camera import project_keypoints
from drake_landing.camera.settings import CameraConfig
from drake_landing.cli import estimate as estimate_cli
from drake_landing.cli.simulate import main as simulate
from drake_landing.common.settings import ConfigError
from drake_landing.control import precision_landing as pl
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose.settings import EstimatorConfig
from drake_landing.cues import model
from drake_landing.cues import pad_marker as pm
from drake_landing.cues.registry import make_cue
from drake_landing.cues.settings import CueConfig
from drake_landing.estimation import relative_state as rs
from drake_landing.estimation.relative_state_estimator import RelativeStateSetup
from drake_landing.scenario import guidance
from drake_landing.scenario.loading import load_scenario
from drake_landing.studies.vision import CueRenderer

PHOTOS = Path(__file__).parent / "data" / "apriltag_photos"
F_PX = 640 / math.tan(math.radians(34.5))  # the default camera's 69 deg horizontal view
K = camera_matrix(1280, 720, F_PX, F_PX, 639.5, 359.5)


def _pad_cue(nested_m: float = 0.12) -> CueConfig:
    return guidance.pad_marker_cue(dataclasses.replace(CueConfig(),
                                                       pad_nested_marker_m=nested_m))


X_WQ = RigidTransform(model.R_PQ, [1.0, 0.0, 0.25])  # the default cue frame, pad at origin


def _views(rng, n, camera):
    """n random views of the pad from above, behind it as far as the camera looks ahead:
    (X_WG of the mount, the level frame's truth)."""
    for _ in range(n):
        h, (dx, dy), yaw = rng.uniform(0.5, 6.0), rng.uniform(-0.5, 0.5, 2), rng.uniform(-0.5, 0.5)
        dx -= h / math.tan(math.radians(-camera.pitch_deg))
        roll, pitch = (rng.uniform(-0.2, 0.2, 2) if camera.mount == "body" else (0.0, 0.0))
        X_WG = RigidTransform(RollPitchYaw(roll, pitch, yaw), [dx, dy, h])
        yield X_WG, model.relative_pose(
            RigidTransform(RollPitchYaw(0, 0, yaw), [dx, dy, h]) @ RigidTransform(R_GC), X_WQ)


def _solve_errors(camera, level, n=150, seed=0):
    """[fwd, side, vert, yaw errors, the attitude's error (rad)] of each view solved."""
    rng = np.random.default_rng(seed)
    cue = make_cue(_pad_cue())
    errors = []
    for X_WG, truth in _views(rng, n, camera):
        X_WC = X_WG @ RigidTransform(camera_R_GC(camera))
        uv = cue.visible_points(project_keypoints(K, X_WC, X_WQ, cue.points_Q, 1280, 720, 50.0,
                                                  0.3, rng, max_view_angle_deg=90.0))
        seen = np.isfinite(uv[:, 0])
        if seen.sum() < 4:
            continue
        pose = pnp.estimate_pose(K, cue.points_Q[seen], uv[seen],
                                 EstimatorConfig(level_camera=level), R_LC=camera_R_LC(camera))
        assert pose is not None
        # The mount's level frame L (right-down-forward on G) in Q, solved and true.
        R_QL = pnp.rotation_from_yaw_pitch_roll(pose.yaw, pose.pitch, pose.roll)
        R_QL_true = (X_WQ.inverse() @ X_WG @ RigidTransform(R_GC)).rotation().matrix()
        angle = math.acos(np.clip((np.trace(R_QL.T @ R_QL_true) - 1) / 2, -1, 1))
        errors.append(np.r_[pose.as_array() - truth, angle])
    return np.array(errors)


def test_a_camera_looking_down_on_the_gimbal_is_solved_level():
    """The pitched camera's level solve (pitched_level_pose) against the 6-DoF solve, on
    the pad marker seen from 0.5-6 m with 0.3 px of noise: measured 0.6 mm, 0.6 mm, 4 mm,
    0.08 deg mean error against 68 mm, 68 mm, 10 mm for the 6-DoF (the tilt ambiguity)."""
    camera = CameraConfig(pitch_deg=-90.0)
    level, free = _solve_errors(camera, True), _solve_errors(camera, False)
    assert len(level) > 100
    mean_level, mean_free = np.abs(level[:, :4]).mean(axis=0), np.abs(free[:, :4]).mean(axis=0)
    assert np.all(mean_level[:2] < 0.002) and mean_level[2] < 0.01
    assert mean_level[3] < math.radians(0.2)
    assert np.all(mean_free[:2] > 10 * mean_level[:2])


def test_a_camera_fixed_on_the_body_reads_the_bodys_roll_and_pitch():
    """A camera fixed 60 deg down on a body rolled and pitched up to 11 deg: the 6-DoF solve
    in the mount's frame gives the body's attitude (measured: median 0.4 deg, 90 % within
    1.0 deg; no gimbal lock, the camera's own pitch is known) and the camera's position
    (median 1.2-1.5 cm, 90 % within 4-6.3 cm: each tenth of a degree of tilt is 1 cm at 6 m,
    twenty times the gimbal's level solve)."""
    camera = CameraConfig(mount="body", pitch_deg=-60.0)
    e = _solve_errors(camera, False)
    assert len(e) > 50
    angle = np.degrees(e[:, 4])
    assert np.median(angle) < 0.5 and np.percentile(angle, 90) < 1.5
    # Without the gimbal's level, the planar tag's two-fold ambiguity remains: measured,
    # one view in 138 flipped onto its mirror (42 deg).
    assert np.mean(angle > 5.0) < 0.03
    position = np.abs(e[:, :3])
    assert np.all(np.median(position, axis=0) < 0.02)
    assert np.all(np.percentile(position, 90, axis=0) < 0.07)


@pytest.mark.parametrize("nested_m", [0.0, 0.12])
def test_the_printed_marker_reads_whole_at_every_scale(nested_m):
    """The texture drawn by OpenCV (single: tag 0; nested: tag 77 holding tag 0), seen from
    2x its texture's size to an eighth of it: the large tag at every scale, the small one
    where it spans 10 px or more, its corners where the texture puts them."""
    cue = make_cue(_pad_cue(nested_m))
    image = cv2.copyMakeBorder(pm.marker_texture(0.6, nested_m), 50, 50, 50, 50,
                               cv2.BORDER_CONSTANT, value=255)
    for scale in (2.0, 1.0, 0.5, 0.25, 0.12):
        small = cv2.resize(image, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        found = cue.detect(small)
        assert found is not None and np.isfinite(found.corners[:4]).all(), scale
        side_px = 400 * scale * 0.8
        corners = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * side_px / 2 + (
            np.array(small.shape[::-1]) - 1) / 2
        np.testing.assert_allclose(found.corners[:4], corners, atol=max(1.5, 0.02 * side_px))
        if nested_m > 0 and scale >= 0.5:
            np.testing.assert_allclose(found.corners[4:], (corners - corners.mean(axis=0))
                                       * nested_m / 0.6 + corners.mean(axis=0),
                                       atol=max(1.5, 0.02 * side_px))


def test_real_photographs_of_printed_tags_agree_with_the_apriltag_library():
    """Three photographs of printed 36h11 tags (CC BY-SA 2.0, tests/data/apriltag_photos)
    with the AprilTag library's own detections: the pad marker's detector (OpenCV's, with
    the AprilTag quad fit) finds 25 of its 47 tags (25-35 px a side; the others are small
    or oblique), every corner within 0.14 px of the library's, and no tag the library
    does not."""
    cue = make_cue(_pad_cue(0.0))
    errors, n = [], 0
    for path in sorted(glob.glob(str(PHOTOS / "*.jpg"))):
        grey = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
        truth = [np.array(re.findall(r"\(([-\d.]+) ([-\d.]+)\)", line), float)
                 for line in Path(path[:-4] + ".txt").read_text().splitlines() if line]
        corners, _, _ = cue._detector.detectMarkers(grey)
        found = [np.asarray(c, float).reshape(4, 2) for c in corners]
        n += len(truth)
        for q in found:  # each tag found is one of the library's, its corners on them
            errors.append(min(np.linalg.norm(np.roll(q[::s], k, 0) - t, axis=1).max()
                              for t in truth for s in (1, -1) for k in range(4)))
        assert cue.detect(grey) is not None  # and the plug-in reports a tag 0 in each
    assert n == 47 and len(errors) >= 25
    assert max(errors) < 0.25


@pytest.mark.slow
def test_a_rendered_downward_view_gives_the_pose_within_a_centimetre():
    """Drake's renderer, the pad marker from 1-4 m above it through the gimballed camera
    looking down: the estimator's level solve within 1 cm horizontally, 0.5 % of the height
    (measured 1.1 cm at 3.7 m) and 0.5 deg of the view."""
    renderer = CueRenderer(overrides=["guidance.kind: pad_marker", "camera.pitch_deg: -90",
                                      "camera.realism: ideal", "camera.render_window: false"])
    from drake_landing.cue_pose.estimator import measure_frame
    for fwd, side, vert, yaw in [(1.1, 0.1, 0.8, 0.1), (0.9, -0.2, 2.0, -0.2),
                                 (1.0, 0.0, 3.7, 0.0)]:
        grey, _ = renderer.render(fwd, side, vert, yaw)
        pose, _ = measure_frame(renderer.setup, grey, None, None)
        assert pose is not None, (fwd, side, vert)
        np.testing.assert_allclose(pose.as_array()[:2], [fwd, side], atol=0.01)
        assert pose.vert == pytest.approx(vert, abs=0.005 + 0.005 * vert)
        assert pose.yaw == pytest.approx(yaw, abs=math.radians(0.5))


def test_precision_landing_decisions_follow_px4():
    s = load_scenario(None, ["guidance.kind: pad_marker", "camera.pitch_deg: -90",
                             "landing.threshold_m: 0.15"])
    p = pl.PrecisionLanding.from_scenario(s)
    assert p.acceptance_radius_m == 0.075  # 0: half the landing box's half side
    assert p.descent_throttle_pct == pytest.approx(-100 * 0.5 / s.autopilot.max_vertical_speed_mps)
    assert pl.tracking_decision(p, 0.2, 3.0, True) == pl.HOLD  # off centre: hold, close in
    assert pl.tracking_decision(p, 0.05, 3.0, False) == pl.HOLD  # filter not yet active
    assert pl.tracking_decision(p, 0.05, 3.0, True) == pl.DESCEND
    assert pl.tracking_decision(p, 0.05, 0.2, True) == pl.LAND
    # Low and off centre before the descent: climb to the approach height first; once the
    # descent has begun, hold instead.
    assert pl.tracking_decision(p, 0.2, 0.3, True) == pl.CLIMB
    assert pl.tracking_throttle_pct(p, pl.CLIMB, 0.3) == pytest.approx(50.0 * 0.2)
    assert pl.tracking_decision(p, 0.2, 0.3, True, descending=True) == pl.HOLD
    assert pl.tracking_throttle_pct(p, pl.HOLD, 0.3) == 0.0
    # A descent begun goes on inside the box (0.15 m), and reaches the final approach only
    # within the acceptance radius again.
    assert pl.tracking_decision(p, 0.12, 3.0, True, descending=True) == pl.DESCEND
    assert pl.tracking_decision(p, 0.12, 3.0, True, descending=False) == pl.HOLD
    assert pl.tracking_decision(p, 0.12, 0.2, True, descending=True) == pl.HOLD
    # Above the board's top (and the UAV's half height and 10 cm) no collision to guard.
    assert p.clear_of_board(0.6) and not p.clear_of_board(0.3)
    # Lost: searches of search_timeout_s each, at most max_searches, then land in place.
    t, start, n = 0.0, math.nan, 0
    decisions = []
    for t in np.arange(0.0, 45.0, 0.1):
        d, start, n = pl.search_decision(p, t, 3.0, start, n)
        decisions.append((d, n))
    assert decisions[0] == (pl.SEARCH, 1)
    assert max(k for _, k in decisions) == 3
    first_blind = next(i for i, (d, _) in enumerate(decisions) if d == pl.LAND_BLIND)
    # (Each search ends on the tick after its 10 s.)
    assert first_blind * 0.1 == pytest.approx(3 * 10.0, abs=0.5)
    # Lost in the final approach: land anyway (PX4's PLD_FAPPR_ALT).
    assert pl.search_decision(p, 0.0, 0.2, math.nan, 0)[0] == pl.LAND_BLIND


def test_a_pad_cameras_frame_is_moved_to_the_board_cameras_place():
    """The fused guidance's pad camera sits under the centre, the board's 8 cm ahead: the
    pad's frame as the board camera would take it (the truth's relative pose of a camera
    moved along its heading)."""
    X_WG = RigidTransform(RollPitchYaw(0, 0, 0.3), [0.2, -0.1, 2.0])
    moved = X_WG @ RigidTransform([0.08, 0.0, 0.0])
    z = model.relative_pose(X_WG @ RigidTransform(R_GC), X_WQ)
    np.testing.assert_allclose(rs.moved_frame(z, 0.08), model.relative_pose(
        moved @ RigidTransform(R_GC), X_WQ), atol=1e-12)


def test_the_fused_frame_weighs_each_by_its_covariance():
    s = load_scenario(None, [])
    kf = RelativeStateSetup.from_scenario(s).kf
    board = np.array([1.0, 0.05, -0.1, 0.02])
    pad = np.array([1.02, 0.03, -0.12, 0.02 + 2 * math.pi])  # the same yaw, a turn apart
    fused = rs.fuse_frames(kf, board, pad, 0.25)
    R_b = np.diag(rs.measurement_noise(kf, board))
    R_p = np.diag(rs.pad_measurement_noise(kf, pad, 0.25))
    # (The board's R couples fwd, side and yaw; its vert is independent: the closed form.)
    expected_vert = (board[2] / R_b[2] + pad[2] / R_p[2]) / (1 / R_b[2] + 1 / R_p[2])
    assert fused[2] == pytest.approx(expected_vert, rel=1e-9)
    assert fused[3] == pytest.approx(0.02, abs=0.01)  # unwrapped: not a turn off
    # The pad's horizontal noise at 0.15 m of height is below the board's at 1 m: the
    # fused fwd and side lie nearer the pad's.
    assert abs(fused[0] - pad[0]) < abs(fused[0] - board[0])
    assert abs(fused[1] - pad[1]) < abs(fused[1] - board[1])


@pytest.mark.parametrize("overrides, key", [
    (["camera.mount: body"], "estimator.level_camera"),
    (["guidance.kind: fused", "estimator.filter: moving_average"], "guidance.kind"),
    (["camera.pitch_deg: -100"], "camera.pitch_deg"),
    (["camera.pitch_deg: 10"], "camera.pitch_deg"),
    (["cue.pad_nested_marker_m: 0.2"], "cue.pad_nested_marker_m"),
    (["guidance.kind: downward"], "guidance.kind"),
    (["guidance.max_searches: -1"], "guidance.max_searches"),
])
def test_bad_guidance_settings_name_their_key(overrides, key):
    with pytest.raises(ConfigError, match=re.escape(key)):
        load_scenario(None, overrides)


def _land(tmp_path, name, extra=()):
    out = tmp_path / name
    sets = sum((["--set", s] for s in ["camera.kind: keypoints", *extra]), [])
    assert simulate(["--scenario", name, *sets, "--output", str(out), "--quiet",
                     "--no-figures"]) == 0
    return json.loads((out / "result.json").read_text())


@pytest.mark.slow
@pytest.mark.parametrize("name", ["pad_marker_straight_2mps", "pad_marker_stationary",
                                  "fused_straight_2mps"])
def test_each_guidances_shipped_scenario_lands_in_the_box(tmp_path, name):
    result = _land(tmp_path, name)
    assert result["landed"] and result["touchdown_surface"] == "pad"
    assert abs(result["landing_error_forward_m"]) <= 0.15
    assert abs(result["landing_error_side_m"]) <= 0.15
    if name == "pad_marker_stationary":
        assert result["searches"] == 1  # nothing in view after take-off: climbed, found it


@pytest.mark.slow
def test_the_pad_marker_from_the_papers_start_on_a_moving_platform_is_never_seen(tmp_path):
    """The limit the paper claims for its cue: a downward camera taking off 3 m behind a
    pad driving away at 2 m/s never has it in view; PX4's searches run out (3 of 10 s)
    and it lands where it is, off the vehicle."""
    result = _land(tmp_path, "straight_2mps", ["guidance.kind: pad_marker",
                                               "camera.pitch_deg: -90"])
    assert not result["landed"] and result["touchdown_surface"] == "ground"
    assert result["searches"] == 3 and result["time_to_threshold_s"] is None


@pytest.mark.slow
def test_estimate_gives_landing_targets_from_a_camera_looking_down(tmp_path, capsys):
    """Rendered views of the nested pad marker from a camera fixed looking straight down on
    a level body, 1-3 m above the pad: ``estimate --pad-marker 600,120 --camera-pitch-deg
    -90`` gives the pad in the body's FRD frame within 2 cm."""
    renderer = CueRenderer(overrides=["guidance.kind: pad_marker", "camera.mount: body",
                                      "camera.pitch_deg: -90", "estimator.level_camera: false",
                                      "camera.realism: ideal", "camera.render_window: false",
                                      "camera.offset_forward_m: 0"])
    views = [(1.2, 0.1, 0.75), (0.8, -0.15, 1.75), (1.0, 0.05, 2.75)]
    (tmp_path / "views").mkdir()
    for i, (fwd, side, vert) in enumerate(views):
        grey, _ = renderer.render(fwd, side, vert, 0.0)
        cv2.imwrite(str(tmp_path / "views" / f"v{i}.png"), grey)
    cam = renderer.scenario.camera
    write_calibration(tmp_path / "cam.yaml", CameraCalibration(
        cam.width, cam.height, renderer.setup.K, np.zeros(5), 0.0))
    code = estimate_cli.main([str(tmp_path / "views"), "--calibration",
                              str(tmp_path / "cam.yaml"), "--pad-marker", "600,120",
                              "--camera-pitch-deg", "-90", "--pad-offset=-1.0,0,0.25",
                              "--no-filter", "--quiet", "--output", str(tmp_path / "out")])
    assert code == 0, capsys.readouterr().err
    import csv
    rows = list(csv.DictReader(open(tmp_path / "out" / "poses.csv")))
    assert len(rows) == 3
    for row, (fwd, side, vert) in zip(rows, views):
        assert row["valid"] == "1"
        # The pad (1 m nearer than the cue frame's origin, 0.25 m below it) in body FRD.
        target = [float(row[c]) for c in ("target_x", "target_y", "target_z")]
        np.testing.assert_allclose(target, [fwd - 1.0, side, vert + 0.25], atol=0.02)
        assert abs(float(row["roll"])) < math.radians(1) and abs(float(row["pitch"])) < \
            math.radians(1)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["camera"] == "fixed, pitch -90 deg"


@pytest.mark.slow
def test_the_rendered_marker_is_read_from_20_m_and_not_from_30_m():
    """Drake's renderer with the realistic look, the 0.6 m tag straight below (nested): read
    from 20 m in every view (27.6 px a side), from none at 30 m (18.5 px), the keypoint
    camera's 24 px threshold (23 px: 24 m) between; the nested tag alone from 4 m down."""
    renderer = CueRenderer(overrides=["guidance.kind: pad_marker", "camera.pitch_deg: -90",
                                      "camera.render_window: false"])
    from drake_landing.cue_pose.estimator import measure_frame_points
    for height_m, expected in ((20.0, True), (30.0, False)):
        for side in (0.0, 0.5):
            grey, _ = renderer.render(1.0, side, height_m - 0.25, 0.1)
            assert (measure_frame_points(renderer.setup, grey, None, None)[0] is not None) \
                == expected, (height_m, side)
    grey, _ = renderer.render(1.0, 0.0, 4.0 - 0.25, 0.0)
    _, _, points = measure_frame_points(renderer.setup, grey, None, None)
    assert np.isfinite(points[4:]).all()  # the nested tag read at 4 m too
