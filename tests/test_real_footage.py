"""Calibration, undistortion and the estimator on recorded footage.

Ground truth comes from Drake's renderer: board views at known intrinsics (and a known
OpenCV distortion, applied to the render), and flown approaches recorded by the simulator
(``--video``) with the true relative pose in log.csv.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest
from pydrake.math import RigidTransform, RotationMatrix
from run_cache import built_once

from drake_landing.camera.calibration_file import (
    CalibrationError,
    CameraCalibration,
    read_calibration,
    write_calibration,
)
from drake_landing.camera.keypoint_camera import project_keypoints
from drake_landing.cli import calibrate as calibrate_cli
from drake_landing.cli import estimate as estimate_cli
from drake_landing.cli import simulate
from drake_landing.common.settings import ConfigError
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose.estimator import EstimatorSetup, measure_frame
from drake_landing.cues import corner_detection
from drake_landing.scenario.loading import load_scenario
from drake_landing.studies.board_views import BoardViewRenderer
from drake_landing.studies.footage import (
    BOARD,
    distortion_field_error,
    errors_against_truth,
    intrinsics_error,
    ray_error_px,
    read_rows,
    render_views,
)

# A camera with an off-centre principal point and non-square pixels, so that a solve that
# ignored either would show.
K_SQUARE = np.array([[1000.0, 0.0, 641.3], [0.0, 1003.0, 477.8], [0.0, 0.0, 1.0]])
# The simulated camera's size with a barrel lens (111 px at the image's corners).
K_WIDE = np.array([[930.0, 0.0, 641.5], [0.0, 932.0, 358.5], [0.0, 0.0, 1.0]])
D_WIDE = np.array([-0.2, 0.05, 0.0, 0.0, 0.0])


def run_cli(module, args, capsys):
    code = module.main([str(a) for a in args])
    out = capsys.readouterr()
    return code, out.out, out.err


# --------------------------------------------------------------------------------------------
# Calibration.


@pytest.fixture(scope="module")
def square_views(tmp_path_factory):
    return built_once(tmp_path_factory, "square_views", _render_square_views) / "views"


def _render_square_views(root):
    folder = root / "views"
    render_views(folder, K_SQUARE, 1280, 960, None, 14, seed=1)
    sharp = cv2.imread(str(folder / "view_00.png"))
    cv2.imwrite(str(folder / "z_blurred.png"), cv2.GaussianBlur(sharp, (0, 0), 3.0))
    partial = sharp.copy()
    corners = cv2.findChessboardCornersSB(cv2.cvtColor(sharp, cv2.COLOR_BGR2GRAY), BOARD)[1]
    cut = int(np.median(corners.reshape(-1, 2)[:, 0]))  # half the board out of the picture
    partial[:, cut:] = partial[0, -1]
    cv2.imwrite(str(folder / "z_partial.png"), partial)
    cv2.imwrite(str(folder / "z_no_board.png"),
                np.random.default_rng(0).integers(0, 255, sharp.shape, np.uint8))


@pytest.mark.slow
def test_calibrate_rejects_blur_only_with_an_explicit_limit(square_views, tmp_path, capsys):
    out = tmp_path / "camera.yaml"
    code, stdout, _ = run_cli(calibrate_cli, [square_views, "--board", "9x6", "--square-mm",
                                              "30", "--output", out, "--max-edge-width-px",
                                              "3"], capsys)
    assert code == 0, stdout
    reasons = dict(zip(*(lambda c: (c.rejected_views, c.rejection_reasons))(
        read_calibration(out))))
    assert reasons["z_blurred.png"].startswith("blurred: edge width")
    assert "z_blurred.png: rejected: blurred" in stdout


@pytest.mark.slow
def test_calibrate_recovers_rendered_intrinsics(square_views, tmp_path, capsys):
    out = tmp_path / "camera.yaml"
    code, stdout, _ = run_cli(calibrate_cli, [square_views, "--board", "9x6", "--square-mm",
                                              "30", "--output", out], capsys)
    assert code == 0, stdout
    calib = read_calibration(out)
    errors = intrinsics_error(K_SQUARE, calib)
    assert max(abs(e) for e in errors.values()) < 0.005, errors  # measured: within 0.11 %
    # Each pixel's ray (what a camera model is for) within 2.5 px (0.15 deg) of the truth
    # over the central 80 % of the image (measured 1.9 px: about 1 px of principal point,
    # typical of 14 views; the fitted k2/k3 of this pinhole lens cancel there).
    assert ray_error_px(K_SQUARE, np.zeros(5), calib, 1280, 960) < 2.5
    assert calib.avg_reprojection_error < 0.3
    assert (calib.image_width, calib.image_height) == (1280, 960)
    # The bad views are named with their reasons; the good ones each have an error.
    reasons = dict(zip(calib.rejected_views, calib.rejection_reasons))
    # A blurred view is no reason by itself: its corners fit the others' solve (a real
    # lens's edges are wider than a renderer's), so it is used.
    assert set(reasons) == {"z_partial.png", "z_no_board.png"}
    assert "no complete board" in reasons["z_partial.png"]
    assert "z_blurred.png" in calib.views
    assert len(calib.views) == 15 and len(calib.per_view_reprojection_errors) == 15
    # OpenCV's sample keys, readable by OpenCV itself.
    fs = cv2.FileStorage(str(out), cv2.FILE_STORAGE_READ)
    for key in ("image_width", "image_height", "camera_matrix", "distortion_coefficients",
                "avg_reprojection_error"):
        assert not fs.getNode(key).empty(), key
    np.testing.assert_allclose(fs.getNode("camera_matrix").mat(), calib.camera_matrix)
    fs.release()


SAMPLE_PHOTOS = Path(__file__).parent / "data" / "opencv_left"  # see its README, LICENSE


def plain_opencv_calibration(files):
    """OpenCV's tutorial calibration of the photographs: findChessboardCorners, cornerSubPix
    (11 x 11), calibrateCamera; (rms, K, std of fx, fy, cx, cy)."""
    obj = np.zeros((54, 3), np.float32)
    obj[:, :2] = np.mgrid[0:9, 0:6].T.reshape(-1, 2) * 0.025
    points = []
    for f in files:
        grey = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)
        found, corners = cv2.findChessboardCorners(grey, (9, 6))
        assert found, f.name
        points.append(cv2.cornerSubPix(grey, corners, (11, 11), (-1, -1), (
            cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.001)))
    rms, K, _, _, _, std, _, _ = cv2.calibrateCameraExtended(
        [obj] * len(points), points, (640, 480), None, None)
    return rms, K, std.ravel()[:4]


@pytest.mark.slow
def test_calibrate_on_real_photographs_uses_every_view(tmp_path, capsys):
    # OpenCV's own 12 sample photographs (a real lens, some views soft): every view is used
    # (a fixed blur limit tuned on renders rejected 4) and the fit is at least as tight as
    # OpenCV's tutorial calibration of the same photographs.
    files = sorted(SAMPLE_PHOTOS.glob("left*.jpg"))
    assert len(files) == 12
    out = tmp_path / "camera.yaml"
    code, stdout, _ = run_cli(calibrate_cli, [SAMPLE_PHOTOS, "--board", "9x6", "--square-mm",
                                              "25", "--output", out], capsys)
    assert code == 0, stdout
    calib = read_calibration(out)
    assert len(calib.views) == 12 and not calib.rejected_views, calib.rejection_reasons
    rms, K, std = plain_opencv_calibration(files)
    assert calib.avg_reprojection_error <= rms  # measured 0.258 against 0.422 px
    ours = [calib.fx, calib.camera_matrix[1, 1], calib.camera_matrix[0, 2],
            calib.camera_matrix[1, 2]]
    plain = [K[0, 0], K[1, 1], K[0, 2], K[1, 2]]
    # The same lens: focal lengths within 1 % (measured 0.8 %: 532.1 against 536.4 px, more
    # than OpenCV's reported 1.0 px deviation; its 23 px sub-pixel window spans squares of
    # these views), the principal point within 3 px (measured 0.3 and 2.2).
    assert abs(ours[0] / plain[0] - 1) < 0.01 and abs(ours[1] / plain[1] - 1) < 0.01
    assert abs(ours[2] - plain[2]) < 3 and abs(ours[3] - plain[3]) < 3
    assert np.all(std > 0)


@pytest.mark.slow
def test_estimate_on_real_photographs_gives_every_pose(tmp_path, capsys):
    """OpenCV's 12 photographs (boards rolled past 45 deg and turned half round, one bent,
    narrow print margins, other checkerboards on a screen beside): the 6-DoF solve gives a
    pose in every one, each camera-to-board-centre distance within 0.5 % of solvePnP on
    OpenCV's own corners with the same calibration (measured within 0.01 %). The
    level-camera solve fits none of these hand-held views, and says so per frame and in
    its error."""
    calibration = tmp_path / "camera.yaml"
    assert run_cli(calibrate_cli, [SAMPLE_PHOTOS, "--board", "9x6", "--square-mm", "25",
                                   "--output", calibration], capsys)[0] == 0
    # (--no-filter: twelve unrelated views, not a sequence to smooth)
    board = ["--board", "9x6", "--square-mm", "25", "--calibration", calibration, "--quiet",
             "--no-annotated", "--no-filter"]
    code, _, _ = run_cli(estimate_cli, [SAMPLE_PHOTOS, *board, "--no-level-camera",
                                        "--output", tmp_path / "free"], capsys)
    assert code == 0
    rows = read_rows(tmp_path / "free" / "poses.csv")
    assert len(rows) == 12 and all(r["valid"] == "1" and r["reject_reason"] == ""
                                   for r in rows)
    calib = read_calibration(calibration)
    obj = np.zeros((54, 3))
    obj[:, :2] = np.mgrid[0:9, 0:6].T.reshape(-1, 2) * 0.025
    for r in rows:
        grey = cv2.imread(str(SAMPLE_PHOTOS / r["file"]), cv2.IMREAD_GRAYSCALE)
        found, corners = cv2.findChessboardCorners(grey, (9, 6))
        corners = cv2.cornerSubPix(grey, corners, (11, 11), (-1, -1), (
            cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.001))
        ok, rvec, tvec = cv2.solvePnP(obj, corners, calib.camera_matrix,
                                      calib.distortion_coefficients)
        centre = cv2.Rodrigues(rvec)[0] @ obj.mean(axis=0) + tvec.ravel()
        ours = math.dist((0, 0, 0), (float(r["fwd"]), float(r["side"]), float(r["vert"])))
        assert ours == pytest.approx(np.linalg.norm(centre), rel=0.005), r["file"]
    code, _, err = run_cli(estimate_cli, [SAMPLE_PHOTOS, *board, "--output",
                                          tmp_path / "level"], capsys)
    assert code == 2 and "--no-level-camera" in err and len(err.strip().splitlines()) == 1
    level = read_rows(tmp_path / "level" / "poses.csv")
    assert {r["reject_reason"] for r in level} <= {"reprojection", "no_level_pose"}


def test_the_board_is_read_by_its_colours_at_any_roll():
    """A 10 x 7 board (its half turn swaps the colours) drawn rolled by 0-330 deg: the
    corners come out in the board's own order at every roll, whatever order the detector
    gave them in; a patch of it (a 3 x 3 of its inner corners) is refused as a larger
    board, and the whole board is not."""
    cols, rows, square = 9, 6, 30.0
    for roll_deg in range(0, 360, 30):
        roll = math.radians(roll_deg)
        R = np.array([[math.cos(roll), -math.sin(roll)], [math.sin(roll), math.cos(roll)]])
        grid = (np.array([(c, r) for r in range(rows) for c in range(cols)], float)
                - [(cols - 1) / 2, (rows - 1) / 2]) * square
        uv = grid @ R.T + [320, 240]
        # The board: squares (i, j) from the top left, black where i + j is even.
        image = np.full((480, 640), 235, np.uint8)
        for j in range(rows + 1):
            for i in range(cols + 1):
                if (i + j) % 2 == 0:
                    corners = (np.array([(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)],
                                        float) - [(cols + 1) / 2, (rows + 1) / 2]) * square
                    cv2.fillConvexPoly(image, np.round(corners @ R.T + [320, 240]).astype(
                        np.int32), 20)
        for reported in (uv, uv[::-1]):
            ordered = corner_detection.order_grid(reported, (cols, rows), image)
            np.testing.assert_allclose(ordered, uv, err_msg=f"roll {roll_deg} deg")
        assert corner_detection.board_problem(image, uv, (cols, rows)) is None
        patch = uv.reshape(rows, cols, 2)[1:4, 1:4].reshape(-1, 2)
        assert corner_detection.board_problem(image, patch, (3, 3)) == "larger_board"


@pytest.mark.parametrize("pattern", [(3, 3), (4, 4), (7, 5)])
@pytest.mark.slow
def test_no_wrong_grid_on_real_photographs(pattern):
    """Searched for a board they do not show (the 9 x 6 board holds every smaller pattern,
    the screen beside it shows other checkerboards), OpenCV's photographs give no grid, on
    either ordering: the patches found are refused (measured: 3 as larger_board, 2 as not
    planar, 1 without contrast for the cue's 3 x 3)."""
    for f in sorted(SAMPLE_PHOTOS.glob("left*.jpg")):
        grey = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)
        for level in (True, False):
            params = corner_detection.DetectorParams(level_camera=level)
            assert corner_detection.detect_corners(grey, None, params, pattern) is None, f.name


