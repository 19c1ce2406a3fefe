"""The flight mode logic, pure (no Drake): which commands the PID flies and which are
replaced, decided once per 0.1 s tick.

Modes (the paper's, plus the take-off that precedes them):

- ``TAKEOFF``: climb on the UAV's own altitude sensing to the take-off altitude;
- ``SCANNING``: no valid cue for longer than the loss timeout: stop relative to the
  platform (brake, on the autopilot's own velocity estimate, to the platform velocity last
  estimated, 0 without one) for ``scan_hold_s`` if the cue vanished in
  mid-view, then (or at once, if it slid off the image edge) stop over the ground and yaw at
  a constant rate until one valid detection;
  the turn is towards the side of the image where the cue was last seen; if it was last seen
  closer than ``scan_backoff_m``, back away (``scan_backoff_pitch_pct`` relative to holding
  station); if it was lost in the final
  approach (last seen within ``lost_climb_range_m`` of the landing point), climb to
  ``lost_climb_altitude_m`` while scanning instead of holding the altitude. With the
  relative-state estimator's trusted prediction (``estimator.filter: kalman``) it instead
  flies to ``reacquire_standoff_m`` behind the predicted cue on its normal, turned towards
  it (:func:`reacquire_command`);
- ``TRACKING``: the gain-scheduled PIDs fly all four axes;
- safety, which supersedes tracking, axis by axis:
  ``DIRECTIONAL`` (filter not yet active, or beyond the range where side and yaw are
  reliable: roll +-10 % from the cue's pixel offset when it is more than 15 % off centre,
  yaw 0, or with the relative-state estimator turned to keep the cue in view),
  ``COLLISION`` (forward error past the pad centre by more than
  ``collision_margin_m``: pitch at most 10 % below what keeps pace with the platform, -10 %
  at rest; and, with the relative-state estimator, the board closing faster than the UAV
  can brake: full pitch back and a climb over it, :mod:`collision`),
  ``LANDING`` (inside the landing threshold in both horizontal axes with the filter active:
  throttle -100 % until touchdown; latched). Beyond the paper, the trigger also waits until
  the touchdown point predicted from the error's rate, one frame of latency and the fall
  (with the fall-back that drag causes while the thrust is cut) lies inside
  ``landing_predicted_fraction`` of the threshold (relaxed to
  ``landing_predicted_max_fraction`` over ``landing_predicted_relax_s`` after it is first
  reached); the time the threshold was
  first reached is recorded as the paper's "time to achieve the landing threshold". The
  fall is the descent at ``landing_throttle_pct`` (a drop at -100 %, a controlled descent
  onto a ship). For a ship, also (beyond the paper): the predicted touchdown must have
  stayed inside for ``landing_dwell_s`` (holding station), and with
  ``landing_quiet_heave_m`` the deck must be in a lull (the cue near its mean height and
  slow, from the relative-state estimator's ``deck_heave``). Blind in the last centimetres, the
  landing keeps pace with the platform's last known velocity.

The reported mode is the highest of those active (LANDING > COLLISION > DIRECTIONAL >
TRACKING). Each axis of the override is ``PID`` (the PID's command), ``SET`` (the override
value) or ``AT_MOST`` (min of the PID's command and the value).

Size: the modes, their transitions and the landing decision they share stay in one module,
so that the selector reads as one state machine.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.common.named_vector import named_vector
from drake_landing.common.numeric import clip
from drake_landing.control import precision_landing as precision
from drake_landing.control.collision import EscapeParams, escape_throttle_pct, must_escape
from drake_landing.control.deck_window import (
    DescentModel,
    predicted_touchdown,
    vertical_loop_accel_mps2,
)
from drake_landing.control.precision_landing import PrecisionLanding
from drake_landing.cue_pose.layout import CuePoseVector
from drake_landing.cues.registry import make_cue
from drake_landing.estimation.deck_wave import deck_period_s
from drake_landing.estimation.platform_motion import CuePrediction, DeckHeave, PlatformMotion
from drake_landing.vehicle.dynamics import UavState, drag_coefficients

if TYPE_CHECKING:
    from drake_landing.control.settings import ControllerConfig
    from drake_landing.scenario.schema import Scenario

TAKEOFF, SCANNING, TRACKING, DIRECTIONAL, COLLISION, LANDING = range(6)
MODE_NAMES = ("takeoff", "scanning", "tracking", "directional", "collision", "landing")
PID, SET, AT_MOST = 0.0, 1.0, 2.0
# Lost with the cue's centre within this fraction of the width from the image centre: it
# vanished in view (hold station); beyond it, it slid off the edge (stop and turn).
SCAN_HOLD_MAX_OFFSET = 0.3
ROLL, PITCH, YAW, THROTTLE = range(4)
# Escaping a braking platform, the UAV climbs until its underside is this far above the
# board's top.
ESCAPE_CLEARANCE_M = 0.1

# The selector's state, by name: the mode, when the cue was last seen (its range and image
# offset then), when tracking began, whether the landing is latched, when the box was first
# reached, the previous tick's forward and side errors, the command it flies instead of the
# PID's and how (per axis), the platform's velocity in the world at the last valid frame,
# since when the predicted touchdown has been inside the box (NaN: not), and whether it is
# escaping a braking platform (0/1), and how many descents it has waved off; with precision
# landing, how many searches it has begun, when the current one began (NaN: none), the
# height above the pad at the last valid estimate and whether the descent has begun.
_AXES = ("roll", "pitch", "yaw", "throttle")
SelectorState = named_vector("SelectorState", [
    "mode", "last_valid_t", "tracking_start_t", "landing_latched", "threshold_t",
    "last_valid_fwd_m", "previous_fwd_error_m", "previous_side_error_m", "last_px_offset_x",
    ("override", _AXES), ("how", _AXES), ("platform_v_W", ("x", "y")), "inside_since_t",
    "escaping", "waveoffs", "searches", "search_start_t", "last_height_m", "descending"])
STATE_SIZE = SelectorState.size


@dataclass(frozen=True)
class ModeParams:
    """The mode selector's parameters: the scenario's controller section as it is, and
    what the selector derives from the other sections."""
    controller: ControllerConfig
    fwd_setpoint_m: float
    threshold_m: float
    period_s: float
    fall_time_s: float  # the descent from the hover height at the landing throttle
    # The fall-back per unit of drag deceleration over that descent (s^2): t^2 / 2 with the
    # thrust cut; less in a controlled descent, where the thrust falls short only at first
    # and the pitch loop restores the speed (descent_profile).
    fall_back_s2: float
    drag_linear: float  # N/(m/s), the UAV's drag model (for the fall-back)
    drag_quadratic: float
    mass_kg: float
    max_tilt_rad: float
    # The lull the landing waits for is the relative-state filter's heave: none (0) on the
    # paper's chain.
    quiet_heave_m: float = 0.0
    # How old the estimate is when the selector acts on it: a frame with the paper's chain;
    # 0 with the relative-state estimator, whose pose is predicted to now.
    estimate_age_s: float = 0.1
    max_yaw_rate_rad_s: float = 1.0
    escape: EscapeParams | None = None  # with the relative-state estimator's motion
    max_vertical_speed_mps: float = 4.0  # the autopilot's at 100 % throttle
    # The filter's heave resonator (period, damping): the heave's expected acceleration.
    wave_period_s: float = math.inf
    wave_damping: float = 0.3
    # The descent the window and the wave-off predict (None: off), and the estimate's
    # vertical offset with the UAV at the hover height, where its underside is hover_gap_m
    # above the pad.
    descent: DescentModel | None = None
    vert_setpoint_m: float = 0.0
    hover_gap_m: float = 0.0
    # The pad marker's precision landing (guidance.kind pad_marker, fused); None: the
    # paper's guidance.
    precision: PrecisionLanding | None = None

    @property
    def lost_timeout_s(self) -> float:
        """The cue unseen this long is lost: the precision landing's target timeout, or the
        controller's."""
        if self.precision is not None:
            return self.precision.target_timeout_s
        return self.controller.cue_lost_timeout_s

    @classmethod
    def from_scenario(cls, s: Scenario) -> ModeParams:
        """The selector's parameters from a scenario."""
        k = s.controller
        c1, c2 = drag_coefficients(s.uav, s.autopilot.max_tilt_deg)
        # The near pitch level's derivative restores lost speed: kd % per m/s of tilt, so
        # g kd / 100 x max tilt of deceleration per m/s.
        correction = GRAVITY_MPS2 * k.pitch_levels[-1].kd / 100.0 * math.radians(
            s.autopilot.max_tilt_deg)
        hover_gap_m = k.hover_height_m - s.uav.body_size_m[2] / 2
        landing_vz_mps = k.landing_throttle_pct * 0.01 * s.autopilot.max_vertical_speed_mps
        descent = descent_profile(max(hover_gap_m, 0.0), landing_vz_mps,
                                  s.autopilot.vertical_speed_gain_per_s, correction)
        kalman = s.estimator.filter == "kalman"
        wave_period_s = deck_period_s(s.kalman, s.platform) if kalman and (
            k.heave_follow_fraction > 0 or k.waveoff_closing_mps > 0) else math.inf
        return cls(controller=k, fwd_setpoint_m=forward_setpoint_m(s),
                   threshold_m=s.landing.threshold_m, period_s=s.outer_loop_period_s,
                   fall_time_s=descent[0], fall_back_s2=descent[1],
                   drag_linear=c1, drag_quadratic=c2, mass_kg=s.uav.mass_kg,
                   max_tilt_rad=math.radians(s.autopilot.max_tilt_deg),
                   quiet_heave_m=k.landing_quiet_heave_m if kalman else 0.0,
                   estimate_age_s=0.0 if kalman else s.outer_loop_period_s,
                   max_yaw_rate_rad_s=math.radians(s.autopilot.max_yaw_rate_deg_s),
                   escape=_escape_params(s) if kalman else None,
                   max_vertical_speed_mps=s.autopilot.max_vertical_speed_mps,
                   wave_period_s=wave_period_s, wave_damping=s.kalman.deck_damping,
                   descent=DescentModel(
                       landing_vz_mps, s.autopilot.vertical_speed_gain_per_s,
                       k.heave_follow_fraction, wave_period_s, s.kalman.deck_damping)
                   if k.waveoff_closing_mps > 0 and math.isfinite(wave_period_s) else None,
                   vert_setpoint_m=vertical_setpoint_m(s), hover_gap_m=hover_gap_m,
                   precision=PrecisionLanding.from_scenario(s))


