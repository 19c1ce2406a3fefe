"""Cue pose estimation from an image: pure functions, no Drake systems.

Pipeline (the paper's "Computer Vision System", with the fixes measured in DESIGN.md):

1. :func:`detect_corners`: the 3 x 3 inner corners, searched in a crop around the previous
   detection when there is one (rescaled so a square spans a detector-friendly number of
   pixels: this is what keeps a far cue tracked), else in the full frame; sub-pixel
   refinement (``cornerSubPix``, Forstner's least squares); ``findChessboardCornersSB`` on the
   crop as a fallback; every search is bounded in size.
2. :func:`order_corners`: a fixed order from the board geometry (rows top to bottom, then left
   to right): the level gimballed camera makes image position unambiguous, whereas OpenCV's
   own order can flip for the 180-degree-symmetric board.
3. :func:`estimate_pose`: ``solvePnPRansac`` (first estimate, inliers), iterative
   Levenberg-Marquardt ``solvePnP``, then the paper's modified rotation: only the yaw is
   kept, and the level-camera 4-DoF problem (yaw, x, y, z) is solved by least squares, which
   removes the two-fold planar ambiguity that flips the yaw of a 6-DoF solution. The result
   is accepted only if its reprojection error is below a bound.

Conventions: the camera C and the cue Q are right-down-forward (see
:mod:`drake_landing.cue_model`). The pose is reported as the paper's distances from the
camera to the cue origin in the cue frame: ``fwd`` (Z, along the cue's normal, > 0), ``side``
(X, the cue origin to the right of the camera), ``vert`` (Y, the cue origin below the
camera), and ``yaw`` (rad), the camera's heading relative to the cue's normal, positive when
the camera is turned to the right (clockwise from above).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

PATTERN = (3, 3)
N_CORNERS = 9
_SUBPIX_CRITERIA = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 40, 1e-3)
_CB_FLAGS = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE


# --------------------------------------------------------------------------------------------
# Camera model.


def camera_matrix(width: int, height: int, focal_x: float, focal_y: float,
                  center_x: float, center_y: float) -> np.ndarray:
    """OpenCV K from Drake CameraInfo values. Drake's VTK renderer puts the optical axis
    half a pixel up-left of CameraInfo's (center_x, center_y) in OpenCV's pixel convention
    (measured: detected corners sit at the projection minus 0.5 px), hence the shift."""
    return np.array([[focal_x, 0.0, center_x - 0.5],
                     [0.0, focal_y, center_y - 0.5],
                     [0.0, 0.0, 1.0]])


def camera_matrix_from_info(info) -> np.ndarray:
    """The OpenCV camera matrix K of a Drake CameraInfo."""
    return camera_matrix(info.width(), info.height(), info.focal_x(), info.focal_y(),
                         info.center_x(), info.center_y())


def rot_y(angle: float) -> np.ndarray:
    """Rotation about the y axis (the cue's and camera's down axis) by an angle (rad)."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def project(K: np.ndarray, R_CQ: np.ndarray, t_C: np.ndarray, p_Q: np.ndarray) -> np.ndarray:
    """Pixel coordinates (N, 2) of cue-frame points p_Q (N, 3): p_C = R_CQ p_Q + t_C."""
    p_C = p_Q @ R_CQ.T + t_C
    uv = p_C[:, :2] / p_C[:, 2:3]
    return uv * [K[0, 0], K[1, 1]] + [K[0, 2], K[1, 2]]


# --------------------------------------------------------------------------------------------
# Detection.


@dataclass
class Detection:
    """The 9 ordered inner corners (px) and which search found them."""
    corners: np.ndarray  # (9, 2) pixel positions, in the fixed order of order_corners.
    method: str  # "crop", "full", "crop_sb", "full_sb"


