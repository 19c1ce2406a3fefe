"""The cue's pose from its points in an image: PnP and the level-camera solve. Pure
functions, no Drake systems.

:func:`estimate_pose`: the paper's modified rotation, with the camera level only the yaw is
free, and the level-camera 4-DoF problem (yaw, x, y, z) is solved by least squares, which
removes the two-fold planar ambiguity that flips the yaw of a 6-DoF solution: a closed-form
first yaw (:func:`level_first_guess`, linear in cos and sin of the yaw), its mirror, head-on
and the tracker's prior as seeds, a few Levenberg-Marquardt steps from each, the best
refined to convergence: one compiled call (:mod:`.pose_kernel`). A camera that is not level
gets OpenCV's ``solvePnPRansac`` and iterative ``solvePnP`` (6-DoF). The result is accepted
only if its reprojection error is below a bound.

Conventions: the camera C and the cue Q are right-down-forward (see
:mod:`drake_landing.cues.model`). The pose is reported as the paper's distances from the
camera to the cue origin in the cue frame: ``fwd`` (Z, along the cue's normal, > 0), ``side``
(X, the cue origin to the right of the camera), ``vert`` (Y, the cue origin below the
camera), and ``yaw`` (rad), the camera's heading relative to the cue's normal, positive when
the camera is turned to the right (clockwise from above).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import cv2
import numpy as np

from drake_landing.camera.camera_model import project, rot_y
from drake_landing.common import compiled
from drake_landing.common.named_vector import named_vector
from drake_landing.cue_pose.settings import EstimatorConfig
from drake_landing.cues.corner_detection import point_spacing_px

_kernel = compiled.load("drake_landing.cue_pose.pose_kernel")
# The compiled level solve's refusals, as estimate_pose names them.
_LEVEL_REFUSALS = {_kernel.COLLINEAR: "too_few_points", _kernel.NO_FIRST_GUESS: "pnp_failed",
                   _kernel.NOT_AHEAD: "no_level_pose"}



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


def level_first_guess(K: np.ndarray, p_Q: np.ndarray, uv: np.ndarray) -> float | None:
    """A closed-form yaw for the level camera: with c = cos(yaw), s = sin(yaw) taken as
    independent unknowns, the projection equations x_n Z = X and y_n Z = Y of
    p_C = Ry(yaw)^T p_Q + t are linear in (c, s, t): one least-squares solve over every
    point, no iteration (the level solve's first seed). None when the points do not fix
    it (fewer than 3, or degenerate)."""
    if len(p_Q) < 3:
        return None
    return _kernel.first_yaw(np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2]]),
                             np.ascontiguousarray(p_Q, float), np.ascontiguousarray(uv, float))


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


# The level solve's answer (pose_kernel.solve_level's out): the yaw, the translation t_C
# (p_C = Ry(yaw)^T p_Q + t_C), the RMS and largest reprojection errors and the points'
# nearest-neighbour spacing (px).
LevelFit = named_vector("LevelFit", ["yaw", ("t_C", ("x", "y", "z")), "rms_px", "largest_px",
                                     "spacing_px"])
# The estimator section's defaults, for a call that passes none.
_DEFAULTS = EstimatorConfig()


def estimate_pose(K: np.ndarray, p_Q: np.ndarray, uv: np.ndarray,
                  params: EstimatorConfig = _DEFAULTS,
                  yaw_prior: tuple[float, float] | None = None,
                  reasons: list | None = None, reference: bool | None = None,
                  R_LC: np.ndarray | None = None, seen_from_front: bool = True
                  ) -> CuePose | None:
    """PnP for ordered corners uv (N, 2) of cue points p_Q (N, 3); None if rejected.
    params: the estimator section (its acceptance limits, the level-camera switch and the
    corner noise that weighs the prior). yaw_prior = (yaw, standard deviation) in rad, from
    a tracker: MAP level-camera solve (the prior's weight: corner noise over its spread; at
    range the corners barely constrain the yaw and the side distance with it).
    reasons: if given, why a pose was rejected is appended ("too_few_points",
    "pnp_failed", "no_level_pose", "reprojection", "behind_camera", "yaw_limit").
    The level-camera solve is the compiled kernel's (:mod:`.pose_kernel`); ``reference``
    is no longer offered (a warning: the kernel's solve runs).
    R_LC: a camera pitched on its mount, its optical frame C in the mount's level frame L
    (right-down-forward; :func:`drake_landing.camera.gimbal_frame.camera_R_LC`): the pose is
    L's, solved level (:func:`pitched_level_pose`) or in 6 DoF with L's roll and pitch.
    seen_from_front False (a marker on the pad, seen from above): no "behind_camera" and
    "yaw_limit" refusals, which judge a board seen from its front."""
    def reject(reason):
        if reasons is not None:
            reasons.append(reason)
        return None

    if reference is not None:
        warnings.warn("estimate_pose(reference=...) is no longer offered: the level solve "
                      "has one implementation, the compiled kernel's", FutureWarning,
                      stacklevel=2)
    if len(uv) < 4 or np.any(~np.isfinite(uv)):
        return reject("too_few_points")
    if params.level_camera and R_LC is not None:
        return _pitched_level_pose(K, p_Q, uv, params, yaw_prior, R_LC, reject,
                                   seen_from_front)
    if params.level_camera:
        return _level_pose(K, p_Q, uv, params, yaw_prior, reject, seen_from_front)
    # Points on one line (a side of the board alone in view) fix no pose: OpenCV's solvers
    # fail on them, or worse, answer.
    spread = np.linalg.svd(p_Q - p_Q.mean(axis=0), compute_uv=False)
    if spread[1] < 0.05 * spread[0]:
        return reject("too_few_points")
    try:
        return _estimate_pose_6dof(K, p_Q, uv, params, reject, R_LC, seen_from_front)
    except cv2.error:  # a degenerate set OpenCV refuses: no pose, not a crash
        return reject("pnp_failed")


def _level_pose(K, p_Q, uv, params, yaw_prior, reject, front=True):
    """The level camera's pose by the compiled kernel, accepted as :func:`_accept` does."""
    out = np.empty(LevelFit.size)
    prior_yaw = prior_weight = 0.0
    if yaw_prior is not None:
        prior_yaw, prior_weight = yaw_prior[0], params.corner_noise_px / yaw_prior[1]
    status = _kernel.solve_level(
        np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2]]), np.ascontiguousarray(p_Q, float),
        np.ascontiguousarray(uv, float), yaw_prior is not None, prior_yaw, prior_weight, out)
    if status != _kernel.OK:
        return reject(_LEVEL_REFUSALS[status])
    fit = LevelFit(out)
    if fit.largest_px > max(2 * params.max_reprojection_error_px, 0.25 * fit.spacing_px):
        return reject("reprojection")
    yaw = fit.yaw
    c, s = math.cos(yaw), math.sin(yaw)
    tx, ty, tz = fit.t_C
    # p_QC = -Ry(yaw) t
    pose = CuePose(fwd=-s * tx + c * tz, side=c * tx + s * tz, vert=ty, yaw=yaw,
                   reprojection_error_px=fit.rms_px, n_corners=len(uv))
    return _judge(pose, params, reject, front)


