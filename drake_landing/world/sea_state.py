"""Ship-deck motion in a seaway (pure; no Drake): a sum of sinusoids from a sea-state
spectrum through simple ship responses, seeded.

The sea: a long-crested Bretschneider (ITTC two-parameter) spectrum with the significant
wave height and modal period of the NATO sea-state table (full scale, below), Froude-scaled
by ``platform.froude_scale`` = lambda: lengths x lambda, times x sqrt(lambda), angles kept.
At the default lambda = 1/4 the 0.91 m pad is a 3.7 m landing spot (a small ship's spot for
a Camcopter-class VTOL UAV), the default 10 m x 2 m hull a 40 m x 8 m patrol vessel, and the
5 m/s ship speed 10 m/s (19 kn), a usual speed for recovering aircraft. Sea state 4
(Hs 1.88 m, Tp 8.8 s) becomes Hs 0.47 m, Tp 4.4 s.

The ship: each wave component excites heave, pitch and roll at the encounter frequency
omega_e = omega + k U cos(chi) (chi: where the waves come from, off the bow), through
second-order responses with the hull's natural periods and damping, the wave averaged over
the hull (heave: sinc of the wave number times the length and beam; pitch and roll: the
moment-weighted mean slope). Surge, sway and yaw of the hull are not modelled; the pad's
own surge and sway come from pitch and roll about the centre of motion (the pad stands
``pad_aft_m`` behind it and ``deck_height_m`` above the still water line).

Angles follow Drake's RollPitchYaw about the platform's forward-left-up axes: roll > 0 lifts
the left (port) side, pitch > 0 lowers the bow.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drake_landing.common import compiled

_linalg = compiled.load("drake_landing.common.linalg_kernel")

GRAVITY_MPS2 = 9.81

# NATO sea-state table (STANAG 4194, open ocean): significant wave height (m) and most
# probable modal period (s), full scale. The table gives no period for sea states 0-1:
# 4 s is a young wind sea (SS0 is calm water).
SEA_STATES = {0: (0.0, 4.0), 1: (0.05, 4.0), 2: (0.3, 7.5), 3: (0.88, 7.5),
              4: (1.88, 8.8), 5: (3.25, 9.7), 6: (5.0, 12.4), 7: (7.5, 15.0)}
WAVE_COMPONENTS = 80
# The spectrum is sampled over [LOW, HIGH] x the modal frequency: 99.7 % of its energy.
LOW_FRACTION, HIGH_FRACTION = 0.5, 4.0


def significant_wave(sea_state: int, froude_scale: float) -> tuple[float, float]:
    """(Hs (m), Tp (s)) of a sea state at the model scale."""
    hs, tp = SEA_STATES[sea_state]
    return hs * froude_scale, tp * math.sqrt(froude_scale)


def encounter_frequency(omega, speed_mps: float, wave_from_deg: float):
    """omega_e = omega + k U cos(chi) (rad/s), k = omega^2 / g the deep-water wave number:
    the frequency at which a ship at speed_mps meets waves of frequency omega coming from
    wave_from_deg off its bow."""
    k = np.asarray(omega, float) ** 2 / GRAVITY_MPS2
    return omega + k * speed_mps * math.cos(math.radians(wave_from_deg))


def bretschneider(omega: np.ndarray, hs_m: float, tp_s: float) -> np.ndarray:
    """Wave spectral density S(omega) (m^2 s / rad): the two-parameter Bretschneider form,
    whose zeroth moment is Hs^2 / 16."""
    wp = 2 * math.pi / tp_s
    omega = np.asarray(omega, float)
    return 5.0 / 16.0 * hs_m**2 * wp**4 / omega**5 * np.exp(-1.25 * (wp / omega) ** 4)


@dataclass(frozen=True)
class ShipParams:
    """The hull and its seaway, at the model scale."""
    sea_state: int
    froude_scale: float
    speed_mps: float
    wave_from_deg: float  # 0: head seas, 90: beam seas from the left (port), 180: following
    length_m: float
    beam_m: float
    pad_aft_m: float  # the pad centre behind the centre of motion
    deck_height_m: float  # the pad surface above the still water line
    heave_period_s: float
    pitch_period_s: float
    roll_period_s: float
    heave_pitch_damping_ratio: float
    roll_damping_ratio: float
    planar_motion: bool = False  # surge, sway and yaw too

    @classmethod
    def from_platform(cls, p) -> ShipParams:
        """From a PlatformConfig of kind ship."""
        return cls(sea_state=p.sea_state, froude_scale=p.froude_scale, speed_mps=p.speed_mps,
                   wave_from_deg=p.wave_from_deg, length_m=p.ship_length_m,
                   beam_m=p.ship_beam_m, pad_aft_m=p.pad_aft_m, deck_height_m=p.deck_height_m,
                   heave_period_s=p.heave_period_s, pitch_period_s=p.pitch_period_s,
                   roll_period_s=p.roll_period_s,
                   heave_pitch_damping_ratio=p.heave_pitch_damping_ratio,
                   roll_damping_ratio=p.roll_damping_ratio,
                   planar_motion=p.hull_planar_motion)


def _resonance(omega_e: np.ndarray, period_s: float, zeta: float) -> np.ndarray:
    """A unit-gain second-order response 1 / (1 - r^2 + 2 i zeta r), r = omega_e / omega_n
    (omega_e may be negative: the conjugate)."""
    r = omega_e * period_s / (2 * math.pi)
    return 1.0 / (1.0 - r**2 + 2j * zeta * r)


def _sinc(x: np.ndarray) -> np.ndarray:
    return np.sinc(x / math.pi)  # numpy's sinc is sin(pi x) / (pi x)


def _mean_slope(x: np.ndarray) -> np.ndarray:
    """3 (sin x - x cos x) / x^3: the moment-weighted mean of a wave's slope over a hull of
    half-length x / k (1 for long waves, falling for waves shorter than the hull)."""
    x = np.abs(np.asarray(x, float))
    out = np.ones_like(x)
    big = x > 1e-3
    xb = x[big]
    out[big] = 3 * (np.sin(xb) - xb * np.cos(xb)) / xb**3
    small = ~big
    out[small] = 1 - x[small] ** 2 / 10
    return out


# The hull's horizontal response is the water's up to this ratio of the wave's frequency to
# the encounter's (following seas meet the waves slowly: the course keeping takes over).
MAX_PLANAR_GAIN = 2.0


def _planar_coefficients(params: ShipParams, amplitude, omega, omega_e, k, c, s):
    """(3, n) surge, sway (m) and yaw (rad) per wave component, before its phase. A hull
    short against the waves, with no horizontal restoring force and as heavy as the water
    it displaces, moves with the water's horizontal orbital motion (deep water, at the
    surface): its acceleration is the water's at the hull, -a omega omega_e sin(.), so its
    displacement is a omega / omega_e along the waves' travel, averaged over its length
    and beam; it yaws with that displacement's gradient along its length, as it pitches
    with the surface's slope."""
    if not params.planar_motion:
        return np.zeros((3, len(omega)), complex)
    half_l, half_b = params.length_m / 2, params.beam_m / 2
    gain = np.minimum(np.abs(omega / omega_e), MAX_PLANAR_GAIN)
    along = -1j * amplitude * gain * _sinc(k * half_l * c) * _sinc(k * half_b * s)
    surge, sway = along * c, along * s
    yaw = -1j * k * c * sway * _mean_slope(k * half_l * c)
    return np.array([surge, sway, yaw])