def _escape_params(s: Scenario) -> EscapeParams:
    """The escape from a braking platform (the relative-state estimator's motion)."""
    return EscapeParams(
        margin_m=s.controller.escape_margin_m,
        brake_mps2=GRAVITY_MPS2 * math.tan(math.radians(s.autopilot.max_tilt_deg)),
        reaction_s=1.0 / s.autopilot.attitude_bandwidth_rad_s + s.outer_loop_period_s,
        front_m=s.uav.body_size_m[0] / 2 - s.camera.offset_forward_m,
        clear_vert_m=make_cue(s.cue).panel_size_m / 2 + s.camera.offset_up_m
        + s.uav.body_size_m[2] / 2 + ESCAPE_CLEARANCE_M)


def descent_profile(height_m: float, vz_command_mps: float, gain_per_s: float,
                    correction_per_s: float = 0.0, dt: float = 1e-3) -> tuple[float, float]:
    """(time to descend height_m, the fall-back per unit of drag deceleration (s^2)) for the
    autopilot's vertical loop from hover: vertical acceleration gain (vz_cmd - vz), no lower
    than -g (the thrust cannot pull down). While the thrust is below the weight its
    horizontal part falls short by that deficit and the UAV falls back; with the thrust
    left (1 - deficit), the pitch loop restores the lost speed at correction_per_s. With
    the landing throttle at -100 % the thrust is cut at once: sqrt(2 h / g) and t^2 / 2."""
    t = z = vz = lost = back = 0.0
    while z < height_m and t < 60.0:
        accel = vertical_loop_accel_mps2(gain_per_s, vz_command_mps, vz)
        deficit = -accel / GRAVITY_MPS2 if accel < 0 else 0.0
        vz += accel * dt
        z -= vz * dt
        lost += (deficit - (1.0 - deficit) * correction_per_s * lost) * dt
        back += lost * dt
        t += dt
    return t, back