def test_a_board_half_out_of_the_image_is_still_a_board():
    """The cue's 4 x 4 board close up, its outer squares beyond the image's left and top
    edges (the squares not seen are not judged: a NaN there once refused 19 frames of a
    rendered landing as mixed_squares)."""
    square = 160.0
    grid = np.array([(c, r) for r in range(3) for c in range(3)], float) * square + [85, 66]
    image = np.full((480, 640), 198, np.uint8)
    for j in range(4):
        for i in range(4):
            if (i + j) % 2 == 0:
                x0, y0 = 85 + (i - 1) * square, 66 + (j - 1) * square
                cv2.rectangle(image, (round(x0), round(y0)),
                              (round(x0 + square) - 1, round(y0 + square) - 1), 0, cv2.FILLED)
    assert corner_detection.board_problem(image, grid) is None


def test_a_folded_or_bent_grid_is_not_a_board():
    cols, rows = 4, 3
    uv = np.array([(c, r) for r in range(rows) for c in range(cols)], float) * 20 + 100
    assert corner_detection.grid_problem(uv, (cols, rows)) is None
    swapped = uv.copy()
    swapped[[0, 1]] = swapped[[1, 0]]
    assert corner_detection.grid_problem(swapped, (cols, rows)) == "grid_folded"
    bent = uv.copy()
    bent[5] += (0, 8)  # 0.4 of a square off the plane's homography
    assert corner_detection.grid_problem(bent, (cols, rows)) == "grid_not_planar"


