"""Pure platform trajectories: where the pad centre is, and how fast it moves, at time t.

A path is a heading function of arc length, psi(s); a speed profile gives s(t): from rest at
t = 0, constant acceleration up to the cruise speed, then constant speed. The four kinds:

- ``straight``: psi(s) = heading;
- ``circle``: psi(s) = heading + s / R (a left turn; curvature 1/R);
- ``s_pattern``: psi(s) = heading + A sin(2 pi s / wavelength) (curvature up to
  A 2 pi / wavelength);
- ``stationary``: no motion;
- ``ship``: straight, under way at the cruise speed from t = 0, the deck heaving, pitching
  and rolling (drake_landing.world.sea_state).

The pad centre moves in the horizontal plane at the deck height (a ship's deck about it);
``platform_state`` returns ``[x, y, z, yaw, vx, vy, vz, yaw_rate, roll, pitch, roll_rate,
pitch_rate]`` in the world frame (angles as Drake's RollPitchYaw, rad and rad/s; the last
four zero but on a ship).
"""

from __future__ import annotations

import math

import numpy as np

from drake_landing.common.named_vector import named_vector
from drake_landing.world.sea_state import DeckMotion, ShipParams, pad_offset, pad_offsets
from drake_landing.world.settings import PlatformConfig

# The platform's state: the pad centre's position (m), heading (rad), velocity (m/s), turn
# rate (rad/s), the deck's roll and pitch (rad) and their rates (rad/s), in the world.
PlatformState = named_vector("PlatformState", [
    "x", "y", "z", "yaw", "vx", "vy", "vz", "yaw_rate", "roll", "pitch", "roll_rate",
    "pitch_rate"], spans={"p_WP": ("x", "z"), "v_WP": ("vx", "vz")})
PLATFORM_STATE_SIZE = PlatformState.size
# Its columns (in logs of many states).
X, Y, Z, YAW, VX, VY, VZ, YAW_RATE, ROLL, PITCH, ROLL_RATE, PITCH_RATE = (
    PlatformState.index_of(field) for field in PlatformState.get_fields())


class SpeedProfile:
    """s(t), v(t), a(t) for a ramp from rest at accel_mps2 to speed_mps, starting at t = 0;
    with step_time_s (None: none) a second ramp, at step_accel_mps2, from whatever the speed
    is then to step_speed_mps (sudden braking, or a surge). Piecewise constant acceleration:
    segments (t0, s0, v0, a) in time order."""

    def __init__(self, speed_mps: float, accel_mps2: float, step_time_s: float | None = None,
                 step_speed_mps: float = 0.0, step_accel_mps2: float = 1.0,
                 under_way: bool = False):
        self.speed = speed_mps
        self.accel = accel_mps2
        self.t_ramp = 0.0 if under_way else speed_mps / accel_mps2
        # (start time, ramp target speed, acceleration magnitude)
        ramps = [(0.0, speed_mps, accel_mps2)]
        if step_time_s is not None:
            ramps.append((step_time_s, step_speed_mps, step_accel_mps2))
        segments = []
        t, s, v = 0.0, 0.0, (speed_mps if under_way else 0.0)
        for k, (t_start, target, a_mag) in enumerate(ramps):
            t_next = ramps[k + 1][0] if k + 1 < len(ramps) else math.inf
            if t_start > t:  # coast at v until this ramp starts
                segments.append((t, s, v, 0.0))
                s, t = s + v * (t_start - t), t_start
            a = math.copysign(a_mag, target - v) if target != v else 0.0
            t_reach = t + (abs(target - v) / a_mag if a else 0.0)
            t_end = min(t_reach, t_next)
            if t_end > t:
                segments.append((t, s, v, a))
                dt = t_end - t
                s, v, t = s + v * dt + 0.5 * a * dt * dt, v + a * dt, t_end
                if t_end == t_reach:
                    v = target  # exactly: braking to rest must not leave -1e-16 m/s
        segments.append((t, s, v, 0.0))
        self._segments = segments

    def _segment(self, t: float):
        seg = self._segments[0]
        for candidate in self._segments:
            if candidate[0] <= t:
                seg = candidate
            else:
                break
        return seg

    def distance(self, t: float) -> float:
        """Distance travelled (m) at time t (from t = 0; a ship under way at t < 0 too)."""
        if t < 0:
            return self._segments[0][2] * t
        t0, s0, v0, a = self._segment(t)
        dt = t - t0
        return s0 + v0 * dt + 0.5 * a * dt * dt

    def speed_at(self, t: float) -> float:
        """Speed (m/s) at time t."""
        t0, _, v0, a = self._segment(max(t, 0.0))
        return v0 + a * (max(t, 0.0) - t0)

    def distances(self, times: np.ndarray) -> np.ndarray:
        """:meth:`distance` at each of the times (vectorised)."""
        t = np.asarray(times, float)
        seg = np.array(self._segments)
        i = np.clip(np.searchsorted(seg[:, 0], t, side="right") - 1, 0, len(seg) - 1)
        dt = t - seg[i, 0]
        return np.where(t < 0, seg[0, 2] * t,
                        seg[i, 1] + seg[i, 2] * dt + 0.5 * seg[i, 3] * dt * dt)

    def speeds(self, times: np.ndarray) -> np.ndarray:
        """:meth:`speed_at` at each of the times (vectorised)."""
        t = np.maximum(np.asarray(times, float), 0.0)
        seg = np.array(self._segments)
        i = np.clip(np.searchsorted(seg[:, 0], t, side="right") - 1, 0, len(seg) - 1)
        return seg[i, 2] + seg[i, 3] * (t - seg[i, 0])

    def accel_at(self, t: float) -> float:
        """Acceleration (m/s^2) at time t."""
        if t <= 0:
            return 0.0
        t0, _, _, a = self._segment(t)
        return a if t > t0 else 0.0


