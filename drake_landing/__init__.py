"""drake_landing: GPS-free, vision-based landing of a VTOL quadrotor on a moving platform,
simulated with Drake's systems framework.

The entry points a notebook or a script needs (``import drake_landing as dl``)::

    scenario = dl.load_scenario("scenarios/straight_2mps.yaml", ["camera.kind: keypoints"])
    result = dl.run_landing(scenario, "out/")                 # one landing: result.json
    summary = dl.run_sweep(scenario, "sweep/", runs=100)      # randomized landings
    models = dl.analyse_loop(scenario)                        # every loop's margins
    landing = dl.build_landing_diagram(scenario)              # the Drake diagram itself

Scenarios
    :func:`load_scenario`, :func:`scenario_path` (a shipped one by name),
    :func:`scenario_to_dict`, :class:`Scenario`, :class:`ConfigError`.
The diagram
    :func:`build_landing_diagram` (a :class:`LandingDiagram`: the diagram and its
    systems), :func:`make_simulator`, :func:`reset_simulator` (the same diagram rewound to
    another seed's run), :func:`set_run_seed`.
One landing
    :func:`run_landing` (or :func:`run` with :class:`RunOptions`), :func:`summary_line`,
    :func:`read_log` (a run's log.csv as arrays).
Sweeps
    :func:`run_sweep` (or :func:`run_monte_carlo` with :class:`SweepOptions`),
    :func:`read_runs` (runs.csv), :func:`run_config` (one run's resolved scenario).
The loop in the frequency domain
    :func:`analyse_loop` (every axis, level and speed), :func:`loop_model`,
    :func:`loop_margins`, :func:`linear_step`, :func:`nonlinear_forward_step`,
    :func:`frozen_level`, :func:`step_metrics`.
The controller's gains
    :class:`PidGains` (one level), :class:`PidSetup` (the whole schedule of a scenario),
    :func:`select_level` (the schedule's level for an error, with hysteresis).
The estimator step by step
    :class:`CueRenderer` (the cue rendered from chosen relative poses),
    :class:`EstimatorSetup`, :func:`detect_corners`, :func:`order_corners`,
    :func:`outer_corners` (the checkerboard's corners on its margin), :func:`estimate_pose`,
    :func:`yaw_of`.
The relative-state estimator (``estimator.filter: kalman``)
    :mod:`relative_state` (the extended Kalman filter, pure: ``step``, ``measure``,
    ``mirrored``, ``measurement_noise``, ``platform_motion``), :class:`RelativeStateSetup`
    (its parameters from a scenario).
Figures and studies
    :mod:`figures` (a run's figures from its log, camera frames with the corners),
    :mod:`loop_figures` (Bode, Nyquist, steps), :mod:`landing_study` (the paper's Table 2
    and landing-points figure from a sweep), :mod:`vision_study` (the estimator against
    rendered ground truth: validation, approach, range).

A learning environment (``pip install -e ".[rl]"``)
    :class:`LandingEnv` (a Gymnasium environment, ``drake_landing/Landing-v0`` once
    ``drake_landing.gym`` is imported), :class:`RewardConfig`, :mod:`gym_observations`
    (the estimate observation's fields, units and bounds).

Everything else is importable from its block (see docs/architecture.md); names are loaded
on first use, so ``import drake_landing`` stays cheap.
"""

# ruff: noqa: F401  (the TYPE_CHECKING block is the API, read by _public_names and __all__)
import ast
import importlib
from pathlib import Path
from typing import TYPE_CHECKING

__version__ = "0.1.0"

if TYPE_CHECKING:  # the public API: plain re-exports of the definitions themselves
    from drake_landing.common.paths import scenario_path
    from drake_landing.common.settings import ConfigError
    from drake_landing.control.pid import select_level
    from drake_landing.control.scheduled_pid import PidSetup
    from drake_landing.control.settings import PidGains
    from drake_landing.cue_pose.estimator import EstimatorSetup
    from drake_landing.cue_pose.pose import estimate_pose, yaw_of
    from drake_landing.cues.board_edges import outer_corners
    from drake_landing.cues.corner_detection import detect_corners, order_corners
    from drake_landing.estimation import relative_state
    from drake_landing.estimation.relative_state_estimator import RelativeStateSetup
    from drake_landing.gym import observations as gym_observations
    from drake_landing.gym.env import LandingEnv
    from drake_landing.gym.settings import RewardConfig
    from drake_landing.loop import plots as loop_figures
    from drake_landing.loop.analysis import analyse_loop, loop_margins, loop_model
    from drake_landing.loop.steps import (
        frozen_level,
        linear_step,
        nonlinear_forward_step,
        step_metrics,
    )
    from drake_landing.scenario.loading import load_scenario, scenario_to_dict
    from drake_landing.scenario.schema import Scenario
    from drake_landing.sim import figures
    from drake_landing.sim.diagram import LandingDiagram, build_landing_diagram
    from drake_landing.sim.figures import read_log
    from drake_landing.sim.run import RunOptions, run, run_landing, summary_line
    from drake_landing.sim.simulator import make_simulator, reset_simulator, set_run_seed
    from drake_landing.studies import landing as landing_study
    from drake_landing.studies import vision as vision_study
    from drake_landing.studies.vision import CueRenderer
    from drake_landing.sweeps.monte_carlo import (
        SweepOptions,
        read_runs,
        run_config,
        run_monte_carlo,
        run_sweep,
    )


def _public_names() -> dict[str, tuple[str, str | None]]:
    """Public name -> (module, attribute; None: the module itself), read from the block
    above, so that the names are written once and import on first use (``import
    drake_landing`` stays cheap: it imports neither Drake nor OpenCV)."""
    tree = ast.parse(Path(__file__).read_text())
    block = next(node for node in tree.body if isinstance(node, ast.If)
                 and getattr(node.test, "id", None) == "TYPE_CHECKING")
    names = {}
    for node in block.body:
        for alias in node.names:
            public = alias.asname or alias.name
            if f"{node.module}.{alias.name}" in _SUBMODULES:
                names[public] = (f"{node.module}.{alias.name}", None)
            else:
                names[public] = (node.module, alias.name)
    return names


# The re-exported modules (the rest are functions and classes).
_SUBMODULES = {"drake_landing.estimation.relative_state", "drake_landing.gym.observations",
               "drake_landing.loop.plots", "drake_landing.sim.figures",
               "drake_landing.studies.landing", "drake_landing.studies.vision"}
_API = _public_names()
__all__ = sorted(_API)


def __getattr__(name: str):
    if name not in _API:
        raise AttributeError(f"module 'drake_landing' has no attribute {name!r}")
    module, attribute = _API[name]
    value = importlib.import_module(module)
    if attribute is not None:
        value = getattr(value, attribute)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_API))