@pytest.fixture(scope="module")
def wide_lens(tmp_path_factory):
    """(true calibration file, recovered calibration, folder) of the barrel lens."""
    root = built_once(tmp_path_factory, "wide_lens", _calibrate_wide_lens)
    return root / "true.yaml", read_calibration(root / "recovered.yaml"), root


def _calibrate_wide_lens(root):
    write_calibration(root / "true.yaml", CameraCalibration(1280, 720, K_WIDE, D_WIDE, 0.0))
    render_views(root / "views", K_WIDE, 1280, 720, D_WIDE, 16, seed=2)
    assert calibrate_cli.main([str(root / "views"), "--board", "9x6", "--square-mm", "30",
                               "--output", str(root / "recovered.yaml"), "--quiet"]) == 0


@pytest.mark.slow
def test_calibrate_recovers_a_distortion_model(wide_lens):
    _, calib, _ = wide_lens
    errors = intrinsics_error(K_WIDE, calib)
    assert max(abs(e) for e in errors.values()) < 0.005, errors  # measured: within 0.1 %
    # The model is judged by what it does: where it moves each pixel, against the true lens
    # (its coefficients trade off against each other).
    field = distortion_field_error(K_WIDE, D_WIDE, calib, 1280, 720)
    assert field["true_max_px"] > 100  # a real barrel lens at the corners
    assert field["central_max_px"] < 0.5  # measured 0.23 px of up to 50 px
    assert field["max_fraction"] < 0.03  # measured 1.4 % (the corners: no view reaches)
    assert ray_error_px(K_WIDE, D_WIDE, calib, 1280, 720) < 1.5  # measured 1.0 px