def forward_setpoint_m(s: Scenario) -> float:
    """Camera-to-cue forward distance with the UAV centre over the pad centre."""
    return s.cue.forward_offset_m - s.camera.offset_forward_m


def vertical_setpoint_m(s: Scenario) -> float:
    """The estimator's vert (cue origin below the camera) with the UAV centre at the hover
    height above the pad: negative, the cue is above."""
    return -(s.cue.height_m - s.controller.hover_height_m - s.camera.offset_up_m)


def initial_state() -> np.ndarray:
    """The selector's state before the first tick: take-off, nothing seen yet."""
    state = SelectorState(np.zeros(STATE_SIZE))
    state.mode = TAKEOFF
    state.last_valid_t = -math.inf
    state.tracking_start_t = math.nan
    state.threshold_t = math.nan
    state.last_valid_fwd_m = math.inf
    state.previous_fwd_error_m = state.previous_side_error_m = math.nan
    state.platform_v_W = 0.0
    state.inside_since_t = math.nan
    state.search_start_t = math.nan
    state.last_height_m = math.inf
    return np.asarray(state)


def mode_of(state: np.ndarray) -> int:
    """The current mode code (an index of MODE_NAMES)."""
    return int(SelectorState(state).mode)


def tracking_start_time(state: np.ndarray) -> float:
    """When tracking began (s), NaN until it has."""
    return float(SelectorState(state).tracking_start_t)


def threshold_time(state: np.ndarray) -> float:
    """When the landing box was first reached (s), NaN until it has."""
    return float(SelectorState(state).threshold_t)


def waveoffs(state: np.ndarray) -> int:
    """How many descents the landing has waved off."""
    return int(SelectorState(state).waveoffs)


def searches(state: np.ndarray) -> int:
    """How many searches the precision landing has begun."""
    return int(SelectorState(state).searches)


def _brake(params: ModeParams, uav_state: np.ndarray,
           target_vw=(0.0, 0.0)) -> tuple[float, float]:
    """Roll, pitch (%) that bring the UAV's horizontal velocity to target_vw (world, m/s;
    the platform's last known velocity: hold station relative to it), with the tilt that
    holds that speed against the drag."""
    uav = UavState(uav_state)
    yaw = uav.yaw
    c, s = math.cos(yaw), math.sin(yaw)
    vx, vy = uav.vx - target_vw[0], uav.vy - target_vw[1]
    forward = c * vx + s * vy
    left = -s * vx + c * vy
    hold_roll, hold_pitch = hold_tilt_pct(params, c * target_vw[0] + s * target_vw[1],
                                          -s * target_vw[0] + c * target_vw[1])
    k = params.controller.scan_brake_gain_pct_per_mps
    pitch = clip(hold_pitch - k * forward, -100, 100)
    roll = clip(hold_roll + k * left, -100, 100)  # Drifting left: roll right.
    return roll, pitch


def reacquire_command(params: ModeParams, prediction, uav_state,
                      disturbance_tilt_pct=(0.0, 0.0), standoff_m: float | None = None
                      ) -> np.ndarray:
    """[roll, pitch, yaw, throttle] % that fly towards where the predicted cue can be seen:
    reacquire_standoff_m behind it on its normal (where the view angle is zero), at the
    platform's predicted velocity plus a correction towards that point, turned towards the
    cue, holding the altitude. prediction: [trusted, fwd, side, yaw, platform velocity
    forward, left] (the relative-state filter's ``cue_prediction``). standoff_m: another
    distance behind the cue (the precision landing's: above the pad)."""
    _, fwd, side, yaw, f, left = (float(v) for v in prediction[:6])  # CuePrediction's
    heading_u = UavState(uav_state).yaw
    normal = heading_u + yaw  # the cue normal's heading in the world
    ahead = np.array([math.cos(normal), math.sin(normal)])
    right = np.array([math.sin(normal), -math.cos(normal)])
    to_cue = fwd * ahead + side * right  # camera to cue, world
    k = params.controller
    standoff = k.reacquire_standoff_m if standoff_m is None else standoff_m
    correction = k.reacquire_gain_per_s * (to_cue - standoff * ahead)
    norm = float(np.hypot(*correction))
    if norm > params.controller.reacquire_speed_mps:
        correction *= params.controller.reacquire_speed_mps / norm
    c, s = math.cos(heading_u), math.sin(heading_u)
    target = np.array([c * f - s * left, s * f + c * left]) + correction
    roll, pitch = _brake(params, uav_state, target)
    roll = clip(roll + disturbance_tilt_pct[0], -100, 100)
    pitch = clip(pitch + disturbance_tilt_pct[1], -100, 100)
    return np.array([roll, pitch, keep_in_view_yaw_pct(params, fwd, side, yaw), 0.0])


def keep_in_view_yaw_pct(params: ModeParams, fwd: float, side: float, yaw: float) -> float:
    """The yaw command (%) that turns the camera to the cue in about a second, from the
    cue's [fwd, side] and the relative yaw: its bearing from the camera's heading is
    yaw - phi (left > 0), phi = atan2(side, fwd) the line of sight's angle to the cue's
    normal (side is to the right); a positive command turns right."""
    bearing = math.remainder(yaw - math.atan2(side, fwd), math.tau)
    return clip(-100.0 * bearing / params.max_yaw_rate_rad_s, -100, 100)


