"""Step responses: the linear loop model's, and the full nonlinear diagram's with one gain
level frozen, to check the linear model against the simulator."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import control
import numpy as np

from drake_landing.loop.analysis import LoopModel, axis_levels, trim
from drake_landing.world.platform_path import PlatformPath

if TYPE_CHECKING:
    from drake_landing.scenario.schema import Scenario


@dataclass
class StepMetrics:
    """A normalized step response's overshoot, 90 % rise time and settled value."""
    overshoot: float  # fraction of the step
    rise_time_s: float  # to 90 % of the step, from the step
    settled: float  # mean of the last second, fraction of the step


def step_metrics(t: np.ndarray, y: np.ndarray) -> StepMetrics:
    """y normalized by the step (0 before, 1 commanded), t from the step."""
    above = np.nonzero(y >= 0.9)[0]
    rise = float(t[above[0]]) if len(above) else math.nan
    tail = y[t >= t[-1] - 1.0]
    return StepMetrics(overshoot=float(max(y.max() - 1.0, 0.0)), rise_time_s=rise,
                       settled=float(tail.mean()))


def linear_step(model: LoopModel, duration_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(t, y): the estimator quantity after a unit setpoint-offset step at t = 0."""
    t = np.arange(0.0, duration_s + 1e-9, model.period_s)
    response = control.step_response(model.reference, t)
    return np.asarray(response.time), np.asarray(response.outputs).ravel()


def frozen_level(scenario: Scenario, axis: str, level: int) -> Scenario:
    """The scenario with every level of the axis's schedule set to `level`'s gains."""
    k = scenario.controller
    g = axis_levels(scenario, axis)[level - 1]
    field = {"pitch": "pitch_levels", "roll": "roll_levels", "yaw": "yaw_levels"}.get(axis)
    if field is None:
        return scenario
    n = len(getattr(k, field))
    controller = dataclasses.replace(k, **{field: [dataclasses.replace(g)
                                                   for _ in range(n)]})
    return dataclasses.replace(scenario, controller=controller)


def approach_ramp_scenario(scenario: Scenario) -> Scenario:
    """The scenario whose pitch and roll PIDs are the loop inside the closing-speed
    reference's ramp (approach_start_m < |error| and the reference below its cap): the
    reference adds approach_gain_per_s x (|error| - start) to the derivative's target, so
    locally kp becomes kp + kd x approach_gain_per_s. Its margins say how the far approach
    is damped (a large-signal region; the loop at the setpoint is the scenario's own)."""
    k = scenario.controller
    a = k.approach_gain_per_s

    def ramp(levels):
        return [dataclasses.replace(g, kp=g.kp + g.kd * a) for g in levels]

    return dataclasses.replace(scenario, controller=dataclasses.replace(
        k, pitch_levels=ramp(k.pitch_levels), roll_levels=ramp(k.roll_levels)))


def nonlinear_forward_step(scenario: Scenario, level: int, speed_mps: float,
                           step_m: float = 0.2, standoff_m: float = 1.0,
                           settle_s: float = 30.0, duration_s: float = 12.0
                           ) -> tuple[np.ndarray, np.ndarray]:
    """(t, y): the full landing diagram (keypoint camera, flight modes) with the pitch
    schedule frozen at `level`, flying alongside the platform at speed_mps standoff_m behind
    the pad (outside every landing box), then the forward setpoint moved step_m closer at
    t = settle_s (long enough for the integral to take over the drag the feedforward
    leaves). y is the true forward distance change / -step_m, t from the step.
    The closing-speed reference is off: the analysed loop is the one inside
    controller.approach_start_m, and a frozen level without integral (level 1) sits about
    0.3 m off at 6-8.5 m/s (the drag the feedforward leaves), where the reference would act;
    its own loop is :func:`approach_ramp_scenario`'s."""
    from drake_landing.sim.diagram import build_landing_diagram, make_simulator
    s = frozen_level(scenario, "pitch", level)
    s = dataclasses.replace(
        s, duration_s=settle_s + duration_s + 1.0,
        controller=dataclasses.replace(s.controller, approach_speed_mps=0.0),
        camera=dataclasses.replace(s.camera, kind="keypoints"),
        platform=dataclasses.replace(s.platform, kind="straight", speed_mps=speed_mps,
                                     accel_mps2=1000.0, heading_deg=0.0))
    landing = build_landing_diagram(s)
    simulator = make_simulator(landing, s)
    context = simulator.get_mutable_context()
    # In flight at the trim, standoff_m behind the pad, instead of on the ground.
    x0, _ = trim(s, speed_mps)
    x0[0] -= standoff_m
    landing.set_uav_state(context, x0)
    port = landing.diagram.GetInputPort("setpoint_offset")
    port.FixValue(context, [0.0, standoff_m, 0.0, 0.0])
    simulator.Initialize()
    simulator.AdvanceTo(settle_s)
    port.FixValue(context, [0.0, standoff_m - step_m, 0.0, 0.0])
    simulator.AdvanceTo(settle_s + duration_s)
    uav = landing.uav_log.FindLog(context)
    path = PlatformPath(s.platform, s.duration_s)
    t = uav.sample_times()
    behind = np.array([path.state(ti)[0] for ti in t]) - uav.data()[0]
    before = behind[np.abs(t - settle_s) < 1e-6][0]
    keep = t >= settle_s - 1e-9
    return t[keep] - settle_s, (before - behind[keep]) / step_m
