"""Wind: a steady air velocity plus seeded 1-cosine gusts and Dryden turbulence, as the
UavPlant's wind input."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_landing.common import compiled
from drake_landing.common.seeded import SeededSystem
from drake_landing.world.settings import PlatformConfig, WindConfig
from drake_landing.world.turbulence import dryden_series

# The turbulence is sampled on this grid and interpolated (its shortest time constant, L_w /
# V at 10 ft and 10 m/s, is 0.3 s).
TURBULENCE_STEP_S = 0.01
# The altitude the turbulence is evaluated at: the low-altitude model's floor (a landing
# UAV flies lower; drake_landing.world.turbulence).
TURBULENCE_ALTITUDE_M = 3.05
wind_kernel = compiled.load("drake_landing.world.wind_kernel")
_CALM = np.zeros((0, 3))  # no turbulence series
_NO_GUSTS = np.zeros(0)
_STILL = wind_kernel.pack_wind((0.0, 0.0, 0.0), 0.0, 0.0, 1.0, TURBULENCE_STEP_S)


def gust_start_times(config: WindConfig, duration_s: float, seed: int) -> np.ndarray:
    """When each gust begins: a Poisson process of mean interval gust_interval_s, seeded
    from (seed, "wind"); none without a gust amplitude."""
    if config.gust_amplitude_mps <= 0:
        return np.zeros(0)
    rng = np.random.default_rng([seed, 0x57494E44])  # "WIND"
    starts, t = [], 0.0
    while True:
        t += rng.exponential(config.gust_interval_s)
        if t >= duration_s:
            return np.array(starts)
        starts.append(t)


def wind_speed_mps(config: WindConfig, starts: np.ndarray, t: float) -> float:
    """The wind speed along its direction at time t: steady plus each gust's 1-cosine
    profile (wind_kernel.wind_at's)."""
    out = np.zeros(3)
    wind_kernel.wind_at(t, pack(config, (1.0, 0.0, 0.0)), np.asarray(starts, float),
                        _CALM, out)
    return float(out[0])


def pack(config: WindConfig, direction=None) -> np.ndarray:
    """The wind kernel's ``wind`` array of this wind (towards direction, default its own)."""
    if direction is None:
        heading = math.radians(config.direction_deg)
        direction = (math.cos(heading), math.sin(heading), 0.0)
    return wind_kernel.pack_wind(direction, config.speed_mps, config.gust_amplitude_mps,
                                 config.gust_length_s, TURBULENCE_STEP_S)


@dataclass(frozen=True)
class WindDraw:
    """A run's gusts and turbulence, drawn from its seed."""
    gust_starts_s: np.ndarray
    turbulence: np.ndarray | None  # (n, 3) world m/s, TURBULENCE_STEP_S apart; None: calm

    def turbulence_at(self, t: float) -> np.ndarray:
        """The turbulence's velocity (world, m/s) at time t (zero without turbulence)."""
        out = np.zeros(3)
        wind_kernel.wind_at(t, _STILL, _NO_GUSTS, self.series(), out)
        return out

    def series(self) -> np.ndarray:
        """The turbulence as the wind kernel reads it ((0, 3): none)."""
        return _CALM if self.turbulence is None else np.ascontiguousarray(self.turbulence,
                                                                          float)


def wind_active(config: WindConfig) -> bool:
    """Whether the air moves at all: a steady wind, gusts or turbulence."""
    turbulent = config.turbulence == "dryden" and config.turbulence_intensity_mps > 0
    return config.speed_mps > 0 or config.gust_amplitude_mps > 0 or turbulent


def mean_airspeed(platform: PlatformConfig, config: WindConfig) -> tuple[float, float]:
    """(speed (m/s), heading (rad)) of the mean airspeed of flying with the platform in this
    wind: the turbulence is swept past at it."""
    heading = math.radians(platform.heading_deg)
    direction = math.radians(config.direction_deg)
    v_air = (platform.speed_mps * np.array([math.cos(heading), math.sin(heading)])
             - config.speed_mps * np.array([math.cos(direction), math.sin(direction)]))
    return float(np.hypot(*v_air)), math.atan2(v_air[1], v_air[0])


def draw_wind(config: WindConfig, duration_s: float, seed: int, airspeed_mps: float = 0.0,
              airspeed_heading_rad: float = 0.0) -> WindDraw:
    """A run's gusts and turbulence from its seed (the turbulence's u along the mean
    airspeed's heading)."""
    turbulence = None
    if config.turbulence == "dryden" and config.turbulence_intensity_mps > 0:
        c, s = math.cos(airspeed_heading_rad), math.sin(airspeed_heading_rad)
        R_W_air = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        n = int(math.ceil(duration_s / TURBULENCE_STEP_S)) + 2
        uvw = dryden_series(config.turbulence_intensity_mps, airspeed_mps,
                            TURBULENCE_ALTITUDE_M, TURBULENCE_STEP_S, n, seed)
        turbulence = uvw @ R_W_air.T  # world frame
    return WindDraw(gust_start_times(config, duration_s, seed), turbulence)


class Wind(SeededSystem, LeafSystem):
    """The air's velocity in the world frame: ``wind.speed_mps`` towards
    ``wind.direction_deg`` plus seeded 1-cosine gusts along the same direction, plus (with
    ``wind.turbulence: dryden``) seeded Dryden turbulence: u along the mean airspeed
    (airspeed_heading_rad), v across it, w up, its time scales those of the field swept past
    at airspeed_mps.

    .. pydrake_system::

        name: Wind
        output_ports:
        - wind_velocity

    - ``wind_velocity`` (3, m/s, world): a function of time only.
    """

    def __init__(self, config: WindConfig, duration_s: float, seed: int,
                 airspeed_mps: float = 0.0, airspeed_heading_rad: float = 0.0):
        super().__init__()
        self._config = config
        self._packed = pack(config)

        def draw(seed: int) -> WindDraw:
            return draw_wind(config, duration_s, seed, airspeed_mps, airspeed_heading_rad)

        self._declare_seed(seed, draw)
        self._output = self.DeclareVectorOutputPort(
            "wind_velocity", 3, self._calc,
            prerequisites_of_calc={self.time_ticket(), self.seed_ticket()})

    @property
    def gust_starts_s(self) -> np.ndarray:
        """When the gusts of the constructor's seed's run begin (s)."""
        return self.default_drawn().gust_starts_s

    def wind_velocity_output_port(self):
        return self._output

    def turbulence_at(self, t: float, context=None) -> np.ndarray:
        """The turbulence's velocity (world, m/s) at time t (zero without turbulence), of the
        seed in this system's context (None: the constructor's seed)."""
        drawn = self.default_drawn() if context is None else self.drawn(context)
        return drawn.turbulence_at(t)

    def _calc(self, context, output):
        drawn = self.drawn(context)
        out = np.zeros(3)
        wind_kernel.wind_at(context.get_time(), self._packed,
                            np.asarray(drawn.gust_starts_s, float), drawn.series(), out)
        output.SetFromVector(out)
