"""Frequency-domain analysis of the landing loop, per axis, gain-schedule level and operating
point (compute only; :mod:`drake_landing.loop.plots` draws; the linear model against the full
diagram is :mod:`drake_landing.loop.steps`).

Per axis the loop of the paper's chain (``estimator.filter: moving_average``) is, at the
0.1 s outer-loop period T::

    setpoint_offset r ─► m = h_pos F(z) z^-1 pos + h_vel vel,  e = m + s_r r
    u = (kp + ki T z / (z - 1)) e + kd D(z) m + G_v vel   (the ScheduledPid, one level)
    [pos, vel] = P(z) u                      (the UAV, zero-order hold of u)

- P(z): the Drake ``UavPlant`` + ``Autopilot`` diagram linearized with
  ``pydrake.systems.primitives.Linearize`` about hover or steady forward flight at the
  platform's speed (the trim that holds it: pitch against drag), the axis's command to its
  position and velocity, discretized with a zero-order hold at T;
- z^-1: one sample of vision latency (the PID at t_k flies the estimate of the frame at
  t_(k-1)); F(z): the estimator's moving-window filter, an N-tap FIR (its least-squares
  trend evaluated at the newest sample; the plain mean with ``filter_trend: false``);
- C(z) = kp + ki T z / (z - 1), with the derivative kd (z - 1) / (T z) on the measured
  error m (a moved setpoint enters P and I only), as ``pid_step`` computes it; G_v the
  linearized drag feedforward of the UAV's own velocity and h_vel the landing aim point's
  lead, all obtained by differentiating the package's own functions (``errors``,
  ``drag_feedforward``) and the cue geometry (``relative_pose``), not retyped here.

The loop transfer is broken at the plant input: L = -(dU_out / dU_in), so that the usual
negative-feedback margins apply. Not modelled (they are off, or constant, about the
operating point): saturation, outlier rejection, level switching and its transfer offset,
the integration gate, the yaw prior of the level solve, the yaw level-1 slow-down of pitch
and roll (taken as 1), and cross-coupling between axes.

With ``estimator.filter: kalman`` (the default) F(z) z^-1 and the feedforwards are the
relative-state filter instead (:func:`kalman_linear`, :func:`kalman_controller_ss`): its
gains at steady state make it a linear filter, linearized here with the PID it feeds.

Size: both chains' controllers and the plant, sensitivities and loop they share stay in one
module, so that the two models read side by side.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import control
import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Linearize

from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.control.flight_modes import body_velocity
from drake_landing.control.pid import integrated, pid_law
from drake_landing.control.scheduled_pid import (
    PidSetup,
    drag_feedforward,
    errors,
)
from drake_landing.control.settings import PidGains
from drake_landing.cue_pose import pose_filter
from drake_landing.cue_pose.layout import CUE_POSE_SIZE, CuePoseVector
from drake_landing.estimation import platform_motion as pm
from drake_landing.estimation import relative_state as rs
from drake_landing.estimation.platform_motion import PlatformMotion
from drake_landing.estimation.relative_state_estimator import RelativeStateSetup
from drake_landing.scenario.schema import Scenario
from drake_landing.vehicle.autopilot import Autopilot
from drake_landing.vehicle.dynamics import STATE_SIZE, InnerLoop, UavState, drag_coefficients
from drake_landing.vehicle.plant import UavPlant
from drake_landing.vehicle.vectors import Odometry
from drake_landing.world.platform_path import PlatformPath

OPERATING_SPEEDS_MPS = (0.0, 2.0, 6.0, 8.5)
AXES = ("pitch", "roll", "yaw", "throttle")


@dataclass(frozen=True)
class AxisSpec:
    """Indices that define one axis's loop: its command, the state it moves, its error."""
    command: int  # index in [roll, pitch, yaw, throttle]
    position: int  # index in the UAV state of what the loop moves
    velocity: int  # its rate's index in the state
    error: int  # index in scheduled_pid.errors ([side, fwd, yaw, vert])
    quantity: str  # the estimator's field it regulates
    attitude: int | None  # the tilt that accelerates it (the Kalman filter's model input)