def step(params: ModeParams, state: np.ndarray, t: float, cue_pose: np.ndarray,
         uav_state: np.ndarray, platform_velocity_mps=None,
         disturbance_tilt_pct=(0.0, 0.0), deck_heave=None, prediction=None,
         platform_motion=None) -> np.ndarray:
    """The selector's update at time t, from the estimate of the previous frame.
    platform_velocity_mps: (forward, left) in the UAV's heading frame, the relative-state
    estimator's (through the PID); with it the predicted touchdown's side rate is the UAV's
    own lateral velocity minus the platform's, else (None or NaN) the difference of the
    last two estimates.
    disturbance_tilt_pct: (roll, pitch) % cancelling an observed disturbance (wind), added
    where the selector keeps station without the cue (take-off, scanning).
    deck_heave: the cue's [height above its mean (m), rate (m/s)] (the deck model's):
    with landing_quiet_heave_m the landing also waits until both are small (a lull).
    prediction: the relative-state filter's [trusted, fwd, side, yaw, platform velocity
    forward, left, sigmas of the relative forward and platform left velocity]: while lost and
    trusted, scanning flies to where the cue can be seen (:func:`reacquire_command`)
    instead of stopping to turn; its sigmas widen the landing predictor's margins.
    platform_motion: the relative-state filter's (its layout): with it, COLLISION also
    escapes a platform braking harder than the UAV can follow (:mod:`collision`): full
    brake and climb over the board while the gap would close within
    ``controller.escape_margin_m`` and the board still approaches."""
    s = SelectorState(np.array(state, float))
    override = np.zeros(4)
    how = np.full(4, PID)
    pose = CuePoseVector(cue_pose)
    valid = pose.valid > 0.5 and bool(np.all(np.isfinite(pose.pose)))
    if valid:
        _note_valid(s, t, cue_pose, uav_state, platform_velocity_mps)
    else:
        s.previous_fwd_error_m = s.previous_side_error_m = math.nan  # No rate across a gap.
        s.inside_since_t = math.nan  # and no dwell
    mode = int(s.mode)

    if mode == TAKEOFF:
        mode = _takeoff(params, s, uav_state, valid, disturbance_tilt_pct, override, how)
        if mode == TAKEOFF:
            return np.asarray(s)

    lost = (t - s.last_valid_t) > params.lost_timeout_s + 1e-9
    if valid:
        s.search_start_t = math.nan
    if s.landing_latched > 0 and valid and s.waveoffs < params.controller.max_waveoffs:
        _wave_off(params, s, cue_pose, uav_state, deck_heave)
    if s.landing_latched > 0:
        mode = LANDING
        _landing(params, s, uav_state, valid, disturbance_tilt_pct, override, how, deck_heave)
    elif lost and params.precision is not None:
        mode = _search(params, s, t, uav_state, prediction, disturbance_tilt_pct, override,
                       how)
        if mode == LANDING:  # lost in the final approach, or out of searches
            _landing(params, s, uav_state, valid, disturbance_tilt_pct, override, how,
                     deck_heave)
    elif lost and prediction is not None and prediction[0] > 0.5 and bool(  # trusted
            np.all(np.isfinite(prediction))):
        mode = SCANNING
        override[:] = reacquire_command(params, prediction, uav_state, disturbance_tilt_pct)
        how[:] = SET
    elif lost:
        mode = SCANNING
        override[:] = _scan_command(params, s, t, uav_state, disturbance_tilt_pct)
        how[:] = SET
    elif not valid:
        # A brief dropout: keep flying the PID, which holds its last command (the precision
        # landing its last throttle, as ArduPilot's descent goes on through PLND_TIMEOUT).
        mode = mode if mode != SCANNING else TRACKING
        if params.precision is not None:
            override[THROTTLE] = s.override[THROTTLE] if s.how[THROTTLE] == SET else 0.0
            how[THROTTLE] = SET
    else:
        mode = _track(params, s, t, cue_pose, uav_state, platform_velocity_mps,
                      disturbance_tilt_pct, deck_heave, prediction, platform_motion,
                      override, how)
    s.mode, s.override, s.how = mode, override, how
    return np.asarray(s)


def _note_valid(s: SelectorState, t: float, cue_pose, uav_state, platform_velocity_mps) -> None:
    """Keeps a valid estimate's time, range, image offset and the platform's velocity."""
    uav = UavState(uav_state)
    seen = CuePoseVector(cue_pose)
    s.last_valid_t = t
    s.last_valid_fwd_m = seen.fwd
    s.last_px_offset_x = seen.px_offset_x
    if platform_velocity_mps is not None and seen.filter_active > 0.5 and all(
            math.isfinite(v) for v in platform_velocity_mps):
        c, sn = math.cos(uav.yaw), math.sin(uav.yaw)
        f, left = platform_velocity_mps
        v_world = (c * f - sn * left, sn * f + c * left)
        # Only its speed along the platform's heading (the cue's normal: the UAV's
        # heading plus the relative yaw) is kept, never negative: the tracker's lateral
        # part swings with the UAV's own manoeuvres, and holding a wrong one in a loss
        # flew a UAV 200 m sideways.
        heading = uav.yaw + seen.yaw
        u = (math.cos(heading), math.sin(heading))
        speed = max(0.0, v_world[0] * u[0] + v_world[1] * u[1])
        s.platform_v_W = (speed * u[0], speed * u[1])


def _takeoff(params: ModeParams, s: SelectorState, uav_state, valid: bool,
             disturbance_tilt_pct, override: np.ndarray, how: np.ndarray) -> int:
    """Climbs to the take-off altitude (the override set and s finished while climbing);
    the next mode once there."""
    uav = UavState(uav_state)
    z, vz = uav.z, uav.vz
    error = params.controller.takeoff_altitude_m - z
    if abs(error) <= params.controller.takeoff_tolerance_m and abs(vz) < 0.2:
        return TRACKING if valid else SCANNING
    override[:] = 0.0
    # Hold position over the ground while climbing (only the wind's tilt: at rest).
    override[ROLL] = clip(disturbance_tilt_pct[0], -100, 100)
    override[PITCH] = clip(disturbance_tilt_pct[1], -100, 100)
    override[THROTTLE] = clip(params.controller.takeoff_gain_pct_per_m * error, -100, 100)
    how[:] = SET
    s.mode, s.override, s.how = TAKEOFF, override, how
    return TAKEOFF


