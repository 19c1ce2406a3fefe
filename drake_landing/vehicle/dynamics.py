"""The UAV's model parameters and the inner loop's gains, derived from its settings.

The equations they enter are written once, in :mod:`drake_landing.vehicle.dynamics_kernel`
(the rotor thrusts of the Parrot-style autopilot and the rigid body with drag), which the
compiled flight and the reference ``UavPlant`` and ``Autopilot`` evaluate; ``params``
packs what this module derives for them. The state layout and the rotor order are that
module's.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from drake_landing.common import compiled
from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.vehicle.settings import AutopilotParams, UavParams
from drake_landing.vehicle.vectors import STATE_SIZE, UavState  # noqa: F401 (re-exported)

dynamics_kernel = compiled.load("drake_landing.vehicle.dynamics_kernel")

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

    def kernel_params(self) -> np.ndarray:
        """The equations' ``params`` with only the body set (the rigid body's derivative)."""
        return dynamics_kernel.pack_params(
            self.mass_kg, self.inertia_diag, self.rotor_xy_m, self.yaw_torque_per_thrust_m,
            self.drag_linear, self.drag_quadratic, self.gravity)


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

    def kernel_params(self) -> np.ndarray:
        """The equations' ``params`` (dynamics_kernel.pack_params): the body and this loop."""
        m = self.model
        return dynamics_kernel.pack_params(
            m.mass_kg, m.inertia_diag, m.rotor_xy_m, m.yaw_torque_per_thrust_m,
            m.drag_linear, m.drag_quadratic, m.gravity, self.max_tilt_rad,
            self.max_yaw_rate_rad_s, self.max_vertical_speed_mps, self.attitude_kp,
            self.attitude_kd, self.yaw_rate_gain, self.vertical_speed_gain,
            self.max_rotor_thrust_n, self.inverse_mixer)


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