AXIS_SPECS = {
    "pitch": AxisSpec(command=1, position=0, velocity=6, error=1, quantity="fwd", attitude=4),
    "roll": AxisSpec(command=0, position=1, velocity=7, error=0, quantity="side", attitude=3),
    "yaw": AxisSpec(command=2, position=5, velocity=11, error=2, quantity="yaw",
                    attitude=None),
    "throttle": AxisSpec(command=3, position=2, velocity=8, error=3, quantity="vert",
                         attitude=None),
}


def kalman(scenario: Scenario) -> bool:
    """Whether the scenario flies on the relative-state Kalman filter."""
    return scenario.estimator.filter == "kalman"


def axis_levels(scenario: Scenario, axis: str) -> list[PidGains]:
    """The axis's gain levels, far to near."""
    k = scenario.controller
    return {"pitch": k.pitch_levels, "roll": k.roll_levels, "yaw": k.yaw_levels,
            "throttle": [k.throttle]}[axis]


# ----------------------------------------------------------------------------- the plant

def trim(scenario: Scenario, speed_mps: float) -> tuple[np.ndarray, np.ndarray]:
    """(state, command %) of steady level flight at speed_mps along +x over the pad centre at
    the hover height: the pitch whose thrust balances the drag."""
    c1, c2 = drag_coefficients(scenario.uav, scenario.autopilot.max_tilt_deg)
    m = scenario.uav.mass_kg
    pitch = math.atan((c1 + c2 * speed_mps) * speed_mps / (m * GRAVITY_MPS2))
    max_tilt = math.radians(scenario.autopilot.max_tilt_deg)
    if pitch > max_tilt:
        raise ValueError(f"speed_mps: {speed_mps} m/s is beyond the UAV's top speed "
                         f"({scenario.uav.max_speed_mps} m/s)")
    x = np.zeros(STATE_SIZE)
    x[2] = (scenario.platform.deck_height_m + scenario.controller.hover_height_m)
    x[4], x[6] = pitch, speed_mps
    u = np.array([0.0, 100.0 * pitch / max_tilt, 0.0, 0.0])
    return x, u


def uav_diagram(scenario: Scenario):
    """UavPlant + Autopilot: command (%) in, state out."""
    loop = InnerLoop.from_params(scenario.uav, scenario.autopilot)
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("uav_plant", UavPlant(loop.model))
    autopilot = builder.AddNamedSystem("autopilot", Autopilot(loop))
    builder.Connect(plant.state_output_port(), autopilot.uav_state_input_port())
    builder.Connect(autopilot.rotor_thrusts_output_port(), plant.rotor_thrusts_input_port())
    builder.ExportInput(autopilot.command_input_port(), "command")
    builder.ExportOutput(plant.state_output_port(), "uav_state")
    return builder.Build()


def linearize_uav(scenario: Scenario, speed_mps: float) -> control.StateSpace:
    """The continuous plant + autopilot linearized with Drake's Linearize about the trim at
    speed_mps (only the position drifts there: it is checked to be a trim of every other
    state). 4 inputs (command %), 12 outputs (the state)."""
    diagram = uav_diagram(scenario)
    context = diagram.CreateDefaultContext()
    x0, u0 = trim(scenario, speed_mps)
    context.SetContinuousState(x0)
    diagram.get_input_port(0).FixValue(context, u0)
    xdot = diagram.EvalTimeDerivatives(context).CopyToVector()
    drift = np.abs(xdot[3:]).max()  # every state but the position is steady
    if drift > 1e-6:
        raise RuntimeError(f"trim at {speed_mps} m/s is not steady: |d/dt| = {drift:.2e}")
    # Only the position drifts (checked above), and nothing depends on it: the expansion is
    # time-invariant, so Drake's own equilibrium check (on every state) is off.
    linear = Linearize(diagram, context, equilibrium_check_tolerance=math.inf)
    return control.ss(linear.A(), linear.B(), linear.C(), linear.D())