class DeckMotion:
    """Heave, pitch and roll of the hull's centre of motion as sums of sinusoids, and the
    pad's displacement and velocity from them. Reproducible from (params, seed)."""

    def __init__(self, params: ShipParams, seed: int):
        self.params = params
        hs, tp = significant_wave(params.sea_state, params.froude_scale)
        self.hs_m, self.tp_s = hs, tp
        rng = np.random.default_rng([seed, 0x5EA])
        wp = 2 * math.pi / tp
        edges = np.linspace(LOW_FRACTION * wp, HIGH_FRACTION * wp, WAVE_COMPONENTS + 1)
        d_omega = np.diff(edges)
        # A random frequency in each band: no common period, so the record never repeats.
        omega = edges[:-1] + rng.uniform(0.0, 1.0, WAVE_COMPONENTS) * d_omega
        amplitude = np.sqrt(2 * bretschneider(omega, hs, tp) * d_omega) if hs > 0 else \
            np.zeros(WAVE_COMPONENTS)
        phase = rng.uniform(0.0, 2 * math.pi, WAVE_COMPONENTS)
        k = omega**2 / GRAVITY_MPS2
        chi = math.radians(params.wave_from_deg)
        # Travel direction relative to the bow is chi + 180 deg.
        c, s = -math.cos(chi), -math.sin(chi)
        self.omega_e = encounter_frequency(omega, params.speed_mps, params.wave_from_deg)
        half_l, half_b = params.length_m / 2, params.beam_m / 2
        heave = amplitude * _sinc(k * half_l * c) * _sinc(k * half_b * s)
        # The hull follows the wave slope: eta = a cos(omega_e t - k (x c + y s) + phase),
        # so d eta / dx = a k c sin(...) and the bow rises (pitch < 0) on a rising slope.
        pitch = 1j * amplitude * k * c * _mean_slope(k * half_l * c)
        roll = -1j * amplitude * k * s * _mean_slope(k * half_b * s)
        zh = params.heave_pitch_damping_ratio
        self._coefficients = np.array([
            heave * _resonance(self.omega_e, params.heave_period_s, zh),
            pitch * _resonance(self.omega_e, params.pitch_period_s, zh),
            roll * _resonance(self.omega_e, params.roll_period_s, params.roll_damping_ratio),
        ]) * np.exp(1j * phase)
        self._planar = _planar_coefficients(params, amplitude, omega, self.omega_e, k, c, s) \
            * np.exp(1j * phase)
        self.wave_amplitude_m = amplitude
        self.wave_omega = omega
        # The surface about the hull (drawn in replays): each component's complex amplitude
        # at the centre of motion, its wavenumber vector in the ship's frame.
        self._surface = amplitude * np.exp(1j * phase)
        self._k_S = np.stack([k * c, k * s])

    def hull(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """([heave (m), pitch, roll (rad)], their rates) of the centre of motion at t."""
        e = np.exp(1j * self.omega_e * t)
        values = self._coefficients @ e
        rates = self._coefficients @ (1j * self.omega_e * e)
        return values.real, rates.real

    def surface(self, p_S: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
        """The sea's elevation (m) at the points p_S (n, 2; the ship's mean frame, from the
        centre of motion, x forward, y left) at t, and its slopes (n, 2): the waves that
        move the hull, a cos(omega_e t - k (x c + y s) + phase), seen from the ship."""
        waves = self._surface * np.exp(1j * (self.omega_e * t - np.asarray(p_S) @ self._k_S))
        return waves.real.sum(axis=1), (-1j * waves @ self._k_S.T).real

    def planar(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """([surge, sway (m, the ship's frame), yaw (rad)], their rates) of the centre of
        motion at t: zeros without ``planar_motion``."""
        e = np.exp(1j * self.omega_e * t)
        return (self._planar @ e).real, (self._planar @ (1j * self.omega_e * e)).real

    def hull_history(self, times) -> np.ndarray:
        """(3, n) heave, pitch, roll at the given times (vectorised, for statistics)."""
        e = np.exp(1j * np.outer(self.omega_e, np.asarray(times, float)))
        return (self._coefficients @ e).real

    def significant_amplitudes(self) -> dict:
        """Significant single amplitudes (2 sigma) of heave (m), pitch and roll (deg) of the
        hull, and of the pad's vertical displacement (m) and velocity (m/s)."""
        power = 0.5 * np.abs(self._coefficients) ** 2  # variance of each component
        sigma = np.sqrt(power.sum(axis=1))
        # The pad's vertical motion: heave - pad_aft * sin(-pitch) ~ heave + pad_aft * pitch
        # (the pad is behind the centre: a bow-down pitch lifts it).
        pad = self._coefficients[0] + self.params.pad_aft_m * self._coefficients[1]
        pad_sigma = math.sqrt(float(np.sum(0.5 * np.abs(pad) ** 2)))
        pad_rate_sigma = math.sqrt(float(np.sum(0.5 * np.abs(pad * self.omega_e) ** 2)))
        return {"heave_m": 2 * sigma[0], "pitch_deg": math.degrees(2 * sigma[1]),
                "roll_deg": math.degrees(2 * sigma[2]), "pad_heave_m": 2 * pad_sigma,
                "pad_vz_mps": 2 * pad_rate_sigma}


def point_spread_m(motion: DeckMotion, forward_of_pad_m: float, above_pad_m: float
                   ) -> np.ndarray:
    """The standard deviations (m) of a deck point's [surge, sway, heave] (the ship's
    frame), the point forward_of_pad_m ahead of the pad centre and above_pad_m above it:
    the hull's motion carried to it to first order (surge = surge + pitch x height, sway =
    sway - roll x height + yaw x the point's distance ahead of the centre of motion, heave =
    heave - pitch x that distance), each the exact variance of the record's sinusoids."""
    p = motion.params
    x = forward_of_pad_m - p.pad_aft_m  # ahead of the centre of motion
    z = p.deck_height_m + above_pad_m  # above the still water line
    heave, pitch, roll = motion._coefficients
    surge, sway, yaw = motion._planar
    components = (surge + z * pitch, sway - z * roll + x * yaw, heave - x * pitch)
    return np.array([math.sqrt(float(np.sum(0.5 * np.abs(c) ** 2))) for c in components])


def rotation_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), Drake's RollPitchYaw, as a 3 x 3 array."""
    R = np.empty((3, 3))
    _linalg.rotation_rpy(roll, pitch, yaw, R)
    return R


def angular_velocity(roll: float, pitch: float, yaw: float, roll_rate: float,
                     pitch_rate: float, yaw_rate: float) -> np.ndarray:
    """The world angular velocity of the RollPitchYaw frame from the angles' rates
    (``linalg_kernel.angular_velocity_rpy``)."""
    w = np.empty(3)
    _linalg.angular_velocity_rpy(roll, pitch, yaw, roll_rate, pitch_rate, yaw_rate, w)
    return w


def pad_offset(motion: DeckMotion, t: float, yaw: float) -> tuple[np.ndarray, np.ndarray,
                                                                   np.ndarray]:
    """The pad centre's displacement from its still-water position (world, m), its velocity
    relative to the still-water position's (m/s), and [roll, pitch, roll_rate, pitch_rate,
    yaw, yaw_rate] of the deck (its yaw about the course), for a ship on heading yaw
    (constant)."""
    (heave, pitch, roll), (heave_rate, pitch_rate, roll_rate) = motion.hull(t)
    (surge, sway, dyaw), (surge_rate, sway_rate, dyaw_rate) = motion.planar(t)
    p = motion.params
    r_body = np.array([-p.pad_aft_m, 0.0, p.deck_height_m])  # pad from the centre of motion
    R = rotation_rpy(roll, pitch, yaw + dyaw)
    r_world = R @ r_body
    R_course = rotation_rpy(0.0, 0.0, yaw)
    r_still = R_course @ r_body
    w = angular_velocity(roll, pitch, yaw + dyaw, roll_rate, pitch_rate, dyaw_rate)
    displacement = r_world - r_still + R_course @ [surge, sway, heave]
    velocity = np.cross(w, r_world) + R_course @ [surge_rate, sway_rate, heave_rate]
    return displacement, velocity, np.array([roll, pitch, roll_rate, pitch_rate, dyaw,
                                             dyaw_rate])


def pad_offsets(motion: DeckMotion, times: np.ndarray, yaw: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`pad_offset` at each of the times (vectorised): (n, 3) displacements, (n, 3)
    velocities, (n, 6) [roll, pitch, roll_rate, pitch_rate, yaw, yaw_rate]; yaw (n,) the
    ship's heading at each."""
    t = np.asarray(times, float)
    e = np.exp(1j * np.outer(motion.omega_e, t))
    values = (motion._coefficients @ e).real
    rates = (motion._coefficients @ (1j * motion.omega_e[:, None] * e)).real
    heave, pitch, roll = values
    heave_rate, pitch_rate, roll_rate = rates
    (surge, sway, dyaw) = (motion._planar @ e).real
    (surge_rate, sway_rate, dyaw_rate) = (motion._planar @ (1j * motion.omega_e[:, None]
                                                            * e)).real
    course = np.asarray(yaw, float)
    yaw = course + dyaw
    p = motion.params
    r_body = np.array([-p.pad_aft_m, 0.0, p.deck_height_m])
    cr, sr, cp, sp = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    cc, sc = np.cos(course), np.sin(course)
    # R r_body with R = Rz(yaw) Ry(pitch) Rx(roll) (rotation_rpy), r_body's y being 0.
    bx, bz = r_body[0], r_body[2]
    r_world = np.stack([cy * cp * bx + (cy * sp * cr + sy * sr) * bz,
                        sy * cp * bx + (sy * sp * cr - cy * sr) * bz,
                        -sp * bx + cp * cr * bz], axis=1)
    r_still = np.stack([cc * bx, sc * bx, np.full_like(cc, bz)], axis=1)
    w = np.stack([-sy * pitch_rate + cy * cp * roll_rate,
                  cy * pitch_rate + sy * cp * roll_rate,
                  -sp * roll_rate + dyaw_rate], axis=1)
    displacement = r_world - r_still
    displacement += np.stack([cc * surge - sc * sway, sc * surge + cc * sway, heave], axis=1)
    velocity = np.cross(w, r_world)
    velocity += np.stack([cc * surge_rate - sc * sway_rate, sc * surge_rate + cc * sway_rate,
                          heave_rate], axis=1)
    return displacement, velocity, np.stack([roll, pitch, roll_rate, pitch_rate, dyaw,
                                             dyaw_rate], axis=1)