def landing_throttle_pct(params: ModeParams, deck_heave) -> float:
    """The descent's throttle: the landing's (the precision landing's: its descent speed to
    the touchdown, as PX4 lands), plus the heave followed's rate."""
    base = params.controller.landing_throttle_pct if params.precision is None \
        else params.precision.descent_throttle_pct
    return clip(base + heave_follow(params, deck_heave)[1], -100, 100)


def _landing(params: ModeParams, s: SelectorState, uav_state, valid: bool,
             disturbance_tilt_pct, override: np.ndarray, how: np.ndarray,
             deck_heave=None) -> None:
    """The latched landing's throttle, and the attitude while blind."""
    uav = UavState(uav_state)
    override[THROTTLE], how[THROTTLE] = landing_throttle_pct(params, deck_heave), SET
    if not valid:
        # Blind for the last centimetres (the cue above the view): keep pace with the
        # platform's last known velocity, as level as that allows (with the thrust cut
        # the attitude hardly matters; in a controlled descent onto a ship, levelling
        # would brake the UAV off the pad), plus the wind's tilt.
        c, sn = math.cos(uav.yaw), math.sin(uav.yaw)
        vx, vy = s.platform_v_W
        roll, pitch = hold_tilt_pct(params, c * vx + sn * vy, -sn * vx + c * vy)
        override[ROLL] = clip(roll + disturbance_tilt_pct[0], -100, 100)
        override[PITCH] = clip(pitch + disturbance_tilt_pct[1], -100, 100)
        override[YAW] = 0.0
        how[:3] = SET


def _scan_command(params: ModeParams, s: SelectorState, t: float, uav_state,
                  disturbance_tilt_pct) -> list:
    """[roll, pitch, yaw, throttle] % while the cue is lost and no prediction is trusted."""
    uav = UavState(uav_state)
    held = t - s.last_valid_t - params.controller.cue_lost_timeout_s
    # Lost in mid-view (a blackout, an occlusion): hold station relative to the platform
    # for scan_hold_s, the cue should be where it was. Lost off the image edge (it slid
    # out while manoeuvring), or after the hold: the paper's stop over the ground and
    # turn towards where it went.
    hold_s = params.controller.scan_hold_s if abs(s.last_px_offset_x) < SCAN_HOLD_MAX_OFFSET \
        else 0.0
    target = s.platform_v_W if held < hold_s else (0.0, 0.0)
    roll, pitch = _brake(params, uav_state, target)
    roll = clip(roll + disturbance_tilt_pct[0], -100, 100)
    pitch = clip(pitch + disturbance_tilt_pct[1], -100, 100)
    speed = math.hypot(uav.vx - target[0], uav.vy - target[1])
    # Turn towards the side of the image where the cue was last seen (positive yaw is to
    # the right), or the configured way if it was near the centre.
    scan = params.controller.scan_yaw_pct
    if abs(s.last_px_offset_x) > 0.05:
        scan = math.copysign(abs(params.controller.scan_yaw_pct), s.last_px_offset_x)
    yaw = scan if speed < params.controller.scan_stopped_speed_mps and held >= hold_s else 0.0
    if s.last_valid_fwd_m < params.controller.scan_backoff_m:
        # Lost from close by (the cue overfills the view or slid off its edge): back
        # away from it, relative to the platform, until it is in view again.
        pitch = clip(pitch + params.controller.scan_backoff_pitch_pct, -100, 100)
    throttle = 0.0  # hold the altitude
    if s.last_valid_fwd_m - params.fwd_setpoint_m < params.controller.lost_climb_range_m:
        # Lost in the final approach: climb clear of the vehicle and the board instead
        # of staying low and blind beside them (on the UAV's own altitude sensing).
        throttle = clip(params.controller.takeoff_gain_pct_per_m
                        * (params.controller.lost_climb_altitude_m - uav.z),
                        -100, 100)
    return [roll, pitch, yaw, throttle]


def _track(params: ModeParams, s: SelectorState, t: float, cue_pose, uav_state,
           platform_velocity_mps, disturbance_tilt_pct, deck_heave, prediction,
           platform_motion, override: np.ndarray, how: np.ndarray) -> int:
    """A valid estimate, not latched: tracking (directional while far or unfiltered),
    collision or escape, and the landing's decision. Returns the mode."""
    if math.isnan(s.tracking_start_t):
        s.tracking_start_t = t
    mode = TRACKING
    seen = CuePoseVector(cue_pose)
    fwd_error = seen.fwd - params.fwd_setpoint_m
    side_error = seen.side
    filter_active = seen.filter_active > 0.5
    if not filter_active or seen.fwd > params.controller.directional_range_m:
        mode = DIRECTIONAL
        _directional(params, cue_pose, disturbance_tilt_pct, prediction, override, how)
    escaping = _escape(params, s, cue_pose, uav_state, platform_motion)
    if escaping:
        mode = COLLISION
        override[PITCH], how[PITCH] = -100.0, SET
        override[THROTTLE] = escape_throttle_pct(params.escape, seen.vert)
        how[THROTTLE] = SET
    elif fwd_error < -params.controller.collision_margin_m and not (
            params.precision is not None and params.precision.clear_of_board(seen.vert)):
        mode = COLLISION
        # Pitch back relative to the pitch that keeps pace with the platform (at rest,
        # the paper's -10 %): an absolute -10 % at speed is a violent brake.
        hold = 0.0
        if not math.isnan(s.previous_fwd_error_m):
            fwd_rate = (fwd_error - s.previous_fwd_error_m) / params.period_s
            side_rate = (side_error - s.previous_side_error_m) / params.period_s
            hold = hold_tilt_pct(params, *platform_velocity(uav_state, fwd_rate,
                                                            side_rate))[1]
        # A command, so within [-100, 100] % like every other.
        override[PITCH] = clip(hold + params.controller.collision_pitch_pct, -100, 100)
        how[PITCH] = AT_MOST
    if params.precision is not None:
        landing = _precision_track(params, s, t, fwd_error, side_error, filter_active,
                                   escaping, seen.vert, override, how)
    else:
        landing = _landing_decided(params, s, t, fwd_error, side_error, filter_active,
                                   escaping, cue_pose, uav_state, platform_velocity_mps,
                                   deck_heave, prediction)
    if landing:
        mode = LANDING
        s.landing_latched = 1.0
        override[THROTTLE], how[THROTTLE] = landing_throttle_pct(params, deck_heave), SET
    s.previous_fwd_error_m, s.previous_side_error_m = fwd_error, side_error
    return mode