def _structural_states(A: np.ndarray, b: np.ndarray, C: np.ndarray) -> list[int]:
    """States that the input reaches and that reach an output, by the sparsity of (A, b,
    C): the other modes (the free yaw and height in the pitch loop, say) are not in this
    loop, and left in they would put poles on the unit circle that it cannot move."""
    n = len(A)
    nz = np.abs(A) > 1e-12
    reached = set(np.nonzero(np.abs(b) > 1e-12)[0])
    frontier = list(reached)
    while frontier:
        j = frontier.pop()
        for i in np.nonzero(nz[:, j])[0]:
            if i not in reached:
                reached.add(i)
                frontier.append(i)
    observed = set(np.nonzero(np.any(np.abs(C) > 1e-12, axis=0))[0])
    frontier = list(observed)
    while frontier:
        i = frontier.pop()
        for j in np.nonzero(nz[i, :])[0]:
            if j not in observed:
                observed.add(j)
                frontier.append(j)
    return sorted(set(range(n)) & reached & observed)


def plant_channel(plant_ct: control.StateSpace, axis: str, period_s: float,
                  attitude: bool = False) -> control.StateSpace:
    """Discrete (zero-order hold) state space from the axis's command (%) to its
    [position, velocity] (and its tilt, with attitude and a tilting axis), reduced to the
    states of this channel."""
    spec = AXIS_SPECS[axis]
    rows = [spec.position, spec.velocity]
    if attitude and spec.attitude is not None:
        rows.append(spec.attitude)
    A, B, C = plant_ct.A, plant_ct.B[:, [spec.command]], plant_ct.C[rows, :]
    keep = _structural_states(A, B[:, 0], C)
    sub = control.ss(A[np.ix_(keep, keep)], B[keep, :], C[:, keep], np.zeros((len(rows), 1)))
    return control.c2d(sub, period_s, method="zoh")


# ----------------------------------------------------------------------- the controller

def filter_fir(scenario: Scenario) -> np.ndarray:
    """The filter's taps, oldest sample first: its output is taps @ window."""
    e = scenario.estimator
    return pose_filter.fir_taps(e.filter_window, e.filter_trend, e.filter_trend_degree)


def filter_tf(scenario: Scenario) -> control.TransferFunction:
    """The pose filter's FIR as a discrete transfer function (python-control)."""
    taps = filter_fir(scenario)
    n = len(taps)
    # Newest sample first in z^-k powers: taps[n - 1] z^0 + taps[n - 2] z^-1 + ...
    return control.tf(taps[::-1].tolist(), [1.0] + [0.0] * (n - 1), scenario.outer_loop_period_s)


@dataclass(frozen=True)
class Sensitivities:
    """Small-signal gains of the real code at the operating point (see the module doc)."""

    h_pos: float  # d error / d position, through the cue geometry
    h_vel: float  # d error / d own velocity (the landing aim point's lead)
    s_r: float  # d error / d setpoint offset
    q_pos: float  # d (estimator quantity) / d position
    g_ff: float  # d feedforward % / d velocity held (pitch: forward, roll: left)
    kappa_v: float  # d own velocity in the heading frame / d the state's velocity


def _cue_pose(scenario: Scenario, x: np.ndarray) -> np.ndarray:
    """The noise-free cue pose (filter active) seen from UAV state x, the platform at rest
    at its start (the world origin, heading +x)."""
    from drake_landing.sim.log import true_cue_pose
    platform = dataclasses.replace(scenario.platform, kind="straight", heading_deg=0.0)
    truth = true_cue_pose(scenario, x, PlatformPath(platform, 1.0).state(0.0))
    pose = CuePoseVector(np.zeros(CUE_POSE_SIZE))
    pose.valid = pose.filter_active = 1.0
    pose.pose = truth[:4]
    return np.asarray(pose)


