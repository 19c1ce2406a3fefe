"""The relative-state extended Kalman filter, pure numpy (no Drake): the platform's cue
relative to the UAV, propagated on the UAV's own odometry and corrected by camera frames at
the instant each was captured.

Why an EKF: the platform's motion (constant turn rate) and the camera's measurement (the
cue's distances in its own, turning frame) are smooth nonlinear functions, mildly so over
one 0.1 s step, and the filter must be linearized with the loop anyway (at steady state it
is a linear filter); an unscented filter would cost 25 sigma points a step for no gain at
this curvature, a linear one cannot hold a heading.

State ``x`` (STATE_FIELDS), in the odometry frame O (the UAV's own: its heading's drift
turns it, which the relative quantities do not feel):

- ``rel_x, rel_y, rel_z`` (m): the cue's origin relative to the UAV's centre;
- ``speed`` (m/s) along the platform's heading, ``accel`` (m/s^2, a Singer process),
  ``heading`` (rad, the cue normal's), ``turn_rate`` (rad/s): the platform's
  constant-turn-rate model;
- ``platform_vz`` (m/s): the cue's vertical velocity (a ship's heave; a Gauss-Markov
  process);
- ``uav_vx, uav_vy`` (m/s): the UAV's velocity, driven by the acceleration its attitude
  and drag give (:func:`model_acceleration`) plus ``dist_x, dist_y`` (m/s^2, a random walk:
  the wind's push), and measured by the odometry every tick: the wind's estimate, in the
  same filter as the platform's;
- ``wave_x, wave_y, wave_z`` (m), ``wave_vx, wave_vy, wave_vz`` (m/s): on a moving deck, the
  cue's oscillation about its mean course (:mod:`drake_landing.estimation.deck_wave`), so
  that the filter's platform states are the mean course the controllers fly; zero, and
  not estimated, elsewhere.

A camera frame measures ``[fwd, side, vert, yaw]`` (:mod:`drake_landing.cue_pose.layout`)
from the camera at the UAV's position and heading at its capture. Its noise is modelled in
range, bearing and board yaw and mapped to those four (:func:`measurement_noise`), so the
filter knows that a yaw error moves the side distance with it.

Delayed fusion (ArduPilot's ``AC_PrecLand`` with ``PLND_LAG``, here exact): the filter keeps
``history`` rows of its posterior, the odometry and the frames fused at each of the last
ticks (:data:`ROW_SIZE`); a frame captured k ticks ago is fused at its row and the filter
is re-propagated through the stored odometry to now (:func:`step`).

Gating: a frame is fused if its normalized innovation squared is within ``gate_nis``; its
mirror (the planar ambiguity's other branch: the same line of sight, the board's angle to
it reversed, :func:`mirrored`) is fused instead if it is inside the gate when the frame is
not, or nearer the prediction by ``mirror_margin_nis``; else the frame is refused. After
``reset_after`` refusals in a row the filter restarts on the frame
(:func:`~drake_landing.estimation.camera_noise.restart_branch`). A frame re-acquiring the
cue after a loss that the prediction no longer bounds starts a tentative track, not flown
until ``confirm_frames`` frames in a row agree on their own branch.

Size: the history rows' layout and :func:`step`, the one function that walks them, stay in
one module with the model they store, so that the layout is read where it is used.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from drake_landing.common import compiled
from drake_landing.common.named_vector import named_vector
from drake_landing.estimation.camera_noise import (
    mirrored,
    restart_branch,
    wrap,
)
from drake_landing.estimation.deck_wave import resonator, wave_covariance
from drake_landing.estimation.settings import KalmanConfig
from drake_landing.vehicle.dynamics import horizontal_acceleration
from drake_landing.vehicle.vectors import Odometry

STATE_FIELDS = ("rel_x", "rel_y", "rel_z", "speed", "accel", "heading", "turn_rate",
                "platform_vz", "uav_vx", "uav_vy", "dist_x", "dist_y",
                "wave_x", "wave_y", "wave_z", "wave_vx", "wave_vy", "wave_vz")
N = len(STATE_FIELDS)
X = {name: i for i, name in enumerate(STATE_FIELDS)}
RX, RY, RZ, SPEED, ACCEL, HEADING, TURN, PVZ, UVX, UVY, DX, DY, WX, WY, WZ, WVX, WVY, WVZ = \
    range(N)
RELATIVE = slice(0, 8)  # the platform's part (unknown until the first frame)
WAVE = slice(WX, WVZ + 1)

# Odometry as the filter reads it (drake_landing.vehicle.odometry): [roll, pitch, yaw (rad),
# vx, vy, vz (m/s, frame O), altitude (m)].

# A history row, one a tick: its tick, the posterior x and P (flat), the input held over
# the next period (the UAV's model acceleration, its climb rate), the odometry fused (its
# velocity, heading), whether a frame was fused here and that frame.
HistoryRow = named_vector("HistoryRow", [
    "tick", ("x", STATE_FIELDS), ("P", N * N), ("u", ("amx", "amy", "uav_vz")),
    ("odometry", ("vx", "vy", "yaw")), "has_z", ("z", ("fwd", "side", "vert", "yaw"))])
ROW_SIZE = HistoryRow.size
_TICK_COLUMN = HistoryRow.index_of("tick")
# The filter's bookkeeping after the rows.
FilterMeta = named_vector("FilterMeta", [
    "initialized", "refused_in_a_row", "fused_count", "last_arrival_tick",
    "last_capture_tick", "newest_tick", "tentative_frames"])  # 0: confirmed
META_SIZE = FilterMeta.size


@dataclass(frozen=True)
class KfParams:
    """The filter's model: the scenario's ``kalman`` section as it is (see
    :class:`drake_landing.estimation.settings.KalmanConfig`), and what it takes from the
    UAV, camera, cue, odometry and platform."""
    period_s: float
    camera_forward_m: float
    camera_up_m: float
    drag_linear: float  # N/(m/s), the UAV's drag model
    drag_quadratic: float
    mass_kg: float
    cue_ahead_m: float = 0.0  # the cue's origin ahead of the platform's turning point
    # Not in the hash (a section is mutable), in the comparison.
    kalman: KalmanConfig = field(default_factory=KalmanConfig, hash=False)
    # The correlation times of the platform's mean course: the kalman section's, or on a
    # deck the controller's deck filters' (deck_model).
    course_accel_time_s: float = 1.0
    course_vertical_time_s: float = 1.0
    odometry_velocity_sigma_mps: float = 0.05
    odometry_yaw_sigma_rad: float = math.radians(0.5)  # the heading the frame is read at
    history: int = 25  # rows (ticks) of history
    # The deck's oscillation (deck_wave): period (s, 0: none), spreads (m, 0: an axis not
    # modelled); its damping is the kalman section's deck_damping.
    wave_period_s: float = 0.0
    wave_horizontal_sigma_m: float = 0.0
    wave_vertical_sigma_m: float = 0.0

    def wave_sigma(self) -> tuple[float, float, float]:
        """The wave's stationary spread per axis (x, y, z of frame O; 0: not modelled)."""
        on = self.wave_period_s > 0
        h, v = (self.wave_horizontal_sigma_m, self.wave_vertical_sigma_m) if on else (0, 0)
        return float(h), float(h), float(v)

    def state_size(self) -> int:
        """The length of the flat filter state (rows and bookkeeping)."""
        return self.history * ROW_SIZE + META_SIZE


