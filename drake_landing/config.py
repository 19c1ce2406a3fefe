"""Scenario configuration: dataclasses, YAML loading and validation.

A scenario is everything needed to reproduce a run: the UAV and its autopilot, the moving
platform, the cue, the camera, the estimator and controller settings, the landing threshold,
the initial conditions, the duration and the seed. It is loaded the way Drake's
``examples/hardware_sim`` loads its ``Scenario``: ``yaml_load_typed`` from a file, then YAML
override text merged on top.

Before anything reaches ``yaml_load_typed`` the raw YAML is checked against the schema here,
so that a wrong key or a wrong type is a one-line :class:`ConfigError` naming the dotted field
(``platform.speed_mps: ...``) rather than a message from deep inside Drake. After loading,
:func:`validate` rejects impossible values the same way.

Frames: W is the world (z up). P is the platform frame at the pad centre on the pad surface,
x forward along the vehicle's heading, y to the left, z up. "Forward" and "side" in this
file are P's x and y.
"""

# No "from __future__ import annotations": Drake's YAML loader reads the field types.
import dataclasses
import math
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import SimulatorConfig

GRAVITY_MPS2 = 9.81

PLATFORM_KINDS = ("straight", "s_pattern", "circle", "stationary", "ship")
# The cue plug-ins (drake_landing.cues.CUES).
CUE_KINDS = ("checkerboard", "aruco_board", "green_bar")
CONTROL_KINDS = ("closed_loop", "script")
CAMERA_KINDS = ("rendered", "keypoints")


class ConfigError(ValueError):
    """An invalid scenario. ``str(error)`` is one line that starts with the dotted field."""

    def __init__(self, field_name: str, message: str):
        self.field_name = field_name
        # One line whatever a user typed: a key or value with a line break is escaped.
        name = _one_line(str(field_name))
        text = _one_line(str(message))
        super().__init__(f"{name}: {text}" if name else text)


def _one_line(text: str) -> str:
    return text if text.isprintable() else repr(text)[1:-1]


# --------------------------------------------------------------------------------------------
# The schema.


@dataclass
class UavParams:
    """Parrot Anafi class quadrotor, "x" rotor layout.

    Sources and estimates:
    - mass 0.320 kg and the unfolded size 175 x 240 x 65 mm (length x width x height) are
      Parrot's published specifications;
    - the inertia is a uniform solid box of that mass and size, I = m/12 (b^2 + c^2): an
      estimate (the real mass is concentrated nearer the centre, so these are upper bounds);
    - rotor hubs at (+-rotor_x_m, +-rotor_y_m) from the centre of mass, estimated from photos
      of the unfolded airframe;
    - max_rotor_thrust_n gives a thrust-to-weight ratio of about 2.3, typical of camera drones;
    - yaw_torque_per_thrust_m (rotor drag torque / thrust) is a typical value for small props;
    - drag: isotropic, F = -(c1 |v| + c2 |v|^2) v/|v|, with c1 and c2 derived (not given) so
      that the sustained level speed at the autopilot's maximum tilt is max_speed_mps, and
      drag_linear_fraction of the drag at that speed is the linear (rotor) part.
    """

    mass_kg: float = 0.320
    inertia_diag_kgm2: list[float] = field(
        default_factory=lambda: [1.649e-3, 9.29e-4, 2.353e-3])
    rotor_x_m: float = 0.07
    rotor_y_m: float = 0.095
    max_rotor_thrust_n: float = 1.8
    yaw_torque_per_thrust_m: float = 0.016
    max_speed_mps: float = 10.5
    drag_linear_fraction: float = 0.3
    body_size_m: list[float] = field(default_factory=lambda: [0.175, 0.24, 0.065])


@dataclass
class AutopilotParams:
    """Inner loop, as Parrot's piloting interface defines the commands (-100..100 %).

    roll/pitch: % of max_tilt_deg (positive roll = right, positive pitch = nose down,
    forward); yaw: % of max_yaw_rate_deg_s (positive = clockwise seen from above, i.e. right);
    throttle: % of max_vertical_speed_mps (positive = up).
    """

    max_tilt_deg: float = 25.0
    max_yaw_rate_deg_s: float = 60.0
    max_vertical_speed_mps: float = 4.0
    attitude_bandwidth_rad_s: float = 10.0
    attitude_damping_ratio: float = 0.8
    yaw_rate_gain_per_s: float = 6.0
    vertical_speed_gain_per_s: float = 4.0


@dataclass
class PlatformConfig:
    """The moving vehicle that carries the pad and the cue. Starts at the world origin,
    heading heading_deg, at rest, and accelerates from t = 0 at accel_mps2 to speed_mps.

    kind ``ship``: a hull under way at speed_mps from t = 0 on a straight course, its deck
    heaving, pitching and rolling in sea state sea_state (0-6, the NATO table Froude-scaled
    by froude_scale; see drake_landing.sea_state); the flight deck is vehicle_length_m x
    vehicle_width_m at the stern of a ship_length_m x ship_beam_m hull, the pad pad_aft_m
    behind the hull's centre of motion and deck_height_m above the water (z = 0)."""

    kind: str = "straight"
    speed_mps: float = 0.5
    accel_mps2: float = 1.0
    heading_deg: float = 0.0
    circle_radius_m: float = 8.0
    s_amplitude_deg: float = 30.0
    s_wavelength_m: float = 20.0
    deck_height_m: float = 0.9
    pad_size_m: float = 0.9144
    vehicle_length_m: float = 3.0
    vehicle_width_m: float = 1.6
    # false: only the cue on its post (the paper's motion-capture set-up, for vision studies:
    # from below the deck the vehicle hides the board).
    show_vehicle: bool = True
    # A disturbance: at speed_step_time_s (null: none) the vehicle changes to
    # speed_step_mps at speed_step_accel_mps2 (sudden braking, or a surge).
    speed_step_time_s: float | None = None
    speed_step_mps: float = 0.0
    speed_step_accel_mps2: float = 3.0
    # kind ship only (model scale; the defaults are a 40 m patrol vessel at 1/4 scale):
    sea_state: int = 4
    wave_from_deg: float = 30.0  # where the waves come from, off the bow (+: port)
    froude_scale: float = 0.25  # lengths x this, times x its square root
    ship_length_m: float = 10.0
    ship_beam_m: float = 2.0
    pad_aft_m: float = 3.5  # the pad centre behind the hull's centre of motion
    heave_period_s: float = 2.0  # natural periods
    pitch_period_s: float = 2.0
    roll_period_s: float = 3.0
    heave_pitch_damping_ratio: float = 0.4
    roll_damping_ratio: float = 0.1