def sensitivities(scenario: Scenario, axis: str, speed_mps: float,
                  step: float = 1e-4) -> Sensitivities:
    """How the PID's error and feedforward respond to the axis's position and
    velocity at this operating point (finite differences of the package's own functions)."""
    spec = AXIS_SPECS[axis]
    setup = PidSetup.from_scenario(scenario)
    x0, _ = trim(scenario, speed_mps)

    def central(f):
        return (f(step) - f(-step)) / (2 * step)

    def with_state(index, d):
        x = x0.copy()
        x[index] += d
        return x

    field = CuePoseVector.index_of(spec.quantity)
    q_pos = central(lambda d: _cue_pose(scenario, with_state(spec.position, d))[field])
    h_pos = central(lambda d: errors(setup, _cue_pose(scenario, with_state(spec.position, d)),
                                     x0)[spec.error])
    pose0 = _cue_pose(scenario, x0)
    h_vel = central(lambda d: errors(setup, pose0, with_state(spec.velocity, d))[spec.error])

    def offset(d):
        o = np.zeros(4)
        o[spec.error] = d
        return o
    s_r = central(lambda d: errors(setup, pose0, x0, offset(d))[spec.error])
    g_ff = kappa_v = 0.0
    if axis in ("pitch", "roll"):
        out = 1 if axis == "pitch" else 0  # drag_feedforward returns (roll, pitch)
        component = 0 if axis == "pitch" else 1  # velocities are (forward, left)
        v0 = np.array(body_velocity(x0))

        def along(d):
            v = v0.copy()
            v[component] += d
            return v
        g_ff = central(lambda d: drag_feedforward(setup, along(d))[out])
        kappa_v = central(lambda d: body_velocity(with_state(spec.velocity, d))[component])
    return Sensitivities(h_pos=h_pos, h_vel=h_vel, s_r=s_r, q_pos=q_pos, g_ff=g_ff,
                         kappa_v=kappa_v)


# ------------------------------------------------------------------------------ the loop

@dataclass
class LoopModel:
    """One axis's linear loop, state space at the outer-loop period. The states are the
    plant channel's then the controller's (filter, latency, PID)."""

    axis: str
    level: int  # 1 = the farthest
    speed_mps: float
    gains: PidGains
    loop: control.StateSpace  # L(z), broken at the plant input
    reference: control.StateSpace  # setpoint offset -> the estimator's quantity
    sensitivities: Sensitivities
    period_s: float

    @property
    def closed_loop_poles(self) -> np.ndarray:
        """The closed loop's poles (z-plane)."""
        return self.reference.poles()

    def loop_response(self, omega_rad_s: np.ndarray) -> np.ndarray:
        """L(e^(j w T)), evaluated directly (no polynomial arithmetic)."""
        return _evaluate(self.loop, omega_rad_s)

    def reference_response(self, omega_rad_s: np.ndarray) -> np.ndarray:
        """The reference-to-output frequency response on a grid of rad/s."""
        return _evaluate(self.reference, omega_rad_s)

    def frequency_grid(self, points: int = 4000) -> np.ndarray:
        """A frequency grid (rad/s) up to the Nyquist frequency."""
        return np.logspace(-2, math.log10(math.pi / self.period_s), points)


def _evaluate(sys: control.StateSpace, omega: np.ndarray, chunk: int = 2000) -> np.ndarray:
    z = np.exp(1j * np.asarray(omega, float) * sys.dt)
    eye = np.eye(sys.nstates)
    out = np.empty(len(z), complex)
    for k in range(0, len(z), chunk):
        zk = z[k:k + chunk, None, None]
        x = np.linalg.solve(zk * eye - sys.A, np.broadcast_to(sys.B, (len(zk),) + sys.B.shape))
        out[k:k + chunk] = (sys.C @ x)[:, 0, 0] + sys.D[0, 0]
    return out


