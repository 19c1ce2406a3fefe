"""The outer loop's settings: the gain-scheduled PIDs and the flight modes (the scenario's
``controller``), and the open-loop command script (``control: script``, ``commands``)."""

# No "from __future__ import annotations": Drake's YAML loader reads the field types.
import math
import warnings
from dataclasses import dataclass, field

from drake_landing.common.settings import (
    require,
    require_in,
    require_nonnegative,
    require_positive,
)

# closed_loop: the estimator, flight modes and PID fly the UAV; script: the open-loop
# `commands` (for identification and tests of the plant).
CONTROL_KINDS = ("closed_loop", "script")
# Keys the controller no longer reads (accepted with a warning, ignored).
REMOVED_KEYS = ("velocity_filter_s", "disturbance_filter_s", "latency_lead_s")


@dataclass
class PidGains:
    """One PID level's gains, in % of the command range per m (per rad for yaw)."""
    kp: float = 0.0  # proportional gain, %/m (%/rad for yaw)
    ki: float = 0.0  # integral gain, %/(m s)
    kd: float = 0.0  # derivative gain, %/(m/s)


def _level(kp: float, ki: float, kd: float):
    return lambda: PidGains(kp=kp, ki=ki, kd=kd)


@dataclass
class ControllerConfig:
    """Gain-scheduled PID outer loop and the flight modes. Gains map metres of error (radians
    for yaw) to % of command: kp in %/m, ki in %/(m s), kd in %/(m/s). Levels are listed from
    far to near; pitch switches on the forward error, roll on the side error, yaw on the
    relative yaw (level 1, above yaw_switch_deg, also scales pitch and roll by
    yaw_level1_scale so the cue stays in view). The defaults were tuned with
    analysis/tune_gains.py for >= 6 dB gain and >= 45 deg phase margin at every level and
    operating speed, latency and filter included (analysis/frequency_response.py)."""

    pitch_levels: list[PidGains] = field(  # far, middle, near (on the forward error)
        default_factory=lambda: [PidGains(kp=20.0, ki=0.0, kd=50.0),
                                 PidGains(kp=20.0, ki=3.0, kd=50.0),
                                 PidGains(kp=20.0, ki=6.0, kd=50.0)])
    pitch_switch_m: list[float] = field(  # forward errors between the pitch levels
        default_factory=lambda: [6.0, 1.5])
    roll_levels: list[PidGains] = field(  # far, near (on the side error)
        default_factory=lambda: [PidGains(kp=20.0, ki=0.0, kd=50.0),
                                 PidGains(kp=20.0, ki=6.0, kd=55.0)])
    roll_switch_m: float = 1.5  # side error between the roll levels
    yaw_levels: list[PidGains] = field(  # large, small relative yaw
        default_factory=lambda: [PidGains(kp=110.0, ki=0.0, kd=10.0),
                                 PidGains(kp=90.0, ki=10.0, kd=10.0)])
    yaw_switch_deg: float = 15.0  # relative yaw between the yaw levels
    yaw_level1_scale: float = 0.5  # pitch and roll scale while |yaw| > yaw_switch_deg
    throttle: PidGains = field(default_factory=_level(50.0, 5.0, 5.0))  # the vertical loop
    # Beyond the paper: add the pitch/roll that holds the platform's velocity against drag
    # (the relative-state estimator's; on the paper's chain the UAV's own, its autopilot's
    # estimate), times this fraction, so that flying alongside a moving platform needs no
    # integral windup. 0: the paper's pure PID.
    drag_feedforward_fraction: float = 0.9
    # Not used (the PID estimates neither the platform's velocity nor the wind: the
    # relative-state estimator, estimator.filter: kalman, does); accepted with a warning
    # that they are ignored, so that older scenario files load.
    velocity_filter_s: float | None = None
    disturbance_filter_s: float | None = None  # ... the observer's (ignored too)
    # Beyond the paper, for a moving deck: hold station relative to the cue's mean place
    # instead of following its oscillation (the pilot's rule). > 0: the relative-state
    # estimator models the cue's surge and sway (kalman.deck_*) and its mean course's
    # acceleration has this correlation time (s); 0: no horizontal deck model.
    deck_filter_s: float = 0.0
    heave_filter_s: float = 0.0  # ... the same for the heave and the mean height (s)
    # Beyond the paper, for a ship: fly the approach this much higher than the hover height
    # while more than 1.5 m behind the hover point, blending down to it by 0.5 m behind:
    # over a pitching stern, not into it. 0: off.
    approach_height_m: float = 0.0
    # Beyond the paper: with frames arriving late (the estimator's frame_age a), pitch, roll
    # and throttle act with their gains times 1 / (1 + a / latency_scale_s): the crossover
    # comes down with the delay, keeping the phase margin. 0: off.
    latency_scale_s: float = 0.2
    # Not used either (the relative-state estimate is predicted to now): ignored.
    latency_lead_s: float | None = None
    # Beyond the paper: a closing-speed reference for pitch and roll far from the setpoint,
    # min(approach_speed_mps, approach_gain_per_s * (|error| - approach_start_m)), added to
    # the derivative's target (2-DOF: inside approach_start_m the loop is the analysed one,
    # margins unchanged). It buys the time to threshold the kd/kp ratio the margins need
    # costs (0: off).
    approach_speed_mps: float = 1.0
    approach_gain_per_s: float = 1.0  # ... the reference's ramp per m of error
    approach_start_m: float = 0.3  # ... from this error on (inside it: the analysed loop)
    level_hysteresis: float = 0.05  # fraction of each switching value
    integral_limit_pct: float = 100.0  # each integral's contribution is clamped to this
    bumpless_bleed_s: float = 1.0  # a level switch's transfer offset decays with this
    # The integrals accumulate only while |d error / dt| is below this (m/s; rad/s for yaw).
    integration_rate: float = 0.3
    hover_height_m: float = 0.15  # UAV centre above the pad surface at the setpoint
    # Take-off (the Anafi's own, on its own altitude sensing) to this altitude above the
    # ground, then the flight modes begin.
    takeoff_altitude_m: float = 1.05
    takeoff_gain_pct_per_m: float = 50.0  # take-off's throttle per m of altitude error
    takeoff_tolerance_m: float = 0.05  # take-off ends within this of its altitude
    # Scanning: brake (on the autopilot's own velocity estimate), then yaw at this rate.
    scan_yaw_pct: float = 30.0
    scan_brake_gain_pct_per_mps: float = 25.0  # scanning's braking tilt per m/s of speed
    scan_stopped_speed_mps: float = 0.3  # scanning turns once slower than this
    cue_lost_timeout_s: float = 0.3  # the cue unseen this long: it is lost
    # Lost: first hold station relative to the platform this long (the cue, moving with it,
    # is still where it was: a blackout ends with it in view), then turn to scan.
    scan_hold_s: float = 3.0
    scan_backoff_m: float = 1.5  # lost from closer than this: back away while turning
    # Re-acquisition on the relative-state filter's prediction (estimator.filter kalman):
    # fly to this far behind the predicted cue on its normal, turned towards it, with the
    # correction towards it limited to reacquire_speed_mps over the platform's velocity.
    reacquire_standoff_m: float = 3.0
    reacquire_gain_per_s: float = 0.8  # ... the correction per m of position error
    reacquire_speed_mps: float = 2.0  # ... at most this much faster than the platform
    scan_backoff_pitch_pct: float = -15.0  # ... with this pitch
    # Lost in the final approach (last seen within this distance of the landing point):
    # climb to lost_climb_altitude_m above the ground (over the cue board) while scanning,
    # rather than stay low and blind next to the vehicle. 0: never climb.
    lost_climb_range_m: float = 1.5
    lost_climb_altitude_m: float = 2.5  # ... to this altitude above the ground
    # Safety: the directional approach (roll from the cue's pixel offset, yaw 0) while the
    # filter is filling or beyond directional_range_m, where side and yaw are unreliable.
    directional_roll_pct: float = 10.0
    directional_offset_fraction: float = 0.15  # ... rolling while the cue is this far off
    directional_range_m: float = 6.0  # ... beyond this range
    collision_pitch_pct: float = -10.0  # collision prevention: pitch below the pace
    # Collision prevention acts once the UAV is this far past the pad centre (the board is
    # cue.forward_offset_m ahead): braking at the centre itself would throw a landing at
    # speed off the pad.
    collision_margin_m: float = 0.2
    # Beyond the paper, with the relative-state estimator: escape a platform braking harder
    # than the UAV can follow. When the UAV, braking at its tilt limit after its reaction,
    # would come within this of the board (the platform decelerating as estimated), brake
    # fully and climb over the board. 0: off.
    escape_margin_m: float = 0.1
    landing_throttle_pct: float = -100.0  # the landing's throttle (-100: the paper's drop)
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
    # touchdown has stayed inside the box this long, holding station: a UAV still settling
    # drifts off during a long descent. 0: off (the paper's immediate drop).
    landing_dwell_s: float = 0.0
    # Beyond the paper: a landing-period indicator from vision. With the deck's heave
    # modelled (heave_filter_s > 0), land only in a lull of the deck's motion: the
    # cue within landing_quiet_heave_m of its mean height and moving slower than
    # landing_quiet_rate_mps. 0: off.
    landing_quiet_heave_m: float = 0.0
    landing_quiet_rate_mps: float = 0.15  # ... the lull's limit on the cue's vertical speed
    # Beyond the paper: with the deck's heave modelled, fly this fraction of it (0: hold the
    # mean height; 1: ride it), its rate fed forward to the throttle, in the hover and in
    # the descent: the deck then rises into a hover or a descent at (1 - fraction) of its
    # rate, and the cue heaves that much less in the view.
    heave_follow_fraction: float = 0.0
    # Beyond the paper: with the deck's heave modelled, descend only while the touchdown
    # predicted from it (the wave filter's resonator ahead, the autopilot's vertical loop)
    # closes at most this fast (m/s), and wave off (climb back to the hover, hold the box
    # again) when a descent's prediction passes it, at most max_waveoffs times and not
    # within waveoff_commit_gap_m of the deck. 0: off.
    waveoff_closing_mps: float = 0.0
    waveoff_commit_gap_m: float = 0.15  # the UAV's underside above the deck
    max_waveoffs: int = 3  # then the descent goes on whatever the prediction

    def validate(self, name: str = "controller") -> None:
        require(len(self.pitch_levels) == 3, f"{name}.pitch_levels",
                f"needs 3 levels (far, middle, near), got {len(self.pitch_levels)}")
        require(len(self.pitch_switch_m) == 2
                and self.pitch_switch_m[0] > self.pitch_switch_m[1] > 0,
                f"{name}.pitch_switch_m",
                f"needs 2 distances, far > near > 0 (got {self.pitch_switch_m})")
        require(len(self.roll_levels) == 2, f"{name}.roll_levels",
                f"needs 2 levels (far, near), got {len(self.roll_levels)}")
        require_positive(self.roll_switch_m, f"{name}.roll_switch_m")
        require(len(self.yaw_levels) == 2, f"{name}.yaw_levels",
                f"needs 2 levels (large, small error), got {len(self.yaw_levels)}")
        require(0 < self.yaw_switch_deg < 90, f"{name}.yaw_switch_deg",
                f"must be in (0, 90) deg (got {self.yaw_switch_deg})")
        require(0 < self.yaw_level1_scale <= 1, f"{name}.yaw_level1_scale",
                f"must be in (0, 1] (got {self.yaw_level1_scale})")
        for axis in ("pitch_levels", "roll_levels", "yaw_levels"):
            for i, g in enumerate(getattr(self, axis)):
                for term in ("kp", "ki", "kd"):
                    require_nonnegative(getattr(g, term), f"{name}.{axis}[{i}].{term}")
        for term in ("kp", "ki", "kd"):
            require_nonnegative(getattr(self.throttle, term), f"{name}.throttle.{term}")
        for key in ("bumpless_bleed_s", "integration_rate", "integral_limit_pct",
                    "takeoff_altitude_m", "takeoff_gain_pct_per_m", "takeoff_tolerance_m",
                    "scan_stopped_speed_mps", "cue_lost_timeout_s",
                    "directional_offset_fraction", "directional_range_m"):
            require_positive(getattr(self, key), f"{name}.{key}")
        for key in REMOVED_KEYS:
            if getattr(self, key) is not None:
                warnings.warn(f"{name}.{key} is no longer used and is ignored: the "
                              "relative-state estimator (estimator.filter: kalman) estimates "
                              "the platform's motion and the wind", UserWarning, stacklevel=2)
        for key in ("latency_scale_s", "deck_filter_s", "heave_filter_s",
                    "approach_height_m"):
            require_nonnegative(getattr(self, key), f"{name}.{key}")
        for key, unit in (("approach_speed_mps", "m/s"), ("approach_start_m", "m")):
            v = getattr(self, key)
            require(math.isfinite(v) and v >= 0, f"{name}.{key}",
                    f"must be >= 0 {unit} (got {v})")
        require_positive(self.approach_gain_per_s, f"{name}.approach_gain_per_s")
        require_in(self.drag_feedforward_fraction, 0, 1, f"{name}.drag_feedforward_fraction")
        require(0 <= self.level_hysteresis < 0.5, f"{name}.level_hysteresis",
                f"must be in [0, 0.5) (got {self.level_hysteresis})")
        require_positive(self.scan_backoff_m, f"{name}.scan_backoff_m")
        require_nonnegative(self.scan_hold_s, f"{name}.scan_hold_s")
        for key in ("reacquire_standoff_m", "reacquire_gain_per_s", "reacquire_speed_mps"):
            require_positive(getattr(self, key), f"{name}.{key}")
        require_nonnegative(self.lost_climb_range_m, f"{name}.lost_climb_range_m")
        require_positive(self.lost_climb_altitude_m, f"{name}.lost_climb_altitude_m")
        for key in ("scan_yaw_pct", "directional_roll_pct", "collision_pitch_pct",
                    "landing_throttle_pct", "scan_brake_gain_pct_per_mps",
                    "scan_backoff_pitch_pct"):
            require_in(getattr(self, key), -100, 100, f"{name}.{key}")
        require(self.scan_yaw_pct != 0, f"{name}.scan_yaw_pct", "must not be 0 (no scanning)")
        require(self.landing_throttle_pct < 0, f"{name}.landing_throttle_pct",
                f"must be < 0 to descend (got {self.landing_throttle_pct})")
        require(math.isfinite(self.landing_predicted_relax_s)
                and self.landing_predicted_relax_s >= 0,
                f"{name}.landing_predicted_relax_s",
                f"must be >= 0 s (got {self.landing_predicted_relax_s})")
        require(self.landing_predicted_fraction <= self.landing_predicted_max_fraction <= 1,
                f"{name}.landing_predicted_max_fraction",
                "must be in [controller.landing_predicted_fraction, 1] "
                f"(got {self.landing_predicted_max_fraction})")
        require_nonnegative(self.landing_dwell_s, f"{name}.landing_dwell_s", "s")
        require_nonnegative(self.escape_margin_m, f"{name}.escape_margin_m", "m")
        require_in(self.landing_predicted_fraction, 0, 1, f"{name}.landing_predicted_fraction")
        self._validate_deck(name)

    def _validate_deck(self, name: str) -> None:
        """The settings that act on the deck's modelled heave."""
        require_nonnegative(self.landing_quiet_heave_m, f"{name}.landing_quiet_heave_m")
        require_positive(self.landing_quiet_rate_mps, f"{name}.landing_quiet_rate_mps")
        require(self.landing_quiet_heave_m == 0 or self.heave_filter_s > 0,
                f"{name}.landing_quiet_heave_m", "needs the deck's heave modelled "
                "(controller.heave_filter_s > 0), which measures it")
        require_in(self.heave_follow_fraction, 0, 1, f"{name}.heave_follow_fraction")
        require_nonnegative(self.waveoff_closing_mps, f"{name}.waveoff_closing_mps", "m/s")
        require_nonnegative(self.waveoff_commit_gap_m, f"{name}.waveoff_commit_gap_m", "m")
        require(self.max_waveoffs >= 0, f"{name}.max_waveoffs",
                f"must be >= 0 (got {self.max_waveoffs})")
        require(self.waveoff_closing_mps == 0 or self.heave_filter_s > 0,
                f"{name}.waveoff_closing_mps", "needs the deck's heave modelled "
                "(controller.heave_filter_s > 0), which predicts it")
        require(self.heave_follow_fraction == 0 or self.heave_filter_s > 0,
                f"{name}.heave_follow_fraction", "needs the deck's heave modelled "
                "(controller.heave_filter_s > 0), which measures it")


