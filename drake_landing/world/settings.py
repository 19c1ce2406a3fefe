"""The moving platform's and the wind's settings (the scenario's ``platform`` and ``wind``).

Frames: W is the world (z up). P is the platform frame at the pad centre on the pad surface,
x forward along the vehicle's heading, y to the left, z up.

Which fields a platform kind reads: every kind reads the common fields (speed, heading,
deck, pad, vehicle, speed step); ``circle_radius_m`` only a circle, ``s_amplitude_deg`` and
``s_wavelength_m`` only an S-pattern, and the fields after ``speed_step_accel_mps2`` only a
ship. A field a kind does not read is ignored for it (and still validated, so that a
scenario stays valid when the kind is switched back). Where a kind needs another default
than the ground vehicles', it is in :data:`KIND_DEFAULTS`: the loader applies it to every
field the scenario does not set (``drake_landing.scenario``).
"""

# No "from __future__ import annotations": Drake's YAML loader reads the field types.
from dataclasses import dataclass

from drake_landing.common.settings import (
    require,
    require_in,
    require_nonnegative,
    require_positive,
)

PLATFORM_KINDS = ("straight", "s_pattern", "circle", "stationary", "ship")
TURBULENCE_KINDS = ("none", "dryden")

# Defaults that differ by kind, applied to the fields a scenario does not set: a stationary
# platform does not move; a ship's flight deck is the stern's 2 m (the default 3 m vehicle
# is longer than the hull behind the pad), the UAV starts airborne astern (there is no
# ground behind a ship to take off from), and the relative-state estimator expects the
# cue to heave (sea state 4 at model scale: 0.3 m at a 4-5 s encounter period, 0.4 m/s)
# on a ship that holds its course (the deck's yaw is not a turn).
KIND_DEFAULTS: dict[str, dict[str, object]] = {
    "stationary": {"platform.speed_mps": 0.0},
    "ship": {"platform.vehicle_length_m": 2.0, "initial.altitude_m": 1.75,
             "kalman.vertical_sigma_mps": 0.4, "kalman.vertical_time_s": 0.7,
             "kalman.turn_rate_sigma_rad_s": 0.05},
}

# The vehicle's deck ends this far ahead of the pad's front edge.
DECK_FRONT_BEYOND_PAD_M = 0.1