def controller_ss(scenario: Scenario, gains: PidGains, sens: Sensitivities, axis: str
                  ) -> control.StateSpace:
    """The ScheduledPid of one axis on the paper's chain (one level, small signal) as a
    discrete state space with inputs [position, own velocity, setpoint offset] and output
    the command (%). States: the position samples the filter sees (one frame late), the
    previous measured error and the integral. Pitch and roll feed forward the drag of the
    UAV's own velocity. Built by applying the linear step below to unit vectors, so that it
    reads like pid_update."""
    T = scenario.outer_loop_period_s
    taps = filter_fir(scenario)[::-1]  # newest first
    n = len(taps)
    feedforward = sens.g_ff * sens.kappa_v if axis in ("pitch", "roll") else 0.0

    def step(x, w):
        buffer, m_prev, integral = x[:n], x[n], x[n + 1]
        pos, vel, r = w
        measured = sens.h_pos * taps @ buffer + sens.h_vel * vel
        e = measured + sens.s_r * r
        # The derivative on the measurement: a moved setpoint is not platform motion.
        rate = (measured - m_prev) / T
        integral = integrated(gains, integral, e, T)
        u = pid_law(gains, e, integral, rate, feedforward=feedforward * vel)
        return np.r_[pos, buffer[:-1], measured, integral], u

    return _linear_step_ss(step, n + 2, 3, T)


def _linear_step_ss(step, size: int, n_in: int, T: float) -> control.StateSpace:
    """The discrete state space of a linear step ``step(x, w) -> (x_next, u)``, from its
    response to unit vectors, without the states that do nothing here (the integral with
    ki = 0: left in, they would be closed-loop poles at z = 1 or 0)."""
    A, B = np.zeros((size, size)), np.zeros((size, n_in))
    C, D = np.zeros((1, size)), np.zeros((1, n_in))
    for i in range(size):
        A[:, i], C[0, i] = step(np.eye(size)[i], np.zeros(n_in))
    for j in range(n_in):
        B[:, j], D[0, j] = step(np.zeros(size), np.eye(n_in)[j])
    keep = _structural_states(A, np.abs(B).sum(axis=1), C)
    return control.ss(A[np.ix_(keep, keep)], B[keep, :], C[:, keep], D, T)


# ------------------------------------------------------------- the relative-state filter

@dataclass(frozen=True)
class KalmanLinear:
    """The relative-state filter linearized at an operating point with its gains at steady
    state (a linear filter there): per tick, the frame captured a tick ago is fused
    (x+ = x + K_v (dz - H dx - H_u dyaw)), the state is propagated (F, G on the odometry's
    model input) and the odometry's velocity fused (K_o); outputs are the pose now (H, H_u)
    and the platform's motion (M, M_u) in the UAV's heading frame."""
    K_v: np.ndarray
    H: np.ndarray
    H_u: np.ndarray  # d pose / d the odometry's heading
    F: np.ndarray
    G: np.ndarray  # d state / d [odometry roll, pitch, yaw, vx, vy, vz] through the input
    K_o: np.ndarray
    M: np.ndarray
    M_u: np.ndarray
    odometry: np.ndarray  # the operating point's odometry
    x: np.ndarray  # the operating point's state


def _jacobian(f, x0: np.ndarray, step: float = 1e-6) -> np.ndarray:
    x0 = np.asarray(x0, float)
    f0 = np.asarray(f(x0), float)
    J = np.zeros((len(f0), len(x0)))
    for i in range(len(x0)):
        d = np.zeros(len(x0))
        d[i] = step
        J[:, i] = (np.asarray(f(x0 + d)) - np.asarray(f(x0 - d))) / (2 * step)
    return J