@dataclass
class FaultsConfig:
    """Camera faults between the camera and the estimator, seeded from the scenario's seed;
    all off by default. Times in s, on the outer loop's frames."""

    blackout_start_s: float = 0.0
    blackout_duration_s: float = 0.0  # no frames at all in [start, start + duration)
    drop_probability: float = 0.0  # each frame lost independently
    latency_s: float = 0.0  # constant delay: a whole number of frames
    latency_random_s: float = 0.0  # plus a uniform random delay per frame, whole frames
    # Rendered camera only (the keypoint camera's noise is camera.keypoint_noise_px):
    pixel_noise_std: float = 0.0  # Gaussian noise on each grey level (0-255 scale)
    salt_pepper_fraction: float = 0.0  # pixels set to black or white
    motion_blur: bool = False  # blur along the image motion of the UAV's velocity
    exposure: float = 1.0  # intensity gain: < 1 under-, > 1 over-exposed (saturates)
    jpeg_quality: int = 0  # 0: off; 1-100 JPEG-compress each frame
    # Both cameras: a vertical bar in front of the cue covering this fraction of its width
    # (centred), and a second checkerboard beside the road (rendered camera).
    occlusion_fraction: float = 0.0
    distractor: bool = False


@dataclass
class WindConfig:
    """Wind as an air velocity that the drag acts on: steady, plus 1-cosine gusts of
    gust_length_s along the same direction at seeded random times (gust_interval_s apart on
    average). direction_deg: where it blows towards, anticlockwise from the world x axis."""

    speed_mps: float = 0.0
    direction_deg: float = 0.0
    gust_amplitude_mps: float = 0.0
    gust_length_s: float = 2.0
    gust_interval_s: float = 5.0


@dataclass
class CueConfig:
    """The vertical checkerboard: 4 x 4 squares with a white margin of one square (so the
    panel is 6 squares wide), its plane forward_offset_m ahead of the pad centre and its
    centre height_m above the pad surface, facing the approaching UAV."""

    kind: str = "checkerboard"  # the plug-in (drake_landing.cues)
    rows: int = 4  # checkerboard: squares down ...
    cols: int = 4  # ... and across
    square_m: float = 0.12
    forward_offset_m: float = 1.0
    height_m: float = 0.25
    # On a gyro-stabilised mount (the horizon reference bar): the board's centre moves with
    # the deck, the board stays vertical and level. false: fixed to the deck, it rolls and
    # pitches with it (the same on a vehicle that does neither).
    stabilized: bool = True


@dataclass
class CameraConfig:
    """Front camera on an ideal gimbal (follows the UAV's position and yaw only)."""

    kind: str = "rendered"
    width: int = 1280
    height: int = 720
    hfov_deg: float = 69.0
    offset_forward_m: float = 0.08
    offset_up_m: float = 0.0
    near_m: float = 0.05
    far_m: float = 120.0
    # Rendered camera: render at this many times the resolution and average down (area), as
    # a real sensor integrates light over each pixel; 1 = one ray per pixel (aliased edges).
    supersample: int = 1
    # Rendered camera: while the estimator tracks the cue, render only a window around its
    # last corners (this many squares beyond them on each side, and the optical axis, which
    # Drake's CameraInfo needs inside the image), the rest of the frame filled with sky;
    # the full frame whenever the cue was not found. Off: every frame is rendered whole.
    # Equal pixels in the window, poses within 1 mm (tests/test_window_camera.py).
    render_window: bool = True
    render_window_margin_squares: float = 4.0
    # Keypoint camera: Gaussian pixel noise on each projected corner, and the range beyond
    # which the cue is not seen (from the rendered detection range study).
    keypoint_noise_px: float = 0.3
    keypoint_max_range_m: float = 25.0
    # A real camera's calibration (python -m drake_landing.calibrate; OpenCV FileStorage
    # YAML; relative to the scenario file's folder, or to the working folder in --set):
    # its fx, fy, cx, cy replace camera.hfov_deg (unused then), width x height must match
    # the file's; its distortion is applied to the rendered image and to the keypoints, and
    # removed from the detected points by the estimator. Empty: an ideal pinhole.
    calibration: str = ""


@dataclass
class EstimatorConfig:
    """Cue pose estimator settings (drake_landing.vision and drake_landing.pose_filter)."""

    filter_window: int = 10
    band_fwd_m: float = 1.0
    band_side_m: float = 0.5
    band_vert_m: float = 0.3
    band_yaw_deg: float = 10.0
    filter_trend: bool = True
    filter_trend_degree: int = 2  # 1: a line through the window, 2: a parabola
    max_filter_rejections: int = 3
    max_reprojection_error_px: float = 2.0
    # While the cue is in sight, the last estimate's yaw (filtered once the window is full)
    # is a Gaussian prior of this standard deviation on the next frame's level-camera solve
    # (0: none, every frame on its own as in the paper); corner_noise_px is the corner noise
    # that weighs it.
    yaw_prior_sigma_deg: float = 3.0
    corner_noise_px: float = 0.3
    # Detection: a crop around the last detection, rescaled so a square spans about
    # target_square_px pixels; findChessboardCornersSB on the crop as the long-range fallback.
    crop_margin_squares: float = 3.0
    target_square_px: float = 18.0
    max_upscale: float = 4.0
    long_range_fallback: bool = True
    # The camera is on the gimbal, level: the 4-DoF solve (yaw and position, the paper's
    # modified rotation). false: the full 6-DoF PnP solution (roll and pitch estimated and
    # reported; for footage from a camera that is not level).
    level_camera: bool = True


@dataclass
class PidGains:
    """One PID level's gains, in % of the command range per m (per rad for yaw)."""
    kp: float = 0.0
    ki: float = 0.0
    kd: float = 0.0


