"""The simulated camera's and the camera fault layer's settings (the scenario's ``camera``
and ``faults``)."""

# No "from __future__ import annotations": Drake's YAML loader reads the field types.
import math
from dataclasses import dataclass

from drake_landing.common.settings import (
    ConfigError,
    require,
    require_in,
    require_nonnegative,
    require_positive,
)

CAMERA_KINDS = ("rendered", "keypoints")
# gimbal: the camera follows the UAV's position and yaw only (the paper's); body: fixed to
# the body, it rolls and pitches with it (most precision-landing rigs).
CAMERA_MOUNTS = ("gimbal", "body")


# camera.realism: the values it gives the camera's look where the scenario does not set
# them (drake_landing.camera.sensor for the levels and where they come from).
REALISM_PRESETS = {
    "ideal": {"supersample": 1, "blur_sigma_px": 0.0, "full_well_e": 0.0,
              "read_noise_e": 0.0},
    "realistic": {"supersample": 2, "blur_sigma_px": 0.5, "full_well_e": 5000.0,
                  "read_noise_e": 3.0},
}


@dataclass
class CameraConfig:
    """The camera: by default forward-looking on an ideal gimbal (follows the UAV's position
    and yaw only)."""

    kind: str = "rendered"  # rendered (VTK) | keypoints (the cue's points projected + noise)
    mount: str = "gimbal"  # gimbal (position and yaw only) | body (fixed to the body)
    # The optical axis's pitch below the gimbal's horizon (gimbal) or the body's forward
    # axis (body), deg: 0 looks forward (the paper's), -90 straight down.
    pitch_deg: float = 0.0
    width: int = 1280  # image width, px
    height: int = 720  # image height, px
    hfov_deg: float = 69.0  # horizontal field of view (unused with a calibration)
    offset_forward_m: float = 0.08  # mount point ahead of the UAV's centre of mass
    offset_up_m: float = 0.0  # mount point above the UAV's centre of mass
    near_m: float = 0.05  # renderer's near clipping plane
    far_m: float = 120.0  # renderer's far clipping plane
    # Rendered camera: render at this many times the resolution and average down (area), as
    # a real sensor integrates light over each pixel; 1 = one ray per pixel (aliased edges).
    supersample: int = 2
    # Rendered camera: realistic (each pixel averaged over 2 x 2 rays, a lens blur of 0.5 px,
    # photon and read noise of a small-pixel sensor, a textured ground) or ideal (one ray
    # per pixel, no blur or noise, a plain ground); the preset fills the four fields below
    # where the scenario does not set them (REALISM_PRESETS).
    realism: str = "realistic"
    blur_sigma_px: float = 0.5  # rendered: the lens's Gaussian point-spread function, px
    # Rendered: the pixels' full-well capacity (photon-transfer noise,
    # drake_landing.camera.sensor), electrons; 0: no noise.
    full_well_e: float = 5000.0
    read_noise_e: float = 3.0  # rendered: the pixels' read noise, electrons
    # Rendered camera: while the estimator tracks the cue, render only a window around its
    # last corners (and the optical axis, which Drake's CameraInfo needs inside the image),
    # the rest of the frame filled with sky; the full frame whenever the cue was not found.
    # false: every frame is rendered whole. Equal pixels in the window, poses within 1 mm
    # (tests/test_window_camera.py).
    render_window: bool = True
    # The render window reaches this many squares beyond the last corners on each side
    # (at least the estimator's crop margin).
    render_window_margin_squares: float = 4.0
    # Rendered camera, supersampled, render window: false renders the whole frame at one ray
    # an estimator pixel while the cue is lost (the detector's search needs no more; the
    # first pose after a loss has the unsupersampled camera's accuracy), true supersampled.
    supersample_while_lost: bool = False
    keypoint_noise_px: float = 0.3  # keypoint camera: Gaussian noise on each projected point
    # Keypoint camera: the range beyond which the cue is not seen (from the rendered
    # detection range study).
    keypoint_max_range_m: float = 25.0
    # Keypoint camera: the angle off the cue's normal beyond which it is not seen: where the
    # rendered detector stops finding the checkerboard (every view to 65 deg at 1.5-5 m,
    # none from 70 deg; tests/test_vision.py measures it).
    keypoint_max_view_angle_deg: float = 65.0
    # A real camera's calibration (python -m drake_landing.calibrate; OpenCV FileStorage
    # YAML; relative to the scenario file's folder, or to the working folder in --set):
    # its fx, fy, cx, cy replace camera.hfov_deg (unused then), width x height must match
    # the file's; its distortion is applied to the rendered image and to the keypoints, and
    # removed from the detected points by the estimator. Empty: an ideal pinhole.
    calibration: str = ""

    def validate(self, name: str = "camera") -> None:
        require(self.kind in CAMERA_KINDS, f"{name}.kind",
                f"must be one of {', '.join(CAMERA_KINDS)} (got {self.kind!r})")
        require(self.mount in CAMERA_MOUNTS, f"{name}.mount",
                f"must be one of {', '.join(CAMERA_MOUNTS)} (got {self.mount!r})")
        require(-90 <= self.pitch_deg <= 0, f"{name}.pitch_deg",
                f"must be in [-90, 0] deg: 0 forward, -90 straight down (got {self.pitch_deg})")
        require(self.width >= 1, f"{name}.width", f"must be >= 1 pixel (got {self.width})")
        require(self.height >= 1, f"{name}.height", f"must be >= 1 pixel (got {self.height})")
        require(0 < self.hfov_deg < 180, f"{name}.hfov_deg",
                f"must be in (0, 180) deg (got {self.hfov_deg})")
        require_positive(self.near_m, f"{name}.near_m")
        require(self.far_m > self.near_m, f"{name}.far_m",
                f"must be > camera.near_m ({self.near_m}) (got {self.far_m})")
        require(1 <= self.supersample <= 4, f"{name}.supersample",
                f"must be 1, 2, 3 or 4 (got {self.supersample})")
        require(self.realism in REALISM_PRESETS, f"{name}.realism",
                f"must be one of {', '.join(REALISM_PRESETS)} (got {self.realism!r})")
        for key in ("blur_sigma_px", "full_well_e", "read_noise_e"):
            require_nonnegative(getattr(self, key), f"{name}.{key}")
        require(self.blur_sigma_px <= 5, f"{name}.blur_sigma_px",
                f"must be at most 5 px (got {self.blur_sigma_px})")
        require(self.full_well_e == 0 or self.full_well_e >= 100, f"{name}.full_well_e",
                f"must be 0 (no noise) or at least 100 electrons (got {self.full_well_e})")
        require_nonnegative(self.keypoint_noise_px, f"{name}.keypoint_noise_px")
        require_positive(self.keypoint_max_range_m, f"{name}.keypoint_max_range_m")
        require(0 < self.keypoint_max_view_angle_deg <= 90, f"{name}.keypoint_max_view_angle_deg",
                f"must be in (0, 90] deg (got {self.keypoint_max_view_angle_deg})")
        if self.calibration:
            self._validate_calibration(name)

    def _validate_calibration(self, name: str) -> None:
        from drake_landing.camera.calibration_file import CalibrationError, read_calibration
        from drake_landing.camera.lens import lens_canvas  # cv2, when used

        try:
            calib = read_calibration(self.calibration)
        except CalibrationError as e:
            raise ConfigError(f"{name}.calibration", str(e)) from None
        require((calib.image_width, calib.image_height) == (self.width, self.height),
                f"{name}.width", f"camera.width x camera.height ({self.width}x{self.height}) "
                f"must be the calibration's image size ({calib.image_width}x"
                f"{calib.image_height})")
        require(calib.camera_matrix[0, 1] == 0, f"{name}.calibration",
                "a skewed camera_matrix (K[0][1] != 0) cannot be rendered")
        try:
            lens_canvas(calib.camera_matrix, calib.distortion_coefficients, self.width,
                        self.height, calib.distortion_model)
        except ValueError as e:
            raise ConfigError(f"{name}.calibration", str(e)) from None