def kalman_linear(scenario: Scenario, speed_mps: float, iterations: int = 600
                  ) -> KalmanLinear:
    """The filter of :mod:`drake_landing.estimation.relative_state` at steady flight over
    the pad at speed_mps (the platform straight ahead at the same speed): its covariance
    iterated to steady state with the package's own steps, then every map differentiated."""
    setup = RelativeStateSetup.from_scenario(scenario)
    p = setup.kf
    x_uav, _ = trim(scenario, speed_mps)
    uav = UavState(x_uav)
    odometry = np.array([uav.roll, uav.pitch, uav.yaw, uav.vx, uav.vy, uav.vz, uav.z])
    z0 = CuePoseVector(_cue_pose(scenario, x_uav)).pose.copy()
    x0 = np.zeros(rs.N)
    x0, _ = rs.from_measurement(p, x0, rs.initial_covariance(p), z0, Odometry(odometry).yaw)
    x0[rs.SPEED], x0[rs.UVX], x0[rs.UVY] = speed_mps, Odometry(odometry).vx, Odometry(odometry).vy
    u0 = rs._input(p, odometry)
    # The wind that balances the model's acceleration error at the trim: none, by the trim.
    x0[rs.DX], x0[rs.DY] = -u0[0], -u0[1]
    P = rs.initial_covariance(p)
    R = rs.measurement_noise(p, z0)
    # The filter's own Joseph-form updates at zero innovation: the short form (I - K H) P
    # loses symmetry over hundreds of steps and its "steady state" wandered (an unstable
    # loop at 8.5 m/s after 600 steps, a stable one after 1200).
    _, H = rs.measure(p, x0, Odometry(odometry).yaw)
    for _ in range(iterations):
        _, P = rs.kalman_update(x0, P, np.zeros(4), H @ P @ H.T + R, H)
        _, P = rs.propagate(p, x0, P, u0)
        _, P = rs.odometry_update(p, x0, P, x0[[rs.UVX, rs.UVY]])
    K_v = np.linalg.solve(H @ P @ H.T + R, H @ P).T
    # The odometry's gain on the covariance it meets: after a frame and a propagation.
    _, P = rs.kalman_update(x0, P, np.zeros(4), H @ P @ H.T + R, H)
    _, P = rs.propagate(p, x0, P, u0)
    Ho = np.zeros((2, rs.N))
    Ho[0, rs.UVX] = Ho[1, rs.UVY] = 1.0
    K_o = np.linalg.solve(Ho @ P @ Ho.T + np.eye(2) * p.odometry_velocity_sigma_mps ** 2,
                          Ho @ P).T
    F = _jacobian(lambda x: rs.propagate(p, x, np.eye(rs.N), u0)[0], x0)
    G_u = _jacobian(lambda u: rs.propagate(p, x0, np.eye(rs.N), u)[0], u0)
    o = Odometry(odometry)
    du_do = _jacobian(lambda v: rs._input(p, np.r_[v, o.altitude]), odometry[:6])
    H_u = _jacobian(lambda y: rs.measure(p, x0, float(y[0]))[0], np.array([o.yaw]))
    M = _jacobian(lambda x: pm.platform_motion(x, o.yaw), x0)
    M_u = _jacobian(lambda y: pm.platform_motion(x0, float(y[0])), np.array([o.yaw]))
    return KalmanLinear(K_v=K_v, H=H, H_u=H_u, F=F, G=G_u @ du_do, K_o=K_o, M=M, M_u=M_u,
                        odometry=odometry, x=x0)