@dataclass
class ControllerConfig:
    """Gain-scheduled PID outer loop and the flight modes. Gains map metres of error (radians
    for yaw) to % of command: kp in %/m, ki in %/(m s), kd in %/(m/s). Levels are listed from
    far to near; pitch switches on the forward error, roll on the side error, yaw on the
    relative yaw (level 1, above yaw_switch_deg, also scales pitch and roll by
    yaw_level1_scale so the cue stays in view)."""

    # Tuned with analysis/tune_gains.py for >= 6 dB gain and >= 45 deg phase margin at every
    # level and operating speed, latency and filter included (analysis/frequency_response.py).
    pitch_levels: list[PidGains] = field(default_factory=lambda: [
        PidGains(kp=20.0, ki=0.0, kd=50.0),
        PidGains(kp=20.0, ki=3.0, kd=50.0),
        PidGains(kp=20.0, ki=6.0, kd=50.0)])
    pitch_switch_m: list[float] = field(default_factory=lambda: [6.0, 1.5])
    roll_levels: list[PidGains] = field(default_factory=lambda: [
        PidGains(kp=20.0, ki=0.0, kd=50.0),
        PidGains(kp=20.0, ki=6.0, kd=55.0)])
    roll_switch_m: float = 1.5
    yaw_levels: list[PidGains] = field(default_factory=lambda: [
        PidGains(kp=110.0, ki=0.0, kd=10.0),
        PidGains(kp=90.0, ki=10.0, kd=10.0)])
    yaw_switch_deg: float = 15.0
    yaw_level1_scale: float = 0.5
    throttle: PidGains = field(default_factory=lambda: PidGains(kp=50.0, ki=5.0, kd=5.0))
    # Beyond the paper: add the pitch/roll that holds the UAV's own velocity (its autopilot's
    # estimate) against drag, times this fraction, so that flying alongside a moving platform
    # needs no integral windup. 0: the paper's pure PID.
    drag_feedforward_fraction: float = 0.9
    # Beyond the paper: the platform's velocity (own velocity + the vision error's rate) is
    # smoothed by an alpha-beta tracker with this memory (s), and pitch and roll take their
    # derivative from it minus the UAV's own velocity: a complementary filter whose fast
    # part is the autopilot's undelayed velocity, not the latency-laden differentiated
    # vision error (the gain margin it buys is in analysis/frequency_response.py). 0: the
    # paper's derivative of the vision error.
    velocity_filter_s: float = 1.0
    # Beyond the paper: a disturbance observer. The horizontal acceleration the UAV's own
    # velocity shows, less what its attitude and still-air drag explain (wind, a gust, any
    # unmodelled force), low-passed with this time constant (s), is cancelled by tilting
    # against it. 0: off (the drag feedforward then assumes still air).
    disturbance_filter_s: float = 1.0
    # Beyond the paper, for a moving deck: hold station relative to the cue's mean place
    # instead of following its oscillation (the pilot's rule; drake_landing.deck_motion_
    # filter). Time constants (s) of the horizontal tracker and of the height's low-pass;
    # 0 and 0: the filter is not in the diagram.
    deck_filter_s: float = 0.0
    heave_filter_s: float = 0.0
    # Beyond the paper, for a ship: fly the approach this much higher than the hover height
    # (m) while more than 1.5 m behind the hover point, blending down to it by 0.5 m
    # behind: over a pitching stern, not into it. 0: off.
    approach_height_m: float = 0.0
    # Beyond the paper: with frames arriving late (the estimator's frame_age a), pitch, roll
    # and throttle act with their gains times 1 / (1 + a / latency_scale_s): the crossover
    # comes down with the delay, keeping the phase margin. 0: off.
    latency_scale_s: float = 0.2
    # With velocity_filter_s > 0, pitch and roll act on the vision error predicted this far
    # ahead with that relative velocity: the frame's latency (0: the error as seen).
    latency_lead_s: float = 0.1
    # Beyond the paper: a closing-speed reference for pitch and roll far from the setpoint,
    # min(approach_speed_mps, approach_gain_per_s * (|error| - approach_start_m)), added to
    # the derivative's target (2-DOF: inside approach_start_m the loop is the analysed one,
    # margins unchanged). It buys the time to threshold the kd/kp ratio the margins need costs
    # (0: off).
    approach_speed_mps: float = 1.0
    approach_gain_per_s: float = 1.0
    approach_start_m: float = 0.3
    level_hysteresis: float = 0.05  # fraction of each switching value
    integral_limit_pct: float = 100.0
    bumpless_bleed_s: float = 1.0  # a level switch's transfer offset decays with this
    # The integrals accumulate only while |d error / dt| is below this (m/s; rad/s for yaw).
    integration_rate: float = 0.3
    hover_height_m: float = 0.15  # UAV centre above the pad surface at the setpoint
    # Take-off (the Anafi's own, on its own altitude sensing) to this altitude above the
    # ground, then the flight modes begin.
    takeoff_altitude_m: float = 1.05
    takeoff_gain_pct_per_m: float = 50.0
    takeoff_tolerance_m: float = 0.05
    # Scanning: brake (on the autopilot's own velocity estimate), then yaw at this rate.
    scan_yaw_pct: float = 30.0
    scan_brake_gain_pct_per_mps: float = 25.0
    scan_stopped_speed_mps: float = 0.3
    cue_lost_timeout_s: float = 0.3
    # Lost: first hold station relative to the platform this long (the cue, moving with it,
    # is still where it was: a blackout ends with it in view), then turn to scan.
    scan_hold_s: float = 3.0
    scan_backoff_m: float = 1.5
    scan_backoff_pitch_pct: float = -15.0
    # Lost in the final approach (last seen within this distance of the landing point):
    # climb to lost_climb_altitude_m above the ground (over the cue board) while scanning,
    # rather than stay low and blind next to the vehicle. 0: never climb.
    lost_climb_range_m: float = 1.5
    lost_climb_altitude_m: float = 2.5
    # Safety: directional approach (roll from the cue's pixel offset, yaw 0) while the filter
    # is filling or beyond directional_range_m, where side and yaw are unreliable.
    directional_roll_pct: float = 10.0
    directional_offset_fraction: float = 0.15
    directional_range_m: float = 6.0
    collision_pitch_pct: float = -10.0
    # Collision prevention acts once the UAV is this far past the pad centre (the board is
    # cue.forward_offset_m ahead): braking at the centre itself would throw a landing at
    # speed off the pad.
    collision_margin_m: float = 0.2
    landing_throttle_pct: float = -100.0
    # Land only when the predicted touchdown point is inside this fraction of the landing
    # threshold (0: the paper's trigger, on the current error alone).
    landing_predicted_fraction: float = 0.5
    # ... relaxed linearly to the whole box over this time after the box is first reached
    # (0: never), so that noise at speed cannot hold the landing off for ever.
    landing_predicted_relax_s: float = 10.0
    # ... but to at most this fraction: the predicted point is good to about 5 mm, and a
    # 5 cm box relaxed to its edge let touchdowns land a few mm outside.
    landing_predicted_max_fraction: float = 0.8
    # Beyond the paper, for a controlled descent (a ship): land only after the predicted
    # touchdown has stayed inside the box this long (s), holding station: a UAV still
    # settling drifts off during a long descent. 0: off (the paper's immediate drop).
    landing_dwell_s: float = 0.0
    # Beyond the paper: a landing-period indicator from vision. With a DeckMotionFilter
    # (deck_filter_s or heave_filter_s > 0), land only in a lull of the deck's motion: the
    # cue within landing_quiet_heave_m (m) of its mean height and moving slower than
    # landing_quiet_rate_mps. 0: off.
    landing_quiet_heave_m: float = 0.0
    landing_quiet_rate_mps: float = 0.15


@dataclass
class LandingConfig:
    """threshold_m is the half-width of the square landing box: 0.15 means |forward| and
    |side| error both <= 0.15 m (the paper's "15 x 15 cm")."""

    threshold_m: float = 0.15
    # A safe touchdown: landed (above), closing on the deck at most max_touchdown_vz_mps,
    # the deck within max_deck_roll_deg / max_deck_pitch_deg. Defaults: the 12 ft/s (3.66 m/s)
    # limit sink rate of naval helicopter landing gear Froude-scaled by sqrt(1/4), and the
    # 5 deg roll / 3 deg pitch design limits for helicopter operations from ships.
    max_touchdown_vz_mps: float = 1.8
    max_deck_roll_deg: float = 5.0
    max_deck_pitch_deg: float = 3.0


@dataclass
class InitialConfig:
    """UAV start relative to the pad centre in the platform frame P at t = 0, on the ground
    (altitude_m 0) or airborne at altitude_m above the ground or sea, flying with the
    platform (a ship's astern approach). side_m is positive to the left (P's +y)."""

    forward_m: float = -3.0
    side_m: float = 1.5
    yaw_deg: float = 0.0
    altitude_m: float = 0.0


