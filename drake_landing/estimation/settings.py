"""The relative-state Kalman filter's settings (the scenario's ``kalman``; used with
``estimator.filter: kalman``)."""

# No "from __future__ import annotations": Drake's YAML loader reads the field types.
from dataclasses import dataclass

from drake_landing.common.settings import require, require_nonnegative, require_positive


@dataclass
class KalmanConfig:
    """Process and measurement noise, gating, coasting and re-acquisition of the
    relative-state estimator (drake_landing.estimation)."""

    # The platform's motion model: constant turn rate, speed with a Singer acceleration
    # (a road vehicle's or ship's manoeuvres: up to about 3 m/s^2, lasting about a second).
    accel_sigma_mps2: float = 2.0  # steady-state spread of the platform's acceleration
    accel_time_s: float = 1.0  # ... and how long an acceleration lasts (its correlation time)
    # The turn rate: a Singer process too (a turn ends), so a prediction over a loss of the
    # cue does not keep turning for ever.
    turn_rate_sigma_rad_s: float = 0.3  # steady-state spread of the platform's turn rate
    turn_time_s: float = 5.0  # ... and how long a turn lasts
    heading_sigma_rad_per_sqrt_s: float = 0.03  # heading noise beyond the turn (deck yaw)
    vertical_sigma_mps: float = 0.1  # spread of the cue's vertical velocity (heave)
    vertical_time_s: float = 1.0  # ... and its correlation time
    uav_accel_sigma_mps2: float = 0.5  # the UAV's acceleration the attitude does not explain
    disturbance_sigma_mps2_per_sqrt_s: float = 0.3  # random walk of the wind's acceleration
    # The camera's measurement, in range, bearing and the cue's yaw (the pose's error is
    # mostly along the line of sight and in the board's turn; side and yaw are correlated).
    range_noise_m: float = 0.005  # at zero range ...
    range_noise_per_m2: float = 0.0012  # ... growing with the square of the range
    bearing_noise_rad: float = 0.002  # the cue's direction from the camera
    vert_noise_m: float = 0.01  # at zero range ...
    vert_noise_per_m2: float = 0.0005  # ... growing with the square of the range
    yaw_noise_deg: float = 0.5  # at zero range ...
    yaw_noise_deg_per_m: float = 0.6  # ... growing with the range
    # The pad marker's measurement (guidance.kind fused weighs it against the board's),
    # from height h above it: its horizontal (fwd, side) error at zero height, m ... (the
    # rendered level solve: 1 cm of height at 3.7 m, a few mm horizontally)
    pad_horizontal_noise_m: float = 0.003
    pad_horizontal_noise_per_m: float = 0.002  # ... growing with the height
    pad_height_noise_m: float = 0.005  # its height's error at zero height ...
    pad_height_noise_per_m2: float = 0.003  # ... growing with its square
    pad_yaw_noise_deg: float = 0.3  # its yaw's error
    # A frame is fused if its normalized innovation squared (4 degrees of freedom) is within
    # this (18.5: the chi-square 0.999 quantile); its mirrored branch instead if that is
    # inside when the frame is not, or nearer by mirror_margin_nis; else it is refused.
    gate_nis: float = 18.5
    mirror_margin_nis: float = 9.0  # (a likelihood ratio of e^4.5, about 90)
    reset_after: int = 5  # frames rejected in a row, then the filter restarts on the frame
    # Re-acquiring after a loss longer than coast_s, with the prediction's position known no
    # better than reacquire_sigma_m (its gate passes anything): the track is tentative, not
    # flown, until this many frames in a row agree (a refused one restarts it). 1: off.
    confirm_frames: int = 3
    min_updates: int = 5  # frames fused before the estimate is active
    # ... and the platform's speed known to within this (a third of its first-frame spread)
    active_speed_sigma_mps: float = 1.0
    coast_s: float = 0.3  # the estimate stays valid this long after the last fused frame
    # Re-acquisition: while lost, the prediction is flown towards while its position is
    # known to within this (m) and for at most reacquire_s.
    reacquire_sigma_m: float = 2.0
    reacquire_s: float = 10.0  # ... (s since the last fused frame)
    history_s: float = 2.5  # odometry kept for late frames (>= the faults' latency)
    # A moving deck (controller.deck_filter_s or heave_filter_s > 0): the cue's oscillation
    # about its mean course has states of its own, a wave filter as dynamic positioning
    # uses (a second-order resonator per axis at the deck's encounter period), and the
    # controllers fly the mean course (whose acceleration and vertical velocity then have
    # the correlation times deck_filter_s and heave_filter_s; a ship's scenario sets the
    # small noise of its steady course above). 0: the encounter period of the sea state's
    # modal wave at the ship's speed and heading (platform.kind: ship).
    deck_period_s: float = 0.0
    deck_damping: float = 0.3  # the resonator's damping ratio (a broad band about it)
    # The spread (standard deviation) of the cue's surge and sway. 0: the ship's motion
    # model's at the cue in the sea state, speed and heading (platform.kind: ship; sea
    # state 4 at 5 m/s 0.04 m, sea state 6 0.09 m).
    deck_horizontal_sigma_m: float = 0.0
    # ... of the cue's heave; 0: the ship model's (sea state 4 at 5 m/s 0.12 m, 6 0.35 m).
    deck_heave_sigma_m: float = 0.0

    def validate(self, name: str = "kalman") -> None:
        for key in ("accel_sigma_mps2", "turn_rate_sigma_rad_s",
                    "heading_sigma_rad_per_sqrt_s", "vertical_sigma_mps",
                    "uav_accel_sigma_mps2", "disturbance_sigma_mps2_per_sqrt_s",
                    "coast_s", "reacquire_s", "mirror_margin_nis", "deck_period_s",
                    "deck_horizontal_sigma_m", "deck_heave_sigma_m"):
            require_nonnegative(getattr(self, key), f"{name}.{key}")
        for key in ("accel_time_s", "turn_time_s", "vertical_time_s", "range_noise_m",
                    "bearing_noise_rad", "vert_noise_m", "yaw_noise_deg", "gate_nis",
                    "active_speed_sigma_mps", "reacquire_sigma_m", "history_s"):
            require_positive(getattr(self, key), f"{name}.{key}")
        for key in ("pad_horizontal_noise_m", "pad_height_noise_m", "pad_yaw_noise_deg"):
            require_positive(getattr(self, key), f"{name}.{key}")
        for key in ("range_noise_per_m2", "vert_noise_per_m2", "yaw_noise_deg_per_m",
                    "pad_horizontal_noise_per_m", "pad_height_noise_per_m2"):
            require_nonnegative(getattr(self, key), f"{name}.{key}")
        require(0 < self.deck_damping < 1, f"{name}.deck_damping",
                f"must be in (0, 1) (got {self.deck_damping})")
        require(self.reset_after >= 1, f"{name}.reset_after",
                f"must be >= 1 (got {self.reset_after})")
        require(self.confirm_frames >= 1, f"{name}.confirm_frames",
                f"must be >= 1 (got {self.confirm_frames})")
        require(self.min_updates >= 1, f"{name}.min_updates",
                f"must be >= 1 (got {self.min_updates})")