def _estimate_pose_6dof(K, p_Q, uv, params, reject, R_LC=None, front=True):
    """A camera that is not level (no gimbal): OpenCV's PnP, its roll and pitch reported
    (those of its mount's frame L with R_LC). The planar two-fold ambiguity is left to the
    solver's choice."""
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
            return reject("pnp_failed")
    # Refine on every corner: a grid from the detector is all right or all wrong, and the
    # reprojection check below is what rejects a wrong one.
    ok, rvec, tvec = cv2.solvePnP(obj, img, K, None, rvec, tvec, useExtrinsicGuess=True,
                                  flags=cv2.SOLVEPNP_ITERATIVE)
    if not ok:
        return reject("pnp_failed")
    R_CQ, _ = cv2.Rodrigues(rvec)
    R_QL = R_CQ.T if R_LC is None else R_CQ.T @ R_LC.T
    yaw, pitch, roll = yaw_pitch_roll_of(R_QL)
    return _accept(K, p_Q, uv, params, yaw, R_CQ, -R_CQ.T @ tvec.ravel(), roll, pitch, reject,
                   front)


def _pnp_candidates(K, p_Q, uv) -> list[tuple[np.ndarray, np.ndarray]]:
    """OpenCV's 6-DoF solutions (R_CQ, t): both of IPPE's for planar points, else one."""
    obj = np.ascontiguousarray(p_Q, dtype=np.float64).reshape(-1, 1, 3)
    img = np.ascontiguousarray(uv, dtype=np.float64).reshape(-1, 1, 2)
    planar = np.linalg.svd(p_Q - p_Q.mean(axis=0), compute_uv=False)[2] < 1e-9
    flags = cv2.SOLVEPNP_IPPE if planar else cv2.SOLVEPNP_SQPNP
    try:
        n, rvecs, tvecs, _ = cv2.solvePnPGeneric(obj, img, K, None, flags=flags)
    except cv2.error:
        return []
    return [(cv2.Rodrigues(r)[0], t.ravel()) for r, t in zip(rvecs[:n], tvecs[:n])
            if np.all(np.isfinite(r)) and np.all(np.isfinite(t))]


def _pitched_residuals(K, R_CL, p_Q, uv, x, prior):
    """Reprojection residuals (px) of the level pose x = [yaw, p_QC] seen through a camera
    at R_CL on the level frame L, and the yaw prior's (yaw, weight) term."""
    R_CQ = R_CL @ rot_y(x[0]).T
    r = (project(K, R_CQ, -R_CQ @ x[1:], p_Q) - uv).ravel()
    if prior is not None:
        r = np.append(r, prior[1] * math.remainder(x[0] - prior[0], math.tau))
    return r