@dataclass
class MonteCarloConfig:
    """Per-run draws of drake_landing.monte_carlo: initial conditions uniform in these
    [low, high] ranges, and the platform speed and landing threshold cycling through these
    lists (empty: the scenario's own value), run i taking cell i mod (speeds x thresholds)."""

    initial_forward_m: list[float] = field(default_factory=lambda: [-3.5, -2.5])
    initial_side_m: list[float] = field(default_factory=lambda: [1.0, 2.0])
    initial_yaw_deg: list[float] = field(default_factory=lambda: [-10.0, 10.0])
    speeds_mps: list[float] = field(default_factory=list)
    thresholds_m: list[float] = field(default_factory=list)


@dataclass
class CommandStep:
    """From t_s on, hold these commands (%), until the next step."""

    t_s: float = 0.0
    roll_pct: float = 0.0
    pitch_pct: float = 0.0
    yaw_pct: float = 0.0
    throttle_pct: float = 0.0


@dataclass
class Scenario:
    """A whole run: every section of the YAML schema (see README), with its defaults."""
    seed: int = 0
    duration_s: float = 30.0
    outer_loop_period_s: float = 0.1
    uav: UavParams = field(default_factory=UavParams)
    autopilot: AutopilotParams = field(default_factory=AutopilotParams)
    platform: PlatformConfig = field(default_factory=PlatformConfig)
    cue: CueConfig = field(default_factory=CueConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    landing: LandingConfig = field(default_factory=LandingConfig)
    initial: InitialConfig = field(default_factory=InitialConfig)
    monte_carlo: MonteCarloConfig = field(default_factory=MonteCarloConfig)
    faults: FaultsConfig = field(default_factory=FaultsConfig)
    wind: WindConfig = field(default_factory=WindConfig)
    # closed_loop: the estimator, flight modes and PID fly the UAV; script: the open-loop
    # `commands` below (for identification and tests of the plant).
    control: str = "closed_loop"
    commands: list[CommandStep] = field(default_factory=lambda: [
        CommandStep(t_s=0.0, throttle_pct=50.0),
        CommandStep(t_s=0.5, throttle_pct=0.0)])
    # Fixed 20 ms RK3 steps (5 per outer-loop tick): the 10 rad/s attitude loop needs no
    # error control at that step; the shipped scenarios land within 0.1 mm of the
    # error-controlled 1e-5 solution at 1.7x its speed (tests/test_landing.py). The accuracy
    # still sets how finely the touchdown witness is located.
    simulator: SimulatorConfig = field(default_factory=lambda: SimulatorConfig(
        integration_scheme="runge_kutta3", accuracy=1e-5, max_step_size=0.02,
        use_error_control=False))


# --------------------------------------------------------------------------------------------
# Structural check of raw YAML against the schema (names the dotted field on error).


def _schema_fields(schema) -> dict[str, typing.Any]:
    if dataclasses.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {f.name: hints[f.name] for f in dataclasses.fields(schema)}
    if hasattr(schema, "__fields__"):  # pydrake's bound structs, e.g. SimulatorConfig.
        return {f.name: f.type for f in schema.__fields__}
    raise TypeError(f"not a schema: {schema}")


def _is_struct(schema) -> bool:
    return dataclasses.is_dataclass(schema) or hasattr(schema, "__fields__")


def _type_name(value) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "a list", dict: "a mapping", type(None): "null"}.get(
                type(value), type(value).__name__)


def _check_raw(value, schema, path: str) -> None:
    origin = typing.get_origin(schema)
    if _is_struct(schema):
        if not isinstance(value, dict):
            raise ConfigError(path, f"expected a mapping of fields, got {_type_name(value)}")
        fields = _schema_fields(schema)
        for key, sub in value.items():
            sub_path = f"{path}.{key}" if path else str(key)
            if key not in fields:
                known = ", ".join(fields)
                raise ConfigError(sub_path, f"unknown key (known keys here: {known})")
            _check_raw(sub, fields[key], sub_path)
    elif origin is list:
        (item_type,) = typing.get_args(schema)
        if not isinstance(value, list):
            raise ConfigError(path, f"expected a list, got {_type_name(value)}")
        for i, item in enumerate(value):
            _check_raw(item, item_type, f"{path}[{i}]")
    elif origin is typing.Union or origin is types.UnionType:
        args = [a for a in typing.get_args(schema) if a is not type(None)]
        if value is not None:
            _check_raw(value, args[0], path)
    elif schema is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(path, f"expected a number, got {_type_name(value)} ({value!r})")
    elif schema is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(path, f"expected an integer, got {_type_name(value)} ({value!r})")
    elif schema is bool:
        if not isinstance(value, bool):
            raise ConfigError(path, f"expected true or false, got {_type_name(value)} ({value!r})")
    elif schema is str:
        if not isinstance(value, str):
            raise ConfigError(path, f"expected a string, got {_type_name(value)} ({value!r})")