@dataclass
class CommandStep:
    """From t_s on, hold these commands (%), until the next step."""

    t_s: float = 0.0  # when this step starts
    roll_pct: float = 0.0  # roll command (positive: right)
    pitch_pct: float = 0.0  # pitch command (positive: nose down, forward)
    yaw_pct: float = 0.0  # yaw-rate command (positive: clockwise from above)
    throttle_pct: float = 0.0  # vertical-speed command (positive: up)


def validate_commands(commands: list[CommandStep], name: str = "commands") -> None:
    """Steps in time order, each command in -100..100 %."""
    last_t = -math.inf
    for i, step in enumerate(commands):
        require_nonnegative(step.t_s, f"{name}[{i}].t_s")
        require(step.t_s > last_t, f"{name}[{i}].t_s",
                f"must be later than the previous step (got {step.t_s})")
        last_t = step.t_s
        for key in ("roll_pct", "pitch_pct", "yaw_pct", "throttle_pct"):
            require_in(getattr(step, key), -100, 100, f"{name}[{i}].{key}", "%")


# vertical_cue: the paper's, the forward camera on the board beyond the pad; pad_marker: the
# industry's, a camera looking down on an AprilTag on the pad, flown as precision landing;
# fused: both cameras, both cues, fused in the relative-state estimator, flown as precision
# landing.
GUIDANCE_KINDS = ("vertical_cue", "pad_marker", "fused")