# --------------------------------------------------------------------------------------------
# Footage of flown approaches.


def fly(out, overrides):
    # The realistic camera's lens blur and sensor noise, one ray a pixel: whole frames
    # supersampled cost four times the renders and say nothing more about the footage.
    overrides = ["camera.supersample: 1", *overrides]
    code = simulate.main(["--scenario", "straight_2mps", "--video", "--no-figures", "--quiet",
                          "--output", str(out), *sum((["--set", o] for o in overrides), [])])
    assert code == 0
    return json.loads((out / "result.json").read_text())


@pytest.fixture(scope="module")
def pinhole_flight(tmp_path_factory):
    out = built_once(tmp_path_factory, "pinhole_flight", lambda folder: fly(
        folder, ["camera.render_window: false", "duration_s: 12"]))
    return out, json.loads((out / "result.json").read_text())


@pytest.mark.slow
def test_simulator_records_its_footage(pinhole_flight):
    out, result = pinhole_flight
    capture = cv2.VideoCapture(str(out / "camera.avi"))
    n = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
    assert capture.get(cv2.CAP_PROP_FPS) == pytest.approx(10.0)
    ok, frame = capture.read()
    assert ok and frame.shape == (720, 1280, 3)
    assert n == result["video_frames"] == len(read_rows(out / "log.csv")) - 1
    calib = read_calibration(out / result["video_calibration"])
    assert calib.fx == pytest.approx(1280 / 2 / math.tan(math.radians(69 / 2)), rel=1e-9)


@pytest.mark.slow
def test_estimate_on_a_flown_video_matches_the_in_loop_estimator(pinhole_flight, tmp_path,
                                                                  capsys):
    flight, _ = pinhole_flight
    code, stdout, _ = run_cli(estimate_cli, [
        flight / "camera.avi", "--calibration", flight / "camera_calibration.yaml",
        "--output", tmp_path, "--quiet"], capsys)
    assert code == 0, stdout
    with open(tmp_path / "poses.csv", newline="") as f:
        assert next(csv.reader(f))[:9] == ["frame", "file", "t", "valid", "fwd", "side",
                                          "vert", "yaw", "reprojection_error_px"]
    poses, log = read_rows(tmp_path / "poses.csv"), read_rows(flight / "log.csv")
    assert len(poses) == len(log) - 1 and all(p["file"] == "" for p in poses)
    offline = errors_against_truth(poses, log)
    in_loop = errors_against_truth(poses, log, in_loop=True)
    assert len(offline) >= len(in_loop) - 1 and len(offline) > 40
    # The same estimator: the same accuracy (the in-loop one also carries its yaw prior over
    # the UAV's turns, which the footage does not record). Measured medians: offline 0.5 /
    # 1.2 / 0.1 cm / 0.34 deg, in loop 0.3 / 1.4 / 0.6 cm / 0.61 deg.
    for column, tolerance in zip(range(4), (0.005, 0.005, 0.002, math.radians(0.2))):
        assert np.median(offline[:, column]) <= 1.25 * np.median(in_loop[:, column]) \
            + tolerance, column
        assert np.percentile(offline[:, column], 90) <= 1.25 * np.percentile(
            in_loop[:, column], 90) + 2 * tolerance, column
    assert np.median(offline[:, 0]) < 0.03 and np.median(offline[:, 1]) < 0.05
    annotated = cv2.VideoCapture(str(tmp_path / "annotated.mp4"))
    assert int(annotated.get(cv2.CAP_PROP_FRAME_COUNT)) == len(poses)


@pytest.mark.slow
def test_estimate_on_a_folder_of_images_is_the_video_frame_by_frame(pinhole_flight, tmp_path,
                                                                    capsys):
    flight, _ = pinhole_flight
    frames = tmp_path / "frames"
    frames.mkdir()
    capture = cv2.VideoCapture(str(flight / "camera.avi"))
    for k in range(45):
        ok, frame = capture.read()
        assert ok
        cv2.imwrite(str(frames / f"img_{k:04d}.png"), frame)
    (frames / "zz_broken.png").write_bytes(b"not a png")  # sorted last: an undecodable image
    args = ["--calibration", flight / "camera_calibration.yaml", "--quiet"]
    assert run_cli(estimate_cli, [frames, *args, "--output", tmp_path / "folder"], capsys)[0] == 0
    assert run_cli(estimate_cli, [flight / "camera.avi", *args, "--no-annotated",
                                  "--output", tmp_path / "video"], capsys)[0] == 0
    folder = read_rows(tmp_path / "folder" / "poses.csv")
    broken = folder.pop()  # a row of its own, no pose, and no annotated image
    assert (broken["frame"], broken["file"], broken["valid"], broken["fwd"]) == \
        ("45", "zz_broken.png", "0", "")
    video = read_rows(tmp_path / "video" / "poses.csv")[:45]
    assert [p["file"] for p in folder] == [f"img_{k:04d}.png" for k in range(45)]
    for a, b in zip(folder, video):  # lossless frames, the same estimator at 10 fps
        assert {k: v for k, v in a.items() if k != "file"} == \
            {k: v for k, v in b.items() if k != "file"}
    assert sorted(p.name for p in (tmp_path / "folder" / "annotated").iterdir()) == \
        [f"img_{k:04d}.png" for k in range(45)]
    assert not (tmp_path / "video" / "annotated.mp4").exists()


