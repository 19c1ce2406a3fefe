"""The scenario: every block's settings composed, and the run's own (seed, duration, start,
sweep draws, the open-loop script, the integrator).

A scenario is everything needed to reproduce a run. It is loaded the way Drake's
``examples/hardware_sim`` loads its ``Scenario`` (``drake_landing.scenario.loading``):
``yaml_load_typed`` from a file, then YAML override text merged on top.
"""

# No "from __future__ import annotations": Drake's YAML loader reads the field types.
from dataclasses import dataclass, field

from pydrake.systems.analysis import SimulatorConfig

from drake_landing.camera.settings import CameraConfig, FaultsConfig
from drake_landing.control.settings import CommandStep, ControllerConfig, GuidanceConfig
from drake_landing.cue_pose.settings import EstimatorConfig
from drake_landing.cues.settings import CueConfig
from drake_landing.estimation.settings import KalmanConfig
from drake_landing.monitor.settings import LandingConfig
from drake_landing.vehicle.settings import AutopilotParams, OdometryConfig, UavParams
from drake_landing.world.settings import PlatformConfig, WindConfig

# The meaning of each field of Drake's SimulatorConfig, the scenario's `simulator` section
# (a pydrake struct: it carries no comments of its own).
SIMULATOR_FIELDS = {
    "integration_scheme": "Drake's integrator: runge_kutta3, implicit_euler, ...",
    "max_step_size": "the integrator's largest (with error control off: every) step",
    "accuracy": "error control's target accuracy; also how finely a touchdown witness is "
                "located",
    "use_error_control": "false: fixed steps of max_step_size",
    "start_time": "the simulation's start time",
    "target_realtime_rate": "0: as fast as possible (--meshcat sets 1)",
    "publish_every_time_step": "Drake's deprecated force-publish switch (leave false)",
}


@dataclass
class InitialConfig:
    """UAV start relative to the pad centre in the platform frame P at t = 0, on the ground
    (altitude_m 0) or airborne at altitude_m above the ground or sea, flying with the
    platform (a ship's astern approach)."""

    forward_m: float = -3.0  # ahead of the pad centre (negative: behind it)
    side_m: float = 1.5  # left of the pad centre (P's +y)
    yaw_deg: float = 0.0  # heading relative to the platform's, anticlockwise
    altitude_m: float = 0.0  # 0: on the ground; > 0: airborne, with the platform's speed


@dataclass
class MonteCarloConfig:
    """Per-run draws of drake_landing.monte_carlo: initial conditions uniform in these
    [low, high] ranges, and the platform speed and landing threshold cycling through these
    lists (empty: the scenario's own value), run i taking cell i mod (speeds x thresholds)."""

    initial_forward_m: list[float] = field(  # [low, high] of initial.forward_m
        default_factory=lambda: [-3.5, -2.5])
    initial_side_m: list[float] = field(  # [low, high] of initial.side_m
        default_factory=lambda: [1.0, 2.0])
    initial_yaw_deg: list[float] = field(  # [low, high] of initial.yaw_deg
        default_factory=lambda: [-10.0, 10.0])
    speeds_mps: list[float] = field(default_factory=list)  # platform speeds to cycle through
    thresholds_m: list[float] = field(default_factory=list)  # landing boxes to cycle through


@dataclass
class Scenario:
    """A whole run: every section of the YAML schema (docs/scenario_reference.md), with its
    defaults."""
    seed: int = 0  # every random draw (noise, faults, gusts, seas) derives from it
    duration_s: float = 30.0  # the run ends at this time if it has not touched down
    outer_loop_period_s: float = 0.1  # camera, estimator, flight modes and PID tick
    uav: UavParams = field(default_factory=UavParams)  # the vehicle
    autopilot: AutopilotParams = field(default_factory=AutopilotParams)  # the UAV's inner loop
    platform: PlatformConfig = field(default_factory=PlatformConfig)  # the moving platform
    cue: CueConfig = field(default_factory=CueConfig)  # the visual cue
    camera: CameraConfig = field(default_factory=CameraConfig)  # the gimballed camera
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)  # the cue's pose
    kalman: KalmanConfig = field(default_factory=KalmanConfig)  # the relative-state filter
    odometry: OdometryConfig = field(default_factory=OdometryConfig)  # the UAV's own sensing
    controller: ControllerConfig = field(default_factory=ControllerConfig)  # PIDs and modes
    guidance: GuidanceConfig = field(default_factory=GuidanceConfig)  # which cue, how flown
    landing: LandingConfig = field(default_factory=LandingConfig)  # the landing box
    initial: InitialConfig = field(default_factory=InitialConfig)  # the UAV's start
    monte_carlo: MonteCarloConfig = field(default_factory=MonteCarloConfig)  # sweep draws
    faults: FaultsConfig = field(default_factory=FaultsConfig)  # camera faults
    wind: WindConfig = field(default_factory=WindConfig)  # wind and gusts
    # closed_loop: the estimator, flight modes and PID fly the UAV; script: the open-loop
    # `commands` (for identification and tests of the plant).
    control: str = "closed_loop"
    commands: list[CommandStep] = field(  # script: the command steps, held in turn
        default_factory=lambda: [CommandStep(t_s=0.0, throttle_pct=50.0),
                                 CommandStep(t_s=0.5, throttle_pct=0.0)])
    # Drake's SimulatorConfig. Fixed 20 ms RK3 steps (5 per outer-loop tick): the 10 rad/s
    # attitude loop needs no error control at that step; the shipped scenarios land within
    # 0.1 mm of the error-controlled 1e-5 solution at 1.7x its speed
    # (tests/test_landing.py). The accuracy still sets how finely the touchdown is located.
    simulator: SimulatorConfig = field(default_factory=lambda: SimulatorConfig(
        integration_scheme="runge_kutta3", accuracy=1e-5, max_step_size=0.02,
        use_error_control=False))
    # The UAV's autopilot, rigid body, wind and touchdown: compiled (one compiled call a
    # tick, drake_landing.flight), continuous (the Python UavPlant, Autopilot, Wind and
    # LandingMonitor under Drake's integrator: the reference, within 1 mm), or auto:
    # compiled unless the simulator section asks for error control or another scheme.
    inner_loop: str = "auto"
