"""Pure vision functions: pose from projected points, corner ordering, rejection of wrong
grids, detection on synthetic images, the filter's band and window behaviour."""

import itertools
import math

import cv2
import numpy as np
import pytest

from drake_landing.camera import camera_model
from drake_landing.common import compiled
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose import pose_filter
from drake_landing.cue_pose.settings import EstimatorConfig
from drake_landing.cues import board_presence, corner_detection
from drake_landing.cues import model as cue_model
from drake_landing.cues.settings import CueConfig

CUE = CueConfig()
P_Q = cue_model.inner_corners_Q(CUE)
K = camera_model.camera_matrix(1280, 720, 931.0, 931.0, 639.5, 359.5)


def view(fwd, side, vert, yaw):
    """R_CQ, t_C of a level camera whose cue origin is at (side, vert, fwd) in the cue
    frame, heading yaw (rad, positive right) relative to the cue normal."""
    R_QC = pnp.rot_y(yaw)
    p_QC = -np.array([side, vert, fwd])
    R_CQ = R_QC.T
    return R_CQ, -R_CQ @ p_QC


@pytest.mark.parametrize("truth", [(1.0, 0.0, 0.0, 0.0), (3.0, 0.4, -0.2, 0.3),
                                   (5.0, -0.5, 0.3, -0.4), (10.0, 1.0, 0.5, 0.2),
                                   (2.0, 0.1, 0.05, math.radians(-30))])
def test_pose_from_exact_projections(truth):
    R, t = view(*truth)
    uv = camera_model.project(K, R, t, P_Q)
    pose = pnp.estimate_pose(K, P_Q, uv)
    assert pose is not None
    np.testing.assert_allclose(pose.as_array(), truth, atol=1e-6)
    assert pose.reprojection_error_px < 1e-6 and pose.n_corners == 9


@pytest.mark.parametrize("fwd", [3.0, 6.0, 8.0])
def test_level_solve_keeps_the_yaw_with_noise(fwd):
    """With 0.1 px corner noise the level-camera solve never lands more than 10 deg off (a
    flip), and is at least as precise as the 6-DoF solution it starts from."""
    rng = np.random.default_rng(0)
    truth = (fwd, 0.3, 0.1, math.radians(20))
    R, t = view(*truth)
    clean = camera_model.project(K, R, t, P_Q)
    level_err, full_err = [], []
    for _ in range(200):
        uv = clean + rng.normal(0, 0.1, clean.shape)
        level = pnp.estimate_pose(K, P_Q, uv)
        full = pnp.estimate_pose(K, P_Q, uv, EstimatorConfig(level_camera=False))
        assert level is not None and full is not None
        level_err.append(level.yaw - truth[3])
        full_err.append(full.yaw - truth[3])
    assert np.max(np.abs(level_err)) < math.radians(10)
    assert np.std(level_err) <= np.std(full_err) * 1.01


def test_order_is_fixed_under_180_degree_relabelling():
    R, t = view(3.0, 0.2, 0.1, 0.2)
    uv = camera_model.project(K, R, t, P_Q)
    # OpenCV's flipped order:
    np.testing.assert_array_equal(corner_detection.order_corners(uv[::-1]), uv)
    rng = np.random.default_rng(1)
    np.testing.assert_array_equal(corner_detection.order_corners(uv[rng.permutation(9)]), uv)


def test_shuffled_grid_is_rejected():
    R, t = view(3.0, 0.2, 0.1, 0.2)
    uv = camera_model.project(K, R, t, P_Q)
    wrong = uv.copy()
    wrong[[0, 4]] = wrong[[4, 0]]  # Two corners swapped: not a board.
    assert pnp.estimate_pose(K, P_Q, wrong) is None
    wrong = uv.copy()
    wrong[:, 1] *= 1.3  # A grid of the wrong shape.
    assert pnp.estimate_pose(K, P_Q, wrong) is None


def test_pose_behind_or_outside_limits_is_rejected():
    R, t = view(3.0, 0.0, 0.0, math.radians(85))
    uv = camera_model.project(K, R, t, P_Q)
    assert pnp.estimate_pose(K, P_Q, uv) is None  # |yaw| beyond the 80 deg bound.
    assert pnp.estimate_pose(K, P_Q, np.full((9, 2), np.nan)) is None


