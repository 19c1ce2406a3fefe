"""Pure rigid-body quadrotor dynamics and inner-loop laws, generic over the scalar type.

These functions take plain Python/NumPy numbers or Drake ``AutoDiffXd`` values (pass
``pydrake.math`` as ``m`` for the latter) so that the same code serves the ``float``
simulation and the scalar-converted systems that ``Linearize`` differentiates.

State (12): ``[x, y, z, roll, pitch, yaw, vx, vy, vz, wx, wy, wz]``: position p_WB and
velocity v_WB of the centre of mass in the world frame W (z up), Drake's
``RollPitchYaw`` angles of R_WB (R = Rz(yaw) Ry(pitch) Rx(roll)), and the angular velocity
w_WB expressed in the body frame B (x forward, y left, z up).

Rotor order: 0 front-left, 1 front-right, 2 rear-right, 3 rear-left ("x" layout). Rotors 0
and 2 react a +z torque on the body (they spin clockwise seen from above), 1 and 3 a -z torque.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.vehicle.settings import AutopilotParams, UavParams

STATE_SIZE = 12
ROTOR_SPIN = (1.0, -1.0, 1.0, -1.0)  # Sign of each rotor's reaction torque about +Bz.


@dataclass(frozen=True)
class RigidBodyModel:
    """What the plant needs, derived once from UavParams."""

    mass_kg: float
    inertia_diag: tuple[float, float, float]
    rotor_xy_m: tuple[tuple[float, float], ...]
    yaw_torque_per_thrust_m: float
    drag_linear: float  # N / (m/s)
    drag_quadratic: float  # N / (m/s)^2
    gravity: float = GRAVITY_MPS2

    @property
    def mixer(self) -> np.ndarray:
        """M with [F, Mx, My, Mz] = M @ thrusts (body frame wrench about the CoM)."""
        rows = [[1.0] * 4,
                [y for _, y in self.rotor_xy_m],
                [-x for x, _ in self.rotor_xy_m],
                [s * self.yaw_torque_per_thrust_m for s in ROTOR_SPIN]]
        return np.array(rows)


def drag_coefficients(params: UavParams, max_tilt_deg: float) -> tuple[float, float]:
    """(c1, c2) with c1 v + c2 v^2 = m g tan(max tilt) at v = max_speed_mps, and c1 v being
    drag_linear_fraction of that force: level flight at full tilt settles at max speed."""
    force = params.mass_kg * GRAVITY_MPS2 * math.tan(math.radians(max_tilt_deg))
    v = params.max_speed_mps
    c1 = params.drag_linear_fraction * force / v
    c2 = (1.0 - params.drag_linear_fraction) * force / v**2
    return c1, c2


def x_layout(rotor_x_m: float, rotor_y_m: float) -> tuple[tuple[float, float], ...]:
    """Rotor hub positions (x, y) in m, x layout: front left, front right, rear right, rear left."""
    return ((rotor_x_m, rotor_y_m), (rotor_x_m, -rotor_y_m),
            (-rotor_x_m, -rotor_y_m), (-rotor_x_m, rotor_y_m))


def make_rigid_body_model(params: UavParams, autopilot: AutopilotParams) -> RigidBodyModel:
    """The rigid-body and drag model of the UAV from its parameters."""
    c1, c2 = drag_coefficients(params, autopilot.max_tilt_deg)
    return RigidBodyModel(
        mass_kg=params.mass_kg, inertia_diag=tuple(params.inertia_diag_kgm2),
        rotor_xy_m=x_layout(params.rotor_x_m, params.rotor_y_m),
        yaw_torque_per_thrust_m=params.yaw_torque_per_thrust_m,
        drag_linear=c1, drag_quadratic=c2)


def rotation_matrix(roll, pitch, yaw, m=np):
    """R_WB for Drake's RollPitchYaw convention, as a nested list (works for AutoDiff)."""
    cr, sr = m.cos(roll), m.sin(roll)
    cp, sp = m.cos(pitch), m.sin(pitch)
    cy, sy = m.cos(yaw), m.sin(yaw)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def rpy_rates(roll, pitch, w_B, m=np):
    """d/dt (roll, pitch, yaw) from the body-frame angular velocity (singular at pitch 90 deg)."""
    wx, wy, wz = w_B
    sr, cr = m.sin(roll), m.cos(roll)
    cp, tp = m.cos(pitch), m.tan(pitch)
    return (wx + (sr * wy + cr * wz) * tp,
            cr * wy - sr * wz,
            (sr * wy + cr * wz) / cp)


