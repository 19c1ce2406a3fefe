"""The UAV's, its autopilot's and its odometry's settings (the scenario's ``uav``,
``autopilot`` and ``odometry``)."""

# No "from __future__ import annotations": Drake's YAML loader reads the field types.
import math
from dataclasses import dataclass, field

from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.common.settings import (
    require,
    require_in,
    require_nonnegative,
    require_positive,
)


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

    mass_kg: float = 0.320  # take-off mass (Parrot's specification)
    # Principal moments of inertia about the body's x (forward), y (left), z (up), kg m^2.
    inertia_diag_kgm2: list[float] = field(
        default_factory=lambda: [1.649e-3, 9.29e-4, 2.353e-3])
    rotor_x_m: float = 0.07  # rotor hubs' offset ahead of and behind the centre of mass
    rotor_y_m: float = 0.095  # rotor hubs' offset left and right of the centre of mass
    max_rotor_thrust_n: float = 1.8  # each rotor's thrust limit (thrust-to-weight ~2.3)
    yaw_torque_per_thrust_m: float = 0.016  # rotor drag torque per newton of thrust
    max_speed_mps: float = 10.5  # sustained level speed at max tilt: sets the drag
    drag_linear_fraction: float = 0.3  # of the drag at max_speed_mps, the linear part
    body_size_m: list[float] = field(  # length, width, height (the touchdown box)
        default_factory=lambda: [0.175, 0.24, 0.065])

    def validate(self, name: str = "uav") -> None:
        require_positive(self.mass_kg, f"{name}.mass_kg")
        require(len(self.inertia_diag_kgm2) == 3, f"{name}.inertia_diag_kgm2",
                f"needs 3 values (Ixx, Iyy, Izz), got {len(self.inertia_diag_kgm2)}")
        for i, v in enumerate(self.inertia_diag_kgm2):
            require_positive(v, f"{name}.inertia_diag_kgm2[{i}]")
        for key in ("rotor_x_m", "rotor_y_m", "yaw_torque_per_thrust_m", "max_speed_mps"):
            require_positive(getattr(self, key), f"{name}.{key}")
        require_in(self.drag_linear_fraction, 0.0, 1.0, f"{name}.drag_linear_fraction")
        require(len(self.body_size_m) == 3, f"{name}.body_size_m",
                f"needs 3 values (length, width, height), got {len(self.body_size_m)}")
        for i, v in enumerate(self.body_size_m):
            require_positive(v, f"{name}.body_size_m[{i}]")


@dataclass
class AutopilotParams:
    """Inner loop, as Parrot's piloting interface defines the commands (-100..100 %).

    roll/pitch: % of max_tilt_deg (positive roll = right, positive pitch = nose down,
    forward); yaw: % of max_yaw_rate_deg_s (positive = clockwise seen from above, i.e. right);
    throttle: % of max_vertical_speed_mps (positive = up).
    """

    max_tilt_deg: float = 25.0  # roll and pitch at +-100 %
    max_yaw_rate_deg_s: float = 60.0  # yaw rate at +-100 %
    max_vertical_speed_mps: float = 4.0  # climb rate at +-100 % throttle
    attitude_bandwidth_rad_s: float = 10.0  # natural frequency of the attitude loop
    attitude_damping_ratio: float = 0.8  # its damping ratio
    yaw_rate_gain_per_s: float = 6.0  # yaw-rate loop gain
    vertical_speed_gain_per_s: float = 4.0  # vertical-speed loop gain

    def validate(self, uav: UavParams, name: str = "autopilot") -> None:
        require(0 < self.max_tilt_deg < 60, f"{name}.max_tilt_deg",
                f"must be in (0, 60) deg (got {self.max_tilt_deg})")
        for key in ("max_yaw_rate_deg_s", "max_vertical_speed_mps", "attitude_bandwidth_rad_s",
                    "attitude_damping_ratio", "yaw_rate_gain_per_s",
                    "vertical_speed_gain_per_s"):
            require_positive(getattr(self, key), f"{name}.{key}")
        weight = uav.mass_kg * GRAVITY_MPS2
        needed = weight / math.cos(math.radians(self.max_tilt_deg))
        require(4 * uav.max_rotor_thrust_n > 1.2 * needed, "uav.max_rotor_thrust_n",
                f"4 rotors x {uav.max_rotor_thrust_n} N cannot hold level flight at max tilt "
                f"with a 20% margin (needs > {1.2 * needed / 4:.3f} N per rotor)")


@dataclass
class OdometryConfig:
    """What the UAV's own autopilot reports without GPS (a Parrot Anafi's: attitude from its
    IMU and magnetometer, velocity from optical flow and the IMU), as the relative-state
    estimator reads it: the true state plus modelled errors, drawn per 0.1 s tick from the
    scenario's seed. The velocity is measured in the body's heading frame and reported in
    the odometry frame, which turns with the heading's drift."""

    velocity_noise_mps: float = 0.05  # white noise on each horizontal velocity component
    vertical_velocity_noise_mps: float = 0.05  # white noise on the climb rate
    velocity_scale_error: float = 0.02  # std of a per-run scale error of the flow velocity
    attitude_noise_deg: float = 0.3  # white noise on roll and pitch
    yaw_noise_deg: float = 0.5  # white noise on the heading
    yaw_drift_deg_per_sqrt_s: float = 0.1  # random walk of the heading's bias

    def validate(self, name: str = "odometry") -> None:
        for key in ("velocity_noise_mps", "vertical_velocity_noise_mps", "attitude_noise_deg",
                    "yaw_noise_deg", "yaw_drift_deg_per_sqrt_s"):
            require_nonnegative(getattr(self, key), f"{name}.{key}")
        require_in(self.velocity_scale_error, 0.0, 0.5, f"{name}.velocity_scale_error")