def order_corners(corners: np.ndarray, pattern: tuple[int, int] = PATTERN) -> np.ndarray:
    """Rows from the top of the image, each row from the left: index cols r + c matches
    cue_model.inner_corners_Q (pattern = (cols, rows) of inner corners). Valid for a level
    camera (rows stay near horizontal)."""
    cols, rows = pattern
    pts = np.asarray(corners, float).reshape(-1, 2)
    by_row = pts[np.argsort(pts[:, 1], kind="stable")]
    ordered = [row[np.argsort(row[:, 0], kind="stable")]
               for row in by_row.reshape(rows, cols, 2)]
    return np.concatenate(ordered)


def order_grid(corners: np.ndarray, pattern: tuple[int, int] = PATTERN) -> np.ndarray:
    """The detector's row-major grid (pattern = (cols, rows)) turned so that it reads as
    order_corners does, rows from the top and each from the left, for a camera rolled by
    less than 45 degrees: of the grid's symmetries (a half turn; for a square grid also the
    quarter turns and transposes that keep its shape), the one whose row direction points
    most to the image's right and column direction most down."""
    cols, rows = pattern
    g = np.asarray(corners, float).reshape(rows, cols, 2)
    candidates = [g, g[::-1, ::-1]]
    if cols == rows:
        t = g.transpose(1, 0, 2)
        candidates += [t, t[::-1, ::-1], g[::-1, :], g[:, ::-1], t[::-1, :], t[:, ::-1]]
    else:
        candidates += [g[::-1, :], g[:, ::-1]]

    def score(c):
        along = c[:, -1] - c[:, 0]  # across each row
        down = c[-1, :] - c[0, :]  # down each column
        along = along / np.linalg.norm(along, axis=1, keepdims=True)
        down = down / np.linalg.norm(down, axis=1, keepdims=True)
        a, d = along.mean(axis=0), down.mean(axis=0)
        handed = a[0] * d[1] - a[1] * d[0] > 0  # not mirrored
        return along[:, 0].mean() + down[:, 1].mean() + (10.0 if handed else 0.0)

    return max(candidates, key=score).reshape(-1, 2)


def _looks_like_grid(corners: np.ndarray, pattern: tuple[int, int] = PATTERN) -> bool:
    """Cheap shape check before PnP: rows of corners, rows separated vertically, columns
    horizontally, and spacings of one scale (a wrong grid has none of these)."""
    g = corners.reshape(pattern[1], pattern[0], 2)
    dx = np.diff(g[:, :, 0], axis=1)
    dy = np.diff(g[:, :, 1], axis=0)
    if dx.min() <= 0 or dy.min() <= 0:
        return False
    spacing = np.concatenate([dx.ravel(), dy.ravel()])
    return spacing.max() < 3.0 * spacing.min()


def _refine(grey: np.ndarray, corners: np.ndarray, square_px: float) -> np.ndarray:
    half = int(np.clip(round(square_px * 0.35), 2, 11))
    pts = corners.reshape(-1, 1, 2).astype(np.float32)
    cv2.cornerSubPix(grey, pts, (half, half), (-1, -1), _SUBPIX_CRITERIA)
    return pts.reshape(-1, 2).astype(float)


def _square_px(corners: np.ndarray, pattern: tuple[int, int] = PATTERN) -> float:
    g = np.asarray(corners, float).reshape(pattern[1], pattern[0], 2)  # ordered corners
    return float(np.median(np.concatenate([
        np.linalg.norm(np.diff(g, axis=1), axis=2).ravel(),
        np.linalg.norm(np.diff(g, axis=0), axis=2).ravel()])))


@dataclass(frozen=True)
class DetectorParams:
    # Target size of a square in the (rescaled) search image, px: findChessboardCorners is
    # reliable from about 10 px per square.
    """Crop tracking and rescaling parameters of the corner detector."""
    target_square_px: float = 18.0
    max_upscale: float = 4.0
    # A crop is the previous corner box grown by this many squares on each side.
    crop_margin_squares: float = 3.0
    # Largest image handed to a detector, in pixels (bounds the time per frame).
    max_search_pixels: int = 1280 * 720
    use_sb_fallback: bool = True
    # The gimbal keeps the camera level, so rows of corners stay near horizontal and image
    # position orders them (order_corners). False (a camera that rolls): the detector's own
    # grid is kept and only turned to read from the top left (order_grid, |roll| < 45 deg).
    level_camera: bool = True