def _smooth_norm(vx, vy, vz, m):
    # The tiny floor keeps |v| differentiable at hover, where Linearize evaluates it.
    return m.sqrt(vx * vx + vy * vy + vz * vz + 1e-12)


def state_derivatives(model: RigidBodyModel, x, thrusts, m=np,
                      force_W=(0.0, 0.0, 0.0), wind_W=(0.0, 0.0, 0.0)) -> list:
    """xdot for the state layout above, rotor thrusts in N; force_W is an external force,
    wind_W the air's velocity (m/s, world): the drag acts on the velocity relative to it."""
    roll, pitch, yaw = x[3], x[4], x[5]
    vx, vy, vz = x[6], x[7], x[8]
    w = (x[9], x[10], x[11])
    R = rotation_matrix(roll, pitch, yaw, m)

    total = thrusts[0] + thrusts[1] + thrusts[2] + thrusts[3]
    rx, ry, rz = vx - wind_W[0], vy - wind_W[1], vz - wind_W[2]
    speed = _smooth_norm(rx, ry, rz, m)
    drag = model.drag_linear + model.drag_quadratic * speed
    inv_m = 1.0 / model.mass_kg
    ax = (R[0][2] * total - drag * rx + force_W[0]) * inv_m
    ay = (R[1][2] * total - drag * ry + force_W[1]) * inv_m
    az = (R[2][2] * total - drag * rz + force_W[2]) * inv_m - model.gravity

    Mx = sum(thrusts[i] * model.rotor_xy_m[i][1] for i in range(4))
    My = sum(-thrusts[i] * model.rotor_xy_m[i][0] for i in range(4))
    Mz = sum(thrusts[i] * ROTOR_SPIN[i] * model.yaw_torque_per_thrust_m for i in range(4))
    Ixx, Iyy, Izz = model.inertia_diag
    # Euler's equations for a diagonal inertia: I wdot = M - w x (I w).
    dwx = (Mx - (Izz - Iyy) * w[1] * w[2]) / Ixx
    dwy = (My - (Ixx - Izz) * w[2] * w[0]) / Iyy
    dwz = (Mz - (Iyy - Ixx) * w[0] * w[1]) / Izz

    droll, dpitch, dyaw = rpy_rates(roll, pitch, w, m)
    return [vx, vy, vz, droll, dpitch, dyaw, ax, ay, az, dwx, dwy, dwz]


# --------------------------------------------------------------------------------------------
# Inner loop (autopilot).

COMMAND_NAMES = ("roll", "pitch", "yaw", "throttle")


class CommandRangeError(RuntimeError):
    """A command outside -100..100 % (or NaN) reached the autopilot."""


def check_command(cmd_pct) -> None:
    """Rejects commands outside [-100, 100] % or not finite: upstream must saturate."""
    for name, value in zip(COMMAND_NAMES, cmd_pct):
        v = value.value() if hasattr(value, "value") else float(value)
        if not (-100.0 <= v <= 100.0):  # Also false for NaN.
            raise CommandRangeError(
                f"Autopilot: {name} command {v!r} % is outside [-100, 100]")


