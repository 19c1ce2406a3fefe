"""The UAV's own odometry without GPS, as its autopilot reports it: the true state with
modelled errors (``odometry`` settings). The noise model is a pure function of the seed and
the tick; :class:`UavOdometry` is the Drake system."""

from __future__ import annotations

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_landing.common.rng import StreamRng
from drake_landing.common.seeded import SeededSystem
from drake_landing.vehicle.settings import OdometryConfig
from drake_landing.vehicle.vectors import (  # noqa: F401 (the layout's home is vectors)
    ODOMETRY_FIELDS,
    ODOMETRY_SIZE,
    STATE_SIZE,
    Odometry,
    UavState,
)

# The noise stream of the odometry is drawn apart from every other of the seed's.
_STREAM = 0x0D0
_RNG = StreamRng()  # default_rng's draws, seeded fast


def scale_error(config: OdometryConfig, seed: int) -> float:
    """The run's flow-velocity scale error (a fraction)."""
    return float(_RNG.seeded([_STREAM, seed, 0]).normal(0.0, 1.0)
                 * config.velocity_scale_error)


def tick_noise(config: OdometryConfig, seed: int, tick: int, period_s: float) -> np.ndarray:
    """[roll, pitch, yaw (rad), body forward, left, up (m/s), yaw-bias step (rad)] drawn for
    one tick."""
    n = _RNG.seeded([_STREAM, seed, 1, tick]).normal(size=7)
    a, y = math.radians(config.attitude_noise_deg), math.radians(config.yaw_noise_deg)
    v, vz = config.velocity_noise_mps, config.vertical_velocity_noise_mps
    walk = math.radians(config.yaw_drift_deg_per_sqrt_s) * math.sqrt(period_s)
    return n * np.array([a, a, y, v, v, vz, walk])


def measure(uav_state, noise, yaw_bias: float, scale: float) -> np.ndarray:
    """The odometry of a true state: the attitude with its noise and the heading's bias; the
    velocity measured in the heading frame (scaled, noisy) and reported in the odometry
    frame (turned by the bias)."""
    uav = UavState(uav_state)
    yaw = uav.yaw
    c, s = math.cos(yaw), math.sin(yaw)
    vx, vy = uav.vx, uav.vy
    forward = (c * vx + s * vy) * (1.0 + scale) + noise[3]
    left = (-s * vx + c * vy) * (1.0 + scale) + noise[4]
    yaw_odo = yaw + yaw_bias + noise[2]
    # The flow is turned into the odometry frame by the heading the autopilot believes.
    heading = yaw + yaw_bias
    ch, sh = math.cos(heading), math.sin(heading)
    return np.array([uav.roll + noise[0], uav.pitch + noise[1], yaw_odo,
                     ch * forward - sh * left, sh * forward + ch * left, uav.vz + noise[5],
                     uav.z])


class UavOdometry(SeededSystem, LeafSystem):
    """The autopilot's own attitude and velocity, with the errors of ``odometry``: white
    noise drawn every ``period_s`` (held between ticks), a random-walk heading bias and a
    per-run velocity scale error, from the scenario's seed.

    .. pydrake_system::

        name: UavOdometry
        input_ports:
        - uav_state
        output_ports:
        - odometry

    - ``uav_state`` (12): the true state from :class:`UavPlant`.
    - ``odometry`` (7): ``[roll, pitch, yaw (rad), vx, vy, vz (m/s, in the odometry frame,
      which turns with the heading's bias), altitude (m)]``.
    """

    def __init__(self, config: OdometryConfig, seed: int, period_s: float):
        super().__init__()
        self._config, self._period = config, period_s
        self._declare_seed(seed, lambda s: scale_error(config, s))
        self._uav = self.DeclareVectorInputPort("uav_state", STATE_SIZE)
        # [yaw bias (rad), this tick's noise (6)]
        self._noise = self.DeclareDiscreteState(7)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)
        self._odometry = self.DeclareVectorOutputPort(
            "odometry", ODOMETRY_SIZE, self._calc,
            prerequisites_of_calc={self.xd_ticket(), self._uav.ticket(),
                                   self.seed_ticket()})

    def uav_state_input_port(self):
        return self._uav

    def odometry_output_port(self):
        return self._odometry

    def _update(self, context, discrete_state):
        tick = round(context.get_time() / self._period)
        state = context.get_discrete_state(self._noise).get_value()
        noise = tick_noise(self._config, self.seed(context), tick, self._period)
        discrete_state.get_mutable_vector(self._noise).SetFromVector(
            np.append(state[0] + noise[6], noise[:6]))

    def _calc(self, context, output):
        state = context.get_discrete_state(self._noise).get_value()
        output.SetFromVector(measure(self._uav.Eval(context), state[1:], state[0],
                                     self.drawn(context)))
