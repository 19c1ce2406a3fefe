"""The cue pose estimator's settings (the scenario's ``estimator``)."""

# No "from __future__ import annotations": Drake's YAML loader reads the field types.
from dataclasses import dataclass

from drake_landing.common.settings import (
    require,
    require_nonnegative,
    require_positive,
)

FILTER_KINDS = ("moving_average", "kalman")


@dataclass
class EstimatorConfig:
    """Cue pose estimator settings (drake_landing.cue_pose: the detector, the pose solve
    and the filter)."""

    # kalman: the relative-state Kalman filter on the UAV's odometry
    # (drake_landing.estimation, the `kalman` section); moving_average: the paper's chain,
    # the window below feeding the PID directly.
    filter: str = "kalman"
    filter_window: int = 10  # the paper's moving average, in frames (40 in its flights)
    band_fwd_m: float = 1.0  # outlier band around the window's prediction: forward
    band_side_m: float = 0.5  # outlier band: side
    band_vert_m: float = 0.3  # outlier band: vertical
    band_yaw_deg: float = 10.0  # outlier band: yaw
    filter_trend: bool = True  # predict with a fitted trend, not the plain mean (no lag)
    filter_trend_degree: int = 2  # 1: a line through the window, 2: a parabola
    max_filter_rejections: int = 3  # outliers in a row, then the window restarts from them
    max_reprojection_error_px: float = 2.0  # a pose with a larger RMS error is rejected
    max_abs_yaw_deg: float = 80.0  # a pose turned further from the cue's normal is rejected
    ransac_reprojection_px: float = 3.0  # the 6-DoF solve's RANSAC inlier distance
    # While the cue is in sight, the last estimate's yaw (filtered once the window is full)
    # is a Gaussian prior of this standard deviation on the next frame's level-camera solve
    # (0: none, every frame on its own as in the paper).
    yaw_prior_sigma_deg: float = 3.0
    corner_noise_px: float = 0.3  # the corner noise that weighs the yaw prior
    # Detection: a crop around the last detection, this many squares beyond it on each side.
    crop_margin_squares: float = 3.0
    target_square_px: float = 18.0  # crops are rescaled so a square spans about this
    max_upscale: float = 4.0  # ... upscaled by at most this
    long_range_fallback: bool = True  # findChessboardCornersSB on the crop when plain fails
    # Searching the whole frame (no crop: the cue lost or not yet seen), first at this
    # scale, then at full scale only if that fails (coarse to fine; 0: full scale only).
    coarse_search_scale: float = 0.5
    # ... and while it stays lost, at full scale only every this many frames (the coarse
    # search on each): a far board is found within that many frames, a near one at once.
    # 1: both on every frame.
    full_search_every: int = 5
    # A frame searched whole is first tested for the board's presence (its checkerboard
    # corners, grouped: cues.board_presence), and searched only around a group of them;
    # false: the whole-frame searches above on every lost frame.
    presence_test: bool = True
    # The camera is on the gimbal, level: the 4-DoF solve (yaw and position, the paper's
    # modified rotation). false: the full 6-DoF PnP solution (roll and pitch estimated and
    # reported; for footage from a camera that is not level).
    level_camera: bool = True

    def validate(self, name: str = "estimator") -> None:
        require(self.filter in FILTER_KINDS, f"{name}.filter",
                f"must be one of {', '.join(FILTER_KINDS)} (got {self.filter!r})")
        require(self.filter_window >= 1, f"{name}.filter_window",
                f"must be >= 1 (got {self.filter_window})")
        for key in ("band_fwd_m", "band_side_m", "band_vert_m", "band_yaw_deg",
                    "max_reprojection_error_px", "crop_margin_squares", "target_square_px",
                    "max_abs_yaw_deg", "ransac_reprojection_px"):
            require_positive(getattr(self, key), f"{name}.{key}")
        require(self.full_search_every >= 1, f"{name}.full_search_every",
                f"must be >= 1 (got {self.full_search_every})")
        require(0 <= self.coarse_search_scale < 1, f"{name}.coarse_search_scale",
                f"must be in [0, 1) (got {self.coarse_search_scale})")
        require(self.filter_trend_degree in (1, 2), f"{name}.filter_trend_degree",
                f"must be 1 or 2 (got {self.filter_trend_degree})")
        require(self.filter_trend_degree + 2 <= self.filter_window or not self.filter_trend,
                f"{name}.filter_window",
                f"must be >= filter_trend_degree + 2 for a trend (got {self.filter_window})")
        require_nonnegative(self.yaw_prior_sigma_deg, f"{name}.yaw_prior_sigma_deg")
        require_positive(self.corner_noise_px, f"{name}.corner_noise_px")
        require_nonnegative(self.max_filter_rejections, f"{name}.max_filter_rejections")
        require(1 <= self.max_upscale <= 8, f"{name}.max_upscale",
                f"must be in [1, 8] (got {self.max_upscale})")