@pytest.mark.slow
def test_no_filter_gives_each_frames_own_estimate(pinhole_flight, tmp_path, capsys):
    flight, _ = pinhole_flight
    args = [flight / "camera.avi", "--calibration", flight / "camera_calibration.yaml",
            "--quiet", "--no-annotated"]
    run_cli(estimate_cli, [*args, "--output", tmp_path / "f"], capsys)
    run_cli(estimate_cli, [*args, "--no-filter", "--output", tmp_path / "r"], capsys)
    filtered = read_rows(tmp_path / "f" / "poses.csv")
    raw = read_rows(tmp_path / "r" / "poses.csv")
    first = next(k for k, p in enumerate(raw) if p["valid"] == "1")
    assert raw[first]["fwd"] == filtered[first]["fwd"]  # one sample: the filter passes it
    differ = [k for k, (a, b) in enumerate(zip(filtered, raw)) if a["valid"] == b["valid"] == "1"
              and a["fwd"] != b["fwd"]]
    assert len(differ) > 20


@pytest.mark.slow
def test_distorted_footage_with_its_recovered_lens_model(wide_lens, tmp_path, capsys):
    """The simulated camera with the barrel lens (camera.calibration: the image distorted,
    the render window on), then the estimator on its footage with the model the calibration
    recovered from board views: as accurate as with the true lens; ignoring the distortion
    is measurably worse."""
    true_file, recovered, root = wide_lens
    # The paper's chain: its approach sweeps the board across the image's edge, where the
    # lens distorts most (the relative-state filter keeps it centred, and there ignoring
    # the distortion costs 3 mm of side, not 3 cm: measured).
    fly(tmp_path / "flight", [f"camera.calibration: {true_file}", "duration_s: 8",
                              "estimator.filter: moving_average"])
    flight = tmp_path / "flight"
    ignored = CameraCalibration(1280, 720, recovered.camera_matrix, np.zeros(5), 0.0)
    write_calibration(tmp_path / "ignored.yaml", ignored)
    medians = {}
    for name, path in (("true", true_file), ("recovered", root / "recovered.yaml"),
                       ("ignored", tmp_path / "ignored.yaml")):
        out = tmp_path / name
        assert run_cli(estimate_cli, [flight / "camera.avi", "--calibration", path,
                                      "--no-filter", "--no-annotated", "--quiet",
                                      "--output", out], capsys)[0] == 0
        errors = errors_against_truth(read_rows(out / "poses.csv"),
                                      read_rows(flight / "log.csv"))
        assert len(errors) > 30
        medians[name] = np.median(errors, axis=0)
    np.testing.assert_array_less(medians["recovered"],
                                 1.3 * medians["true"] + [0.005, 0.005, 0.002, 0.004])
    assert medians["recovered"][0] < 0.02 and medians["recovered"][1] < 0.05
    assert medians["ignored"][1] > 3 * medians["recovered"][1]  # side: 35 vs 2.6 cm measured


# --------------------------------------------------------------------------------------------
# A camera that is not level: the 6-DoF switch.


TILTED = [  # (yaw, pitch, roll) deg
    (11.5, -14.3, 0.0), (-17.2, 8.6, 20.1), (5.7, -17.2, -28.6), (0.0, 11.5, 40.0)]


def tilted_view(renderer, yaw_deg, pitch_deg, roll_deg, distance_m=3.0):
    R_QC = pnp.rotation_from_yaw_pitch_roll(*np.radians([yaw_deg, pitch_deg, roll_deg]))
    p_QC = -R_QC @ np.array([0.1, -0.05, distance_m])
    image = renderer.render(RigidTransform(RotationMatrix(R_QC), p_QC))
    return image, (-p_QC[2], -p_QC[0], -p_QC[1])


