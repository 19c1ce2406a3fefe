"""The UAV's flight as one Drake system: the autopilot, the rigid body, the wind and the
touchdown stepped over each outer-loop tick by one call of the compiled kernel."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from pydrake.systems.framework import (
    EventStatus,
    LeafSystem,
    PublishEvent,
    WitnessFunctionDirection,
)

from drake_landing.common import compiled
from drake_landing.common.named_vector import named_vector
from drake_landing.common.seeded import SeededSystem
from drake_landing.monitor.landing_monitor import CONTACT_TOLERANCE_M, TouchdownGeometry
from drake_landing.vehicle.dynamics import STATE_SIZE, InnerLoop, check_command
from drake_landing.world.platform_path import PlatformPath
from drake_landing.world.settings import PlatformConfig, WindConfig
from drake_landing.world.wind import (
    TURBULENCE_STEP_S,
    draw_wind,
    mean_airspeed,
    wind_active,
)

if TYPE_CHECKING:
    from drake_landing.scenario.schema import Scenario

kernel = compiled.load("drake_landing.flight.kernel")
wind_kernel = compiled.load("drake_landing.world.wind_kernel")
touchdown_kernel = compiled.load("drake_landing.monitor.touchdown_kernel")

# The update that steps a tick runs this long after the tick's discrete updates (which read
# the state at the tick and set the command it flies with).
STEP_OFFSET_S = 1e-9
# Knots a tick can store: five steps, or a touchdown's isolation restarts (at most one a
# halving of a step).
MAX_KNOTS = 64
# The discrete state: the tick's knots (how many, their times and the UAV's states, which
# the state output interpolates between), the touchdown's time (inf: none), and the
# command and force the tick was flown with.
FlightState = named_vector("FlightState", [
    "knot_count", "touchdown_t", ("command", 4), ("force", 3), ("knot_t", MAX_KNOTS),
    ("knot_x", MAX_KNOTS * STATE_SIZE)])
STATE_VECTOR_SIZE = FlightState.size


@dataclass(frozen=True)
class FlightSetup:
    """What the flight steps: the inner loop and body, the tick and the integrator's step,
    the wind, and where the UAV can touch down (None: nowhere, it flies on)."""
    inner_loop: InnerLoop
    period_s: float
    max_step_s: float
    isolation_s: float  # the touchdown's witness isolation length
    duration_s: float
    wind: WindConfig
    airspeed_mps: float = 0.0  # the mean airspeed the turbulence is swept past at
    airspeed_heading_rad: float = 0.0
    platform: PlatformConfig | None = None
    touchdown: TouchdownGeometry | None = None

    @classmethod
    def from_scenario(cls, s: Scenario) -> FlightSetup:
        """From the scenario's uav, autopilot, wind, platform, landing and simulator
        sections (the witness isolation length Drake's Simulator uses in fixed-step mode:
        0.01 x accuracy x the maximum step)."""
        airspeed, heading = mean_airspeed(s.platform, s.wind)
        return cls(inner_loop=InnerLoop.from_params(s.uav, s.autopilot),
                   period_s=s.outer_loop_period_s, max_step_s=s.simulator.max_step_size,
                   isolation_s=0.01 * s.simulator.accuracy * s.simulator.max_step_size,
                   duration_s=s.duration_s, wind=s.wind, airspeed_mps=airspeed,
                   airspeed_heading_rad=heading, platform=s.platform,
                   touchdown=TouchdownGeometry.from_scenario(s))


@dataclass(frozen=True)
class FlightDraw:
    """A run's draws as the kernel reads them: the gusts' starts, the turbulence series,
    and the platform's path tabulated every step (for the touchdown)."""
    gusts: np.ndarray
    turbulence: np.ndarray  # (n, 3); n = 0 without turbulence
    platform: np.ndarray  # (m, 12)


