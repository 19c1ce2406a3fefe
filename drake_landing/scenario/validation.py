"""A scenario's validation: each block's own checks (beside its settings), then the checks
that relate the blocks to each other (the cue and the pad, the camera and the cue, the
start and the vehicle, the sweep's draws)."""

from __future__ import annotations

import warnings

from drake_landing.camera.settings import camera_half_tangents
from drake_landing.common.settings import (
    ConfigError,
    require,
    require_finite,
    require_in,
    require_nonnegative,
    require_positive,
)
from drake_landing.control.settings import CONTROL_KINDS, validate_commands
from drake_landing.flight.settings import resolve_inner_loop
from drake_landing.scenario.schema import Scenario
from drake_landing.world.settings import deck_x_range_m


def closest_setpoint_view_margin(scenario: Scenario) -> tuple[float, float]:
    """Margins (as fractions of the half image, > 0 means inside) of the squares of the
    cue (the checkerboard's rows x cols) seen from the closest setpoint: the UAV centre over
    the pad centre at the hover height, level, facing the cue. Returns (horizontal,
    vertical)."""
    cam, cue = scenario.camera, scenario.cue
    distance = cue.forward_offset_m - cam.offset_forward_m
    half_width, half_height = cue.cols / 2 * cue.square_m, cue.rows / 2 * cue.square_m
    tan_h, tan_v = camera_half_tangents(cam)
    camera_height = scenario.controller.hover_height_m + cam.offset_up_m
    vertical_extent = abs(cue.height_m - camera_height) + half_height
    return (1 - half_width / distance / tan_h, 1 - vertical_extent / distance / tan_v)


def starts_inside_vehicle(s: Scenario, forward_m: float, side_m: float) -> bool:
    """Whether a start on the ground at (forward, side) from the pad centre is under the
    vehicle."""
    p = s.platform
    if not p.show_vehicle or s.initial.altitude_m > 0:
        return False
    rear, front = deck_x_range_m(p)
    return rear <= forward_m <= front and abs(side_m) <= p.vehicle_width_m / 2


def _validate_cue_on_platform(s: Scenario) -> None:
    c, p = s.cue, s.platform
    require(c.forward_offset_m > p.pad_size_m / 2, "cue.forward_offset_m",
            f"must put the cue beyond the pad's front edge (> {p.pad_size_m / 2:.4f} m, "
            f"got {c.forward_offset_m})")
    require(c.height_m - (c.rows / 2 + 1) * c.square_m > -p.deck_height_m, "cue.height_m",
            f"puts the cue panel below the ground (got {c.height_m})")


def _validate_camera_and_cue(s: Scenario) -> None:
    cam, c, e = s.camera, s.cue, s.estimator
    require(cam.render_window_margin_squares >= e.crop_margin_squares,
            "camera.render_window_margin_squares",
            f"must be >= estimator.crop_margin_squares ({e.crop_margin_squares}: the "
            f"detector's crop must lie inside the window) (got "
            f"{cam.render_window_margin_squares})")
    require(cam.offset_forward_m < c.forward_offset_m - cam.near_m, "camera.offset_forward_m",
            f"puts the camera at or past the cue at the closest setpoint (got "
            f"{cam.offset_forward_m})")


def _validate_guidance(s: Scenario) -> None:
    """The guidance, the camera's mount and the filter that reads them."""
    s.guidance.validate("guidance")
    require(s.camera.mount == "gimbal" or not s.estimator.level_camera,
            "estimator.level_camera", "must be false with camera.mount body: a camera fixed "
            "to the body is not level (the 6-DoF solve reads its roll and pitch)")
    require(s.guidance.kind != "fused" or s.estimator.filter == "kalman",
            "guidance.kind", "fused needs estimator.filter kalman: the relative-state "
            f"estimator fuses the two cameras' frames (got {s.estimator.filter!r})")
    require(s.guidance.kind != "fused" or s.camera.mount == "gimbal", "camera.mount",
            "must be gimbal with guidance.kind fused (its second camera is on the gimbal)")