def _search(grey: np.ndarray, x0: int, y0: int, x1: int, y1: int, scale: float,
            use_sb: bool, pattern: tuple[int, int] = PATTERN) -> tuple[np.ndarray | None, str]:
    sub = grey[y0:y1, x0:x1]
    if sub.size == 0:
        return None, ""
    if scale != 1.0:
        interp = cv2.INTER_CUBIC if scale > 1 else cv2.INTER_AREA
        sub = cv2.resize(sub, None, fx=scale, fy=scale, interpolation=interp)
    found, pts = cv2.findChessboardCorners(sub, pattern, flags=_CB_FLAGS)
    how = "cb"
    if not found and use_sb:
        found, pts = cv2.findChessboardCornersSB(sub, pattern, flags=cv2.CALIB_CB_NORMALIZE_IMAGE)
        how = "sb"
    if not found or pts is None or len(pts) != pattern[0] * pattern[1]:
        return None, ""
    pts = pts.reshape(-1, 2).astype(float)
    # Map back to full-frame pixel coordinates (pixel centres at integers in both).
    pts = (pts + 0.5) / scale - 0.5 + [x0, y0]
    return pts, how


def detect_corners(grey: np.ndarray, prior_box: tuple[float, float, float, float] | None = None,
                   params: DetectorParams = DetectorParams(),
                   pattern: tuple[int, int] = PATTERN) -> Detection | None:
    """Finds and orders the inner corners (pattern = (cols, rows) of them: the cue's 3 x 3
    by default). prior_box = (u_min, v_min, u_max, v_max) of the previous detection's
    corners: search a crop around it first."""
    h, w = grey.shape
    attempts = []
    if prior_box is not None:
        u0, v0, u1, v1 = prior_box
        # The inner corners span (cols - 1) x (rows - 1) squares.
        square = max((u1 - u0) / (pattern[0] - 1), (v1 - v0) / (pattern[1] - 1))
        margin = params.crop_margin_squares * square + 4
        x0, y0 = int(max(0, math.floor(u0 - margin))), int(max(0, math.floor(v0 - margin)))
        x1, y1 = int(min(w, math.ceil(u1 + margin))), int(min(h, math.ceil(v1 + margin)))
        scale = float(np.clip(params.target_square_px / max(square, 1e-3), 0.25,
                              params.max_upscale))
        scale = min(scale, math.sqrt(params.max_search_pixels / max((x1 - x0) * (y1 - y0), 1)))
        attempts.append(("crop", (x0, y0, x1, y1), scale, params.use_sb_fallback))
        # The detectors fail on some frames at one scale and not at another (aliasing at a
        # few px per square): one retry at a larger scale before the full-frame search.
        retry = min(scale * 1.5, params.max_upscale * 1.5)
        if retry > scale * 1.2:
            attempts.append(("crop", (x0, y0, x1, y1), retry, False))
    full_scale = min(1.0, math.sqrt(params.max_search_pixels / (w * h)))
    attempts.append(("full", (0, 0, w, h), full_scale, False))
    for name, (x0, y0, x1, y1), scale, use_sb in attempts:
        pts, how = _search(grey, x0, y0, x1, y1, scale, use_sb, pattern)
        if pts is None:
            continue
        order = order_corners if params.level_camera else order_grid
        ordered = order(pts, pattern)
        if not _looks_like_grid(ordered, pattern):
            continue
        refined = _refine(grey, ordered, _square_px(ordered, pattern))
        if params.level_camera:
            refined = order_corners(refined, pattern)
        if not _looks_like_grid(refined, pattern):
            continue
        if not has_cue_margin(grey, refined, pattern):
            continue  # 3 x 3 corners of some other checkerboard: not the cue
        return Detection(corners=refined, method=name if how == "cb" else name + "_sb")
    return None