def model_acceleration(params: KfParams, odometry) -> np.ndarray:
    """The UAV's horizontal acceleration (frame O, m/s^2) that its odometry's attitude and
    still-air drag give (:func:`drake_landing.vehicle.dynamics.horizontal_acceleration`)."""
    o = Odometry(odometry)
    return horizontal_acceleration(o.roll, o.pitch, o.yaw, o.v, params.drag_linear,
                                   params.drag_quadratic, params.mass_kg)


_kernel = compiled.load("drake_landing.estimation.relative_state_kernel")


@functools.lru_cache(maxsize=64)
def kernel_params(params: KfParams) -> np.ndarray:
    """The compiled kernel's ``params`` of a filter model (its wave resonators over a
    period included)."""
    waves = [resonator(params.wave_period_s, params.kalman.deck_damping, sigma, params.period_s)
             if sigma > 0 else None for sigma in params.wave_sigma()]
    p, k = params, params.kalman
    packed = _kernel.pack_params(
        p.period_s, p.camera_forward_m, p.camera_up_m, p.cue_ahead_m, k.accel_sigma_mps2,
        p.course_accel_time_s, k.turn_rate_sigma_rad_s, k.turn_time_s,
        k.heading_sigma_rad_per_sqrt_s, k.vertical_sigma_mps, p.course_vertical_time_s,
        k.uav_accel_sigma_mps2, k.disturbance_sigma_mps2_per_sqrt_s,
        p.odometry_velocity_sigma_mps, k.range_noise_m, k.range_noise_per_m2,
        k.bearing_noise_rad, k.vert_noise_m, k.vert_noise_per_m2,
        math.radians(k.yaw_noise_deg), math.radians(k.yaw_noise_deg_per_m),
        p.odometry_yaw_sigma_rad, waves)
    return packed