@pytest.mark.slow
def test_six_dof_solution_reports_roll_and_pitch(tmp_path, capsys):
    K = np.array([[930.0, 0.0, 640.0], [0.0, 930.0, 360.0], [0.0, 0.0, 1.0]])
    renderer = BoardViewRenderer((3, 3), 0.12, K, 1280, 720)  # the paper's cue
    folder = tmp_path / "tilted"
    folder.mkdir()
    truths = []
    for i, angles in enumerate(TILTED):
        image, position = tilted_view(renderer, *angles)
        cv2.imwrite(str(folder / f"t{i}.png"), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
        truths.append((position, np.radians(angles)))
    calib = tmp_path / "cam.yaml"
    write_calibration(calib, CameraCalibration(1280, 720, K, np.zeros(5), 0.0))
    code, stdout, _ = run_cli(estimate_cli, [folder, "--calibration", calib, "--no-filter",
                                             "--no-level-camera", "--board", "3x3",
                                             "--square-mm", "120", "--quiet", "--output",
                                             tmp_path / "out"], capsys)
    assert code == 0, stdout
    rows = read_rows(tmp_path / "out" / "poses.csv")
    for row, (position, (yaw, pitch, roll)) in zip(rows, truths):
        assert row["valid"] == "1", row
        np.testing.assert_allclose([float(row[c]) for c in ("fwd", "side", "vert")], position,
                                   atol=0.03)
        np.testing.assert_allclose([float(row["yaw"]), float(row["pitch"]), float(row["roll"])],
                                   [yaw, pitch, roll], atol=math.radians(0.5))
    # The level-camera solve on the same views: rejected, or (pitch alone, which a yaw
    # about a tilted axis can half mimic) far off: the switch is needed for such footage.
    setup = EstimatorSetup.from_scenario(load_scenario(None), K, np.zeros(5))
    image, position = tilted_view(renderer, *TILTED[0])
    pose, _ = measure_frame(setup, cv2.cvtColor(image, cv2.COLOR_RGB2GRAY), None, None)
    assert pose is None or np.abs([pose.fwd, pose.side, pose.vert] - np.array(position)).max() \
        > 0.2
    for angles in TILTED[1:]:
        image, _ = tilted_view(renderer, *angles)
        assert measure_frame(setup, cv2.cvtColor(image, cv2.COLOR_RGB2GRAY), None,
                             None)[0] is None


@pytest.mark.slow
@pytest.mark.parametrize("board", [(13, 12), (30, 25)])
def test_estimate_reads_a_board_of_any_size(board, tmp_path, capsys):
    """A lab's calibration target as the cue (13 x 12 inner corners, as `calibrate` takes
    it, and 30 x 25): the estimator's pose of the rendered views within 5 mm. A flown
    landing still refuses a board wider than the view at its closest setpoint."""
    K = np.array([[930.0, 0.0, 640.0], [0.0, 930.0, 360.0], [0.0, 0.0, 1.0]])
    renderer = BoardViewRenderer(board, 0.03, K, 1280, 720)
    folder = tmp_path / "views"
    folder.mkdir()
    truths = []
    for i, yaw_deg in enumerate((0.0, 8.0)):
        image, position = tilted_view(renderer, yaw_deg, 0.0, 0.0, distance_m=1.5)
        cv2.imwrite(str(folder / f"v{i}.png"), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
        truths.append(position)
    calib = tmp_path / "cam.yaml"
    write_calibration(calib, CameraCalibration(1280, 720, K, np.zeros(5), 0.0))
    size = f"{board[0]}x{board[1]}"
    code, stdout, _ = run_cli(estimate_cli, [folder, "--calibration", calib, "--board", size,
                                             "--square-mm", "30", "--no-filter", "--quiet",
                                             "--output", tmp_path / "out"], capsys)
    assert code == 0, stdout
    for row, position in zip(read_rows(tmp_path / "out" / "poses.csv"), truths):
        assert row["valid"] == "1", row
        np.testing.assert_allclose([float(row[c]) for c in ("fwd", "side", "vert")],
                                   position, atol=0.005)
    squares = [f"cue.cols: {board[0] + 1}", f"cue.rows: {board[1] + 1}", "cue.square_m: 0.03"]
    if board == (30, 25):  # 0.93 m wide, 0.92 m from the camera at the closest setpoint
        with pytest.raises(ConfigError, match="does not fit in the camera view"):
            load_scenario(None, squares)
    else:
        load_scenario(None, squares)


def test_yaw_pitch_roll_round_trip():
    rng = np.random.default_rng(3)
    for yaw, pitch, roll in rng.uniform(-1.2, 1.2, (50, 3)):
        R = pnp.rotation_from_yaw_pitch_roll(yaw, pitch, roll)
        np.testing.assert_allclose(pnp.yaw_pitch_roll_of(R), (yaw, pitch, roll), atol=1e-12)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
    assert pnp.yaw_pitch_roll_of(pnp.rot_y(0.3)) == pytest.approx((0.3, 0.0, 0.0))


def test_order_grid_reads_a_rolled_grid_from_the_top_left():
    # A 4 x 3 grid rolled by 30 deg, in each order a detector may report it.
    cols, rows = 4, 3
    base = np.array([(c, r) for r in range(rows) for c in range(cols)], float) * 20
    roll = math.radians(30)
    R = np.array([[math.cos(roll), -math.sin(roll)], [math.sin(roll), math.cos(roll)]])
    uv = base @ R.T + [300, 200]
    np.testing.assert_allclose(corner_detection.order_grid(uv, (cols, rows)), uv)
    np.testing.assert_allclose(corner_detection.order_grid(uv[::-1], (cols, rows)), uv)
    # The sort by image rows that the level camera uses gets this one wrong.
    assert not np.allclose(corner_detection.order_corners(uv, (cols, rows)), uv)


# --------------------------------------------------------------------------------------------
# The simulated camera with a real calibration.


def test_camera_calibration_config_key(tmp_path):
    good = tmp_path / "cam.yaml"
    write_calibration(good, CameraCalibration(1280, 720, K_WIDE, D_WIDE, 0.1))
    scenario = load_scenario(None, [f"camera.calibration: {good}"])
    from drake_landing.camera import renderer as camera_lib
    np.testing.assert_array_equal(camera_lib.opencv_camera_matrix(scenario.camera), K_WIDE)
    lens = camera_lib.camera_lens(scenario.camera)
    assert lens.distorted and lens.canvas_width > 1280 and lens.canvas_height > 720
    # A scenario file names its calibration relative to itself.
    (tmp_path / "s.yaml").write_text("camera:\n  calibration: cam.yaml\n")
    assert load_scenario(tmp_path / "s.yaml").camera.calibration == str(good)
    with pytest.raises(ConfigError, match=r"^camera\.calibration: calibration file not found"):
        load_scenario(None, [f"camera.calibration: {tmp_path / 'missing.yaml'}"])
    with pytest.raises(ConfigError, match=r"^camera\.width: .*640x480.*1280x720"):
        load_scenario(None, [f"camera.calibration: {good}", "camera.width: 640",
                             "camera.height: 480"])
    (tmp_path / "bad.yaml").write_text("%YAML:1.0\n---\nimage_width: 1280\n")
    with pytest.raises(ConfigError, match=r"^camera\.calibration: .*no 'image_height'"):
        load_scenario(None, [f"camera.calibration: {tmp_path / 'bad.yaml'}"])
    fisheye = tmp_path / "fisheye.yaml"
    write_calibration(fisheye, CameraCalibration(1280, 720, K_WIDE,
                                                 np.array([-0.6, 0.0, 0, 0, 0.0]), 0.1))
    with pytest.raises(ConfigError, match=r"^camera\.calibration: .*(canvas|invert)"):
        load_scenario(None, [f"camera.calibration: {fisheye}"])


def test_keypoint_camera_distorts_and_the_estimator_undistorts(tmp_path):
    """The synthetic camera projects through the lens; the estimator removes it: the pose
    comes back exact (no noise); solved as a pinhole, it is centimetres off."""
    scenario = load_scenario(None, ["camera.kind: keypoints"])
    setup = EstimatorSetup.from_scenario(scenario, K_WIDE, D_WIDE)
    R_QC = pnp.rot_y(0.1)
    p_QC = np.array([-2.2, -0.8, -4.0])  # the cue well off the image centre
    X_WC = RigidTransform(RotationMatrix(R_QC), p_QC)  # the world frame is the cue's
    uv = project_keypoints(K_WIDE, X_WC, RigidTransform(), setup.corners_Q, 1280, 720, 50.0,
                           0.0, None, distortion=D_WIDE)
    assert np.all(np.isfinite(uv))
    pinhole = project_keypoints(K_WIDE, X_WC, RigidTransform(), setup.corners_Q, 1280, 720,
                                50.0, 0.0, None)
    assert np.abs(uv - pinhole).max() > 5  # the lens moves them
    pose, _ = measure_frame(setup, None, uv, None)
    np.testing.assert_allclose(pose.as_array(), [4.0, 2.2, 0.8, 0.1], atol=1e-6)
    ignored = EstimatorSetup.from_scenario(scenario, K_WIDE, np.zeros(5))
    wrong, _ = measure_frame(ignored, None, uv, None)
    assert wrong is None or np.abs(wrong.as_array()[:3] - [4.0, 2.2, 0.8]).max() > 0.05


def test_calibration_file_round_trip_and_opencv_sample_files(tmp_path):
    calib = CameraCalibration(640, 480, K_SQUARE * [[0.5], [0.5], [1]], np.arange(5) * 0.01,
                              0.2, np.array([0.1, 0.3]), ["a.png", "b.png"], ["c.png"],
                              ["blurred: edge width 5.00 px > 3"], (9, 6), 0.025)
    write_calibration(tmp_path / "c.yaml", calib)
    back = read_calibration(tmp_path / "c.yaml")
    np.testing.assert_allclose(back.camera_matrix, calib.camera_matrix)
    np.testing.assert_allclose(back.distortion_coefficients, calib.distortion_coefficients)
    np.testing.assert_allclose(back.per_view_reprojection_errors, [0.1, 0.3])
    assert (back.views, back.rejected_views, back.board) == (["a.png", "b.png"], ["c.png"],
                                                             (9, 6))
    # A file as OpenCV's calibration sample writes it (1.0 header, 1 x 5 distortion).
    (tmp_path / "sample.yml").write_text(
        "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
        "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 500., 0., 320., 0., 500., 240., 0., 0., "
        "1. ]\ndistortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n"
        "   data: [ -0.1, 0.01, 0., 0., 0. ]\navg_reprojection_error: 0.25\n")
    sample = read_calibration(tmp_path / "sample.yml")
    assert sample.fx == 500 and sample.distortion_coefficients.shape == (5,)
    with pytest.raises(CalibrationError, match="not found"):
        read_calibration(tmp_path / "none.yaml")
    (tmp_path / "junk.yaml").write_text("this: [is not, {an opencv file")
    with pytest.raises(CalibrationError):
        read_calibration(tmp_path / "junk.yaml")


# --------------------------------------------------------------------------------------------
# Bad input: one line, exit status 2.


@pytest.fixture
def calib_file(tmp_path):
    path = tmp_path / "cam.yaml"
    write_calibration(path, CameraCalibration(1280, 720, K_WIDE, np.zeros(5), 0.1))
    return path


def expect_error(module, args, capsys, pattern):
    code, _, err = run_cli(module, [*args, "--quiet"], capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert pattern in lines[0], lines[0]


def test_calibrate_bad_input(tmp_path, capsys):
    out = ["--output", tmp_path / "c.yaml"]
    expect_error(calibrate_cli, [tmp_path / "nope", "--board", "9x6", "--square-mm", "25",
                                 *out], capsys, "image folder not found")
    (tmp_path / "empty").mkdir()
    expect_error(calibrate_cli, [tmp_path / "empty", "--board", "9x6", "--square-mm", "25",
                                 *out], capsys, "no images")
    noise = tmp_path / "noise"
    noise.mkdir()
    for i in range(3):
        cv2.imwrite(str(noise / f"{i}.png"), np.random.default_rng(i).integers(
            0, 255, (240, 320, 3), np.uint8))
    (noise / "broken.png").write_bytes(b"not a png")
    expect_error(calibrate_cli, [noise, "--board", "9x6", "--square-mm", "25", *out], capsys,
                 "no 9x6 board found in any of the 4 images")
    expect_error(calibrate_cli, [noise, "--board", "nine", "--square-mm", "25", *out], capsys,
                 "--board must be COLSxROWS")
    expect_error(calibrate_cli, [noise, "--board", "9x6", "--square-mm", "0", *out], capsys,
                 "--square-mm must be > 0")
    assert not (tmp_path / "c.yaml").exists()


def test_estimate_bad_input(tmp_path, calib_file, capsys):
    args = ["--calibration", calib_file, "--output", tmp_path / "out", "--quiet"]
    expect_error(estimate_cli, [tmp_path / "missing.mp4", *args], capsys, "input not found")
    (tmp_path / "text.mp4").write_text("not a video")
    expect_error(estimate_cli, [tmp_path / "text.mp4", *args], capsys, "cannot read a frame")
    frames = tmp_path / "frames"
    frames.mkdir()
    for i in range(3):
        cv2.imwrite(str(frames / f"{i}.png"), np.full((720, 1280, 3), 128, np.uint8))
    expect_error(estimate_cli, [frames, *args], capsys,
                 "no cue (checkerboard, 4x4 squares of 120 mm) found in any of the 3 frames: "
                 "3 refused as not_found")
    expect_error(estimate_cli, [frames, "--calibration", tmp_path / "none.yaml", "--output",
                                tmp_path / "o"], capsys, "calibration file not found")
    small = tmp_path / "small"
    small.mkdir()
    cv2.imwrite(str(small / "0.png"), np.zeros((480, 640, 3), np.uint8))
    expect_error(estimate_cli, [small, *args], capsys, "frame 0 is 640x480 but the "
                 "calibration is for 1280x720")
    expect_error(estimate_cli, [frames, *args, "--board", "9x6"], capsys,
                 "--board needs --square-mm")
    expect_error(estimate_cli, [frames / "0.png", *args], capsys, "is one image")


def test_render_window_through_a_distorting_lens_equals_the_full_frame(tmp_path):
    """With a barrel lens the render window is the cue box's rays on the pinhole canvas:
    the windowed, distorted frame gives the full frame's pose within 1 mm (pixel for
    pixel: no sensor noise, whose draw differs between a window and a frame)."""
    from drake_landing.camera import renderer as camera_lib
    from drake_landing.studies.vision import CueRenderer

    path = tmp_path / "lens.yaml"
    write_calibration(path, CameraCalibration(1280, 720, K_WIDE, D_WIDE, 0.0))
    renderer = CueRenderer(overrides=[f"camera.calibration: {path}",
                                      "camera.render_window: true", "camera.realism: ideal"])
    setup = renderer.setup
    diagram = renderer.landing.diagram
    camera = renderer.landing.windowed_camera
    lens = camera_lib.camera_lens(renderer.scenario.camera)
    assert lens.distorted
    canvas_pixels = lens.canvas_width * lens.canvas_height
    for pose in [(2.0, 0.8, -0.3, 0.1), (4.0, -1.6, 0.2, -0.2), (8.0, 2.5, -0.5, 0.15)]:
        grey_full, truth = renderer.render(*pose)
        detection = corner_detection.detect_corners(grey_full, None, setup.detector)
        box = corner_detection.corner_box(detection.corners)
        camera.cue_box_input_port().FixValue(camera.GetMyContextFromRoot(renderer.context),
                                             np.r_[1.0, box, 0.0])
        grey_window = cv2.cvtColor(np.asarray(diagram.GetOutputPort("estimator_image").Eval(
            renderer.context).data), cv2.COLOR_RGBA2GRAY)
        x0, y0, x1, y1 = camera.render_window_output_port().Eval(
            camera.GetMyContextFromRoot(renderer.context))
        assert (x1 - x0) * (y1 - y0) < 0.8 * canvas_pixels  # a window, not the frame
        prior = (truth[3], setup.yaw_prior_sigma_rad)
        full, _ = measure_frame(setup, grey_full, None, box, prior)
        windowed, _ = measure_frame(setup, grey_window, None, box, prior)
        assert full is not None and windowed is not None, pose
        np.testing.assert_allclose(windowed.as_array()[:3], full.as_array()[:3], atol=1e-3)
        assert abs(full.fwd - truth[0]) < 0.02 * truth[0]