# Board coordinates in squares, origin at the centre of the inner corners (which are at -1,
# 0, 1): the 4 x 4 squares span -2..2, the white margin -3..-2 and 2..3.
_MARGIN_SAMPLES = np.array([(x, y) for y in (-2.5, 2.5) for x in (-2.0, -1.0, 0.0, 1.0, 2.0)]
                           + [(x, y) for x in (-2.5, 2.5) for y in (-2.0, -1.0, 0.0, 1.0, 2.0)])
_BLACK_SAMPLES = np.array([(-1.5, -1.5), (0.5, -1.5), (-0.5, -0.5), (1.5, -0.5),
                           (-1.5, 0.5), (0.5, 0.5), (-0.5, 1.5), (1.5, 1.5)])
_WHITE_SAMPLES = np.array([(x + 1.0, y) for x, y in _BLACK_SAMPLES if x + 1.0 < 2.0]
                          + [(x - 1.0, y) for x, y in _BLACK_SAMPLES if x - 1.0 > -2.0])
_GRID = np.array([(x, y) for y in (-1.0, 0.0, 1.0) for x in (-1.0, 0.0, 1.0)])


def board_samples(pattern: tuple[int, int]) -> tuple[np.ndarray, ...]:
    """(inner-corner grid, black-square centres, white-square centres, margin points) of a
    board with pattern = (cols, rows) inner corners, in squares from the grid's centre (the
    top-left square black). The cue's 3 x 3 keeps the sample sets it was tuned with."""
    if tuple(pattern) == PATTERN:
        return _GRID, _BLACK_SAMPLES, _WHITE_SAMPLES, _MARGIN_SAMPLES
    cols, rows = pattern[0] + 1, pattern[1] + 1  # squares
    grid = np.array([(x - (pattern[0] - 1) / 2, y - (pattern[1] - 1) / 2)
                     for y in range(pattern[1]) for x in range(pattern[0])], float)
    centres = [((c - cols / 2 + 0.5), (r - rows / 2 + 0.5), (r + c) % 2 == 0)
               for r in range(rows) for c in range(cols)]
    black = np.array([(x, y) for x, y, b in centres if b])
    white = np.array([(x, y) for x, y, b in centres if not b])
    xs, ys = np.arange(-cols / 2, cols / 2 + 0.5), np.arange(-rows / 2, rows / 2 + 0.5)
    margin = np.array([(x, y) for y in (-rows / 2 - 0.5, rows / 2 + 0.5) for x in xs]
                      + [(x, y) for x in (-cols / 2 - 0.5, cols / 2 + 0.5) for y in ys])
    return grid, black, white, margin


def has_cue_margin(grey: np.ndarray, corners: np.ndarray,
                   pattern: tuple[int, int] = PATTERN) -> bool:
    """Whether the 3 x 3 corners are the cue's: the squares around them alternate as the
    4 x 4 board does and a white margin surrounds it, sampled through the homography of the
    corners. A 3 x 3 patch of a larger checkerboard (the fault layer's distractor) has
    squares where the cue has its margin. Samples outside the image are not judged; fewer
    than 8 margin samples in view (the board at the image edge) pass."""
    grid, black_samples, white_samples, margin_samples = board_samples(pattern)
    H, _ = cv2.findHomography(grid.astype(np.float32), corners.astype(np.float32))
    if H is None:
        return False
    h, w = grey.shape

    def values(points):
        uv = cv2.perspectiveTransform(points.reshape(-1, 1, 2).astype(np.float32), H)
        uv = uv.reshape(-1, 2)
        out = []
        for u, v in uv:
            x, y = int(round(u)), int(round(v))
            if 1 <= x < w - 1 and 1 <= y < h - 1:
                out.append(float(np.median(grey[y - 1:y + 2, x - 1:x + 2])))
            else:
                out.append(math.nan)
        return np.array(out)

    black, white = values(black_samples), values(white_samples)
    margin = values(margin_samples)
    black, white = black[np.isfinite(black)], white[np.isfinite(white)]
    seen = margin[np.isfinite(margin)]
    if len(black) < 4 or len(white) < 4:
        return False
    threshold = 0.5 * (np.median(black) + np.median(white))
    if np.median(white) - np.median(black) < 20:  # no contrast to judge by
        return False
    if len(seen) < 8:
        return True
    return bool(np.all(seen > threshold))