@dataclass
class PlatformConfig:
    """The moving vehicle that carries the pad and the cue. Starts at the world origin,
    heading heading_deg, at rest, and accelerates from t = 0 at accel_mps2 to speed_mps.

    kind ``ship``: a hull under way at speed_mps from t = 0 on a straight course, its deck
    heaving, pitching and rolling in sea state sea_state (0-7, the NATO table Froude-scaled
    by froude_scale; see drake_landing.world.sea_state); the flight deck is vehicle_length_m x
    vehicle_width_m at the stern of a ship_length_m x ship_beam_m hull, the pad pad_aft_m
    behind the hull's centre of motion and deck_height_m above the water (z = 0)."""

    kind: str = "straight"  # straight | s_pattern | circle | stationary | ship
    speed_mps: float = 0.5  # cruise speed, reached from rest at accel_mps2 (ship: from t = 0)
    accel_mps2: float = 1.0  # acceleration from rest to speed_mps
    heading_deg: float = 0.0  # initial heading, anticlockwise from the world x axis
    circle_radius_m: float = 8.0  # circle: the radius of its left turn
    s_amplitude_deg: float = 30.0  # s_pattern: the heading's swing either side ...
    s_wavelength_m: float = 20.0  # s_pattern: ... over this much path
    deck_height_m: float = 0.9  # pad surface above the ground (ship: above the water)
    pad_size_m: float = 0.9144  # side of the square pad (3 ft)
    vehicle_length_m: float = 3.0  # the vehicle's deck (ship: the flight deck at the stern)
    vehicle_width_m: float = 1.6  # its width
    # false: only the cue on its post (the paper's motion-capture set-up, for vision studies:
    # from below the deck the vehicle hides the board).
    show_vehicle: bool = True
    # A disturbance: at speed_step_time_s (null: none) the vehicle changes to speed_step_mps
    # at speed_step_accel_mps2 (sudden braking, or a surge).
    speed_step_time_s: float | None = None
    speed_step_mps: float = 0.0  # the speed after the step (0: brake to a stop)
    speed_step_accel_mps2: float = 3.0  # how hard it changes speed
    sea_state: int = 4  # ship: the NATO sea state 0-7 (significant height and period)
    wave_from_deg: float = 30.0  # ship: where the waves come from, off the bow (+: port)
    froude_scale: float = 0.25  # ship: lengths x this, times x its square root
    ship_length_m: float = 10.0  # ship: hull length (a 40 m patrol vessel at 1/4)
    ship_beam_m: float = 2.0  # ship: hull beam
    pad_aft_m: float = 3.5  # ship: the pad centre behind the hull's centre of motion
    heave_period_s: float = 2.0  # ship: natural period in heave
    pitch_period_s: float = 2.0  # ship: natural period in pitch
    roll_period_s: float = 3.0  # ship: natural period in roll
    heave_pitch_damping_ratio: float = 0.4  # ship: damping of heave and pitch
    roll_damping_ratio: float = 0.1  # ship: damping of roll
    # ship: the hull's surge, sway and yaw at the waves' frequencies too (it moves with the
    # water's orbital motion, its course held at low frequencies); false: heave, pitch and
    # roll only
    hull_planar_motion: bool = False

    def validate(self, name: str = "platform") -> None:
        require(self.kind in PLATFORM_KINDS, f"{name}.kind",
                f"must be one of {', '.join(PLATFORM_KINDS)} (got {self.kind!r})")
        require_nonnegative(self.speed_mps, f"{name}.speed_mps")
        if self.kind == "stationary":
            require(self.speed_mps == 0, f"{name}.speed_mps",
                    f"must be 0 for platform.kind 'stationary' (got {self.speed_mps})")
        require_positive(self.accel_mps2, f"{name}.accel_mps2")
        require_positive(self.circle_radius_m, f"{name}.circle_radius_m")
        require(0 < self.s_amplitude_deg < 90, f"{name}.s_amplitude_deg",
                f"must be in (0, 90) deg (got {self.s_amplitude_deg})")
        require_positive(self.s_wavelength_m, f"{name}.s_wavelength_m")
        require_nonnegative(self.deck_height_m, f"{name}.deck_height_m")
        require_positive(self.pad_size_m, f"{name}.pad_size_m")
        for key in ("vehicle_length_m", "vehicle_width_m"):
            require(getattr(self, key) >= self.pad_size_m, f"{name}.{key}",
                    f"must be >= platform.pad_size_m ({self.pad_size_m}) (got "
                    f"{getattr(self, key)})")
        if self.speed_step_time_s is not None:
            require(self.kind != "stationary", f"{name}.speed_step_time_s",
                    "needs a moving platform (platform.kind is 'stationary')")
            require(self.speed_step_time_s >= 0, f"{name}.speed_step_time_s",
                    f"must be >= 0 or null (got {self.speed_step_time_s})")
            require_nonnegative(self.speed_step_mps, f"{name}.speed_step_mps")
            require_positive(self.speed_step_accel_mps2, f"{name}.speed_step_accel_mps2")
        if self.kind == "ship":
            self._validate_ship(name)

    def _validate_ship(self, name: str) -> None:
        require(isinstance(self.sea_state, int) and 0 <= self.sea_state <= 7,
                f"{name}.sea_state", f"must be an integer 0-7 (got {self.sea_state})")
        require(0 < self.froude_scale <= 1, f"{name}.froude_scale",
                f"must be in (0, 1] (got {self.froude_scale})")
        for key in ("ship_length_m", "ship_beam_m", "heave_period_s", "pitch_period_s",
                    "roll_period_s"):
            require_positive(getattr(self, key), f"{name}.{key}")
        for key in ("heave_pitch_damping_ratio", "roll_damping_ratio"):
            require(0 < getattr(self, key) <= 2, f"{name}.{key}",
                    f"must be in (0, 2] (got {getattr(self, key)})")
        require_in(self.wave_from_deg, -180, 180, f"{name}.wave_from_deg", "deg")
        rear, front = deck_x_range_m(self)
        stern = self.pad_aft_m - self.ship_length_m / 2
        require(stern <= rear, f"{name}.vehicle_length_m",
                f"puts the flight deck's rear ({rear:.2f} m from the pad) behind the hull's "
                f"stern ({stern:.2f} m: platform.pad_aft_m - ship_length_m / 2) (got "
                f"{self.vehicle_length_m})")
        require(front <= self.pad_aft_m + self.ship_length_m / 2, f"{name}.pad_aft_m",
                f"puts the pad beyond the bow (got {self.pad_aft_m})")
        require(self.ship_beam_m >= self.vehicle_width_m, f"{name}.ship_beam_m",
                f"must be >= platform.vehicle_width_m, the flight deck ({self.vehicle_width_m}) "
                f"(got {self.ship_beam_m})")
        require(self.speed_step_time_s is None, f"{name}.speed_step_time_s",
                "a ship keeps its speed (must be null for platform.kind 'ship')")


def deck_x_range_m(platform: PlatformConfig) -> tuple[float, float]:
    """(rear, front) of the vehicle's deck along the platform frame's x (pad centre at 0)."""
    front = platform.pad_size_m / 2 + DECK_FRONT_BEYOND_PAD_M
    return front - platform.vehicle_length_m, front


@dataclass
class WindConfig:
    """Wind as an air velocity that the drag acts on: steady, plus 1-cosine gusts of
    gust_length_s along the same direction at seeded random times (gust_interval_s apart on
    average), plus, with turbulence dryden, seeded Dryden turbulence (MIL-F-8785C,
    low-altitude form: drake_landing.world.turbulence) swept past at the mean airspeed of
    flying with the platform."""

    speed_mps: float = 0.0  # steady wind speed
    direction_deg: float = 0.0  # where it blows towards, anticlockwise from the world x axis
    gust_amplitude_mps: float = 0.0  # peak of each 1-cosine gust, along the same direction
    gust_length_s: float = 2.0  # duration of each gust
    gust_interval_s: float = 5.0  # mean time between gusts (Poisson, seeded)
    turbulence: str = "none"  # none | dryden
    # With turbulence dryden: its horizontal intensity sigma_u = sigma_v (the vertical one
    # follows from the low-altitude model, about half of it).
    turbulence_intensity_mps: float = 1.0

    def validate(self, name: str = "wind") -> None:
        require(self.turbulence in TURBULENCE_KINDS, f"{name}.turbulence",
                f"must be one of {', '.join(TURBULENCE_KINDS)} (got {self.turbulence!r})")
        require_nonnegative(self.turbulence_intensity_mps, f"{name}.turbulence_intensity_mps")
        require_nonnegative(self.speed_mps, f"{name}.speed_mps")
        require_nonnegative(self.gust_amplitude_mps, f"{name}.gust_amplitude_mps")
        require_positive(self.gust_length_s, f"{name}.gust_length_s")
        require_positive(self.gust_interval_s, f"{name}.gust_interval_s")
