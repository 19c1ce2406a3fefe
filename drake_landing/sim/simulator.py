"""A built landing diagram's Simulator: its initial state, its run's seed, and its reset to
another run (a learning environment's episodes, a sweep's runs) without a rebuild."""

from __future__ import annotations

import json
import math
from typing import TYPE_CHECKING

import numpy as np

from drake_landing.common.seeded import SeededSystem
from drake_landing.scenario.schema import Scenario
from drake_landing.vehicle.dynamics import STATE_SIZE
from drake_landing.world.platform_path import PlatformPath

if TYPE_CHECKING:
    from drake_landing.sim.diagram import LandingDiagram


def initial_uav_state(scenario: Scenario, path: PlatformPath | None = None) -> np.ndarray:
    """On the ground at (initial.forward_m, initial.side_m) from the pad centre in the
    platform frame at t = 0, yawed initial.yaw_deg from the platform's heading. path: the
    run's platform path, if already drawn (else drawn from the scenario)."""
    if path is None:
        path = PlatformPath(scenario.platform, scenario.duration_s, scenario.seed)
    p0 = path.state(0.0)
    heading = p0[3]
    fwd, side = scenario.initial.forward_m, scenario.initial.side_m
    x = np.zeros(STATE_SIZE)
    x[0] = p0[0] + math.cos(heading) * fwd - math.sin(heading) * side
    x[1] = p0[1] + math.sin(heading) * fwd + math.cos(heading) * side
    x[2] = scenario.uav.body_size_m[2] / 2  # Resting on the ground (z = 0).
    x[5] = heading + math.radians(scenario.initial.yaw_deg)
    if scenario.initial.altitude_m > 0:
        # Airborne, flying with the platform's mean velocity (its course and speed, not the
        # deck's oscillation).
        x[2] = scenario.initial.altitude_m
        speed = scenario.platform.speed_mps if scenario.platform.kind == "ship" else 0.0
        x[6], x[7] = speed * math.cos(heading), speed * math.sin(heading)
    return x


def set_initial_conditions(landing: LandingDiagram, root_context, scenario: Scenario) -> None:
    """Puts the UAV at the scenario's initial state in the root context, beside the
    platform path of the context's seed (drawn once, by the PlatformTrajectory)."""
    platform = landing.platform
    path = platform.path_in(platform.GetMyContextFromRoot(root_context))
    landing.set_uav_state(root_context, initial_uav_state(scenario, path))


def diagram_key(config: dict) -> str:
    """What a built diagram depends on: a scenario's plain data but for its seed and initial
    pose, which a reset sets (:func:`reset_simulator`)."""
    return json.dumps({k: v for k, v in config.items() if k not in ("seed", "initial")},
                      sort_keys=True)


def set_run_seed(landing: LandingDiagram, root_context, seed: int) -> None:
    """Gives every seeded system of the diagram (its paths, noise, faults, turbulence) the
    run of `seed` in root_context: the same draws as a diagram built with that seed."""
    for system in landing.diagram.GetSystems():
        if isinstance(system, SeededSystem):
            system.set_seed(system.GetMyMutableContextFromRoot(root_context), seed)


def reset_simulator(landing: LandingDiagram, simulator, scenario: Scenario) -> None:
    """Rewinds a built diagram's simulator to the start of the scenario's run: the default
    context (state, parameters) at t = 0, empty logs, the scenario's seed and initial
    state. The scenario must be the one the diagram was built from but for ``seed`` and
    ``initial`` (what its context holds); call ``simulator.Initialize()`` next."""
    context = simulator.get_mutable_context()
    context.SetTime(0.0)
    landing.diagram.SetDefaultContext(context)
    for log in (landing.uav_log, landing.platform_log, landing.command_log,
                landing.estimate_log, landing.mode_log, landing.kf_log):
        if log is not None:
            log.FindMutableLog(context).Clear()
    set_run_seed(landing, context, scenario.seed)
    set_initial_conditions(landing, context, scenario)


def make_simulator(landing: LandingDiagram, scenario: Scenario):
    """A Simulator configured from scenario.simulator, with the initial conditions set. The
    context's accuracy is set too: the LandingMonitor's witness functions need it."""
    from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
    simulator = Simulator(landing.diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    context = simulator.get_mutable_context()
    context.SetAccuracy(scenario.simulator.accuracy)
    set_initial_conditions(landing, context, scenario)
    return simulator