def corner_box(corners: np.ndarray) -> tuple[float, float, float, float]:
    """(u_min, v_min, u_max, v_max) of a set of corners (px)."""
    return (float(corners[:, 0].min()), float(corners[:, 1].min()),
            float(corners[:, 0].max()), float(corners[:, 1].max()))


# --------------------------------------------------------------------------------------------
# Pose.


@dataclass
class CuePose:
    """One estimate: the camera relative to the cue (m, rad), its fit and corner count."""
    fwd: float  # Z: camera to cue origin along the cue normal, m.
    side: float  # X: cue origin to the right of the camera, m.
    vert: float  # Y: cue origin below the camera, m.
    yaw: float  # camera heading relative to the cue normal, rad, positive to the right.
    reprojection_error_px: float  # RMS over the corners used.
    n_corners: int
    # The camera's roll (about its forward axis, right side down > 0) and pitch (about its
    # right axis, nose up > 0) relative to the cue, rad: R_QC = Ry(yaw) Rx(pitch) Rz(roll).
    # 0 by construction from the level-camera solve; measured by the 6-DoF one.
    roll: float = 0.0
    pitch: float = 0.0

    def as_array(self) -> np.ndarray:
        """[fwd, side, vert, yaw]."""
        return np.array([self.fwd, self.side, self.vert, self.yaw])


def pose_from_level_camera(yaw: float, p_QC: np.ndarray, rms: float, n: int) -> CuePose:
    """The CuePose of a level-camera fit: yaw and the camera's position in the cue frame."""
    return CuePose(fwd=-p_QC[2], side=-p_QC[0], vert=-p_QC[1], yaw=yaw,
                   reprojection_error_px=rms, n_corners=n)


def _level_translation(yaw: float, xn: np.ndarray, p_Q: np.ndarray) -> np.ndarray:
    """Linear least squares for t_C with R_CQ = Ry(yaw)^T fixed; xn = normalized image
    coordinates. Algebraic error: x_n (R p + t)_z = (R p + t)_x, likewise y."""
    rp = p_Q @ rot_y(yaw)  # rows: (R_CQ p)^T with R_CQ = Ry(yaw)^T
    n = len(p_Q)
    A = np.zeros((2 * n, 3))
    b = np.zeros(2 * n)
    A[:n, 0], A[:n, 2] = 1.0, -xn[:, 0]
    A[n:, 1], A[n:, 2] = 1.0, -xn[:, 1]
    b[:n] = xn[:, 0] * rp[:, 2] - rp[:, 0]
    b[n:] = xn[:, 1] * rp[:, 2] - rp[:, 1]
    return np.linalg.lstsq(A, b, rcond=None)[0]


def _residuals(params: np.ndarray, K, p_Q, uv, prior=None) -> np.ndarray:
    yaw, t = params[0], params[1:]
    r = (project(K, rot_y(yaw).T, t, p_Q) - uv).ravel()
    if prior is None:
        return r
    yaw_prior, weight = prior
    return np.append(r, weight * (yaw - yaw_prior))  # (np.r_ costs 10 x more here)