@dataclass
class GuidanceConfig:
    """Which cue the UAV lands by and how (the scenario's ``guidance``). The precision
    landing's settings follow PX4's PrecLand (PLD_*) and ArduPilot's AC_PrecLand (PLND_*):
    approach at the altitude it has, descend while centred over the marker, search (climb
    and wait) when it is lost, at most max_searches times, then land where it is."""

    kind: str = "vertical_cue"  # vertical_cue | pad_marker | fused
    # fused: the second camera's pitch, looking at the pad marker (the rest is camera's) ...
    pad_camera_pitch_deg: float = -90.0
    # ... and its mount ahead of the centre of mass (m; 0: under the centre, where a
    # precision-landing camera sits, the marker below it to the last centimetres).
    pad_camera_offset_forward_m: float = 0.0
    # Begin the descent within this of the pad centre horizontally (PX4's PLD_HACC_RAD,
    # 0.2 m), go on while within the landing box (landing.threshold_m), hold the altitude
    # further off; the final approach only within it again. 0: half the landing box's half
    # side, the margin the paper's predictive trigger keeps.
    acceptance_radius_m: float = 0.0
    # The horizontal approach at least this high above the pad (the UAV's centre, by
    # vision): clear of the deck's edge and the board; lower, it climbs first.
    approach_height_m: float = 0.5
    descent_speed_mps: float = 0.5  # the descent above the marker (PX4's MPC_LAND_SPEED 0.7)
    # Below this height above the pad (the UAV's centre), centred: the landing is latched,
    # descending on at descent_speed_mps to the touchdown (PX4's land speed; not the
    # paper's drop, controller.landing_throttle_pct); lost below it: land anyway (PX4's
    # PLD_FAPPR_ALT, ArduPilot's PLND_ALT_MIN 0.75 m).
    final_approach_height_m: float = 0.25
    # The marker unseen this long: search (PX4's PLD_BTOUT, 5 s; shorter here, a moving
    # pad leaves the view fast).
    target_timeout_s: float = 1.0
    search_height_m: float = 10.0  # climb to this altitude to search (PX4's PLD_SRCH_ALT)
    search_timeout_s: float = 10.0  # each search's length (PX4's PLD_SRCH_TOUT)
    max_searches: int = 3  # then land where it is (PX4's PLD_MAX_SRCH; ArduPilot's RET_MAX 4)

    @property
    def uses_pad_marker(self) -> bool:
        """Whether the pad marker is read, and with it the precision landing flown."""
        return self.kind != "vertical_cue"

    def validate(self, name: str = "guidance") -> None:
        require(self.kind in GUIDANCE_KINDS, f"{name}.kind",
                f"must be one of {', '.join(GUIDANCE_KINDS)} (got {self.kind!r})")
        require(-90 <= self.pad_camera_pitch_deg <= 0, f"{name}.pad_camera_pitch_deg",
                f"must be in [-90, 0] deg (got {self.pad_camera_pitch_deg})")
        for key in ("descent_speed_mps", "final_approach_height_m", "target_timeout_s",
                    "search_height_m", "approach_height_m"):
            require_positive(getattr(self, key), f"{name}.{key}")
        for key in ("acceptance_radius_m", "search_timeout_s"):
            require_nonnegative(getattr(self, key), f"{name}.{key}")
        require(isinstance(self.max_searches, int) and self.max_searches >= 0,
                f"{name}.max_searches", f"must be an integer >= 0 (got {self.max_searches})")