def synthetic_board_image(fwd, side, vert, yaw, width=1280, height=720, supersample=4):
    """Renders the textured panel by warping the texture with the true homography at
    supersample x resolution, then area-averages (anti-aliased like a real sensor)."""
    tex = cue_model.texture_image()
    panel = cue_model.panel_size_m(CUE)
    R, t = view(fwd, side, vert, yaw)
    # Texture pixel (i, j) centre -> panel point in Q.
    n = tex.shape[0]
    corners_tex = np.array([[-0.5, -0.5], [n - 0.5, -0.5], [n - 0.5, n - 0.5], [-0.5, n - 0.5]])
    corners_Q = np.c_[(corners_tex + 0.5) / n * panel - panel / 2, np.zeros(4)]
    Ks = K.copy()
    Ks[:2] *= supersample
    Ks[0, 2] = (K[0, 2] + 0.5) * supersample - 0.5
    Ks[1, 2] = (K[1, 2] + 0.5) * supersample - 0.5
    uv = camera_model.project(Ks, R, t, corners_Q)
    H = cv2.getPerspectiveTransform(corners_tex.astype(np.float32), uv.astype(np.float32))
    big = cv2.warpPerspective(tex, H, (width * supersample, height * supersample),
                              flags=cv2.INTER_LINEAR, borderValue=110)
    return cv2.resize(big, (width, height), interpolation=cv2.INTER_AREA)


@pytest.mark.parametrize("truth", [(2.0, 0.3, -0.1, math.radians(10)),
                                   (4.0, -0.6, 0.2, math.radians(-20))])
def test_detect_and_estimate_on_a_synthetic_image(truth):
    grey = synthetic_board_image(*truth)
    detection = corner_detection.detect_corners(grey)
    # Found in a crop around the board-presence test's corners, not by a whole-frame search.
    assert detection is not None and detection.method == "presence"
    pose = pnp.estimate_pose(K, P_Q, detection.corners)
    assert pose is not None
    err = pose.as_array() - truth
    assert abs(err[0]) < 0.01 and abs(err[2]) < 0.01
    assert abs(math.degrees(err[3])) < 1.5


def test_without_the_presence_test_the_whole_frame_is_searched_coarse_to_fine():
    """With the presence test off the frame is searched at half scale first: a near board
    is found there with the full-scale search's corners (both refined on the full image), a
    far one only at full scale, which a lost cue's tracker runs every few frames."""
    whole = corner_detection.DetectorParams(presence_test=False)
    full_only = corner_detection.DetectorParams(coarse_scale=0.0, presence_test=False)
    coarse_only = corner_detection.DetectorParams(full_search=False, presence_test=False)
    near = synthetic_board_image(8.0, 0.2, 0.0, 0.0)
    coarse, full = (corner_detection.detect_corners(near, params=p)
                    for p in (whole, full_only))
    assert coarse.method == "coarse" and full.method == "full"
    np.testing.assert_allclose(coarse.corners, full.corners, atol=0.01)
    far = synthetic_board_image(20.0, 0.2, 0.0, 0.0)
    assert corner_detection.detect_corners(far, params=whole).method == "full"
    assert corner_detection.detect_corners(far, params=coarse_only) is None


def test_the_presence_test_finds_the_board_where_the_whole_frame_search_does():
    """Near and far, the crop around the presence test's corners gives the whole-frame
    search's corners; a lost cue's frames but every few look from half scale (as its
    coarse search did), where the 20 m board's corners still show (in the blocks turned by
    45 deg: the quadrants alone missed them there)."""
    whole = corner_detection.DetectorParams(presence_test=False)
    for fwd in (2.0, 8.0, 20.0, 28.0):
        grey = synthetic_board_image(fwd, 0.2, 0.0, 0.0)
        found = corner_detection.detect_corners(grey)
        assert found is not None and found.method == "presence", fwd
        searched = corner_detection.detect_corners(grey, params=whole)
        np.testing.assert_allclose(found.corners, searched.corners, atol=0.02)
    far = synthetic_board_image(20.0, 0.2, 0.0, 0.0)
    half_scale = corner_detection.DetectorParams(full_search=False)
    assert board_presence.board_candidates(far, full_scale=False)
    assert corner_detection.detect_corners(far, params=half_scale).method == "presence"
    assert corner_detection.detect_corners(synthetic_board_image(4.0, 0.2, 0.0, 0.0),
                                           params=half_scale).method == "presence"