def solve_level_pnp(K: np.ndarray, p_Q: np.ndarray, uv: np.ndarray,
                    yaw_seeds: list[float],
                    prior: tuple[float, float] | None = None) -> tuple[float, np.ndarray, float]:
    """4-DoF (yaw about the camera's vertical axis + translation) reprojection-error
    minimization. Returns (yaw, t_C, rms px over the corners). Each seed gets a linear
    translation and is refined by Levenberg-Marquardt; the lowest refined cost wins.
    prior = (yaw, weight px/rad)
    adds a Gaussian prior on the yaw (a tracker's prediction), MAP instead of ML."""
    xn = (uv - [K[0, 2], K[1, 2]]) / [K[0, 0], K[1, 1]]
    best = None
    # Multi-start: each seed is refined, and the lowest refined cost wins. Near eye level
    # the two-fold planar ambiguity leaves two minima of similar initial cost; choosing on
    # the unrefined cost picked the wrong one in a few frames out of a hundred.
    # A few iterations from each seed tell the basins apart; only the winner is refined to
    # convergence (the cost of a frame stays close to one solve).
    tried = []
    for yaw in yaw_seeds:
        if any(abs(yaw - other) < 0.03 for other in tried):  # the same basin
            continue
        tried.append(yaw)
        t = _level_translation(yaw, xn, p_Q)
        if t[2] <= 0:
            continue
        x, cost = _refine_level(np.r_[yaw, t], K, p_Q, uv, prior, iterations=3)
        if best is None or cost < best[0]:
            best = (cost, x)
    if best is None:
        raise ValueError("no level-camera pose puts the cue in front of the camera")
    x, _ = _refine_level(best[1], K, p_Q, uv, prior)
    fit = _residuals(x, K, p_Q, uv)
    rms = math.sqrt(float(fit @ fit) / len(p_Q))
    return float(x[0]), x[1:], rms


def _residuals_and_jacobian(x: np.ndarray, K, p_Q, uv, prior=None
                            ) -> tuple[np.ndarray, np.ndarray]:
    """The residuals of :func:`_residuals` and their analytic Jacobian (rows as r, columns
    yaw, tx, ty, tz): p_C = Ry(yaw)^T p_Q + t, u = fx X / Z + cx, v = fy Y / Z + cy."""
    c, s = math.cos(x[0]), math.sin(x[0])
    px, py, pz = p_Q[:, 0], p_Q[:, 1], p_Q[:, 2]
    # Ry(yaw)^T p and its derivative in yaw.
    X = c * px - s * pz + x[1]
    Y = py + x[2]
    Z = s * px + c * pz + x[3]
    dX = -s * px - c * pz
    dZ = c * px - s * pz
    fx, fy = K[0, 0], K[1, 1]
    iz = 1.0 / Z
    n = len(p_Q)
    m = 2 * n + (prior is not None)
    r = np.empty(m)
    J = np.zeros((m, 4))
    r[0:2 * n:2] = fx * X * iz + K[0, 2] - uv[:, 0]
    r[1:2 * n:2] = fy * Y * iz + K[1, 2] - uv[:, 1]
    J[0:2 * n:2, 0] = fx * (dX * iz - X * dZ * iz * iz)
    J[0:2 * n:2, 1] = fx * iz
    J[0:2 * n:2, 3] = -fx * X * iz * iz
    J[1:2 * n:2, 0] = -fy * Y * dZ * iz * iz
    J[1:2 * n:2, 2] = fy * iz
    J[1:2 * n:2, 3] = -fy * Y * iz * iz
    if prior is not None:
        yaw_prior, weight = prior
        r[-1] = weight * (x[0] - yaw_prior)
        J[-1, 0] = weight
    return r, J


def _refine_level(x: np.ndarray, K, p_Q, uv, prior, iterations: int = 30
                  ) -> tuple[np.ndarray, float]:
    """Levenberg-Marquardt on the level-camera residuals from x; (x, final cost). The
    Jacobian is analytic (finite differences cost four more residual evaluations a step)."""
    lam = 1e-3
    r, J = _residuals_and_jacobian(x, K, p_Q, uv, prior)
    cost = r @ r
    for _ in range(iterations):
        JTJ, JTr = J.T @ J, J.T @ r
        while True:
            delta = np.linalg.solve(JTJ + lam * np.diag(np.diag(JTJ) + 1e-12), -JTr)
            x_new = x + delta
            r_new, J_new = _residuals_and_jacobian(x_new, K, p_Q, uv, prior)
            cost_new = r_new @ r_new
            if cost_new < cost:
                x, r, J, lam = x_new, r_new, J_new, max(lam / 10, 1e-9)
                improved = cost - cost_new
                cost = cost_new
                break
            lam *= 10
            if lam > 1e8:
                improved = 0.0
                break
        if improved < 1e-12 * max(cost, 1e-12) or np.abs(delta).max() < 1e-10:
            break
    return x, float(cost)


