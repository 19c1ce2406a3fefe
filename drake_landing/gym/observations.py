"""What a policy observes: the layout, units and bounds of the estimate observation, and
the camera frame as an image observation. Pure functions of the diagram's outputs."""

from __future__ import annotations

import math

import cv2
import numpy as np

from drake_landing.control.flight_modes import MODE_NAMES
from drake_landing.cue_pose.layout import CUE_POSE_FIELDS

_FAR_M, _FAST_MPS = 1.0e4, 100.0
# (name, unit, low, high) in the order of the observation vector.
ESTIMATE_FIELDS = (
    ("cue_valid", "1 valid, 0 not", 0.0, 1.0),
    ("cue_forward_m", "m", -_FAR_M, _FAR_M),
    ("cue_side_m", "m", -_FAR_M, _FAR_M),
    ("cue_vertical_m", "m", -_FAR_M, _FAR_M),
    ("cue_yaw_rad", "rad", -math.pi, math.pi),
    ("cue_filter_active", "1 or 0", 0.0, 1.0),
    ("cue_px_offset_x", "fraction of the width", -10.0, 10.0),
    ("cue_px_offset_y", "fraction of the height", -10.0, 10.0),
    ("cue_corner_count", "points", 0.0, 1000.0),
    ("cue_reprojection_error_px", "px", 0.0, 1.0e4),
    ("odometry_roll_rad", "rad", -math.pi, math.pi),
    ("odometry_pitch_rad", "rad", -math.pi, math.pi),
    ("odometry_yaw_rad", "rad", -math.pi, math.pi),
    ("odometry_vx_mps", "m/s, odometry frame", -_FAST_MPS, _FAST_MPS),
    ("odometry_vy_mps", "m/s, odometry frame", -_FAST_MPS, _FAST_MPS),
    ("odometry_vz_mps", "m/s", -_FAST_MPS, _FAST_MPS),
    ("odometry_altitude_m", "m", -_FAR_M, _FAR_M),
    ("mode", "index of " + ", ".join(MODE_NAMES), 0.0, len(MODE_NAMES) - 1.0),
)
ESTIMATE_SIZE = len(ESTIMATE_FIELDS)
ESTIMATE_LOW = np.array([f[2] for f in ESTIMATE_FIELDS], np.float32)
ESTIMATE_HIGH = np.array([f[3] for f in ESTIMATE_FIELDS], np.float32)
_ANGLES = [i for i, f in enumerate(ESTIMATE_FIELDS) if f[1] == "rad"]
assert len(CUE_POSE_FIELDS) == 10  # the first ten fields are the cue_pose vector's


def estimate_observation(cue_pose, odometry, mode: int) -> np.ndarray:
    """The estimate observation (float32, ESTIMATE_FIELDS' order) from the controllers'
    cue_pose (10), the odometry (7) and the mode code. Angles are wrapped to [-pi, pi];
    fields an invalid estimate leaves undefined (NaN) are 0, with cue_valid 0."""
    obs = np.concatenate([np.asarray(cue_pose, float), np.asarray(odometry, float),
                          [float(mode)]])
    if obs.shape != (ESTIMATE_SIZE,):
        raise ValueError(f"an estimate observation has {ESTIMATE_SIZE} fields (got "
                         f"{obs.shape})")
    obs[_ANGLES] = np.arctan2(np.sin(obs[_ANGLES]), np.cos(obs[_ANGLES]))
    obs[~np.isfinite(obs)] = 0.0
    return obs.astype(np.float32)


def image_shape(width: int, height: int, downscale: int) -> tuple[int, int, int]:
    """(rows, columns, 3) of the image observation of a width x height camera."""
    if width % downscale or height % downscale:
        raise ValueError(f"image_downscale {downscale} does not divide the camera's "
                         f"{width}x{height}")
    return height // downscale, width // downscale, 3


def image_observation(rgba, downscale: int) -> np.ndarray:
    """The camera frame (an ImageRgba8U's data) as RGB uint8, each downscale x downscale
    block averaged."""
    rgb = np.asarray(rgba)[:, :, :3]
    if downscale == 1:
        return np.array(rgb, np.uint8)
    h, w = rgb.shape[0] // downscale, rgb.shape[1] // downscale
    return cv2.resize(np.ascontiguousarray(rgb), (w, h), interpolation=cv2.INTER_AREA)


def keypoint_frame(points_px, width: int, height: int) -> np.ndarray:
    """The keypoint camera's frame, drawn: its points (px, NaN unseen) as white dots on
    black, RGB uint8 (the keypoint camera renders no image)."""
    frame = np.zeros((height, width, 3), np.uint8)
    points = np.asarray(points_px, float).reshape(-1, 2)
    radius = max(2, round(height / 180))
    for u, v in points[np.all(np.isfinite(points), axis=1)]:
        cv2.circle(frame, (round(u), round(v)), radius, (255, 255, 255), -1, cv2.LINE_AA)
    return frame