def kalman_controller_ss(scenario: Scenario, gains: PidGains, sens: Sensitivities,
                         axis: str, speed_mps: float) -> control.StateSpace:
    """The relative-state filter and the ScheduledPid of one axis (one level, small signal)
    as a discrete state space with inputs [position, own velocity, (tilt,) setpoint offset]
    and output the command (%): the pose the PID flies is the filter's, predicted to now,
    from the frame of a tick ago; pitch and roll take their derivative from its relative
    velocity and add the feedforwards of the platform's velocity, turn and acceleration
    (pid_update) and the tilt against the filter's wind. Built, like controller_ss, by
    applying the linear step to unit vectors."""
    T = scenario.outer_loop_period_s
    spec = AXIS_SPECS[axis]
    kl = kalman_linear(scenario, speed_mps)
    setup = PidSetup.from_scenario(scenario)
    x_uav, _ = trim(scenario, speed_mps)
    step = 1e-4
    tilting = spec.attitude is not None

    def pose_of(index, d):
        x = x_uav.copy()
        x[index] += d
        return CuePoseVector(_cue_pose(scenario, x)).pose.copy()

    # How a frame's [fwd, side, vert, yaw] and the odometry move with the axis's state.
    dz_dpos = (pose_of(spec.position, step) - pose_of(spec.position, -step)) / (2 * step)
    o_index = {0: None, 1: None, 5: 2, 2: None}[spec.position]  # odometry heading: yaw axis
    v_index = {6: 3, 7: 4, 11: None, 8: 5}[spec.velocity]  # odometry velocity component
    a_index = {4: 1, 3: 0}.get(spec.attitude)

    def odometry_delta(pos, vel, att):
        d = np.zeros(6)
        if o_index is not None:
            d[o_index] = pos
        if v_index is not None:
            d[v_index] = vel
        if a_index is not None:
            d[a_index] = att
        return d

    de_dq = sens.h_pos / sens.q_pos
    k_tilt = 100.0 / setup.modes.max_tilt_rad / GRAVITY_MPS2  # %/(m/s^2) at level
    n = rs.N
    Ho = np.zeros((2, n))
    Ho[0, rs.UVX] = Ho[1, rs.UVY] = 1.0

    def lin_step(xs, w):
        dx = xs[:n]
        pos_prev, vel_prev, att_prev, e_prev, integral = xs[n:n + 5]
        if tilting:
            pos, vel, att, r = w
        else:
            (pos, vel, r), att = w, 0.0
        # The frame of a tick ago, fused at its row.
        o_prev = odometry_delta(pos_prev, vel_prev, att_prev)
        nu = dz_dpos * pos_prev - kl.H @ dx - kl.H_u[:, 0] * o_prev[2]
        dx = dx + kl.K_v @ nu
        # Propagated on that tick's odometry, then this tick's velocity fused.
        dx = kl.F @ dx + kl.G @ o_prev
        o_now = odometry_delta(pos, vel, att)
        dx = dx + kl.K_o @ (o_now[3:5] - Ho @ dx)
        pose = kl.H @ dx + kl.H_u[:, 0] * o_now[2]
        motion = kl.M @ dx + kl.M_u[:, 0] * o_now[2]
        q = pose[("fwd", "side", "vert", "yaw").index(spec.quantity)]
        e = de_dq * q + sens.h_vel * vel + sens.s_r * r
        m = PlatformMotion(motion)
        if axis == "pitch":
            d = m.relative_v_forward
            # drag, the platform's acceleration, and the tilt against the wind's push
            ff = sens.g_ff * m.v_forward + k_tilt * (m.a_forward - dx[rs.DX])
        elif axis == "roll":
            d = -m.relative_v_left
            ff = sens.g_ff * m.v_left - k_tilt * (m.a_left - dx[rs.DY])
        else:
            d = (e - e_prev) / T
            ff = -100.0 * m.turn_rate / setup.max_yaw_rate_rad_s if axis == "yaw" else 0.0
        integral = integrated(gains, integral, e, T)
        u = pid_law(gains, e, integral, d, feedforward=ff)
        return np.r_[dx, pos, vel, att, e, integral], u

    return _linear_step_ss(lin_step, n + 5, 4 if tilting else 3, T)


def loop_model(scenario: Scenario, axis: str, level: int, speed_mps: float,
               plant_ct: control.StateSpace | None = None) -> LoopModel:
    """The linear loop of one axis with level `level` (1-based) of its schedule frozen."""
    levels = axis_levels(scenario, axis)
    if not 1 <= level <= len(levels):
        raise ValueError(f"level: {axis} has levels 1..{len(levels)} (got {level})")
    T = scenario.outer_loop_period_s
    if plant_ct is None:
        plant_ct = linearize_uav(scenario, speed_mps)
    plant = plant_channel(plant_ct, axis, T, attitude=kalman(scenario))
    sens = sensitivities(scenario, axis, speed_mps)
    gains = levels[level - 1]
    if kalman(scenario):
        K = kalman_controller_ss(scenario, gains, sens, axis, speed_mps)
    else:
        K = controller_ss(scenario, gains, sens, axis)
    Ap, Bp, Cp = plant.A, plant.B, plant.C
    Ak, Bk, Ck, Dk = K.A, K.B, K.C, K.D
    ny = Cp.shape[0]
    Bky, Bkr, Dky, Dkr = Bk[:, :ny], Bk[:, ny:], Dk[:, :ny], Dk[:, ny:]
    n_p, n_k = plant.nstates, K.nstates
    # Broken at the plant input: u_in -> plant -> controller -> -u_out.
    A_L = np.block([[Ap, np.zeros((n_p, n_k))], [Bky @ Cp, Ak]])
    B_L = np.vstack([Bp, np.zeros((n_k, 1))])
    C_L = -np.hstack([Dky @ Cp, Ck])
    loop = control.ss(A_L, B_L, C_L, np.zeros((1, 1)), T)
    A_cl = np.block([[Ap + Bp @ Dky @ Cp, Bp @ Ck], [Bky @ Cp, Ak]])
    B_cl = np.vstack([Bp @ Dkr, Bkr])
    C_cl = np.hstack([sens.q_pos * Cp[[0], :], np.zeros((1, n_k))])
    reference = control.ss(A_cl, B_cl, C_cl, np.zeros((1, 1)), T)
    return LoopModel(axis=axis, level=level, speed_mps=speed_mps, gains=gains, loop=loop,
                     reference=reference, sensitivities=sens, period_s=T)


