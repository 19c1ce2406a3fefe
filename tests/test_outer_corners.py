"""The checkerboard's outer corners (drake_landing.cues.board_edges): where its outer squares
meet the white margin, measured as straight edges, unbiased by blur, dropped side by side
where a side cannot be measured, and what they buy in yaw and side at range."""

import math

import cv2
import numpy as np
import pytest
from test_vision import K, synthetic_board_image, view

from drake_landing.camera import camera_model
from drake_landing.cue_pose import pose as pnp
from drake_landing.cues import board_edges, corner_detection
from drake_landing.cues import model as cue_model
from drake_landing.cues.registry import make_cue
from drake_landing.cues.settings import CueConfig

CUE = CueConfig()
PATTERN = (3, 3)
INNER_Q = cue_model.inner_corners_Q(CUE)
OUTER_BOARD = board_edges.outer_corners_board(PATTERN)
OUTER_Q = np.c_[OUTER_BOARD * CUE.square_m, np.zeros(len(OUTER_BOARD))]


def true_points(truth):
    R, t = view(*truth)
    return camera_model.project(K, R, t, INNER_Q), camera_model.project(K, R, t, OUTER_Q)


def test_the_outer_corners_are_the_black_squares_corners_on_the_margin():
    # 5 along the top and the bottom (x = -2..2 squares), 3 down each side; the cue's plug-in
    # lists them after its 9 inner corners, which alone frame the tracking box.
    assert len(OUTER_BOARD) == 16
    assert set(map(tuple, OUTER_BOARD[:5])) == {(x, -2.0) for x in (-2, -1, 0, 1, 2)}
    assert set(map(tuple, OUTER_BOARD[10:13])) == {(-2.0, y) for y in (-1, 0, 1)}
    cue = make_cue(CUE)
    assert cue.n_points == 25 and cue.n_track_points == 9
    np.testing.assert_allclose(cue.points_Q[9:], OUTER_Q)
    assert make_cue(CueConfig(outer_corners=False)).n_points == 9


@pytest.mark.parametrize("truth", [(1.5, 0.2, -0.1, math.radians(15)),
                                   (4.0, -0.5, 0.2, math.radians(-25)),
                                   (8.0, 0.8, 0.3, math.radians(10))])
@pytest.mark.parametrize("blur_sigma_px", [0.0, 1.2])
def test_outer_corners_are_where_the_board_puts_them_even_blurred(truth, blur_sigma_px):
    """On an anti-aliased image of the board every outer corner lies within 0.3 px of its
    true position (median 0.15: as near as the inner corners, 0.1-0.16 px at worst), and on
    one blurred as a soft lens would, within 0.15 px: an edge's half-way level is on the
    edge under any symmetric blur, whereas the gradient refinement of the L-corners
    themselves is pulled inward by the blur."""
    grey = synthetic_board_image(*truth)
    if blur_sigma_px:
        grey = cv2.GaussianBlur(grey, (0, 0), blur_sigma_px)
    inner_true, outer_true = true_points(truth)
    detection = corner_detection.detect_corners(grey)
    assert detection is not None
    outer = board_edges.outer_corners(grey, detection.corners, PATTERN)
    assert np.all(np.isfinite(outer))
    errors = np.linalg.norm(outer - outer_true, axis=1)
    assert errors.max() < (0.15 if blur_sigma_px else 0.3) and np.median(errors) < 0.15, errors
    if blur_sigma_px and truth[0] < 5:
        # cornerSubPix on the same L-corners (the 8 that are black squares' corners).
        black = np.array([i for i, (x, y) in enumerate(OUTER_BOARD)
                          if x in (-2.0, -1.0, 0.0, 1.0) and y in (-2.0, 2.0)
                          or x in (-2.0, 2.0) and y in (-1.0, 0.0, 1.0)])
        refined = outer_true[black].reshape(-1, 1, 2).astype(np.float32)
        cv2.cornerSubPix(grey, refined, (5, 5), (-1, -1),
                         (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 40, 1e-3))
        subpix = np.linalg.norm(refined.reshape(-1, 2) - outer_true[black], axis=1)
        assert np.median(subpix) > 2 * np.median(errors[black])