def test_the_presence_test_finds_an_under_exposed_board():
    """A frame at a fifth of its exposure (the board's black and white some 40 grey levels
    apart): the corner threshold follows the frame's range, and the board is found where
    the whole-frame search finds it (at a fixed 30 grey levels the 3 m board was not; nor
    were 14 of 40 rendered frames at 0.3 of their exposure, the fault layer's
    under_exposed)."""
    whole = corner_detection.DetectorParams(presence_test=False)
    for fwd in (3.0, 8.0):
        dim = np.round(synthetic_board_image(fwd, 0.2, 0.0, 0.0) * 0.2).astype(np.uint8)
        assert board_presence.contrast_threshold(dim, 30.0) < 30.0
        found = corner_detection.detect_corners(dim)
        assert found is not None and found.method == "presence", fwd
        searched = corner_detection.detect_corners(dim, params=whole)
        np.testing.assert_allclose(found.corners, searched.corners, atol=0.02)


def test_the_presence_test_sees_no_board_in_a_frame_without_one():
    rng = np.random.default_rng(0)
    blank = np.full((720, 1280), 120, np.uint8)
    noise = np.clip(120 + rng.normal(0, 3, (720, 1280)), 0, 255).astype(np.uint8)
    # Dark and bright rectangles: their edges and L-shaped corners are no checkerboard
    # corners.
    shapes = noise.copy()
    shapes[100:300, 900:1280] = 20
    shapes[400:500, 100:400] = 240
    for frame in (blank, noise, shapes):
        assert board_presence.board_candidates(frame) == []
        assert corner_detection.detect_corners(frame) is None


def _saddle_peaks_opencv(grey, min_contrast, turned):
    """The corner response as the kernel's docstring states it, with OpenCV's box filter
    and dilation: the 5 x 5 local maxima (points between the quadrants) above
    min_contrast."""
    s, g = board_presence.SADDLE_HALF_PX, grey.astype(np.float32)
    m = cv2.boxFilter(g, -1, (s, s), anchor=(0, 0), borderType=cv2.BORDER_REPLICATE)
    h, w = g.shape

    def saddle(p, q, a, b):
        return 0.5 * (np.abs((p + q) - (a + b)) - np.abs(p - q) - np.abs(a - b))

    response = saddle(m[:h - s - 1, :w - s - 1], m[s:h - 1, s:w - 1], m[:h - s - 1, s:w - 1],
                      m[s:h - 1, :w - s - 1])
    rh, rw = response.shape
    if turned:  # blocks 2 px above, below, left and right, all four in the frame
        inner = response[1:rh - 2, 1:rw - 2]
        np.maximum(inner, saddle(m[0:rh - 3, 2:rw - 1], m[4:rh + 1, 2:rw - 1],
                                 m[2:rh - 1, 0:rw - 3], m[2:rh - 1, 4:rw + 1]), out=inner)
    peaks = (response > min_contrast) & (response >= cv2.dilate(response, np.ones((5, 5))))
    ys, xs = np.nonzero(peaks)
    return np.c_[xs + s - 0.5, ys + s - 0.5], response[ys, xs]


def test_the_corner_response_is_the_quadrant_contrast():
    rng = np.random.default_rng(1)
    frames = [synthetic_board_image(3.0, 0.2, 0.0, 0.1), synthetic_board_image(15.0, -0.5,
                                                                               0.2, 0.0),
              (rng.random((240, 320)) * 255).astype(np.uint8)]
    for frame, turned in itertools.product(frames, (True, False)):
        fast, fast_r = board_presence.saddle_corners(frame, 30.0, max_peaks=10**6,
                                                     turned=turned)
        expected, expected_r = _saddle_peaks_opencv(frame, 30.0, turned)
        order_f, order_e = np.lexsort(fast.T), np.lexsort(expected.T)
        np.testing.assert_array_equal(fast[order_f], expected[order_e])
        np.testing.assert_allclose(fast_r[order_f], expected_r[order_e], rtol=1e-6)
    with pytest.raises(TypeError, match="8-bit grey frame"):
        board_presence.saddle_corners(frames[0].astype(np.float32), 30.0)