class PlatformPath:
    """Pad-centre trajectory for a PlatformConfig (pure; no Drake)."""

    # Arc-length step for integrating the S-pattern's position (m); the cubic Hermite
    # interpolation between knots is then accurate to well below a micrometre.
    _S_STEP_M = 0.05

    def __init__(self, config: PlatformConfig, duration_s: float, seed: int = 0):
        self.config = config
        self.kind = config.kind
        self.heading = math.radians(config.heading_deg)
        self.z = config.deck_height_m
        speed = 0.0 if config.kind == "stationary" else config.speed_mps
        self.profile = SpeedProfile(speed, config.accel_mps2, config.speed_step_time_s,
                                    config.speed_step_mps, config.speed_step_accel_mps2,
                                    under_way=config.kind == "ship")
        self.deck_motion = None
        if config.kind == "ship":
            self.deck_motion = DeckMotion(ShipParams.from_platform(config), seed)
        self.radius = config.circle_radius_m
        self.s_amplitude = math.radians(config.s_amplitude_deg)
        self.s_wavenumber = 2 * math.pi / config.s_wavelength_m
        if self.kind == "s_pattern":
            s_max = self.profile.distance(duration_s + 10.0) + 1.0
            self._knots = np.arange(0.0, s_max + 2 * self._S_STEP_M, self._S_STEP_M)
            self._xy = self._integrate_s_pattern(self._knots)

    # -- the path as a function of arc length s ------------------------------------------

    def heading_at_s(self, s: float) -> float:
        """Heading (rad) at path length s."""
        if self.kind == "circle":
            return self.heading + s / self.radius
        if self.kind == "s_pattern":
            return self.heading + self.s_amplitude * math.sin(self.s_wavenumber * s)
        return self.heading

    def curvature_at_s(self, s: float) -> float:
        """Curvature (1/m, left positive) at path length s."""
        if self.kind == "circle":
            return 1.0 / self.radius
        if self.kind == "s_pattern":
            return self.s_amplitude * self.s_wavenumber * math.cos(self.s_wavenumber * s)
        return 0.0

    def _integrate_s_pattern(self, knots: np.ndarray) -> np.ndarray:
        # Simpson's rule on each interval of the unit tangent (cos psi, sin psi).
        psi = self.heading + self.s_amplitude * np.sin(self.s_wavenumber * knots)
        mid = 0.5 * (knots[1:] + knots[:-1])
        psi_mid = self.heading + self.s_amplitude * np.sin(self.s_wavenumber * mid)
        h = np.diff(knots)
        dx = h / 6 * (np.cos(psi[:-1]) + 4 * np.cos(psi_mid) + np.cos(psi[1:]))
        dy = h / 6 * (np.sin(psi[:-1]) + 4 * np.sin(psi_mid) + np.sin(psi[1:]))
        xy = np.zeros((len(knots), 2))
        xy[1:, 0] = np.cumsum(dx)
        xy[1:, 1] = np.cumsum(dy)
        return xy

    def position_at_s(self, s: float) -> tuple[float, float]:
        """Position (x, y) in the world at path length s."""
        if self.kind == "circle":
            phi = s / self.radius
            along, left = self.radius * math.sin(phi), self.radius * (1 - math.cos(phi))
            ch, sh = math.cos(self.heading), math.sin(self.heading)
            return ch * along - sh * left, sh * along + ch * left
        if self.kind == "s_pattern":
            if s > self._knots[-1]:
                raise ValueError(f"platform path evaluated past its end (s = {s:.1f} m)")
            i = min(int(s / self._S_STEP_M), len(self._knots) - 2)
            s0, h = self._knots[i], self._S_STEP_M
            u = (s - s0) / h
            # Cubic Hermite with the exact tangents at the knots.
            h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
            h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
            p0, p1 = self._xy[i], self._xy[i + 1]
            t0 = self.heading_at_s(s0)
            t1 = self.heading_at_s(s0 + h)
            x = h00 * p0[0] + h10 * h * math.cos(t0) + h01 * p1[0] + h11 * h * math.cos(t1)
            y = h00 * p0[1] + h10 * h * math.sin(t0) + h01 * p1[1] + h11 * h * math.sin(t1)
            return x, y
        return s * math.cos(self.heading), s * math.sin(self.heading)

    def _path_at_s(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                  np.ndarray]:
        """(x, y, heading, curvature) at each path length (vectorised)."""
        if self.kind == "circle":
            phi = s / self.radius
            along, left = self.radius * np.sin(phi), self.radius * (1 - np.cos(phi))
            ch, sh = math.cos(self.heading), math.sin(self.heading)
            return (ch * along - sh * left, sh * along + ch * left, self.heading + phi,
                    np.full_like(s, 1.0 / self.radius))
        if self.kind == "s_pattern":
            if np.any(s > self._knots[-1]):
                raise ValueError(f"platform path evaluated past its end (s = {s.max():.1f} m)")
            h = self._S_STEP_M
            i = np.minimum((s / h).astype(int), len(self._knots) - 2)
            u = (s - self._knots[i]) / h
            h00, h10 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u
            h01, h11 = -2 * u**3 + 3 * u**2, u**3 - u**2
            p0, p1 = self._xy[i], self._xy[i + 1]
            t0 = self.heading + self.s_amplitude * np.sin(self.s_wavenumber * self._knots[i])
            t1 = self.heading + self.s_amplitude * np.sin(self.s_wavenumber
                                                          * (self._knots[i] + h))
            x = h00 * p0[:, 0] + h10 * h * np.cos(t0) + h01 * p1[:, 0] + h11 * h * np.cos(t1)
            y = h00 * p0[:, 1] + h10 * h * np.sin(t0) + h01 * p1[:, 1] + h11 * h * np.sin(t1)
            psi = self.heading + self.s_amplitude * np.sin(self.s_wavenumber * s)
            kappa = self.s_amplitude * self.s_wavenumber * np.cos(self.s_wavenumber * s)
            return x, y, psi, kappa
        return (s * math.cos(self.heading), s * math.sin(self.heading),
                np.full_like(s, self.heading), np.zeros_like(s))

    # -- as a function of time ------------------------------------------------------------

    def states(self, times) -> np.ndarray:
        """(n, PLATFORM_STATE_SIZE): :meth:`state` at each of the times, vectorised (a
        compiled kernel's table of the path)."""
        t = np.asarray(times, float)
        s = self.profile.distances(t)
        v = self.profile.speeds(t)
        x, y, psi, kappa = self._path_at_s(s)
        out = np.zeros((len(t), PLATFORM_STATE_SIZE))
        out[:, X], out[:, Y], out[:, Z], out[:, YAW] = x, y, self.z, psi
        out[:, VX], out[:, VY], out[:, YAW_RATE] = v * np.cos(psi), v * np.sin(psi), v * kappa
        if self.deck_motion is not None:
            displacement, velocity, attitude = pad_offsets(self.deck_motion, t, psi)
            out[:, X:Z + 1] += displacement
            out[:, VX:VZ + 1] += velocity
            out[:, ROLL:] = attitude[:, :4]
            out[:, YAW] += attitude[:, 4]
            out[:, YAW_RATE] += attitude[:, 5]
        return out

    def state(self, t: float) -> np.ndarray:
        """platform_state (PLATFORM_STATE_SIZE) of the pad centre (on its surface) at t."""
        s = self.profile.distance(t)
        v = self.profile.speed_at(t)
        x, y = self.position_at_s(s)
        psi = self.heading_at_s(s)
        out = np.array([x, y, self.z, psi, v * math.cos(psi), v * math.sin(psi), 0.0,
                        v * self.curvature_at_s(s), 0.0, 0.0, 0.0, 0.0])
        if self.deck_motion is not None:
            displacement, velocity, attitude = pad_offset(self.deck_motion, t, psi)
            out[X:Z + 1] += displacement
            out[VX:VZ + 1] += velocity
            out[ROLL:] = attitude[:4]
            out[YAW] += attitude[4]
            out[YAW_RATE] += attitude[5]
        return out