@dataclass(frozen=True)
class InnerLoop:
    """Parrot-style inner loop: tilt, yaw-rate and vertical-speed setpoints from % commands,
    PD attitude / P rate loops, and a mixer that saturates each rotor."""

    model: RigidBodyModel
    max_tilt_rad: float
    max_yaw_rate_rad_s: float
    max_vertical_speed_mps: float
    attitude_kp: float  # 1/s^2
    attitude_kd: float  # 1/s
    yaw_rate_gain: float  # 1/s
    vertical_speed_gain: float  # 1/s
    max_rotor_thrust_n: float

    @classmethod
    def from_params(cls, uav: UavParams, ap: AutopilotParams) -> InnerLoop:
        """The inner loop (model, gains, mixer) from the UAV and autopilot configs."""
        wn = ap.attitude_bandwidth_rad_s
        return cls(model=make_rigid_body_model(uav, ap),
                   max_tilt_rad=math.radians(ap.max_tilt_deg),
                   max_yaw_rate_rad_s=math.radians(ap.max_yaw_rate_deg_s),
                   max_vertical_speed_mps=ap.max_vertical_speed_mps,
                   attitude_kp=wn * wn, attitude_kd=2 * ap.attitude_damping_ratio * wn,
                   yaw_rate_gain=ap.yaw_rate_gain_per_s,
                   vertical_speed_gain=ap.vertical_speed_gain_per_s,
                   max_rotor_thrust_n=uav.max_rotor_thrust_n)

    @functools.cached_property
    def inverse_mixer(self) -> np.ndarray:
        """The matrix taking a body wrench (collective thrust, torques) to rotor thrusts (N).
        Computed once: inverting it at every derivative evaluation was a tenth of a keypoint
        landing's wall time."""
        return np.linalg.inv(self.model.mixer)

    def setpoints(self, cmd_pct):
        """(roll_rad, pitch_rad, yaw_rate_rad_s, vz_mps) from [roll, pitch, yaw, throttle] %.
        Yaw right (clockwise from above) is a negative rate about +z."""
        return (cmd_pct[0] * 0.01 * self.max_tilt_rad,
                cmd_pct[1] * 0.01 * self.max_tilt_rad,
                -cmd_pct[2] * 0.01 * self.max_yaw_rate_rad_s,
                cmd_pct[3] * 0.01 * self.max_vertical_speed_mps)

    def wrench(self, cmd_pct, x, m=np):
        """Desired [F, Mx, My, Mz] in the body frame."""
        roll_d, pitch_d, yaw_rate_d, vz_d = self.setpoints(cmd_pct)
        roll, pitch = x[3], x[4]
        w = (x[9], x[10], x[11])
        Ixx, Iyy, Izz = self.model.inertia_diag
        mx = Ixx * (self.attitude_kp * (roll_d - roll) - self.attitude_kd * w[0])
        my = Iyy * (self.attitude_kp * (pitch_d - pitch) - self.attitude_kd * w[1])
        yaw_rate = rpy_rates(roll, pitch, w, m)[2]
        mz = Izz * self.yaw_rate_gain * (yaw_rate_d - yaw_rate)
        # Gravity and tilt compensated: zero throttle holds the vertical speed at zero.
        accel_z = self.model.gravity + self.vertical_speed_gain * (vz_d - x[8])
        force = self.model.mass_kg * accel_z / (m.cos(roll) * m.cos(pitch))
        return [force, mx, my, mz]

    def thrusts(self, cmd_pct, x, m=np) -> tuple[list, int]:
        """Rotor thrusts (N), each saturated to [0, max], and how many rotors saturated."""
        w = self.wrench(cmd_pct, x, m)
        inv = self.inverse_mixer
        out, saturated = [], 0
        for i in range(4):
            f = inv[i, 0] * w[0] + inv[i, 1] * w[1] + inv[i, 2] * w[2] + inv[i, 3] * w[3]
            if f < 0.0:
                f, saturated = 0.0 * f, saturated + 1
            elif f > self.max_rotor_thrust_n:
                f, saturated = 0.0 * f + self.max_rotor_thrust_n, saturated + 1
            out.append(f)
        return out, saturated


def horizontal_acceleration(roll: float, pitch: float, yaw: float, velocity,
                            drag_linear: float, drag_quadratic: float, mass_kg: float
                            ) -> np.ndarray:
    """The horizontal acceleration (m/s^2, the frame of yaw and velocity) that an attitude
    and still-air drag give: the autopilot holds the vertical force at m g, so the thrust's
    horizontal part is g (R_02, R_12) / R_22. velocity: (vx, vy, vz) m/s."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    tilt = np.array([cy * sp * cr + sy * sr, sy * sp * cr - cy * sr]) * GRAVITY_MPS2 / (cp * cr)
    v = np.array([velocity[0], velocity[1]])
    speed = math.sqrt(float(v @ v) + velocity[2] ** 2)
    return tilt - (drag_linear + drag_quadratic * speed) * v / mass_kg