def test_crop_search_tracks_a_far_board_that_the_full_frame_misses():
    truth = (24.0, 0.2, 0.0, 0.0)
    grey = synthetic_board_image(*truth)
    R, t = view(*truth)
    box = corner_detection.corner_box(camera_model.project(K, R, t, P_Q))
    tracked = corner_detection.detect_corners(grey, prior_box=box)
    assert tracked is not None and tracked.method.startswith("crop")
    pose = pnp.estimate_pose(K, P_Q, tracked.corners)
    assert pose is not None and abs(pose.fwd - 24.0) < 0.24  # 1 % of range.


def test_blank_image_gives_nothing():
    assert corner_detection.detect_corners(np.full((720, 1280), 120, np.uint8)) is None


def test_camera_matrix_half_pixel_shift():
    K2 = camera_model.camera_matrix(1280, 720, 900.0, 900.0, 639.5, 359.5)
    assert (K2[0, 2], K2[1, 2]) == (639.0, 359.0)


# ---- the moving-average filter --------------------------------------------------------------



def filter_settings(window=10, bands_m=(0.5, 0.3, 0.3), band_yaw_deg=10.0, trend=True,
                    degree=1, max_rejections=3) -> EstimatorConfig:
    """The estimator section's filter settings (bands: fwd, side, vert m, yaw deg)."""
    return EstimatorConfig(filter_window=window, band_fwd_m=bands_m[0], band_side_m=bands_m[1],
                           band_vert_m=bands_m[2], band_yaw_deg=band_yaw_deg,
                           filter_trend=trend, filter_trend_degree=degree,
                           max_filter_rejections=max_rejections)


PARAMS = filter_settings(trend=False)


def run_filter(samples, params=PARAMS):
    state = pose_filter.initial_state(params.filter_window)
    outputs = []
    for s in samples:
        state, out = pose_filter.filter_step(state, s, params)
        outputs.append(out)
    return state, outputs


def test_filter_activates_when_the_window_is_full_and_averages():
    samples = [np.array([5.0 + 0.01 * k, 0.1, 0.0, 0.02]) for k in range(12)]
    _, outs = run_filter(samples)
    assert [o.active for o in outs] == [False] * 9 + [True] * 3
    np.testing.assert_allclose(outs[3].value, samples[3])  # Inactive: raw sample.
    np.testing.assert_allclose(outs[9].value, np.mean(samples[:10], axis=0))
    np.testing.assert_allclose(outs[11].value, np.mean(samples[2:12], axis=0))


def test_filter_replaces_an_outlier_with_the_average():
    samples = [np.array([5.0, 0.1, 0.0, 0.02])] * 10
    _, outs = run_filter(samples + [np.array([5.0, 0.9, 0.0, 0.02])])  # side jumps 0.8 m
    last = outs[-1]
    assert last.rejected.tolist() == [False, True, False, False]
    np.testing.assert_allclose(last.value, [5.0, 0.1, 0.0, 0.02])
    # Inside the band: accepted.
    _, outs = run_filter(samples + [np.array([5.0, 0.35, 0.0, 0.02])])
    assert not outs[-1].rejected.any()
    assert outs[-1].value[1] == pytest.approx((9 * 0.1 + 0.35) / 10)


def test_filter_restarts_after_persistent_outliers():
    params = filter_settings(trend=False, max_rejections=3)
    samples = [np.array([5.0, 0.1, 0.0, 0.0])] * 10 + [np.array([5.0, 1.5, 0.0, 0.0])] * 4
    _, outs = run_filter(samples, params)
    assert [o.rejected[1] for o in outs[10:13]] == [True] * 3
    assert not outs[13].active and outs[13].value[1] == 1.5  # Restarted from the new value.