def _precision_track(params: ModeParams, s: SelectorState, t: float, fwd_error: float,
                     side_error: float, filter_active: bool, escaping: bool, vert: float,
                     override: np.ndarray, how: np.ndarray) -> bool:
    """The precision landing with the marker in view (:mod:`.precision_landing`): the
    throttle that holds or descends (unless escaping), and whether to latch the landing.
    Keeps the threshold's time (the paper's box, as for its guidance)."""
    p = params.precision
    if filter_active and math.isnan(s.threshold_t) and abs(fwd_error) <= params.threshold_m \
            and abs(side_error) <= params.threshold_m:
        s.threshold_t = t
    height = p.height_m(vert)
    s.last_height_m = height
    decision = precision.tracking_decision(p, math.hypot(fwd_error, side_error), height,
                                           filter_active, s.descending > 0.5)
    if escaping:
        return False
    if decision == precision.LAND:
        return True
    s.descending = float(s.descending > 0.5 or decision == precision.DESCEND)
    override[THROTTLE] = precision.tracking_throttle_pct(p, decision, height)
    how[THROTTLE] = SET
    return False


def _search(params: ModeParams, s: SelectorState, t: float, uav_state, prediction,
            disturbance_tilt_pct, override: np.ndarray, how: np.ndarray) -> int:
    """The precision landing with the marker lost: climb and search over the platform's
    last known course (or above the pad the filter predicts), or latch a blind landing
    (lost in the final approach, or out of searches). Returns the mode."""
    p = params.precision
    decision, s.search_start_t, searches = precision.search_decision(
        p, t, s.last_height_m, s.search_start_t, int(s.searches))
    s.searches = searches
    s.descending = 0.0  # a search ends the descent: the approach again once found
    if decision == precision.LAND_BLIND:
        s.landing_latched = 1.0
        return LANDING
    if prediction is not None and prediction[0] > 0.5 and bool(np.all(np.isfinite(prediction))):
        override[:] = reacquire_command(params, prediction, uav_state, disturbance_tilt_pct,
                                        standoff_m=params.fwd_setpoint_m)
    else:
        roll, pitch = _brake(params, uav_state, s.platform_v_W)
        override[:] = [clip(roll + disturbance_tilt_pct[0], -100, 100),
                       clip(pitch + disturbance_tilt_pct[1], -100, 100), 0.0, 0.0]
    override[THROTTLE] = precision.search_throttle_pct(p, float(UavState(uav_state).z))
    how[:] = SET
    return SCANNING


def _directional(params: ModeParams, cue_pose, disturbance_tilt_pct, prediction,
                 override: np.ndarray, how: np.ndarray) -> None:
    """The paper's directional mode: a fixed roll towards the cue's side of the image."""
    estimate = CuePoseVector(cue_pose)
    offset = estimate.px_offset_x
    roll = 0.0
    if abs(offset) > params.controller.directional_offset_fraction:
        roll = math.copysign(params.controller.directional_roll_pct, offset)
    # (plus the wind's tilt: a fixed roll alone drifts off in a crosswind)
    roll = clip(roll + disturbance_tilt_pct[0], -100, 100)
    # Yaw 0 (the paper's); with the relative-state filter, turned to keep the cue
    # in the middle of the view, which a turning platform otherwise leaves.
    yaw = 0.0 if prediction is None else keep_in_view_yaw_pct(
        params, estimate.fwd, estimate.side, estimate.yaw)
    override[ROLL], override[YAW] = roll, yaw
    how[ROLL] = how[YAW] = SET


def _landing_decided(params: ModeParams, s: SelectorState, t: float, fwd_error: float,
                     side_error: float, filter_active: bool, escaping: bool, cue_pose,
                     uav_state, platform_velocity_mps, deck_heave, prediction) -> bool:
    """Whether to latch the landing now: the touchdown predicted inside the box for the
    dwell (and the deck quiet, and the descent's predicted closing inside the window).
    Keeps the threshold's and the dwell's times in s."""
    inside = abs(fwd_error) <= params.threshold_m and abs(side_error) <= params.threshold_m
    if filter_active and inside and math.isnan(s.threshold_t):
        s.threshold_t = t  # The paper's "time to achieve the landing threshold".
    predicted_inside = filter_active and inside and not escaping and \
        _touchdown_predicted_inside(
        params, fwd_error, side_error, s.previous_fwd_error_m, s.previous_side_error_m, uav_state,
        t - s.threshold_t, platform_velocity_mps,
        # (On a deck the rates are the mean course's.)
        CuePrediction(prediction).sigmas if prediction is not None
        and len(prediction) == CuePrediction.size and deck_heave is None else None)
    if not predicted_inside:
        s.inside_since_t = math.nan
    elif math.isnan(s.inside_since_t):
        s.inside_since_t = t
    dwell_s = params.controller.landing_dwell_s
    return bool(predicted_inside and t - s.inside_since_t >= dwell_s - 1e-9
                and deck_quiet(params, deck_heave)
                and window_open(params, cue_pose, uav_state, deck_heave))