def _validate_start_and_draws(s: Scenario) -> None:
    p, mc = s.platform, s.monte_carlo
    require_nonnegative(s.initial.altitude_m, "initial.altitude_m")
    if p.kind == "ship":
        require(s.initial.altitude_m > 0, "initial.altitude_m",
                "must be > 0 for platform.kind 'ship': the UAV starts airborne, astern")
    require_in(s.initial.yaw_deg, -180, 180, "initial.yaw_deg", "deg")
    require(not starts_inside_vehicle(s, s.initial.forward_m, s.initial.side_m),
            "initial.side_m", "puts the UAV's start inside the vehicle's footprint")
    for key in ("initial_forward_m", "initial_side_m", "initial_yaw_deg"):
        r = getattr(mc, key)
        require(len(r) == 2 and r[0] <= r[1], f"monte_carlo.{key}",
                f"needs [low, high] with low <= high (got {r})")
    require(-180 <= mc.initial_yaw_deg[0] and mc.initial_yaw_deg[1] <= 180,
            "monte_carlo.initial_yaw_deg",
            f"must be within [-180, 180] (got {mc.initial_yaw_deg})")
    for f in mc.initial_forward_m:
        for side in mc.initial_side_m:
            require(not starts_inside_vehicle(s, f, side), "monte_carlo.initial_side_m",
                    "lets the UAV start inside the vehicle's footprint")
    for i, v in enumerate(mc.speeds_mps):
        require_nonnegative(v, f"monte_carlo.speeds_mps[{i}]")
        if p.kind == "stationary":
            require(v == 0, f"monte_carlo.speeds_mps[{i}]",
                    f"must be 0 for platform.kind 'stationary' (got {v})")
    for i, v in enumerate(mc.thresholds_m):
        require(0 < v < p.pad_size_m / 2, f"monte_carlo.thresholds_m[{i}]",
                f"must be in (0, {p.pad_size_m / 2:.4f}) m (got {v})")


def validate(s: Scenario, flight: bool = True) -> None:
    """Rejects impossible values with a ConfigError naming the field. flight False skips
    what only a flown landing needs (the whole board in view at the closest setpoint): the
    offline estimator reads footage of any board at any distance."""
    require_finite(s)
    require_nonnegative(s.seed, "seed")
    require_positive(s.duration_s, "duration_s")
    require_positive(s.outer_loop_period_s, "outer_loop_period_s")
    s.uav.validate("uav")
    s.autopilot.validate(s.uav, "autopilot")
    s.platform.validate("platform")
    s.cue.validate("cue")
    _validate_cue_on_platform(s)
    s.camera.validate("camera")
    _validate_camera_and_cue(s)
    s.estimator.validate("estimator")
    s.kalman.validate("kalman")
    s.odometry.validate("odometry")
    require(s.kalman.history_s >= s.faults.latency_s + s.faults.latency_random_s
            + s.outer_loop_period_s or s.estimator.filter != "kalman", "kalman.history_s",
            f"must cover the frames' latency plus a tick (>= "
            f"{s.faults.latency_s + s.faults.latency_random_s + s.outer_loop_period_s:g} s, "
            f"got {s.kalman.history_s})")
    s.controller.validate("controller")
    k = s.controller
    if (k.deck_filter_s > 0 or k.heave_filter_s > 0) and s.estimator.filter != "kalman":
        warnings.warn("controller.deck_filter_s, heave_filter_s, landing_quiet_heave_m and "
                      "heave_follow_fraction act through the relative-state estimator's deck "
                      "model (estimator.filter: kalman) and are ignored on the paper's chain "
                      f"(estimator.filter: {s.estimator.filter})", UserWarning, stacklevel=2)
    require(0 <= k.collision_margin_m < s.cue.forward_offset_m, "controller.collision_margin_m",
            f"must be in [0, cue.forward_offset_m) (got {k.collision_margin_m})")
    require(s.control in CONTROL_KINDS, "control",
            f"must be one of {', '.join(CONTROL_KINDS)} (got {s.control!r})")
    require(k.hover_height_m > s.uav.body_size_m[2] / 2, "controller.hover_height_m",
            f"must keep the UAV above the pad (> {s.uav.body_size_m[2] / 2} m, got "
            f"{k.hover_height_m})")
    require(0 < s.landing.threshold_m < s.platform.pad_size_m / 2, "landing.threshold_m",
            f"must be in (0, {s.platform.pad_size_m / 2:.4f}) m, inside the pad (got "
            f"{s.landing.threshold_m})")
    s.landing.validate("landing")
    _validate_start_and_draws(s)
    validate_commands(s.commands, "commands")
    require_positive(s.simulator.max_step_size, "simulator.max_step_size")
    require_positive(s.simulator.accuracy, "simulator.accuracy")
    resolve_inner_loop(s.inner_loop, s.simulator)
    s.faults.validate(s.outer_loop_period_s, "faults")
    if s.camera.kind == "keypoints":
        for key, on in s.faults.image_faults().items():
            require(not on, f"faults.{key}", "degrades images: needs camera.kind rendered "
                    "(the keypoint camera's noise is camera.keypoint_noise_px)")
    s.wind.validate("wind")
    _validate_guidance(s)
    if not flight or s.guidance.kind == "pad_marker":
        return
    h_margin, v_margin = closest_setpoint_view_margin(s)
    c, cam = s.cue, s.camera
    if h_margin <= 0 or v_margin <= 0:
        raise ConfigError(
            "cue.square_m", f"a {c.cols * c.square_m:.3f} m board does not fit in the camera "
            f"view at the closest setpoint ({c.forward_offset_m - cam.offset_forward_m:.3f} m "
            f"from the camera, camera.hfov_deg {cam.hfov_deg}, {cam.width}x{cam.height})")