def _work() -> np.ndarray:
    return np.empty((3 * N + 8, N))


def _vector(v) -> np.ndarray:
    return np.ascontiguousarray(v, dtype=float)


def propagate(params: KfParams, x: np.ndarray, P: np.ndarray, u) -> tuple[np.ndarray,
                                                                          np.ndarray]:
    """One period's prediction. u: [amx, amy (the UAV's model acceleration, frame O),
    vz (the UAV's climb rate from its odometry)] held over the period (the kernel's
    equations)."""
    x_out, P_out = np.empty(N), np.empty((N, N))
    _kernel.propagate(kernel_params(params), _vector(x), _vector(P), _vector(u), x_out,
                      P_out, _work())
    return x_out, P_out


def measure(params: KfParams, x: np.ndarray, uav_yaw: float, wave: bool = True
            ) -> tuple[np.ndarray, np.ndarray]:
    """(the predicted [fwd, side, vert, yaw] of a frame taken at uav_yaw, its Jacobian H):
    of the cue where it is (wave) or on its mean course (not wave: what the controllers
    fly on a deck). The kernel's equations."""
    z, H = np.empty(4), np.empty((4, N))
    _kernel.measure(kernel_params(params), _vector(x), float(uav_yaw), bool(wave), z, H)
    return z, H


def measurement_noise(params: KfParams, z) -> np.ndarray:
    """R (4 x 4) of a measured [fwd, side, vert, yaw]: independent errors in range r,
    bearing, vertical and the board's yaw, through fwd = r cos(phi), side = r sin(phi), with
    phi the board normal's angle to the line of sight (phi = board yaw - bearing), plus the
    odometry heading's noise on the yaw. The kernel's equations."""
    R = np.empty((4, 4))
    _kernel.measurement_noise(kernel_params(params), _vector(z), R)
    return R


def pad_measurement_noise(params: KfParams, z, cue_height_m: float) -> np.ndarray:
    """R (4 x 4) of a pad marker's [fwd, side, vert, yaw] (guidance.kind fused): seen from
    the camera's height above the pad, cue_height_m + vert, independent horizontal, height
    and yaw errors (the kalman section's pad_* noise)."""
    k = params.kalman
    h = max(cue_height_m + float(z[2]), 0.0)
    s_h = k.pad_horizontal_noise_m + k.pad_horizontal_noise_per_m * h
    s_v = k.pad_height_noise_m + k.pad_height_noise_per_m2 * h * h
    s_y = math.radians(k.pad_yaw_noise_deg)
    return np.diag([s_h ** 2, s_h ** 2, s_v ** 2, s_y ** 2])


def moved_frame(z, forward_m: float) -> np.ndarray:
    """A frame [fwd, side, vert, yaw] as a camera forward_m further ahead along its heading
    would take it (the fused guidance's pad camera seen from the board camera's place)."""
    fwd, side, vert, yaw = (float(v) for v in z)
    return np.array([fwd - forward_m * math.cos(yaw), side - forward_m * math.sin(yaw), vert,
                     yaw])