def touchdown_closing_mps(params: ModeParams, cue_pose, uav_state, deck_heave
                          ) -> tuple[float, float]:
    """(the UAV's underside above the deck from the estimate (m), the closing speed (m/s) of
    the touchdown a descent from now would make, NaN past the prediction's horizon or
    without a descent model or heave)."""
    gap = params.hover_gap_m + float(CuePoseVector(cue_pose).vert) - params.vert_setpoint_m
    if params.descent is None or deck_heave is None or not np.all(np.isfinite(deck_heave)):
        return gap, math.nan
    heave = DeckHeave(deck_heave)
    _, closing = predicted_touchdown(params.descent, gap, float(UavState(uav_state).vz),
                                     float(heave.height_m), float(heave.rate_mps))
    return gap, closing


def window_open(params: ModeParams, cue_pose, uav_state, deck_heave) -> bool:
    """Whether a descent started now touches down closing at most waveoff_closing_mps
    (always, without the window; never while the heave is unknown)."""
    if params.descent is None:
        return True
    _, closing = touchdown_closing_mps(params, cue_pose, uav_state, deck_heave)
    return bool(closing <= params.controller.waveoff_closing_mps)


def _wave_off(params: ModeParams, s: SelectorState, cue_pose, uav_state, deck_heave) -> None:
    """Waves the latched descent off (back to tracking, which climbs to the hover, and the
    dwell held again) while it is above the commit gap and its touchdown is predicted to
    close faster than the window allows. As a helicopter's deck landing does: the deck's
    motion is judged until the last moment the UAV can still climb away from it."""
    if params.descent is None:
        return
    gap, closing = touchdown_closing_mps(params, cue_pose, uav_state, deck_heave)
    if gap > params.controller.waveoff_commit_gap_m and \
            closing > params.controller.waveoff_closing_mps:
        s.landing_latched = 0.0
        s.inside_since_t = math.nan
        s.waveoffs += 1.0


def _escape(params: ModeParams, s: SelectorState, cue_pose, uav_state, platform_motion) -> bool:
    """Whether to escape a braking platform this tick (updating the latch in s): while the
    predicted least gap is under the margin, and after it while the board still closes."""
    if params.escape is None or platform_motion is None:
        s.escaping = 0.0
        return False
    forward = body_velocity(uav_state)[0]
    if must_escape(params.escape, CuePoseVector(cue_pose).fwd, platform_motion, forward,
                   float(UavState(uav_state).pitch)):
        s.escaping = 1.0
    elif s.escaping > 0.5 and not float(PlatformMotion(platform_motion).relative_v_forward) < 0.0:
        s.escaping = 0.0  # no longer closing
    return bool(s.escaping > 0.5)


def deck_quiet(params: ModeParams, deck_heave) -> bool:
    """Whether the deck is in a lull where the cue stands: its height within
    landing_quiet_heave_m of its mean and moving slower than landing_quiet_rate_mps (always,
    with landing_quiet_heave_m 0). Unknown (None, NaN) is not quiet."""
    if params.quiet_heave_m <= 0:
        return True
    if deck_heave is None or not np.all(np.isfinite(deck_heave)):
        return False
    heave = DeckHeave(deck_heave)
    return (abs(heave.height_m) <= params.quiet_heave_m
            and abs(heave.rate_mps) <= params.controller.landing_quiet_rate_mps)


def heave_follow(params: ModeParams, deck_heave) -> tuple[float, float]:
    """(vertical setpoint offset (m), throttle feedforward (%)) that fly
    ``heave_follow_fraction`` of the deck's heave (the cue's height above its mean and its
    rate): the setpoint moves with it and its rate is fed forward as the autopilot's
    vertical speed. Zero without the fraction or while the heave is unknown."""
    f = params.controller.heave_follow_fraction
    if f <= 0 or deck_heave is None or not np.all(np.isfinite(deck_heave)):
        return 0.0, 0.0
    heave = DeckHeave(deck_heave)
    return f * float(heave.height_m), \
        100.0 * f * float(heave.rate_mps) / params.max_vertical_speed_mps


def heave_follow_accel_mps2(params: ModeParams, deck_heave) -> float:
    """The vertical acceleration (m/s^2, up) that riding the heave asks of the UAV: the
    fraction of the heave resonator's expected acceleration, -w^2 z - 2 zeta w v."""
    f = params.controller.heave_follow_fraction
    if f <= 0 or deck_heave is None or not np.all(np.isfinite(deck_heave)):
        return 0.0
    heave = DeckHeave(deck_heave)
    w = 2.0 * math.pi / params.wave_period_s
    return -f * (w * w * float(heave.height_m) + 2.0 * params.wave_damping * w
                 * float(heave.rate_mps))


def tilt_under_vertical_accel_pct(params: ModeParams, tilt_pct: float,
                                  accel_up_mps2: float) -> float:
    """The tilt (%) that gives the horizontal acceleration tilt_pct gives in level flight
    (g tan theta) while the thrust also accelerates the UAV up at accel_up_mps2: an attitude
    autopilot's thrust is (g + a) / cos theta, so its horizontal part is (g + a) tan theta."""
    if accel_up_mps2 == 0.0:
        return tilt_pct
    theta = tilt_pct / 100.0 * params.max_tilt_rad
    ratio = GRAVITY_MPS2 / max(GRAVITY_MPS2 + accel_up_mps2, 0.5 * GRAVITY_MPS2)
    return clip(100.0 * math.atan(math.tan(theta) * ratio) / params.max_tilt_rad, -100, 100)


def body_velocity(uav_state) -> tuple[float, float]:
    """The UAV's own horizontal velocity along its heading: (forward, left), m/s."""
    uav = UavState(uav_state)
    yaw = uav.yaw
    vx, vy = uav.vx, uav.vy
    return (math.cos(yaw) * vx + math.sin(yaw) * vy, -math.sin(yaw) * vx + math.cos(yaw) * vy)