def _parse_yaml(text: str, where: str):
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        first = str(e).strip().splitlines()
        raise ConfigError(
            "", f"{where}: invalid YAML: {' '.join(s.strip() for s in first)}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError("", f"{where}: expected a mapping of scenario fields")
    return data


def _expand_dotted(data: dict) -> dict:
    """{'platform.speed_mps': 8.5} -> {'platform': {'speed_mps': 8.5}}; merges siblings."""
    out: dict = {}
    for key, value in data.items():
        parts = str(key).split(".")
        node = out
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(key, "conflicts with another override of its parent")
        if isinstance(value, dict):
            value = _expand_dotted(value)
        node[parts[-1]] = value
    return out


def _load_onto(base: Scenario, data: dict) -> Scenario:
    _check_raw(data, Scenario, "")
    if not data:
        return base
    text = yaml.safe_dump(data)
    try:
        return yaml_load_typed(schema=Scenario, data=text, defaults=base)
    except Exception as e:  # Anything the structural check let through.
        first_line = (str(e).strip().splitlines() or [type(e).__name__])[0]
        raise ConfigError("", f"could not load scenario: {first_line}") from e


def load_scenario(filename: str | Path | None = None, overrides: list[str] = (),
                  *, validate_result: bool = True) -> Scenario:
    """Loads a scenario from a YAML file (None: the defaults) plus override snippets, each
    YAML text with dotted keys, e.g. ``'platform.speed_mps: 8.5'``; later ones win."""
    scenario = Scenario()
    if filename is not None:
        path = Path(filename)
        if not path.is_file():
            raise ConfigError("", f"scenario file not found: {path}")
        try:
            text = path.read_text()
        except (OSError, UnicodeDecodeError) as e:
            raise ConfigError("", f"cannot read scenario file {path}: "
                                  f"{getattr(e, 'strerror', None) or e}") from None
        if not text.strip():
            raise ConfigError("", f"scenario file is empty: {path} (an empty scenario is "
                                  "not the defaults by accident: write {} for those)")
        scenario = _load_onto(scenario, _expand_dotted(_parse_yaml(text, str(path))))
        calibration = scenario.camera.calibration
        if calibration and not Path(calibration).is_absolute():
            # A file the scenario names lives beside it.
            scenario.camera.calibration = str(path.parent / calibration)
    for text in overrides:
        scenario = _load_onto(scenario, _expand_dotted(_parse_yaml(text, f"--set '{text}'")))
    if validate_result:
        validate(scenario)
    return scenario


def scenario_to_dict(scenario: Scenario) -> dict:
    """Plain-data form of the scenario (for result.json), round-trippable through YAML."""

    def convert(value):
        if _is_struct(value.__class__) and not isinstance(value, type):
            return {name: convert(getattr(value, name)) for name in _schema_fields(type(value))}
        if isinstance(value, list):
            return [convert(v) for v in value]
        return value

    return convert(scenario)


# --------------------------------------------------------------------------------------------
# Semantic validation.


def _require(condition: bool, field_name: str, message: str) -> None:
    if not condition:
        raise ConfigError(field_name, message)


def _finite(scenario: Scenario) -> None:
    def walk(value, path):
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(path, f"must be finite (got {value})")
        if isinstance(value, list):
            for i, v in enumerate(value):
                walk(v, f"{path}[{i}]")
        elif _is_struct(type(value)):
            for name in _schema_fields(type(value)):
                walk(getattr(value, name), f"{path}.{name}" if path else name)

    walk(scenario, "")


def _positive(value: float, name: str) -> None:
    _require(value > 0, name, f"must be > 0 (got {value})")


def camera_vertical_fov_rad(camera: CameraConfig) -> float:
    """The vertical field of view (rad) that the horizontal one and the aspect ratio give."""
    half_h = math.tan(math.radians(camera.hfov_deg) / 2)
    return 2 * math.atan(half_h * camera.height / camera.width)


def _validate_calibration(cam: CameraConfig) -> None:
    from .calibration import CalibrationError, read_calibration  # cv2, only when used
    from .lens_distortion import lens_canvas

    try:
        calib = read_calibration(cam.calibration)
    except CalibrationError as e:
        raise ConfigError("camera.calibration", str(e)) from None
    _require((calib.image_width, calib.image_height) == (cam.width, cam.height),
             "camera.width", f"camera.width x camera.height ({cam.width}x{cam.height}) must be "
             f"the calibration's image size ({calib.image_width}x{calib.image_height})")
    _require(calib.camera_matrix[0, 1] == 0, "camera.calibration",
             "a skewed camera_matrix (K[0][1] != 0) cannot be rendered")
    try:
        lens_canvas(calib.camera_matrix, calib.distortion_coefficients, cam.width, cam.height)
    except ValueError as e:
        raise ConfigError("camera.calibration", str(e)) from None


def camera_half_tangents(camera: CameraConfig) -> tuple[float, float]:
    """tan of the half fields of view (horizontal, vertical): from camera.hfov_deg, or the
    calibration's focal lengths (about the image centre)."""
    if camera.calibration:
        from .calibration import read_calibration
        K = read_calibration(camera.calibration).camera_matrix
        return camera.width / 2 / K[0, 0], camera.height / 2 / K[1, 1]
    return (math.tan(math.radians(camera.hfov_deg) / 2),
            math.tan(camera_vertical_fov_rad(camera) / 2))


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


# The vehicle's deck ends this far ahead of the pad's front edge.
DECK_FRONT_BEYOND_PAD_M = 0.1


def deck_x_range_m(platform: PlatformConfig) -> tuple[float, float]:
    """(rear, front) of the vehicle's deck along the platform frame's x (pad centre at 0)."""
    front = platform.pad_size_m / 2 + DECK_FRONT_BEYOND_PAD_M
    return front - platform.vehicle_length_m, front


def _starts_inside_vehicle(s: Scenario, forward_m: float, side_m: float) -> bool:
    """Whether a start on the ground at (forward, side) from the pad centre is under the
    vehicle."""
    p = s.platform
    if not p.show_vehicle or s.initial.altitude_m > 0:
        return False
    rear, front = deck_x_range_m(p)
    return rear <= forward_m <= front and abs(side_m) <= p.vehicle_width_m / 2


def _whole_frames(value: float, period: float) -> bool:
    return abs(value / period - round(value / period)) < 1e-6


def _validate_faults(s: Scenario) -> None:
    f, period = s.faults, s.outer_loop_period_s
    for name in ("blackout_start_s", "blackout_duration_s", "latency_s", "latency_random_s",
                 "pixel_noise_std", "occlusion_fraction"):
        _require(getattr(f, name) >= 0, f"faults.{name}", f"must be >= 0 (got "
                 f"{getattr(f, name)})")
    _require(0 <= f.drop_probability <= 1, "faults.drop_probability",
             f"must be in [0, 1] (got {f.drop_probability})")
    _require(0 <= f.salt_pepper_fraction <= 1, "faults.salt_pepper_fraction",
             f"must be in [0, 1] (got {f.salt_pepper_fraction})")
    _require(f.occlusion_fraction < 1, "faults.occlusion_fraction",
             f"must be < 1 (got {f.occlusion_fraction})")
    for name in ("latency_s", "latency_random_s"):
        _require(_whole_frames(getattr(f, name), period), f"faults.{name}",
                 f"must be a whole number of outer-loop periods ({period} s): frames are "
                 f"delayed whole (got {getattr(f, name)})")
    _require(f.latency_s + f.latency_random_s <= 2.0, "faults.latency_s",
             f"latency_s + latency_random_s must be <= 2 s (got "
             f"{f.latency_s + f.latency_random_s})")
    _positive(f.exposure, "faults.exposure")
    _require(0 <= f.jpeg_quality <= 100, "faults.jpeg_quality",
             f"must be 0 (off) or 1-100 (got {f.jpeg_quality})")
    if s.camera.kind == "keypoints":
        image_only = {"pixel_noise_std": f.pixel_noise_std != 0,
                      "salt_pepper_fraction": f.salt_pepper_fraction != 0,
                      "motion_blur": f.motion_blur, "exposure": f.exposure != 1.0,
                      "jpeg_quality": f.jpeg_quality != 0, "distractor": f.distractor}
        for name, on in image_only.items():
            _require(not on, f"faults.{name}", "degrades images: needs camera.kind "
                     "rendered (the keypoint camera's noise is camera.keypoint_noise_px)")
    w = s.wind
    _require(w.speed_mps >= 0, "wind.speed_mps", f"must be >= 0 (got {w.speed_mps})")
    _require(w.gust_amplitude_mps >= 0, "wind.gust_amplitude_mps",
             f"must be >= 0 (got {w.gust_amplitude_mps})")
    _positive(w.gust_length_s, "wind.gust_length_s")
    _positive(w.gust_interval_s, "wind.gust_interval_s")


def _validate_ship(s: Scenario) -> None:
    p = s.platform
    _require(isinstance(p.sea_state, int) and 0 <= p.sea_state <= 6, "platform.sea_state",
             f"must be an integer 0-6 (got {p.sea_state})")
    _require(0 < p.froude_scale <= 1, "platform.froude_scale",
             f"must be in (0, 1] (got {p.froude_scale})")
    for name in ("ship_length_m", "ship_beam_m", "heave_period_s", "pitch_period_s",
                 "roll_period_s"):
        _positive(getattr(p, name), f"platform.{name}")
    for name in ("heave_pitch_damping_ratio", "roll_damping_ratio"):
        _require(0 < getattr(p, name) <= 2, f"platform.{name}",
                 f"must be in (0, 2] (got {getattr(p, name)})")
    _require(-180 <= p.wave_from_deg <= 180, "platform.wave_from_deg",
             f"must be in [-180, 180] deg (got {p.wave_from_deg})")
    rear, front = deck_x_range_m(p)
    _require(p.pad_aft_m - p.ship_length_m / 2 <= rear, "platform.vehicle_length_m",
             f"puts the flight deck's rear ({rear:.2f} m from the pad) behind the hull's "
             f"stern ({p.pad_aft_m - p.ship_length_m / 2:.2f} m: platform.pad_aft_m - "
             f"ship_length_m / 2) (got {p.vehicle_length_m})")
    _require(front <= p.pad_aft_m + p.ship_length_m / 2, "platform.pad_aft_m",
             f"puts the pad beyond the bow (got {p.pad_aft_m})")
    _require(p.ship_beam_m >= p.vehicle_width_m, "platform.ship_beam_m",
             f"must be >= platform.vehicle_width_m, the flight deck ({p.vehicle_width_m}) "
             f"(got {p.ship_beam_m})")
    _require(p.speed_step_time_s is None, "platform.speed_step_time_s",
             "a ship keeps its speed (must be null for platform.kind 'ship')")
    _require(s.initial.altitude_m > 0, "initial.altitude_m",
             "must be > 0 for platform.kind 'ship': the UAV starts airborne, astern")


def validate(s: Scenario) -> None:
    """Rejects impossible values with a ConfigError naming the field."""
    _finite(s)
    _require(s.seed >= 0, "seed", f"must be >= 0 (got {s.seed})")
    _positive(s.duration_s, "duration_s")
    _positive(s.outer_loop_period_s, "outer_loop_period_s")

    u = s.uav
    _positive(u.mass_kg, "uav.mass_kg")
    _require(len(u.inertia_diag_kgm2) == 3, "uav.inertia_diag_kgm2",
             f"needs 3 values (Ixx, Iyy, Izz), got {len(u.inertia_diag_kgm2)}")
    for i, v in enumerate(u.inertia_diag_kgm2):
        _positive(v, f"uav.inertia_diag_kgm2[{i}]")
    _positive(u.rotor_x_m, "uav.rotor_x_m")
    _positive(u.rotor_y_m, "uav.rotor_y_m")
    _positive(u.yaw_torque_per_thrust_m, "uav.yaw_torque_per_thrust_m")
    _positive(u.max_speed_mps, "uav.max_speed_mps")
    _require(0.0 <= u.drag_linear_fraction <= 1.0, "uav.drag_linear_fraction",
             f"must be in [0, 1] (got {u.drag_linear_fraction})")
    _require(len(u.body_size_m) == 3, "uav.body_size_m",
             f"needs 3 values (length, width, height), got {len(u.body_size_m)}")
    for i, v in enumerate(u.body_size_m):
        _positive(v, f"uav.body_size_m[{i}]")

    a = s.autopilot
    _require(0 < a.max_tilt_deg < 60, "autopilot.max_tilt_deg",
             f"must be in (0, 60) deg (got {a.max_tilt_deg})")
    _positive(a.max_yaw_rate_deg_s, "autopilot.max_yaw_rate_deg_s")
    _positive(a.max_vertical_speed_mps, "autopilot.max_vertical_speed_mps")
    _positive(a.attitude_bandwidth_rad_s, "autopilot.attitude_bandwidth_rad_s")
    _positive(a.attitude_damping_ratio, "autopilot.attitude_damping_ratio")
    _positive(a.yaw_rate_gain_per_s, "autopilot.yaw_rate_gain_per_s")
    _positive(a.vertical_speed_gain_per_s, "autopilot.vertical_speed_gain_per_s")
    weight = u.mass_kg * GRAVITY_MPS2
    needed = weight / math.cos(math.radians(a.max_tilt_deg))
    _require(4 * u.max_rotor_thrust_n > 1.2 * needed, "uav.max_rotor_thrust_n",
             f"4 rotors x {u.max_rotor_thrust_n} N cannot hold level flight at max tilt with a "
             f"20% margin (needs > {1.2 * needed / 4:.3f} N per rotor)")

    p = s.platform
    _require(p.kind in PLATFORM_KINDS, "platform.kind",
             f"must be one of {', '.join(PLATFORM_KINDS)} (got {p.kind!r})")
    _require(p.speed_mps >= 0, "platform.speed_mps", f"must be >= 0 (got {p.speed_mps})")
    if p.kind == "stationary":
        _require(p.speed_mps == 0, "platform.speed_mps",
                 f"must be 0 for platform.kind 'stationary' (got {p.speed_mps})")
    _positive(p.accel_mps2, "platform.accel_mps2")
    _positive(p.circle_radius_m, "platform.circle_radius_m")
    _require(0 < p.s_amplitude_deg < 90, "platform.s_amplitude_deg",
             f"must be in (0, 90) deg (got {p.s_amplitude_deg})")
    _positive(p.s_wavelength_m, "platform.s_wavelength_m")
    _require(p.deck_height_m >= 0, "platform.deck_height_m",
             f"must be >= 0 (got {p.deck_height_m})")
    _positive(p.pad_size_m, "platform.pad_size_m")
    _require(p.vehicle_length_m >= p.pad_size_m, "platform.vehicle_length_m",
             f"must be >= platform.pad_size_m ({p.pad_size_m}) (got {p.vehicle_length_m})")
    _require(p.vehicle_width_m >= p.pad_size_m, "platform.vehicle_width_m",
             f"must be >= platform.pad_size_m ({p.pad_size_m}) (got {p.vehicle_width_m})")
    if p.speed_step_time_s is not None:
        _require(p.kind != "stationary", "platform.speed_step_time_s",
                 "needs a moving platform (platform.kind is 'stationary')")
        _require(p.speed_step_time_s >= 0, "platform.speed_step_time_s",
                 f"must be >= 0 or null (got {p.speed_step_time_s})")
        _require(p.speed_step_mps >= 0, "platform.speed_step_mps",
                 f"must be >= 0 (got {p.speed_step_mps})")
        _positive(p.speed_step_accel_mps2, "platform.speed_step_accel_mps2")

    if p.kind == "ship":
        _validate_ship(s)

    c = s.cue
    _require(c.kind in CUE_KINDS, "cue.kind",
             f"must be one of {', '.join(CUE_KINDS)} (got {c.kind!r})")
    for name in ("rows", "cols"):
        v = getattr(c, name)
        _require(isinstance(v, int) and 3 <= v <= 10, f"cue.{name}",
                 f"must be an integer 3-10 squares (got {v})")
        _require(v == 4 or c.kind == "checkerboard", f"cue.{name}",
                 f"sizes only the checkerboard (cue.kind is {c.kind!r}; got {v})")
    _positive(c.square_m, "cue.square_m")
    _require(c.forward_offset_m > p.pad_size_m / 2, "cue.forward_offset_m",
             f"must put the cue beyond the pad's front edge (> {p.pad_size_m / 2:.4f} m, "
             f"got {c.forward_offset_m})")
    _require(c.height_m - (c.rows / 2 + 1) * c.square_m > -p.deck_height_m, "cue.height_m",
             f"puts the cue panel below the ground (got {c.height_m})")

    cam = s.camera
    _require(cam.kind in CAMERA_KINDS, "camera.kind",
             f"must be one of {', '.join(CAMERA_KINDS)} (got {cam.kind!r})")
    _require(cam.width >= 1, "camera.width", f"must be >= 1 pixel (got {cam.width})")
    _require(cam.height >= 1, "camera.height", f"must be >= 1 pixel (got {cam.height})")
    _require(0 < cam.hfov_deg < 180, "camera.hfov_deg",
             f"must be in (0, 180) deg (got {cam.hfov_deg})")
    _positive(cam.near_m, "camera.near_m")
    _require(cam.far_m > cam.near_m, "camera.far_m",
             f"must be > camera.near_m ({cam.near_m}) (got {cam.far_m})")
    _require(1 <= cam.supersample <= 4, "camera.supersample",
             f"must be 1, 2, 3 or 4 (got {cam.supersample})")
    _require(cam.render_window_margin_squares >= s.estimator.crop_margin_squares,
             "camera.render_window_margin_squares",
             f"must be >= estimator.crop_margin_squares ({s.estimator.crop_margin_squares}: the "
             f"detector's crop must lie inside the window) (got "
             f"{cam.render_window_margin_squares})")
    _require(cam.keypoint_noise_px >= 0, "camera.keypoint_noise_px",
             f"must be >= 0 (got {cam.keypoint_noise_px})")
    _positive(cam.keypoint_max_range_m, "camera.keypoint_max_range_m")
    if cam.calibration:
        _validate_calibration(cam)
    _require(cam.offset_forward_m < c.forward_offset_m - cam.near_m, "camera.offset_forward_m",
             f"puts the camera at or past the cue at the closest setpoint (got "
             f"{cam.offset_forward_m})")

    e = s.estimator
    _require(e.filter_window >= 1, "estimator.filter_window",
             f"must be >= 1 (got {e.filter_window})")
    for name in ("band_fwd_m", "band_side_m", "band_vert_m", "band_yaw_deg",
                 "max_reprojection_error_px", "crop_margin_squares", "target_square_px"):
        _positive(getattr(e, name), f"estimator.{name}")
    _require(e.filter_trend_degree in (1, 2), "estimator.filter_trend_degree",
             f"must be 1 or 2 (got {e.filter_trend_degree})")
    _require(e.filter_trend_degree + 2 <= e.filter_window or not e.filter_trend,
             "estimator.filter_window",
             f"must be >= filter_trend_degree + 2 for a trend (got {e.filter_window})")
    _require(e.yaw_prior_sigma_deg >= 0, "estimator.yaw_prior_sigma_deg",
             f"must be >= 0 (got {e.yaw_prior_sigma_deg})")
    _positive(e.corner_noise_px, "estimator.corner_noise_px")
    _require(e.max_filter_rejections >= 0, "estimator.max_filter_rejections",
             f"must be >= 0 (got {e.max_filter_rejections})")
    _require(1 <= e.max_upscale <= 8, "estimator.max_upscale",
             f"must be in [1, 8] (got {e.max_upscale})")

    k = s.controller
    _require(len(k.pitch_levels) == 3, "controller.pitch_levels",
             f"needs 3 levels (far, middle, near), got {len(k.pitch_levels)}")
    _require(len(k.pitch_switch_m) == 2 and k.pitch_switch_m[0] > k.pitch_switch_m[1] > 0,
             "controller.pitch_switch_m", f"needs 2 distances, far > near > 0 (got "
             f"{k.pitch_switch_m})")
    _require(len(k.roll_levels) == 2, "controller.roll_levels",
             f"needs 2 levels (far, near), got {len(k.roll_levels)}")
    _positive(k.roll_switch_m, "controller.roll_switch_m")
    _require(len(k.yaw_levels) == 2, "controller.yaw_levels",
             f"needs 2 levels (large, small error), got {len(k.yaw_levels)}")
    _require(0 < k.yaw_switch_deg < 90, "controller.yaw_switch_deg",
             f"must be in (0, 90) deg (got {k.yaw_switch_deg})")
    _require(0 < k.yaw_level1_scale <= 1, "controller.yaw_level1_scale",
             f"must be in (0, 1] (got {k.yaw_level1_scale})")
    for axis in ("pitch_levels", "roll_levels", "yaw_levels"):
        for i, g in enumerate(getattr(k, axis)):
            for term in ("kp", "ki", "kd"):
                _require(getattr(g, term) >= 0, f"controller.{axis}[{i}].{term}",
                         f"must be >= 0 (got {getattr(g, term)})")
    for term in ("kp", "ki", "kd"):
        _require(getattr(k.throttle, term) >= 0, f"controller.throttle.{term}",
                 f"must be >= 0 (got {getattr(k.throttle, term)})")
    for name in ("bumpless_bleed_s", "integration_rate", "integral_limit_pct",
                 "takeoff_altitude_m",
                 "takeoff_gain_pct_per_m", "takeoff_tolerance_m", "scan_stopped_speed_mps",
                 "cue_lost_timeout_s", "directional_offset_fraction", "directional_range_m"):
        _positive(getattr(k, name), f"controller.{name}")
    _require(k.latency_scale_s >= 0, "controller.latency_scale_s",
             f"must be >= 0 (got {k.latency_scale_s})")
    _require(k.disturbance_filter_s >= 0, "controller.disturbance_filter_s",
             f"must be >= 0 (got {k.disturbance_filter_s})")
    for name in ("deck_filter_s", "heave_filter_s", "approach_height_m"):
        _require(getattr(k, name) >= 0, f"controller.{name}",
                 f"must be >= 0 (got {getattr(k, name)})")
    _require(math.isfinite(k.velocity_filter_s) and k.velocity_filter_s >= 0,
             "controller.velocity_filter_s", f"must be >= 0 s (got {k.velocity_filter_s})")
    _require(math.isfinite(k.latency_lead_s) and k.latency_lead_s >= 0,
             "controller.latency_lead_s", f"must be >= 0 s (got {k.latency_lead_s})")
    for name, unit in (("approach_speed_mps", "m/s"), ("approach_start_m", "m")):
        _require(math.isfinite(getattr(k, name)) and getattr(k, name) >= 0,
                 f"controller.{name}", f"must be >= 0 {unit} (got {getattr(k, name)})")
    _positive(k.approach_gain_per_s, "controller.approach_gain_per_s")
    _require(0 <= k.drag_feedforward_fraction <= 1, "controller.drag_feedforward_fraction",
             f"must be in [0, 1] (got {k.drag_feedforward_fraction})")
    _require(0 <= k.level_hysteresis < 0.5, "controller.level_hysteresis",
             f"must be in [0, 0.5) (got {k.level_hysteresis})")
    _positive(k.scan_backoff_m, "controller.scan_backoff_m")
    _require(k.scan_hold_s >= 0, "controller.scan_hold_s", f"must be >= 0 (got {k.scan_hold_s})")
    _require(k.lost_climb_range_m >= 0, "controller.lost_climb_range_m",
             f"must be >= 0 (got {k.lost_climb_range_m})")
    _positive(k.lost_climb_altitude_m, "controller.lost_climb_altitude_m")
    _require(0 <= k.collision_margin_m < c.forward_offset_m, "controller.collision_margin_m",
             f"must be in [0, cue.forward_offset_m) (got {k.collision_margin_m})")
    for name in ("scan_yaw_pct", "directional_roll_pct", "collision_pitch_pct",
                 "landing_throttle_pct", "scan_brake_gain_pct_per_mps",
                 "scan_backoff_pitch_pct"):
        v = getattr(k, name)
        _require(-100 <= v <= 100, f"controller.{name}", f"must be in [-100, 100] (got {v})")
    _require(k.scan_yaw_pct != 0, "controller.scan_yaw_pct", "must not be 0 (no scanning)")
    _require(k.landing_throttle_pct < 0, "controller.landing_throttle_pct",
             f"must be < 0 to descend (got {k.landing_throttle_pct})")
    _require(math.isfinite(k.landing_predicted_relax_s) and k.landing_predicted_relax_s >= 0,
             "controller.landing_predicted_relax_s",
             f"must be >= 0 s (got {k.landing_predicted_relax_s})")
    _require(k.landing_predicted_fraction <= k.landing_predicted_max_fraction <= 1,
             "controller.landing_predicted_max_fraction",
             "must be in [controller.landing_predicted_fraction, 1] "
             f"(got {k.landing_predicted_max_fraction})")
    _require(k.landing_dwell_s >= 0, "controller.landing_dwell_s",
             f"must be >= 0 s (got {k.landing_dwell_s})")
    _require(k.landing_quiet_heave_m >= 0, "controller.landing_quiet_heave_m",
             f"must be >= 0 (got {k.landing_quiet_heave_m})")
    _positive(k.landing_quiet_rate_mps, "controller.landing_quiet_rate_mps")
    _require(k.landing_quiet_heave_m == 0 or k.deck_filter_s > 0 or k.heave_filter_s > 0,
             "controller.landing_quiet_heave_m", "needs the deck motion filter "
             "(controller.deck_filter_s or heave_filter_s > 0), which measures the heave")
    _require(0 <= k.landing_predicted_fraction <= 1, "controller.landing_predicted_fraction",
             f"must be in [0, 1] (got {k.landing_predicted_fraction})")
    _require(s.control in CONTROL_KINDS, "control",
             f"must be one of {', '.join(CONTROL_KINDS)} (got {s.control!r})")
    _require(k.hover_height_m > u.body_size_m[2] / 2, "controller.hover_height_m",
             f"must keep the UAV above the pad (> {u.body_size_m[2] / 2} m, got "
             f"{k.hover_height_m})")

    _require(0 < s.landing.threshold_m < p.pad_size_m / 2, "landing.threshold_m",
             f"must be in (0, {p.pad_size_m / 2:.4f}) m, inside the pad (got "
             f"{s.landing.threshold_m})")

    _require(s.initial.altitude_m >= 0, "initial.altitude_m",
             f"must be >= 0 (got {s.initial.altitude_m})")
    _positive(s.landing.max_touchdown_vz_mps, "landing.max_touchdown_vz_mps")
    for name in ("max_deck_roll_deg", "max_deck_pitch_deg"):
        _require(0 < getattr(s.landing, name) < 90, f"landing.{name}",
                 f"must be in (0, 90) deg (got {getattr(s.landing, name)})")
    _require(-180 <= s.initial.yaw_deg <= 180, "initial.yaw_deg",
             f"must be in [-180, 180] deg (got {s.initial.yaw_deg})")
    _require(not _starts_inside_vehicle(s, s.initial.forward_m, s.initial.side_m),
             "initial.side_m", "puts the UAV's start inside the vehicle's footprint")

    mc = s.monte_carlo
    for name in ("initial_forward_m", "initial_side_m", "initial_yaw_deg"):
        r = getattr(mc, name)
        _require(len(r) == 2 and r[0] <= r[1], f"monte_carlo.{name}",
                 f"needs [low, high] with low <= high (got {r})")
    _require(-180 <= mc.initial_yaw_deg[0] and mc.initial_yaw_deg[1] <= 180,
             "monte_carlo.initial_yaw_deg",
             f"must be within [-180, 180] (got {mc.initial_yaw_deg})")
    for f in mc.initial_forward_m:
        for side in mc.initial_side_m:
            _require(not _starts_inside_vehicle(s, f, side), "monte_carlo.initial_side_m",
                     "lets the UAV start inside the vehicle's footprint")
    for i, v in enumerate(mc.speeds_mps):
        _require(v >= 0, f"monte_carlo.speeds_mps[{i}]", f"must be >= 0 (got {v})")
        if p.kind == "stationary":
            _require(v == 0, f"monte_carlo.speeds_mps[{i}]",
                     f"must be 0 for platform.kind 'stationary' (got {v})")
    for i, v in enumerate(mc.thresholds_m):
        _require(0 < v < p.pad_size_m / 2, f"monte_carlo.thresholds_m[{i}]",
                 f"must be in (0, {p.pad_size_m / 2:.4f}) m (got {v})")

    last_t = -math.inf
    for i, step in enumerate(s.commands):
        _require(step.t_s >= 0, f"commands[{i}].t_s", f"must be >= 0 (got {step.t_s})")
        _require(step.t_s > last_t, f"commands[{i}].t_s",
                 f"must be later than the previous step (got {step.t_s})")
        last_t = step.t_s
        for name in ("roll_pct", "pitch_pct", "yaw_pct", "throttle_pct"):
            v = getattr(step, name)
            _require(-100 <= v <= 100, f"commands[{i}].{name}",
                     f"must be in [-100, 100] % (got {v})")

    sim = s.simulator
    _positive(sim.max_step_size, "simulator.max_step_size")
    _positive(sim.accuracy, "simulator.accuracy")
    _validate_faults(s)

    h_margin, v_margin = closest_setpoint_view_margin(s)
    if h_margin <= 0 or v_margin <= 0:
        raise ConfigError(
            "cue.square_m", f"a {c.cols * c.square_m:.3f} m board does not fit in the camera view "
            f"at the closest setpoint ({c.forward_offset_m - cam.offset_forward_m:.3f} m from "
            f"the camera, camera.hfov_deg {cam.hfov_deg}, {cam.width}x{cam.height})")