def fuse_frames(params: KfParams, board_z, pad_z, cue_height_m: float) -> np.ndarray:
    """One frame from the board's and the pad marker's of the same instant, each weighed by
    its measurement covariance (measurement_noise, pad_measurement_noise): the information
    form, (R_b^-1 + R_p^-1)^-1 (R_b^-1 z_b + R_p^-1 z_p), the yaws unwrapped together."""
    z_b = np.asarray(board_z, float)
    z_p = np.asarray(pad_z, float).copy()
    z_p[3] = z_b[3] + wrap(z_p[3] - z_b[3])
    W_b = np.linalg.inv(measurement_noise(params, z_b))
    W_p = np.linalg.inv(pad_measurement_noise(params, z_p, cue_height_m))
    return np.linalg.solve(W_b + W_p, W_b @ z_b + W_p @ z_p)


def innovation(params: KfParams, x, P, z, uav_yaw):
    """(innovation, S, H, nis) of a measurement against the prediction (the kernel's
    equations)."""
    nu, S, H = np.empty(4), np.empty((4, 4)), np.empty((4, N))
    nis = _kernel.innovation(kernel_params(params), _vector(x), _vector(P), _vector(z),
                             float(uav_yaw), nu, S, H, _work())
    return nu, S, H, float(nis)


def kalman_update(x, P, nu, S, H) -> tuple[np.ndarray, np.ndarray]:
    """The Kalman update in Joseph form (keeps P symmetric and positive): the kernel's."""
    H = _vector(H)
    x_out, P_out = np.empty(N), np.empty((N, N))
    if not _kernel.kalman_update(_vector(x), _vector(P), _vector(nu), _vector(S), H,
                                 H.shape[0], x_out, P_out, _work()):
        raise np.linalg.LinAlgError("Singular matrix")
    return x_out, P_out


def odometry_update(params: KfParams, x, P, velocity_O) -> tuple[np.ndarray, np.ndarray]:
    """Fuses the odometry's horizontal velocity velocity_O = (vx, vy, ...) (frame O)."""
    H = np.zeros((2, N))
    H[0, UVX] = H[1, UVY] = 1.0
    vx, vy = velocity_O[0], velocity_O[1]
    nu = np.array([vx - x[UVX], vy - x[UVY]])
    S = H @ P @ H.T + np.eye(2) * params.odometry_velocity_sigma_mps ** 2
    return kalman_update(x, P, nu, S, H)


def initial_covariance(params: KfParams) -> np.ndarray:
    """P before the platform is seen: its part unknown (large), the UAV's velocity known
    from the first odometry, the wind unknown, the deck's wave at its stationary spread."""
    sigma = np.array([10, 10, 10, 3.0, 1.0, math.pi, 0.3, 0.3, 0.1, 0.1, 1.0, 1.0])
    P = np.zeros((N, N))
    P[:DY + 1, :DY + 1] = np.diag(sigma ** 2)
    P[WAVE, WAVE] = wave_covariance(params.wave_period_s, params.wave_sigma())
    return P


# The spread of the platform's motion at the first frame: speed, acceleration, turn rate and
# vertical velocity are not measured by one frame.
_FIRST_FRAME_SIGMA = {SPEED: 3.0, ACCEL: 1.0, TURN: 0.3, PVZ: 0.3}