def draw_flight(setup: FlightSetup, seed: int) -> FlightDraw:
    """The seed's wind and platform path (the same draws as the Wind and
    PlatformTrajectory systems of that seed)."""
    wind = draw_wind(setup.wind, setup.duration_s, seed, setup.airspeed_mps,
                     setup.airspeed_heading_rad) if wind_active(setup.wind) else None
    gusts = np.zeros(0) if wind is None else np.asarray(wind.gust_starts_s, float)
    turbulence = np.zeros((0, 3)) if wind is None else wind.series()
    platform = np.zeros((2, 12))
    if setup.platform is not None and setup.touchdown is not None:
        path = PlatformPath(setup.platform, setup.duration_s, seed)
        n = int(math.ceil(setup.duration_s / setup.max_step_s)) + 2
        platform = np.ascontiguousarray(path.states(np.arange(n) * setup.max_step_s))
    return FlightDraw(gusts, turbulence, platform)


class UavFlight(SeededSystem, LeafSystem):
    """The UAV's inner-loop autopilot, rigid body, wind and touchdown, stepped over each
    outer-loop tick by one compiled call (:mod:`drake_landing.flight.kernel`): the
    reference ``Autopilot`` + ``UavPlant`` (+ ``Wind``) integrated with Drake's fixed-step
    ``runge_kutta3`` as the Simulator integrates them, and the ``LandingMonitor``'s
    witnesses located as the Simulator locates them, in one call a tick instead of a
    Python callback at every integrator stage.

    The tick's step runs just after the tick's discrete updates (``STEP_OFFSET_S``), with
    the command they set; between ticks the state is re-integrated from the nearest step
    (as Drake's witness isolation does), so the ``state`` output is the reference's at any
    time. At a touchdown a time witness ends the simulation at the isolated instant.

    .. pydrake_system::

        name: UavFlight
        input_ports:
        - command
        - external_force
        output_ports:
        - state
        - wind_velocity

    - ``command`` (4, %): ``[roll, pitch, yaw, throttle]``, held over the tick; outside
      -100..100 % (or NaN) raises :class:`~drake_landing.vehicle.autopilot.
      CommandRangeError`, as the reference autopilot does.
    - ``external_force`` (3, N, world): optional (zero if unconnected), held over the tick.
    - ``state`` (12): ``[p_WB (m), rpy (rad), v_WB (m/s), w_WB_B (rad/s)]``, as
      ``UavPlant``'s.
    - ``wind_velocity`` (3, m/s, world): the air's velocity the drag acts relative to.

    Set the state with :meth:`set_state` (there is no continuous state to set).
    """

    def __init__(self, setup: FlightSetup, seed: int = 0):
        super().__init__()
        self._setup = setup
        self._params = setup.inner_loop.kernel_params()
        self._geometry = touchdown_kernel.pack_geometry(False) if setup.touchdown is None \
            else setup.touchdown.kernel_params(CONTACT_TOLERANCE_M)
        w = setup.wind
        direction = math.radians(w.direction_deg)
        self._wind = wind_kernel.pack_wind([math.cos(direction), math.sin(direction), 0.0],
                                      w.speed_mps, w.gust_amplitude_mps, w.gust_length_s,
                                      TURBULENCE_STEP_S) if wind_active(w) else \
            wind_kernel.pack_wind([0.0, 0.0, 0.0], 0.0, 0.0, 1.0, TURBULENCE_STEP_S)
        self._work = np.zeros((11, STATE_SIZE))
        self._declare_seed(seed, lambda s: draw_flight(setup, s))
        self._command = self.DeclareVectorInputPort("command", 4)
        self._force = self.DeclareVectorInputPort("external_force", 3)
        self._state_index = self.DeclareDiscreteState(self._held(np.zeros(STATE_SIZE)))
        self.DeclarePeriodicUnrestrictedUpdateEvent(setup.period_s, STEP_OFFSET_S,
                                                    self._fly)
        tickets = {self.time_ticket(), self.xd_ticket(), self.seed_ticket()}
        self._state = self.DeclareVectorOutputPort("state", STATE_SIZE, self._calc_state,
                                                   prerequisites_of_calc=tickets)
        self._wind_velocity = self.DeclareVectorOutputPort(
            "wind_velocity", 3, self._calc_wind,
            prerequisites_of_calc={self.time_ticket(), self.seed_ticket()})
        self._touchdown = self.MakeWitnessFunction(
            "touchdown", WitnessFunctionDirection.kPositiveThenNonPositive,
            self._until_touchdown, PublishEvent(self._terminate))

    @property
    def setup(self) -> FlightSetup:
        return self._setup

    @property
    def inner_loop(self) -> InnerLoop:
        return self._setup.inner_loop

    def command_input_port(self):
        return self._command

    def external_force_input_port(self):
        return self._force

    def state_output_port(self):
        return self._state

    def wind_velocity_output_port(self):
        return self._wind_velocity

    @staticmethod
    def _held(x) -> np.ndarray:
        """A state vector holding x at every time until the next tick steps it."""
        v = FlightState(np.zeros(STATE_VECTOR_SIZE))
        v.knot_count, v.touchdown_t, v.knot_t_0 = 1, math.inf, -math.inf
        v.knot_x[:STATE_SIZE] = x
        return np.asarray(v)

    def set_state(self, context, x) -> None:
        """Puts the UAV at state x (12) in this system's context, held until the next tick
        steps it (set it at a tick time)."""
        context.SetDiscreteState(0, self._held(np.asarray(x, float)))

    def touchdown_time(self, context) -> float:
        """When the touchdown the last step found happens (inf: none)."""
        return float(FlightState(context.get_discrete_state(0).get_value()).touchdown_t)

    def _fly(self, context, state):
        setup = self._setup
        t = context.get_time()
        tick = round((t - STEP_OFFSET_S) / setup.period_s)
        stored = FlightState(context.get_discrete_state(0).get_value())
        x0 = stored.knot_x.reshape(MAX_KNOTS, STATE_SIZE)[int(stored.knot_count) - 1].copy()
        command = np.array(self._command.Eval(context), float)
        check_command(command)
        force = np.array(self._force.Eval(context), float) if self._force.HasValue(context) \
            else np.zeros(3)
        new = FlightState(
            state.get_mutable_discrete_state().get_mutable_vector(0).get_mutable_value())
        drawn = self.drawn(context)
        knots, touchdown = kernel.fly(
            x0, tick * setup.period_s, (tick + 1) * setup.period_s, setup.max_step_s,
            setup.isolation_s, command, force, self._params, self._wind, drawn.gusts,
            drawn.turbulence, self._geometry, drawn.platform, setup.max_step_s, self._work,
            new.knot_t, new.knot_x.reshape(MAX_KNOTS, STATE_SIZE))
        if knots < 0:
            raise RuntimeError(f"UavFlight: more than {MAX_KNOTS} integration steps in the "
                               f"tick at {t:.6f} s isolating a touchdown")
        new.knot_count = knots
        new.touchdown_t = touchdown if touchdown >= 0 else math.inf
        new.command, new.force = command, force
        if 0 <= touchdown <= t:
            return EventStatus.ReachedTermination(self, "touchdown")
        return EventStatus.Succeeded()

    def _calc_state(self, context, output):
        stored = FlightState(context.get_discrete_state(0).get_value())
        count = int(stored.knot_count)
        times = stored.knot_t[:count]
        t = context.get_time()
        i = max(int(np.searchsorted(times, t, side="right")) - 1, 0)
        x_i = stored.knot_x.reshape(MAX_KNOTS, STATE_SIZE)[i].copy()
        if i == count - 1 or times[i] == t:
            output.SetFromVector(x_i)
            return
        drawn = self.drawn(context)
        out = np.empty(STATE_SIZE)
        kernel.state_at(self._params, x_i, times[i], t - times[i],
                        stored.command.copy(), stored.force.copy(), self._wind,
                        drawn.gusts, drawn.turbulence, self._work, out)
        output.SetFromVector(out)

    def _calc_wind(self, context, output):
        drawn = self.drawn(context)
        out = np.empty(3)
        wind_kernel.wind_at(context.get_time(), self._wind, drawn.gusts, drawn.turbulence, out)
        output.SetFromVector(out)

    def DoGetWitnessFunctions(self, context):
        """The touchdown's time witness while a touchdown is ahead (re-read after each
        tick's step, an unrestricted update)."""
        return [self._touchdown] if math.isfinite(self.touchdown_time(context)) else []

    def _until_touchdown(self, context):
        return self.touchdown_time(context) - context.get_time()

    def _terminate(self, context, event):
        return EventStatus.ReachedTermination(self, "touchdown")