def test_a_side_that_cannot_be_measured_is_left_out_alone():
    """A bar across the top margin, and a dark surround with no margin at all: the top side's
    corners (and only those) are NaN; with no margin, all of them."""
    truth = (3.0, 0.1, 0.0, math.radians(5))
    grey = synthetic_board_image(*truth)
    inner_true, outer_true = true_points(truth)
    detection = corner_detection.detect_corners(grey)
    top_v = outer_true[:5, 1].mean()
    square_px = np.linalg.norm(inner_true[1] - inner_true[0])
    occluded = grey.copy()
    u = int(outer_true[2:4, 0].mean())  # over the middle of the top row's second black square
    occluded[int(top_v - square_px * 0.6):int(top_v - 2), u - 3:u + 3] = 30
    outer = board_edges.outer_corners(occluded, detection.corners, PATTERN)
    top = OUTER_BOARD[:, 1] == -2.0
    assert np.all(np.isnan(outer[top])) and np.all(np.isfinite(outer[~top]))
    # Paint everything beyond the squares dark: a board printed without a margin.
    outline = outer_true[[0, 4, 9, 5]].astype(np.float32)
    mask = np.zeros_like(grey)
    cv2.fillConvexPoly(mask, np.rint(outline).astype(np.int32), 255)
    bare = np.where(mask > 0, grey, 25).astype(np.uint8)
    assert np.all(np.isnan(board_edges.outer_corners(bare, detection.corners, PATTERN)))


def test_the_outer_corners_cut_the_yaw_and_side_noise():
    """With the same corner noise (0.15 px, the rendered detector's at range) on every point,
    twice the baseline of points cuts the spread of the yaw, and of the side distance with
    it, by about four at 3-6 m (measured 0.22-0.29 of the inner corners' alone) and still
    by a third at 10-15 m, where the yaw is barely observable from either (0.52-0.75)."""
    rng = np.random.default_rng(3)
    for fwd, ratio in ((3.0, 0.35), (6.0, 0.35), (10.0, 0.8), (15.0, 0.8)):
        truth = (fwd, 0.4, 0.1, math.radians(10))
        inner, outer = true_points(truth)
        spread = {}
        for name, uv_true, p_Q in (("inner", inner, INNER_Q),
                                   ("all", np.r_[inner, outer], np.r_[INNER_Q, OUTER_Q])):
            yaw, side = [], []
            for _ in range(200):
                pose = pnp.estimate_pose(K, p_Q, uv_true + rng.normal(0, 0.15, uv_true.shape))
                assert pose is not None
                yaw.append(pose.yaw - truth[3])
                side.append(pose.side - truth[1])
            spread[name] = (np.std(yaw), np.percentile(np.abs(side), 95))
        assert spread["all"][0] < ratio * spread["inner"][0], (fwd, spread)
        assert spread["all"][1] < ratio * spread["inner"][1], (fwd, spread)


def test_the_keypoint_camera_sees_the_outer_corners_as_the_detector_does():
    """The outer corners come from the inner ones' grid and whole sides: with an inner
    corner missing, none; with one outer corner out of the image, its side's (and the board
    corners on that side) go, the others stay."""
    cue = make_cue(CUE)
    inner, outer = true_points((3.0, 0.1, 0.0, 0.1))
    points = np.vstack([inner, outer])
    np.testing.assert_array_equal(cue.visible_points(points), points)
    missing_inner = points.copy()
    missing_inner[4] = np.nan
    assert np.all(np.isnan(cue.visible_points(missing_inner)[9:]))
    off_top = points.copy()
    off_top[9 + 2] = np.nan  # the top side's middle corner
    seen = cue.visible_points(off_top)
    top = OUTER_BOARD[:, 1] == -2.0
    assert np.all(np.isnan(seen[9:][top])) and np.all(np.isfinite(seen[9:][~top]))


def test_points_on_one_line_give_no_pose_and_no_error():
    """A side of the board alone (its 5 outer corners, collinear) fixes no pose: refused as
    too few points rather than handed to OpenCV, whose solvers raise on them."""
    inner, outer = true_points((3.0, 0.1, 0.0, 0.1))
    reasons = []
    assert pnp.estimate_pose(K, OUTER_Q[:5], outer[:5], reasons=reasons) is None
    assert reasons == ["too_few_points"]
    corner = [0, 1, 2, 10]  # three on the top side and one below: a pose
    assert pnp.estimate_pose(K, OUTER_Q[corner], outer[corner]) is not None