def from_measurement(params: KfParams, x, P, z, uav_yaw) -> tuple[np.ndarray, np.ndarray]:
    """x, P with the platform's position and heading set from one frame (its motion keeps
    its value with the first-frame spread): the start, and the restart after a refusal run."""
    fwd, side, vert, yaw = (float(v) for v in z)
    heading = wrap(uav_yaw + yaw)
    c, s = math.cos(heading), math.sin(heading)
    new = np.asarray(x, float).copy()
    new[RX] = params.camera_forward_m * math.cos(uav_yaw) + fwd * c + side * s
    new[RY] = params.camera_forward_m * math.sin(uav_yaw) + fwd * s - side * c
    new[RZ] = params.camera_up_m - vert
    new[HEADING] = heading
    new[WAVE] = 0.0
    R = measurement_noise(params, z)
    # The four measured states' covariance: the measurement's, through the inverse of measure().
    _, H = measure(params, new, uav_yaw)
    Hm = H[:, [RX, RY, RZ, HEADING]]
    Hinv = np.linalg.inv(Hm)
    newP = np.asarray(P, float).copy()
    for part in (RELATIVE, WAVE):
        newP[part, :] = 0.0
        newP[:, part] = 0.0
    idx = [RX, RY, RZ, HEADING]
    newP[np.ix_(idx, idx)] = Hinv @ R @ Hinv.T
    for i, sigma in _FIRST_FRAME_SIGMA.items():
        newP[i, i] = sigma * sigma
    # On a deck the frame saw the mean course plus an unknown wave (at its stationary
    # spread): the mean is known the less, and anti-correlated with the wave.
    W = wave_covariance(params.wave_period_s, params.wave_sigma())
    newP[WAVE, WAVE] = W
    for axis in range(3):
        var = W[axis, axis]
        newP[RX + axis, RX + axis] += var
        newP[RX + axis, WX + axis] = newP[WX + axis, RX + axis] = -var
    return new, newP


def empty_state(params: KfParams) -> np.ndarray:
    """The flat filter state before the first tick."""
    state = np.zeros(params.state_size())
    rows = state[:params.history * ROW_SIZE].reshape(params.history, ROW_SIZE)
    rows[:, _TICK_COLUMN] = -1.0
    meta = FilterMeta(state[params.history * ROW_SIZE:])
    meta.last_arrival_tick = meta.last_capture_tick = meta.newest_tick = -1e9
    return state


@dataclass
class StepResult:
    """One tick's outcome."""
    state: np.ndarray  # the new flat filter state
    x: np.ndarray  # the posterior now
    P: np.ndarray
    initialized: bool  # the platform has been seen
    fused: bool  # this tick's frame was fused (either branch)
    mirrored: bool  # ... on its mirrored branch
    refused: bool  # this tick's frame was refused by the gate
    nis: float  # the fused or refused frame's normalized innovation squared (NaN: none)
    fused_count: int
    since_fused_s: float  # since the last fused frame arrived (inf: never)
    repeated: bool = False  # this tick was already in: nothing new
    confirmed: bool = True  # not on a tentative track (re-acquired, not yet confirmed)


def _rows(params: KfParams, state: np.ndarray) -> np.ndarray:
    return state[:params.history * ROW_SIZE].reshape(params.history, ROW_SIZE)


def _input(params: KfParams, odometry) -> np.ndarray:
    return np.append(model_acceleration(params, odometry), Odometry(odometry).vz)


def _repeated(params: KfParams, state: np.ndarray, tick: int) -> StepResult:
    # This tick is already in (an output read again after the tick's own update): as is.
    H = params.history
    meta = FilterMeta(state[H * ROW_SIZE:])
    row = HistoryRow(state[(tick % H) * ROW_SIZE:(tick % H + 1) * ROW_SIZE])
    since = (tick - meta.last_arrival_tick) * params.period_s if meta.fused_count > 0 \
        else math.inf
    return StepResult(state=state, x=row.x.copy(), P=row.P.reshape(N, N).copy(),
                      initialized=meta.initialized > 0.5, fused=False, mirrored=False,
                      refused=False, nis=math.nan, fused_count=int(meta.fused_count),
                      since_fused_s=since, repeated=True, confirmed=meta.tentative_frames < 0.5)