def transfer_margins(loop: control.StateSpace, points: int = 20000) -> dict:
    """Gain margin (dB), phase margin (deg), their crossovers (rad/s) and the delay margin
    (s) of a discrete SISO loop transfer (negative feedback), from its exact frequency
    response on a dense grid up to the Nyquist frequency (python-control's
    stability_margins on it). A margin with no crossover is None."""
    omega = np.logspace(-2, math.log10(math.pi / loop.dt), points)
    frd = control.frd(_evaluate(loop, omega), omega, dt=loop.dt)
    gm, pm, _, w_pc, w_gc, _ = control.stability_margins(frd)

    def finite(v):
        return None if v is None or not np.isfinite(v) else float(v)

    gm, pm, w_gc, w_pc = finite(gm), finite(pm), finite(w_gc), finite(w_pc)
    return {"gain_margin_db": 20 * math.log10(gm) if gm and gm > 0 else None,
            "phase_margin_deg": pm, "gain_crossover_rad_s": w_gc,
            "phase_crossover_rad_s": w_pc,
            "delay_margin_s": math.radians(pm) / w_gc if pm is not None and w_gc else None}


def loop_margins(model: LoopModel, points: int = 20000) -> dict:
    """One entry of margins.json: the loop's margins, the closed loop's bandwidth and
    largest pole magnitude (< 1: stable), and the gains."""
    m = transfer_margins(model.loop, points)
    return {"axis": model.axis, "level": model.level, "speed_mps": model.speed_mps,
            "kp": model.gains.kp, "ki": model.gains.ki, "kd": model.gains.kd,
            "gain_margin_db": m["gain_margin_db"], "phase_margin_deg": m["phase_margin_deg"],
            "gain_crossover_rad_s": m["gain_crossover_rad_s"],
            "phase_crossover_rad_s": m["phase_crossover_rad_s"],
            "bandwidth_rad_s": _bandwidth(model),
            "max_pole_magnitude": float(np.abs(model.closed_loop_poles).max()),
            "delay_margin_s": m["delay_margin_s"]}


def _bandwidth(model: LoopModel) -> float | None:
    """First frequency where the closed loop falls 3 dB below its DC gain (None: not below
    the Nyquist frequency)."""
    omega = model.frequency_grid()
    mag = np.abs(model.reference_response(omega))
    dc = abs(model.reference_response(np.array([1e-6]))[0])
    below = np.nonzero(mag < dc / math.sqrt(2))[0]
    return None if len(below) == 0 else float(omega[below[0]])


def analyse_loop(scenario: Scenario, speeds_mps=OPERATING_SPEEDS_MPS) -> list[LoopModel]:
    """Every level of every axis at every operating speed."""
    models = []
    for speed in speeds_mps:
        plant_ct = linearize_uav(scenario, speed)
        for axis in AXES:
            for level in range(1, len(axis_levels(scenario, axis)) + 1):
                models.append(loop_model(scenario, axis, level, speed, plant_ct))
    return models
