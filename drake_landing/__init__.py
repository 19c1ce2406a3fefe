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

import importlib

from drake_landing import _compat

__version__ = "0.1.0"

# Public name -> (module, attribute); None: the module itself.
_API = {
    "load_scenario": ("scenario.loading", "load_scenario"),
    "scenario_path": ("common.paths", "scenario_path"),
    "scenario_to_dict": ("scenario.loading", "scenario_to_dict"),
    "Scenario": ("scenario.schema", "Scenario"),
    "ConfigError": ("common.settings", "ConfigError"),
    "build_landing_diagram": ("sim.diagram", "build_landing_diagram"),
    "make_simulator": ("sim.simulator", "make_simulator"),
    "reset_simulator": ("sim.simulator", "reset_simulator"),
    "set_run_seed": ("sim.simulator", "set_run_seed"),
    "LandingDiagram": ("sim.diagram", "LandingDiagram"),
    "run_landing": ("sim.run", "run_landing"),
    "run": ("sim.run", "run"),
    "RunOptions": ("sim.run", "RunOptions"),
    "summary_line": ("sim.run", "summary_line"),
    "read_log": ("sim.figures", "read_log"),
    "run_sweep": ("sweeps.monte_carlo", "run_sweep"),
    "run_monte_carlo": ("sweeps.monte_carlo", "run_monte_carlo"),
    "SweepOptions": ("sweeps.monte_carlo", "SweepOptions"),
    "read_runs": ("sweeps.monte_carlo", "read_runs"),
    "run_config": ("sweeps.monte_carlo", "run_config"),
    "analyse_loop": ("loop.analysis", "analyse"),
    "loop_model": ("loop.analysis", "loop_model"),
    "loop_margins": ("loop.analysis", "margins"),
    "linear_step": ("loop.steps", "linear_step"),
    "nonlinear_forward_step": ("loop.steps", "nonlinear_forward_step"),
    "frozen_level": ("loop.steps", "frozen_level"),
    "step_metrics": ("loop.steps", "step_metrics"),
    "PidGains": ("control.settings", "PidGains"),
    "PidSetup": ("control.scheduled_pid", "PidSetup"),
    "select_level": ("control.pid", "select_level"),
    "CueRenderer": ("studies.vision", "CueRenderer"),
    "EstimatorSetup": ("perception.cue_pose_estimator", "EstimatorSetup"),
    "detect_corners": ("cues.corner_detection", "detect_corners"),
    "order_corners": ("cues.corner_detection", "order_corners"),
    "outer_corners": ("cues.board_edges", "outer_corners"),
    "estimate_pose": ("perception.pose", "estimate_pose"),
    "yaw_of": ("perception.pose", "yaw_of"),
    "relative_state": ("estimation.relative_state", None),
    "RelativeStateSetup": ("estimation.relative_state_estimator", "RelativeStateSetup"),
    "figures": ("sim.figures", None),
    "loop_figures": ("loop.plots", None),
    "landing_study": ("studies.landing", None),
    "vision_study": ("studies.vision", None),
    "LandingEnv": ("gym.env", "LandingEnv"),
    "RewardConfig": ("gym.settings", "RewardConfig"),
    "gym_observations": ("gym.observations", None),
}

__all__ = sorted(_API)


def __getattr__(name: str):
    if name not in _API:
        raise AttributeError(f"module 'drake_landing' has no attribute {name!r}")
    module, attribute = _API[name]
    value = importlib.import_module(f"drake_landing.{module}")
    if attribute is not None:
        value = getattr(value, attribute)
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_API))


_compat.install()