def camera_vertical_fov_rad(camera: CameraConfig) -> float:
    """The vertical field of view (rad) that the horizontal one and the aspect ratio give."""
    half_h = math.tan(math.radians(camera.hfov_deg) / 2)
    return 2 * math.atan(half_h * camera.height / camera.width)


def camera_half_tangents(camera: CameraConfig) -> tuple[float, float]:
    """tan of the half fields of view (horizontal, vertical): from camera.hfov_deg, or the
    calibration's focal lengths (about the image centre)."""
    if camera.calibration:
        from drake_landing.camera.calibration_file import read_calibration
        K = read_calibration(camera.calibration).camera_matrix
        return camera.width / 2 / K[0, 0], camera.height / 2 / K[1, 1]
    return (math.tan(math.radians(camera.hfov_deg) / 2),
            math.tan(camera_vertical_fov_rad(camera) / 2))


@dataclass
class FaultsConfig:
    """Camera faults between the camera and the estimator, seeded from the scenario's seed;
    all off by default. Times in s, on the outer loop's frames."""

    blackout_start_s: float = 0.0  # no frames at all from this time ...
    blackout_duration_s: float = 0.0  # ... for this long
    drop_probability: float = 0.0  # each frame lost independently
    latency_s: float = 0.0  # constant delay: a whole number of frames
    latency_random_s: float = 0.0  # plus a uniform random delay per frame, whole frames
    pixel_noise_std: float = 0.0  # rendered only: Gaussian noise, grey levels (0-255)
    salt_pepper_fraction: float = 0.0  # rendered only: pixels set to black or white
    motion_blur: bool = False  # rendered only: blur along the image motion, 20 ms shutter
    exposure: float = 1.0  # rendered only: intensity gain (< 1 under-, > 1 over-exposed)
    jpeg_quality: int = 0  # rendered only: 1-100 JPEG-compress each frame (0: off)
    # A vertical bar in front of the cue covering this fraction of its width (centred).
    occlusion_fraction: float = 0.0
    distractor: bool = False  # rendered only: a second checkerboard beside the cue

    def validate(self, period_s: float, name: str = "faults") -> None:
        for key in ("blackout_start_s", "blackout_duration_s", "latency_s", "latency_random_s",
                    "pixel_noise_std", "occlusion_fraction"):
            require_nonnegative(getattr(self, key), f"{name}.{key}")
        require_in(self.drop_probability, 0, 1, f"{name}.drop_probability")
        require_in(self.salt_pepper_fraction, 0, 1, f"{name}.salt_pepper_fraction")
        require(self.occlusion_fraction < 1, f"{name}.occlusion_fraction",
                f"must be < 1 (got {self.occlusion_fraction})")
        for key in ("latency_s", "latency_random_s"):
            v = getattr(self, key)
            require(abs(v / period_s - round(v / period_s)) < 1e-6, f"{name}.{key}",
                    f"must be a whole number of outer-loop periods ({period_s} s): frames are "
                    f"delayed whole (got {v})")
        require(self.latency_s + self.latency_random_s <= 2.0, f"{name}.latency_s",
                f"latency_s + latency_random_s must be <= 2 s (got "
                f"{self.latency_s + self.latency_random_s})")
        require_positive(self.exposure, f"{name}.exposure")
        require(0 <= self.jpeg_quality <= 100, f"{name}.jpeg_quality",
                f"must be 0 (off) or 1-100 (got {self.jpeg_quality})")

    def image_faults(self) -> dict[str, bool]:
        """Which faults that degrade images (rendered camera only) are on."""
        return {"pixel_noise_std": self.pixel_noise_std != 0,
                "salt_pepper_fraction": self.salt_pepper_fraction != 0,
                "motion_blur": self.motion_blur, "exposure": self.exposure != 1.0,
                "jpeg_quality": self.jpeg_quality != 0, "distractor": self.distractor}