def yaw_of(R_QC: np.ndarray) -> float:
    """Heading of C relative to Q about the shared down axis (R_QC = Ry(yaw) if level)."""
    return math.atan2(R_QC[0, 2], R_QC[2, 2])


def yaw_pitch_roll_of(R_QC: np.ndarray) -> tuple[float, float, float]:
    """(yaw, pitch, roll) rad with R_QC = Ry(yaw) Rx(pitch) Rz(roll): heading about the
    cue's down axis, then nose up about the camera's right axis, then right side down about
    its forward axis (the aerospace order in right-down-forward frames)."""
    pitch = math.asin(float(np.clip(-R_QC[1, 2], -1.0, 1.0)))
    return yaw_of(R_QC), pitch, math.atan2(R_QC[1, 0], R_QC[1, 1])


def rotation_from_yaw_pitch_roll(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """R_QC = Ry(yaw) Rx(pitch) Rz(roll) (see yaw_pitch_roll_of)."""
    cp, sp, cr, sr = math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
    R_x = np.array([[1.0, 0.0, 0.0], [0.0, cp, -sp], [0.0, sp, cp]])
    R_z = np.array([[cr, -sr, 0.0], [sr, cr, 0.0], [0.0, 0.0, 1.0]])
    return rot_y(yaw) @ R_x @ R_z


@dataclass(frozen=True)
class PoseParams:
    """PnP acceptance limits, the level-camera switch and the yaw prior's noise scale."""
    max_reprojection_error_px: float = 2.0
    ransac_reprojection_px: float = 3.0
    max_abs_yaw_rad: float = math.radians(80.0)
    level_camera: bool = True
    # Weight of a yaw prior (from the filter, while tracking): corner noise (px) over the
    # prior's standard deviation (rad). At range the corners barely constrain the yaw and
    # the side distance with it; the prior keeps both from wandering.
    corner_noise_px: float = 0.3


def estimate_pose(K: np.ndarray, p_Q: np.ndarray, uv: np.ndarray,
                  params: PoseParams = PoseParams(),
                  yaw_prior: tuple[float, float] | None = None) -> CuePose | None:
    """PnP for ordered corners uv (N, 2) of cue points p_Q (N, 3); None if rejected.
    yaw_prior = (yaw, standard deviation) in rad, from a tracker: MAP level-camera solve."""
    if len(uv) < 4 or np.any(~np.isfinite(uv)):
        return None
    obj = np.ascontiguousarray(p_Q, dtype=np.float64).reshape(-1, 1, 3)
    img = np.ascontiguousarray(uv, dtype=np.float64).reshape(-1, 1, 2)
    ok, rvec, tvec, inliers = cv2.solvePnPRansac(
        obj, img, K, None, flags=cv2.SOLVEPNP_IPPE,
        reprojectionError=params.ransac_reprojection_px, iterationsCount=100, confidence=0.999)
    if not ok or inliers is None or len(inliers) < 4 or not (
            np.all(np.isfinite(rvec)) and np.all(np.isfinite(tvec))):
        # RANSAC's minimal samples degenerate on a small, far board (and IPPE's can come
        # back NaN with ok set, a board seen exactly head-on); every corner at once still
        # fits (the reprojection check below stays the judge).
        ok, rvec, tvec = cv2.solvePnP(obj, img, K, None, flags=cv2.SOLVEPNP_IPPE)
        if not ok or not (np.all(np.isfinite(rvec)) and np.all(np.isfinite(tvec))):
            ok, rvec, tvec = cv2.solvePnP(obj, img, K, None, flags=cv2.SOLVEPNP_ITERATIVE)
        if not ok:
            return None
    # Refine on every corner: a grid from the detector is all right or all wrong, and the
    # reprojection check below is what rejects a wrong one.
    ok, rvec, tvec = cv2.solvePnP(obj, img, K, None, rvec, tvec, useExtrinsicGuess=True,
                                  flags=cv2.SOLVEPNP_ITERATIVE)
    if not ok:
        return None
    R_CQ, _ = cv2.Rodrigues(rvec)
    yaw6 = yaw_of(R_CQ.T)
    roll = pitch = 0.0
    if not params.level_camera:
        # A camera that is not level (no gimbal): the full 6-DoF solution, its roll and
        # pitch reported. The planar two-fold ambiguity is left to the solver's choice.
        R_fit, t_fit = R_CQ, tvec.ravel()
        yaw, pitch, roll = yaw_pitch_roll_of(R_CQ.T)
        p_QC = -R_CQ.T @ t_fit
    else:
        # The modified rotation: the planar two-fold ambiguity gives a second yaw of the
        # opposite sign, so seed both, plus head-on.
        prior = None
        if yaw_prior is not None:
            prior = (yaw_prior[0], params.corner_noise_px / yaw_prior[1])
        seeds = [yaw6, -yaw6, 0.0] + ([yaw_prior[0]] if yaw_prior is not None else [])
        yaw, t_fit, _ = solve_level_pnp(K, p_Q, uv, seeds, prior)
        R_fit = rot_y(yaw).T
        p_QC = -rot_y(yaw) @ t_fit
    errors = np.linalg.norm(project(K, R_fit, t_fit, p_Q) - uv, axis=1)
    rms = float(np.sqrt(np.mean(errors**2)))
    if errors.max() > 2 * params.max_reprojection_error_px:
        return None
    pose = pose_from_level_camera(yaw, p_QC, rms, len(uv))
    pose.roll, pose.pitch = roll, pitch
    if not np.all(np.isfinite(pose.as_array())) or not math.isfinite(rms + roll + pitch):
        return None  # never a NaN or Inf pose, whatever the corners were
    if not (pose.fwd > 0 and abs(pose.yaw) < params.max_abs_yaw_rad
            and pose.reprojection_error_px <= params.max_reprojection_error_px):
        return None
    return pose


def undistort_points(uv: np.ndarray, K: np.ndarray, distortion: np.ndarray | None
                     ) -> np.ndarray:
    """Pixel positions (N, 2) in a distorted image -> where the ideal pinhole camera of the
    same K sees them (OpenCV's distortion model, solved iteratively to 1e-9 px in normalized
    units, 40 iterations at most: the default 5 leave 0.1 px at a wide lens's corners).
    distortion None or all zero: uv unchanged."""
    if distortion is None or not np.any(distortion):
        return uv
    pts = np.ascontiguousarray(uv, dtype=np.float64).reshape(-1, 1, 2)
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 40, 1e-12)
    out = cv2.undistortPoints(pts, K, np.asarray(distortion, np.float64), P=K,
                              criteria=criteria)
    return out.reshape(-1, 2)


def distort_points(uv_ideal: np.ndarray, K: np.ndarray, distortion: np.ndarray | None
                   ) -> np.ndarray:
    """The inverse of undistort_points: ideal pinhole pixels (N, 2) -> distorted pixels."""
    if distortion is None or not np.any(distortion):
        return uv_ideal
    xn = (np.asarray(uv_ideal, float) - [K[0, 2], K[1, 2]]) / [K[0, 0], K[1, 1]]
    rays = np.c_[xn, np.ones(len(xn))].reshape(-1, 1, 3)
    uv, _ = cv2.projectPoints(rays, np.zeros(3), np.zeros(3), K,
                              np.asarray(distortion, np.float64))
    return uv.reshape(-1, 2)


def cue_pixel_offset(corners: np.ndarray, width: int, height: int) -> tuple[float, float]:
    """Centre of the detected corners from the image centre, as fractions of width and
    height (positive right and down)."""
    c = corners.mean(axis=0)
    return float(c[0] / width - 0.5), float(c[1] / height - 0.5)
