"""Wind: a steady air velocity plus seeded 1-cosine gusts, as the UavPlant's wind input."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_landing.world.settings import WindConfig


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
    profile, (A / 2) (1 - cos(2 pi (t - t0) / L)) for t0 <= t < t0 + L (the discrete gust
    of MIL-F-8785C, in time)."""
    v = config.speed_mps
    length = config.gust_length_s
    for t0 in starts:
        if t0 <= t < t0 + length:
            v += 0.5 * config.gust_amplitude_mps * (1 - math.cos(2 * math.pi * (t - t0) / length))
        elif t0 > t:
            break
    return v


class Wind(LeafSystem):
    """The air's velocity in the world frame: ``wind.speed_mps`` towards
    ``wind.direction_deg`` plus seeded 1-cosine gusts along the same direction.

    .. pydrake_system::

        name: Wind
        output_ports:
        - wind_velocity

    - ``wind_velocity`` (3, m/s, world): horizontal, a function of time only.
    """

    def __init__(self, config: WindConfig, duration_s: float, seed: int):
        super().__init__()
        self._config = config
        self._starts = gust_start_times(config, duration_s, seed)
        heading = math.radians(config.direction_deg)
        self._direction = np.array([math.cos(heading), math.sin(heading), 0.0])
        self._output = self.DeclareVectorOutputPort("wind_velocity", 3, self._calc,
                                                    prerequisites_of_calc={self.time_ticket()})

    @property
    def gust_starts_s(self) -> np.ndarray:
        """When the gusts of this run begin (s)."""
        return self._starts

    def wind_velocity_output_port(self):
        return self._output

    def _calc(self, context, output):
        speed = wind_speed_mps(self._config, self._starts, context.get_time())
        output.SetFromVector(speed * self._direction)
