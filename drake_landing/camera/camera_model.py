"""The pinhole camera with OpenCV's lens model: pure functions, no Drake systems.

Conventions: the camera C is right-down-forward, as in OpenCV; pixels are OpenCV's (the
centre of the top-left pixel at (0, 0)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np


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


# OpenCV's two lens models: "opencv", cv2.calibrateCamera's radial-tangential (k1, k2, p1,
# p2[, k3...]); "fisheye", cv2.fisheye's equidistant model (k1..k4 of theta).
LENS_MODELS = ("opencv", "fisheye")


def undistort_points(uv: np.ndarray, K: np.ndarray, distortion: np.ndarray | None,
                     model: str = "opencv") -> np.ndarray:
    """Pixel positions (N, 2) in a distorted image -> where the ideal pinhole camera of the
    same K sees them (OpenCV's distortion model, solved iteratively to 1e-9 px in normalized
    units, 40 iterations at most: the default 5 leave 0.1 px at a wide lens's corners).
    distortion None or all zero: uv unchanged. A fisheye's rays at 90 deg and beyond from
    the axis have no pinhole image: NaN."""
    if distortion is None or not np.any(distortion):
        return uv
    pts = np.ascontiguousarray(uv, dtype=np.float64).reshape(-1, 1, 2)
    criteria = (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 40, 1e-12)
    D = np.asarray(distortion, np.float64)
    if model == "fisheye":
        out = cv2.fisheye.undistortPoints(pts, K, D.reshape(4), P=K, criteria=criteria)
        theta = fisheye_theta(pts.reshape(-1, 2), K, D)
        out = out.reshape(-1, 2)
        out[~(theta < math.pi / 2)] = np.nan
        return out
    out = cv2.undistortPoints(pts, K, D, P=K, criteria=criteria)
    return out.reshape(-1, 2)


def fisheye_theta(uv: np.ndarray, K: np.ndarray, D: np.ndarray) -> np.ndarray:
    """The angle from the optical axis (rad) of a fisheye image's pixels: theta_d =
    theta (1 + k1 theta^2 + ... + k4 theta^8) solved by Newton's method."""
    xn = (uv - [K[0, 2], K[1, 2]]) / [K[0, 0], K[1, 1]]
    theta_d = np.linalg.norm(xn, axis=1)
    theta = theta_d.copy()
    k = np.asarray(D, float).reshape(4)
    for _ in range(20):
        t2 = theta * theta
        f = theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])))) - theta_d
        df = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])))
        theta = theta - f / np.where(df == 0, 1.0, df)
    return theta


def distort_points(uv_ideal: np.ndarray, K: np.ndarray, distortion: np.ndarray | None,
                   model: str = "opencv") -> np.ndarray:
    """The inverse of undistort_points: ideal pinhole pixels (N, 2) -> distorted pixels."""
    if distortion is None or not np.any(distortion):
        return uv_ideal
    xn = (np.asarray(uv_ideal, float) - [K[0, 2], K[1, 2]]) / [K[0, 0], K[1, 1]]
    rays = np.c_[xn, np.ones(len(xn))].reshape(-1, 1, 3)
    D = np.asarray(distortion, np.float64)
    if model == "fisheye":
        uv, _ = cv2.fisheye.projectPoints(rays, np.zeros(3), np.zeros(3), K, D.reshape(4))
    else:
        uv, _ = cv2.projectPoints(rays, np.zeros(3), np.zeros(3), K, D)
    return uv.reshape(-1, 2)


def project_points(p_C: np.ndarray, K: np.ndarray, distortion: np.ndarray | None,
                   model: str = "opencv") -> np.ndarray:
    """Pixels (N, 2) of camera-frame points p_C (N, 3) in front of the camera, through the
    lens (OpenCV's projectPoints of either model)."""
    D = np.zeros(5) if distortion is None else np.asarray(distortion, np.float64)
    pts = np.asarray(p_C, np.float64).reshape(-1, 1, 3)
    if model == "fisheye" and np.any(D):
        uv, _ = cv2.fisheye.projectPoints(pts, np.zeros(3), np.zeros(3), K, D.reshape(4))
    else:
        uv, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), K, D)
    return uv.reshape(-1, 2)


@dataclass(frozen=True, eq=False)
class Lens:
    """A calibrated camera's lens (K, OpenCV coefficients of model), as the detector takes
    it (:class:`drake_landing.cues.corner_detection.PointLens`)."""
    K: np.ndarray
    distortion: np.ndarray
    model: str = "opencv"

    def to_ideal(self, uv: np.ndarray) -> np.ndarray:
        return undistort_points(uv, self.K, self.distortion, self.model)

    def to_image(self, uv_ideal: np.ndarray) -> np.ndarray:
        return distort_points(uv_ideal, self.K, self.distortion, self.model)


def lens_or_none(K: np.ndarray, distortion: np.ndarray | None, model: str = "opencv"
                 ) -> Lens | None:
    """The Lens of a distorting calibration, None for a pinhole (no coefficients)."""
    if distortion is None or not np.any(distortion):
        return None
    return Lens(np.asarray(K, float), np.asarray(distortion, float).ravel(), model)


def cue_pixel_offset(corners: np.ndarray, width: int, height: int) -> tuple[float, float]:
    """Centre of the detected corners from the image centre, as fractions of width and
    height (positive right and down)."""
    c = corners.mean(axis=0)
    return float(c[0] / width - 0.5), float(c[1] / height - 0.5)