def platform_velocity(uav_state, fwd_rate: float, side_rate: float) -> tuple[float, float]:
    """The platform's velocity in the UAV's heading frame (forward, left), from the UAV's own
    velocity and the rates of the cue's forward and side distances (side is to the right)."""
    forward, left = body_velocity(uav_state)
    return forward + fwd_rate, left - side_rate


def hold_tilt_pct(params: ModeParams, forward_mps: float, left_mps: float) -> tuple[float, float]:
    """(roll, pitch) % whose tilt balances the drag at this velocity (times the configured
    fraction): what flying alongside a platform at that velocity takes."""
    if params.controller.drag_feedforward_fraction == 0:
        return 0.0, 0.0
    speed = math.hypot(forward_mps, left_mps)
    per_speed = (params.drag_linear + params.drag_quadratic * speed) / (params.mass_kg
                                                                        * GRAVITY_MPS2)
    k = params.controller.drag_feedforward_fraction * 100.0 / params.max_tilt_rad
    # Forward motion needs nose down (+pitch); leftward motion needs roll left (-roll). Past
    # the top speed no command holds the pace: the hold saturates at the full command.
    roll = clip(-k * math.atan(per_speed * left_mps), -100.0, 100.0)
    pitch = clip(k * math.atan(per_speed * forward_mps), -100.0, 100.0)
    return roll, pitch


def fall_back_m(params: ModeParams, uav_state) -> float:
    """How far the UAV drops back relative to the platform while it falls onto the pad with
    the thrust cut: only drag acts, (drag / m) t_fall^2 / 2 at its own airspeed."""
    uav = UavState(uav_state)
    speed = math.hypot(uav.vx, uav.vy)
    drag_accel = (params.drag_linear * speed + params.drag_quadratic * speed**2) / params.mass_kg
    return drag_accel * params.fall_back_s2


def predicted_fraction(params: ModeParams, since_threshold_s: float) -> float:
    """The fraction of the box the predicted touchdown must be inside: landing_predicted_
    fraction when the box is first reached, growing linearly to landing_predicted_max_
    fraction over landing_predicted_relax_s (0: never), so noise at speed cannot hold the
    landing off, while the predicted point's own error still has room inside the box."""
    f = params.controller.landing_predicted_fraction
    if params.controller.landing_predicted_relax_s <= 0 or not since_threshold_s > 0:
        return f
    ramp = min(1.0, since_threshold_s / params.controller.landing_predicted_relax_s)
    return f + (params.controller.landing_predicted_max_fraction - f) * ramp


def _touchdown_predicted_inside(params: ModeParams, fwd_error, side_error, prev_fwd,
                                prev_side, uav_state, since_threshold_s: float = 0.0,
                                platform_velocity_mps=None,
                                rate_sigma_mps=None) -> bool:
    """Whether the touchdown point, predicted the estimate's age (one frame of latency in
    the paper's chain, none with the relative-state estimator) plus the fall ahead, is
    inside predicted_fraction() of the threshold. While the thrust is cut only drag acts,
    so the UAV falls back relative to the platform by (drag / m) t^2 / 2. The forward rate is
    the difference of the last two estimates; the side rate is the UAV's own (fast, now) minus
    the platform's lateral velocity when it is estimated: the difference of two estimates is
    noisy (5 mm of estimate noise is 0.05 m/s of rate, 1-3 cm of predicted point), and
    sideways the platform hardly accelerates. Forward it does (0 to 8.5 m/s at 1 m/s^2),
    and an estimated velocity overshoots for a second after the acceleration ends (an
    alpha-beta tracker's by up to 0.4 m/s: touchdowns 5-13 cm ahead of the prediction).
    rate_sigma_mps (the relative-state filter's spread of the forward and side rates,
    m/s): the predicted point must be inside by its extrapolation's spread, lead x sigma,
    so that one tick of velocity noise cannot latch a landing at the box's edge (at
    8.5 m/s the filter's cross velocity is uncertain by about 0.1 m/s)."""
    if params.controller.landing_predicted_fraction <= 0:
        return True
    if math.isnan(prev_fwd):
        return False  # Need a rate first.
    lead = params.estimate_age_s + params.fall_time_s
    fwd_rate = (fwd_error - prev_fwd) / params.period_s
    side_rate = (side_error - prev_side) / params.period_s
    if platform_velocity_mps is not None and np.all(np.isfinite(platform_velocity_mps)):
        side_rate = body_velocity(uav_state)[1] - float(platform_velocity_mps[1])
    fall_back = fall_back_m(params, uav_state)
    predicted_fwd = fwd_error + fwd_rate * lead + fall_back
    predicted_side = side_error + side_rate * lead
    limit = predicted_fraction(params, since_threshold_s) * params.threshold_m
    margin_fwd = margin_side = 0.0
    if rate_sigma_mps is not None and np.all(np.isfinite(rate_sigma_mps)):
        margin_fwd, margin_side = (lead * float(v) for v in rate_sigma_mps)
    return abs(predicted_fwd) + margin_fwd <= limit and abs(predicted_side) + margin_side \
        <= limit


def overridden_axes(state: np.ndarray, pid_command: np.ndarray) -> np.ndarray:
    """For each axis on which the selector flies something else than the PID's command: 1
    where it replaces it, 2 where it caps it (AT_MOST, the PID's command above the cap);
    0 elsewhere."""
    view = SelectorState(state)
    override, how = view.override, view.how
    capped = (how == AT_MOST) & (pid_command > override)
    return np.where(how == SET, 1.0, np.where(capped, 2.0, 0.0))


def combine(state: np.ndarray, pid_command: np.ndarray) -> np.ndarray:
    """The command flown: the PID's, with the selector's overrides applied. A non-finite
    PID command (a controller plugged in may send one) is flown as 0 %: level, no yaw, hold
    the altitude; the autopilot never sees a NaN."""
    view = SelectorState(state)
    override, how = view.override, view.how
    out = np.asarray(pid_command, float).copy()
    out = np.where(np.isfinite(out), out, 0.0)
    out = np.where(how == SET, override, out)
    return np.where(how == AT_MOST, np.minimum(out, override), out)