def pitched_level_pose(K, p_Q, uv, R_LC, yaw_prior=None, corner_noise_px=0.3,
                       iterations=8) -> tuple[float, np.ndarray, float] | None:
    """The level 4-DoF pose (yaw, p_QC) of a camera pitched on a level mount (R_LC): seeded
    from OpenCV's 6-DoF solutions levelled, refined by Gauss-Newton on the reprojection
    (and the yaw prior's term, weighted as the compiled level solve weighs it). Returns
    (yaw, p_QC, rms px) of the best, or None."""
    R_CL = R_LC.T
    prior = None if yaw_prior is None else (yaw_prior[0], corner_noise_px / yaw_prior[1])
    best = None
    for R_CQ, t in _pnp_candidates(K, p_Q, uv):
        x = np.r_[yaw_of(R_CQ.T @ R_CL), -R_CQ.T @ t]
        for _ in range(iterations):
            r = _pitched_residuals(K, R_CL, p_Q, uv, x, prior)
            J = np.empty((len(r), 4))
            for j in range(4):
                dx = np.zeros(4)
                dx[j] = 1e-6
                J[:, j] = (_pitched_residuals(K, R_CL, p_Q, uv, x + dx, prior) - r) / 1e-6
            step, *_ = np.linalg.lstsq(J, -r, rcond=None)
            x = x + step
            if np.abs(step).max() < 1e-9:
                break
        cost = float(np.sum(_pitched_residuals(K, R_CL, p_Q, uv, x, prior) ** 2))
        if np.all(np.isfinite(x)) and (best is None or cost < best[0]):
            best = (cost, x)
    if best is None:
        return None
    x = best[1]
    errors = np.linalg.norm(_pitched_residuals(K, R_CL, p_Q, uv, x, None).reshape(-1, 2),
                            axis=1)
    return float(math.remainder(x[0], math.tau)), x[1:], float(np.sqrt(np.mean(errors ** 2)))


def _pitched_level_pose(K, p_Q, uv, params, yaw_prior, R_LC, reject, front=True):
    """The level pose of a pitched camera (:func:`pitched_level_pose`), accepted as the
    level solve's is."""
    fit = pitched_level_pose(K, p_Q, uv, R_LC, yaw_prior, params.corner_noise_px)
    if fit is None:
        return reject("pnp_failed")
    yaw, p_QC, _ = fit
    R_CQ = R_LC.T @ rot_y(yaw).T
    if np.any((p_Q - p_QC) @ R_CQ.T[:, 2] <= 0):  # every point in front of the lens
        return reject("behind_camera")
    return _accept(K, p_Q, uv, params, yaw, R_CQ, p_QC, 0.0, 0.0, reject, front)


def _accept(K, p_Q, uv, params, yaw, R_fit, p_QC, roll, pitch, reject, front=True):
    """The pose of a 6-DoF fit (R_CQ = R_fit, the camera at p_QC in the cue frame), or None with
    the reason it is refused."""
    t_fit = -R_fit @ p_QC
    errors = np.linalg.norm(project(K, R_fit, t_fit, p_Q) - uv, axis=1)
    rms = float(np.sqrt(np.mean(errors**2)))
    # One corner far off the fit is a wrong corner, not noise: refused beyond twice the RMS
    # limit or a quarter of a square, whichever is larger (a real board printed on paper
    # bends: OpenCV's left02 misses its own best pose by 4.9 px at 34 px a square).
    square_px = point_spacing_px(uv)
    if errors.max() > max(2 * params.max_reprojection_error_px, 0.25 * square_px):
        return reject("reprojection")
    pose = pose_from_level_camera(yaw, p_QC, rms, len(uv))
    pose.roll, pose.pitch = roll, pitch
    return _judge(pose, params, reject, front)


def _judge(pose: CuePose, params: EstimatorConfig, reject, front: bool = True
           ) -> CuePose | None:
    """The pose, or None with the reason it is refused: not finite, its RMS reprojection
    error, behind the camera, beyond the yaw limit."""
    if not (math.isfinite(pose.fwd) and math.isfinite(pose.side) and math.isfinite(pose.vert)
            and math.isfinite(pose.yaw) and math.isfinite(
                pose.reprojection_error_px + pose.roll + pose.pitch)):
        return reject("pnp_failed")  # never a NaN or Inf pose, whatever the corners were
    if pose.reprojection_error_px > params.max_reprojection_error_px:
        return reject("reprojection")
    if not front:
        return pose
    if not pose.fwd > 0:
        return reject("behind_camera")
    if not abs(pose.yaw) < math.radians(params.max_abs_yaw_deg):
        return reject("yaw_limit")
    return pose