def _first_frame(params: KfParams, x_c: np.ndarray, P_c: np.ndarray, z: np.ndarray,
                 yaw_c: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The platform's part started from the first frame: (x, P, the frame's branch)."""
    # No prediction yet to resolve the planar ambiguity with: the branch that has the
    # platform heading nearer the UAV's (it starts behind it, facing its way); both
    # branches see the cue at the same angle off its normal.
    z = min((z, mirrored(z)), key=lambda m: abs(wrap(m[3])))
    x_c, P_c = from_measurement(params, x_c, P_c, z, yaw_c)
    # The platform's speed unknown: start it at the UAV's own along the cue's normal (a
    # UAV keeping pace is the usual start; one at rest gives 0, the prior's mean anyway),
    # so a late first frame is not predicted to now on a platform assumed at rest while
    # the UAV flies at its speed.
    heading = x_c[HEADING]
    x_c[SPEED] = math.cos(heading) * x_c[UVX] + math.sin(heading) * x_c[UVY]
    return x_c, P_c, z


def _gated_frame(params: KfParams, meta: FilterMeta, tick: int, x_c: np.ndarray,
                 P_c: np.ndarray, z: np.ndarray, yaw_c: float):
    """A frame against the prediction at its capture: fused on the branch the gate takes,
    a tentative track started or restarted, or refused. Updates meta's track counters.
    Returns (x, P, the fused branch or None, fused, refused, mirrored, nis)."""
    fused = refused = False
    # Both branches of the planar ambiguity against the prediction: the solved one unless
    # it is outside the gate or the mirror is much nearer (nearly head-on the two differ
    # by noise, and a choice by noise walks the heading off onto the mirror).
    nu, S, Hm, nis = innovation(params, x_c, P_c, z, yaw_c)
    zm = mirrored(z)
    nu_m, S_m, H_m, nis_m = innovation(params, x_c, P_c, zm, yaw_c)
    was_mirrored = False
    if nis_m + params.kalman.mirror_margin_nis < nis or (nis > params.kalman.gate_nis >= nis_m):
        z_best, nu, S, Hm, nis = zm, nu_m, S_m, H_m, nis_m
        was_mirrored = abs(math.atan2(z[1], z[0])) > math.radians(1.0)
    else:
        z_best = z
    used = z_best if nis <= params.kalman.gate_nis else None
    if used is None:
        was_mirrored = False
    tentative = meta.tentative_frames > 0.5
    lost = (tick - meta.last_arrival_tick) * params.period_s > params.kalman.coast_s + 1e-9 \
        and math.sqrt(P_c[RX, RX] + P_c[RY, RY]) > params.kalman.reacquire_sigma_m
    # A tentative track agrees with a frame on the frame's own branch only.
    contradicted = tentative and (used is None or was_mirrored)
    if params.kalman.confirm_frames > 1 and (lost or contradicted):
        # Re-acquired after a loss the prediction no longer bounds (any frame would pass
        # its gate), or a tentative track contradicted: start a tentative track on it.
        pick, was_mirrored = restart_branch(z, x_c[HEADING], P_c[HEADING, HEADING], yaw_c)
        x_c, P_c = from_measurement(params, x_c, P_c, pick, yaw_c)
        used, fused = pick, True
        meta.tentative_frames = 1.0
    elif used is not None:
        x_c, P_c = kalman_update(x_c, P_c, nu, S, Hm)
        fused = True
        if tentative:
            meta.tentative_frames += 1.0
            if meta.tentative_frames >= params.kalman.confirm_frames:
                meta.tentative_frames = 0.0
    else:
        refused = True
        meta.refused_in_a_row += 1
        if meta.refused_in_a_row >= params.kalman.reset_after:
            # The prediction has lost the platform: restart on the frame.
            pick, was_mirrored = restart_branch(z, x_c[HEADING], P_c[HEADING, HEADING],
                                                yaw_c)
            x_c, P_c = from_measurement(params, x_c, P_c, pick, yaw_c)
            used, fused, refused = pick, True, False
            meta.tentative_frames = float(params.kalman.confirm_frames > 1)
    return x_c, P_c, used, fused, refused, was_mirrored, nis


def _repropagate(params: KfParams, rows: np.ndarray, c: int, newest: int) -> None:
    """Re-propagates through the stored odometry from row c to the newest row, re-fusing
    any frame captured after c that arrived earlier."""
    H = params.history
    for k in range(c + 1, newest + 1):
        prev, row = HistoryRow(rows[(k - 1) % H]), HistoryRow(rows[k % H])
        x_k, P_k = propagate(params, prev.x, prev.P.reshape(N, N), prev.u)
        x_k, P_k = odometry_update(params, x_k, P_k, row.odometry)
        if row.has_z > 0.5:
            nu, S, Hm, _ = innovation(params, x_k, P_k, row.z, row.odometry_yaw)
            x_k, P_k = kalman_update(x_k, P_k, nu, S, Hm)
        row.x, row.P = x_k, P_k.ravel()


def step(params: KfParams, state: np.ndarray, tick: int, odometry,
         frame=None, capture_tick: int | None = None) -> StepResult:
    """The filter at tick ``tick``: fuses ``frame`` ([fwd, side, vert, yaw], captured at
    ``capture_tick`` < = tick, or None) at its row, re-propagates to now and fuses this
    tick's odometry. A frame older than the history, or with no odometry row at its
    capture, is refused. (A tick already in returns the state given, not a copy.)"""
    state = np.asarray(state, float)
    H = params.history
    meta = FilterMeta(state[H * ROW_SIZE:])
    newest = int(meta.newest_tick)
    if newest == tick and state[(tick % H) * ROW_SIZE + _TICK_COLUMN] == tick:
        return _repeated(params, state, tick)
    state = state.copy()
    rows = _rows(params, state)
    meta = FilterMeta(state[H * ROW_SIZE:])
    odometry = np.asarray(odometry, float)
    seen = Odometry(odometry)
    odo_row = np.array([seen.vx, seen.vy, seen.yaw])
    fused = refused = was_mirrored = False
    nis = math.nan
    if newest < 0 or rows[newest % H, _TICK_COLUMN] != newest or tick - newest != 1:
        # The first tick (or a gap in the ticks): start the UAV's part from the odometry.
        x = np.zeros(N)
        x[UVX], x[UVY] = seen.vx, seen.vy
        P = initial_covariance(params)
        meta.initialized = 0.0
        rows[:, _TICK_COLUMN] = -1.0
        start = None
    else:
        start = newest
    if frame is not None and capture_tick is not None and start is not None:
        c = int(capture_tick)
        row_c = HistoryRow(rows[c % H])
        if c <= newest and row_c.tick == c and c > newest - H:
            x_c = row_c.x.copy()
            P_c = row_c.P.reshape(N, N).copy()
            z = np.asarray(frame, float)
            if meta.initialized < 0.5:
                x_c, P_c, used = _first_frame(params, x_c, P_c, z, row_c.odometry_yaw)
                meta.initialized, fused = 1.0, True
            else:
                x_c, P_c, used, fused, refused, was_mirrored, nis = _gated_frame(
                    params, meta, tick, x_c, P_c, z, row_c.odometry_yaw)
            if fused:
                meta.refused_in_a_row = 0.0
                meta.fused_count += 1
                meta.last_arrival_tick = tick
                meta.last_capture_tick = max(meta.last_capture_tick, c)
                row_c.x, row_c.P = x_c, P_c.ravel()
                row_c.has_z, row_c.z = 1.0, used
                _repropagate(params, rows, c, newest)
        else:
            refused = True
    if start is not None:
        prev = HistoryRow(rows[start % H])
        x, P = propagate(params, prev.x, prev.P.reshape(N, N), prev.u)
        x, P = odometry_update(params, x, P, odo_row)
    row = HistoryRow(rows[tick % H])
    row.tick = tick
    row.x, row.P = x, P.ravel()
    row.u, row.odometry = _input(params, odometry), odo_row
    row.has_z = 0.0
    meta.newest_tick = tick
    since = (tick - meta.last_arrival_tick) * params.period_s if meta.fused_count > 0 else math.inf
    return StepResult(state=state, x=x, P=P, initialized=meta.initialized > 0.5, fused=fused,
                      mirrored=was_mirrored, refused=refused, nis=nis,
                      fused_count=int(meta.fused_count), since_fused_s=since,
                      confirmed=meta.tentative_frames < 0.5)