def test_trend_prediction_follows_a_closing_uav():
    """At 4 m/s closing (0.4 m per frame) a plain mean lags 1.8 m and rejects every sample;
    the trend prediction accepts them and has no lag."""
    samples = [np.array([20.0 - 0.4 * k, 0.0, 0.0, 0.0]) for k in range(20)]
    _, plain = run_filter(samples, PARAMS)
    trend_params = filter_settings(trend=True)
    _, trend = run_filter(samples, trend_params)
    assert any(o.rejected[0] for o in plain)
    assert not any(o.rejected[0] for o in trend)
    np.testing.assert_allclose(trend[-1].value[0], samples[-1][0], atol=1e-9)


@pytest.mark.parametrize("truth", [(1.0, 0.0, 0.0, 0.0), (5.0, -0.5, 0.3, -0.4),
                                   (12.0, 1.0, 0.5, 0.2), (2.0, 0.1, 0.05, math.radians(-45))])
def test_the_closed_form_yaw_is_exact_on_exact_points(truth):
    """The level camera's first guess (linear in cos and sin of the yaw and in t) is the
    yaw itself on exact projections, no iteration; with 0.3 px of noise its error is of
    the order of the refined yaw's own (at 5 m on the 9 inner corners, measured medians
    3.3 and 2.3 deg: the yaw is weakly observable there, the refinement's seeds cover
    it)."""
    R, t = view(*truth)
    uv = camera_model.project(K, R, t, P_Q)
    assert pnp.level_first_guess(K, P_Q, uv) == pytest.approx(truth[3], abs=1e-9)
    if truth[0] == 5.0:
        rng = np.random.default_rng(2)
        guess, refined = [], []
        for _ in range(100):
            noisy = uv + rng.normal(0, 0.3, uv.shape)
            guess.append(abs(pnp.level_first_guess(K, P_Q, noisy) - truth[3]))
            refined.append(abs(pnp.estimate_pose(K, P_Q, noisy).yaw - truth[3]))
        assert np.median(guess) < 2 * np.median(refined)
    assert pnp.level_first_guess(K, P_Q[:2], uv[:2]) is None  # two points fix no yaw


@pytest.mark.parametrize("prior", [None, (0.1, 30.0)])
def test_level_normal_equations_match_finite_differences(prior):
    """The level solve's J^T r is half the gradient of its cost (central differences of
    the reprojection residuals; prior = (yaw, weight px/rad)), and its J^T J the cost's
    half Hessian where the residuals vanish (exact pixels at the truth), so
    Levenberg-Marquardt steps on the true problem. The kernel's source, run by the
    interpreter, exposes its C functions."""
    kernel = compiled.load_source("drake_landing.cue_pose.pose_kernel", "_pose_kernel_fd")
    f = np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2]])
    R_CQ, t_C = view(4.0, 0.3, -0.2, 0.2)
    exact = camera_model.project(K, R_CQ, t_C, P_Q)
    truth = np.r_[0.2, t_C]

    def cost(x, uv, prior):
        r = (camera_model.project(K, pnp.rot_y(x[0]).T, x[1:], P_Q) - uv).ravel()
        return r @ r + (0.0 if prior is None else (prior[1] * (x[0] - prior[0])) ** 2)

    def normal(x, uv, prior):
        JTJ, JTr = np.zeros((4, 4)), np.zeros(4)
        c = kernel._cost_and_normal(np.array(x, float), f, P_Q, np.ascontiguousarray(uv),
                                    len(P_Q), prior is not None, *(prior or (0.0, 0.0)),
                                    JTJ, JTr)
        return c, JTJ, JTr

    h, rng = 1e-6, np.random.default_rng(1)
    for x, uv in (([0.2, -0.3, 0.2, 4.0], exact + rng.normal(0, 0.5, (len(P_Q), 2))),
                  ([-0.6, 1.0, 0.5, 9.0], exact), ([0.0, 0.0, 0.0, 1.0], exact)):
        x = np.array(x)
        c, _, JTr = normal(x, uv, prior)
        assert c == pytest.approx(cost(x, uv, prior), rel=1e-12)
        gradient = [(cost(x + h * e, uv, prior) - cost(x - h * e, uv, prior)) / (2 * h)
                    for e in np.eye(4)]
        np.testing.assert_allclose(2 * JTr, gradient, rtol=1e-6, atol=1e-4)
    at_truth = None if prior is None else (truth[0], prior[1])
    _, JTJ, _ = normal(truth, exact, at_truth)
    h = 1e-4

    def c(dx):
        return cost(truth + dx, exact, at_truth)

    hessian = np.array([[(c(h * (a + b)) - c(h * (a - b)) - c(h * (b - a)) + c(-h * (a + b)))
                         / (4 * h * h) for b in np.eye(4)] for a in np.eye(4)])
    np.testing.assert_allclose(2 * JTJ, hessian, rtol=1e-5, atol=1e-3)


