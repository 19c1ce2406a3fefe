"""Pure camera-fault models: which frames are lost or late, and how an image degrades.

Every draw is seeded from (scenario seed, frame index, a tag per fault), so a faulty run is
reproducible from its config and seed, and one fault's draws do not shift when another
fault is switched on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from drake_landing.camera.settings import FaultsConfig
from drake_landing.common.rng import StreamRng

_TAG_DROP, _TAG_DELAY, _TAG_NOISE, _TAG_SALT = 0xD0, 0xDE, 0x40, 0x5A
_RNG = StreamRng()  # default_rng's draws, seeded fast (each drawn from at once)
SHUTTER_S = 0.02  # exposure time behind the motion blur (a 50 Hz shutter)


@dataclass(frozen=True)
class FrameFate:
    """What happens to frame k: lost (dropped or blacked out), or delivered delay_frames
    frames late."""
    lost: bool
    delay_frames: int


def frame_fate(config: FaultsConfig, seed: int, frame: int, period_s: float) -> FrameFate:
    """The fate of the frame captured at tick `frame` (time frame * period_s)."""
    t = frame * period_s
    end = config.blackout_start_s + config.blackout_duration_s
    blackout = config.blackout_duration_s > 0 and config.blackout_start_s - 1e-9 <= t < end - 1e-9
    dropped = False
    if config.drop_probability > 0:
        dropped = _RNG.seeded([seed, frame, _TAG_DROP]).random() < \
            config.drop_probability
    delay = int(round(config.latency_s / period_s))
    if config.latency_random_s > 0:
        extra = int(round(config.latency_random_s / period_s))
        delay += int(_RNG.seeded([seed, frame, _TAG_DELAY]).integers(0, extra + 1))
    return FrameFate(lost=blackout or dropped, delay_frames=delay)


def _newest_arrived(config: FaultsConfig, seed: int, tick: int, period_s: float,
                    max_delay: int) -> int | None:
    for k in range(tick, max(tick - max_delay, 0) - 1, -1):
        if k + frame_fate(config, seed, k, period_s).delay_frames <= tick:
            return k
    return None


def delivered_frame(config: FaultsConfig, seed: int, tick: int, period_s: float) -> int | None:
    """Which captured frame the estimator receives at `tick`: the newest frame whose delay
    has elapsed (a late frame never overtakes a newer one that already arrived). None when
    nothing new arrived since the last tick (the newest is the one delivered then, or none
    yet) or when the newest one was lost."""
    max_delay = int(round((config.latency_s + config.latency_random_s) / period_s))
    newest = _newest_arrived(config, seed, tick, period_s, max_delay)
    if newest is None or frame_fate(config, seed, newest, period_s).lost:
        return None
    if tick > 0 and _newest_arrived(config, seed, tick - 1, period_s, max_delay) == newest:
        return None  # no new frame this tick
    return newest


def frame_faults_active(config: FaultsConfig) -> bool:
    """Whether the CameraFaults layer has anything to do (lost, late or degraded frames)."""
    return (config.blackout_duration_s > 0 or config.drop_probability > 0
            or config.latency_s > 0 or config.latency_random_s > 0
            or image_faults_active(config))


def image_faults_active(config: FaultsConfig) -> bool:
    """Whether any image degradation is switched on."""
    return (config.pixel_noise_std > 0 or config.salt_pepper_fraction > 0
            or config.motion_blur or config.exposure != 1.0 or config.jpeg_quality > 0)


def motion_blur_kernel(blur_px: tuple[float, float]) -> np.ndarray | None:
    """A normalised line kernel along the image motion (du, dv) px over the shutter time;
    None when the motion is under half a pixel."""
    du, dv = blur_px
    length = math.hypot(du, dv)
    if length < 0.5:
        return None
    size = int(math.ceil(length)) | 1  # odd
    kernel = np.zeros((size, size), np.float32)
    c = size // 2
    steps = max(2 * size, 2)
    for s in np.linspace(-0.5, 0.5, steps):
        x, y = c + s * du, c + s * dv
        kernel[int(round(y)), int(round(x))] += 1.0
    return kernel / kernel.sum()


def degrade_image(rgba: np.ndarray, config: FaultsConfig, seed: int, frame: int,
                  blur_px: tuple[float, float] = (0.0, 0.0)) -> np.ndarray:
    """The camera pipeline's faults on an RGBA uint8 frame, in the order a camera applies
    them: motion blur (optics while the shutter is open), exposure gain (saturating at 255),
    Gaussian sensor noise, salt-and-pepper pixels, JPEG compression. Returns a new array."""
    rgb = np.ascontiguousarray(rgba[:, :, :3])
    if config.motion_blur:
        kernel = motion_blur_kernel(blur_px)
        if kernel is not None:
            rgb = cv2.filter2D(rgb, -1, kernel, borderType=cv2.BORDER_REPLICATE)
    if config.exposure != 1.0 or config.pixel_noise_std > 0:
        work = rgb.astype(np.float32) * np.float32(config.exposure)
        if config.pixel_noise_std > 0:
            rng = _RNG.seeded([seed, frame, _TAG_NOISE])
            work += rng.standard_normal(work.shape, dtype=np.float32) * np.float32(
                config.pixel_noise_std)
        rgb = np.clip(work + 0.5, 0, 255).astype(np.uint8)
    if config.salt_pepper_fraction > 0:
        rng = _RNG.seeded([seed, frame, _TAG_SALT])
        h, w = rgb.shape[:2]
        n = int(round(config.salt_pepper_fraction * h * w))
        idx = rng.choice(h * w, size=n, replace=False)
        values = np.where(rng.random(n) < 0.5, 0, 255).astype(np.uint8)
        flat = rgb.reshape(-1, 3)
        flat[idx] = values[:, None]
    if config.jpeg_quality > 0:
        ok, data = cv2.imencode(".jpg", rgb, [cv2.IMWRITE_JPEG_QUALITY, config.jpeg_quality])
        if not ok:
            raise RuntimeError("JPEG encoding failed")
        rgb = cv2.imdecode(data, cv2.IMREAD_COLOR)
    out = np.empty_like(rgba)
    out[:, :, :3] = rgb
    out[:, :, 3] = 255
    return out


def image_motion_px(K: np.ndarray, v_rel_C: np.ndarray, depth_m: float,
                    yaw_rate_rad_s: float, shutter_s: float = SHUTTER_S) -> tuple[float, float]:
    """Image motion (du, dv) px of the cue's centre over the shutter: the camera's velocity
    relative to the cue (camera frame C, right-down-forward) at its depth, plus the yaw turn
    (a left turn, +, moves the image right)."""
    fx, fy = K[0, 0], K[1, 1]
    z = max(depth_m, 0.1)
    du = (-fx * v_rel_C[0] / z + fx * yaw_rate_rad_s) * shutter_s
    dv = (-fy * v_rel_C[1] / z) * shutter_s
    return du, dv


def occluded(p_C_camera_in_Q: np.ndarray, corners_Q: np.ndarray, bar_half_width_m: float,
             bar_offset_m: float) -> np.ndarray:
    """Which corners (N, 3 in the cue frame Q) the occluding bar hides from a camera at
    p_QC: a vertical bar |x| < bar_half_width_m in the plane z = -bar_offset_m (in front
    of the board, towards the camera), as tall as the board."""
    if bar_half_width_m <= 0:
        return np.zeros(len(corners_Q), bool)
    c = np.asarray(p_C_camera_in_Q, float)
    z_bar = -bar_offset_m
    lam = (z_bar - c[2]) / (corners_Q[:, 2] - c[2])
    x = c[0] + lam * (corners_Q[:, 0] - c[0])
    return (lam > 0) & (lam < 1) & (np.abs(x) < bar_half_width_m)