def test_filter_fits_capture_times_and_predicts_across_missing_frames():
    """A UAV closing at 0.2 m a frame, with frames 3 and 7 lost: the trend is fitted against
    the frames' times, so the estimate at a frame that never came (predict) and a late
    sample's answer for now are on the line."""
    params = filter_settings(window=6, bands_m=(1.0, 1.0, 1.0), band_yaw_deg=math.degrees(1.0),
                             trend=True, degree=1)
    state = pose_filter.initial_state(params.filter_window)
    for k in [0, 1, 2, 4, 5, 6, 8]:
        sample = np.array([10.0 - 0.2 * k, 0.1, 0.0, 0.0])
        state, out = pose_filter.filter_step(state, sample, params, float(k), float(k))
    assert out.active and out.value[0] == pytest.approx(10.0 - 0.2 * 8)
    assert pose_filter.predict(state, params, 9.0)[0] == pytest.approx(10.0 - 0.2 * 9)
    # A sample captured at frame 9 that arrives at frame 11: the answer is for frame 11.
    state, out = pose_filter.filter_step(state, np.array([10.0 - 1.8, 0.1, 0, 0]), params,
                                         9.0, 11.0)
    assert out.value[0] == pytest.approx(10.0 - 0.2 * 11)


@pytest.mark.slow
def test_the_keypoint_cameras_viewing_angle_is_the_rendered_detectors():
    """camera.keypoint_max_view_angle_deg is where the rendered detector stops finding the
    board: every view inside it is found, none 5 deg beyond it; the keypoint camera then
    sees nothing."""
    from pydrake.math import RigidTransform, RollPitchYaw

    from drake_landing.camera.keypoint_camera import project_keypoints
    from drake_landing.cue_pose.estimator import measure_frame
    from drake_landing.studies.vision import CueRenderer

    renderer = CueRenderer()
    limit = renderer.scenario.camera.keypoint_max_view_angle_deg
    for distance_m in (1.5, 3.0):
        for angle_deg, expected in ((limit - 5.0, True), (limit, True), (limit + 5.0, False)):
            for sign in (1, -1):
                a = math.radians(angle_deg)
                pose = (distance_m * math.cos(a), sign * distance_m * math.sin(a), 0.0, sign * a)
                grey, truth = renderer.render(*pose)
                box = renderer.tracking_box(truth)
                found = measure_frame(renderer.setup, grey, None, box)[0] is not None
                assert found == expected, (distance_m, angle_deg, sign)
    # The keypoint camera: the same geometry, the cue at the origin facing -x of the world.
    setup = renderer.setup
    R_WQ = RollPitchYaw(-math.pi / 2, 0.0, -math.pi / 2).ToRotationMatrix()
    X_WQ = RigidTransform(R_WQ, [0.0, 0.0, 0.0])  # Q: x right (-y_W), y down, z along +x_W
    for angle_deg, seen in ((limit - 1.0, True), (limit + 1.0, False)):
        a = math.radians(angle_deg)
        p_WC = [-3.0 * math.cos(a), 3.0 * math.sin(a), 0.0]
        R_WC = RollPitchYaw(-math.pi / 2, 0.0, -math.pi / 2 - a).ToRotationMatrix()
        uv = project_keypoints(setup.K, RigidTransform(R_WC, p_WC), X_WQ, setup.corners_Q,
                               1280, 720, 25.0, 0.0, None, max_view_angle_deg=limit)
        assert np.isfinite(uv).all() == seen, angle_deg
