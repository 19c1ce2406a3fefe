"""The gain-scheduled PID against hand-computed steps."""

import math

import numpy as np
import pytest

from drake_landing.control import pid

DT = 0.1
ONE = pid.AxisSchedule(levels=(pid.Gains(kp=10.0, ki=2.0, kd=4.0),), switch_at=())
THREE = pid.AxisSchedule(levels=(pid.Gains(30.0, 0.0, 10.0), pid.Gains(16.0, 3.0, 38.0),
                                 pid.Gains(20.0, 8.0, 38.0)), switch_at=(6.0, 1.5),
                         hysteresis=0.05, bleed_s=1.0)


def test_p_i_d_terms_by_hand():
    state = pid.initial_axis_state()
    state, step = pid.pid_step(ONE, state, 1.0, DT)
    assert (step.p, step.i, step.d, step.output) == (10.0, 0.0, 0.0, 10.0)  # First step: P.
    state, step = pid.pid_step(ONE, state, 0.98, DT)
    d = (0.98 - 1.0) / DT  # -0.2 m/s: nearly steady, so the integral accumulates
    assert step.d == pytest.approx(4.0 * d)
    assert step.i == pytest.approx(2.0 * 0.98 * DT)
    assert step.output == pytest.approx(10.0 * 0.98 + 2.0 * 0.98 * DT + 4.0 * d)
    # A constant error integrates at ki * e per second.
    for _ in range(10):
        state, step = pid.pid_step(ONE, state, 0.98, DT)
    assert step.i == pytest.approx(2.0 * 0.98 * DT * 11)
    assert step.d == 0.0


def test_no_integration_while_the_error_sweeps():
    """An approach (|de/dt| above integration_rate) does not wind the integral either way."""
    state = pid.initial_axis_state()
    for e in np.linspace(5.0, 0.5, 46):  # closing at 1 m/s
        state, step = pid.pid_step(ONE, state, e, DT)
    assert step.i == 0.0


def test_output_clips_and_integral_does_not_wind_up():
    state = pid.initial_axis_state()
    for _ in range(100):
        state, step = pid.pid_step(ONE, state, 20.0, DT)  # Kp e = 200 %: saturated.
    assert step.output == 100.0
    assert step.i == 0.0  # Conditional integration: no growth while saturated that way.
    # Error reverses: the command leaves saturation at once.
    state, step = pid.pid_step(ONE, state, -1.0, DT)
    assert step.output < 0


def test_integral_limit():
    schedule = pid.AxisSchedule(levels=(pid.Gains(1.0, 50.0, 0.0),), switch_at=(),
                                integral_limit=30.0)
    state = pid.initial_axis_state()
    for _ in range(100):
        state, step = pid.pid_step(schedule, state, 1.0, DT)
    assert step.i == 30.0 and step.output == 31.0


def test_levels_and_hysteresis():
    assert pid.select_level(THREE, 7.0, None) == 0
    assert pid.select_level(THREE, 3.0, None) == 1
    assert pid.select_level(THREE, 1.0, None) == 2
    # From level 0, 5.8 m is not yet far enough inside 6 m (band 0.3 m); 5.6 m is.
    assert pid.select_level(THREE, 5.8, 0) == 0 and pid.select_level(THREE, 5.6, 0) == 1
    # From level 1, 6.2 m is still level 1; 6.4 m is level 0.
    assert pid.select_level(THREE, 6.2, 1) == 1 and pid.select_level(THREE, 6.4, 1) == 0


def test_level_switch_is_bumpless_and_the_offset_bleeds_away():
    schedule = pid.AxisSchedule(levels=(pid.Gains(10.0, 0.0, 5.0), pid.Gains(16.0, 3.0, 38.0),
                                        pid.Gains(20.0, 8.0, 38.0)), switch_at=(6.0, 1.5))
    state = pid.initial_axis_state()
    errors = np.linspace(8.0, 3.0, 51)  # Closing at 1 m/s through the 6 m switch.
    outputs, levels, offsets = [], [], []
    for e in errors:
        state, step = pid.pid_step(schedule, state, e, DT)
        outputs.append(step.output)
        levels.append(step.level)
        offsets.append(step.offset)
    switch = levels.index(1)
    jumps = np.abs(np.diff(outputs))
    assert jumps[switch - 1] < 10.0  # No jump > 10 % from the level change alone.
    assert jumps.max() < 10.0
    # Before the switch: 10 e + 5 de/dt; the step after it, the same value (bumpless, to the
    # change of e in one step); after the bleed the new level's own law holds.
    assert outputs[switch - 1] == pytest.approx(10 * errors[switch - 1] - 5.0, abs=1e-9)
    assert outputs[switch] == pytest.approx(outputs[switch - 1], abs=1e-9)
    k = switch + 25  # 2.5 s: the offset has bled by exp(-2.5)
    assert abs(offsets[k]) == pytest.approx(abs(offsets[switch]) * math.exp(-2.5), rel=1e-6)
    assert outputs[-1] == pytest.approx(
        16 * errors[-1] - 38.0 + state[0] + offsets[-1], abs=1e-6)


def test_override_holds_the_integral():
    state = pid.initial_axis_state()
    state, _ = pid.pid_step(ONE, state, 1.0, DT)
    integral_before = state[0]
    for _ in range(5):
        state, step = pid.pid_step(ONE, state, 1.0, DT, applied=-10.0)  # Overridden.
    assert state[0] == integral_before
    state, step = pid.pid_step(ONE, state, 1.0, DT)  # Flown again: the law as it stands.
    assert state[0] == pytest.approx(integral_before + 2.0 * 1.0 * DT)
    assert step.output == pytest.approx(10.0 * 1.0 + state[0])


def test_scale_change_is_bumpless():
    state = pid.initial_axis_state()
    state, step = pid.pid_step(ONE, state, 2.0, DT, scale=1.0)
    state, scaled = pid.pid_step(ONE, state, 2.0, DT, scale=0.5)
    assert scaled.output == pytest.approx(step.output)  # Continuous at the change ...
    for _ in range(40):
        state, scaled = pid.pid_step(ONE, state, 2.0, DT, scale=0.5)
    assert scaled.output < 0.6 * step.output + 0.5 * scaled.i * 2  # ... then halved P.


def test_closing_speed_reference_only_far_out():
    """approach_rate: nothing inside approach_start_m (the analysed linear loop), a ramp of
    approach_gain_per_s beyond it, capped at approach_speed_mps, with the error's sign."""
    import dataclasses

    from drake_landing.control.scheduled_pid import PidSetup, approach_rate
    from drake_landing.scenario.loading import load_scenario

    setup = PidSetup.from_scenario(load_scenario(None))
    assert (setup.controller.approach_speed_mps, setup.controller.approach_gain_per_s,
            setup.controller.approach_start_m) == (1.0, 1.0, 0.3)
    assert approach_rate(setup, 0.0) == 0.0
    assert approach_rate(setup, 0.3) == 0.0 and approach_rate(setup, -0.29) == 0.0
    assert approach_rate(setup, 0.8) == pytest.approx(0.5)
    assert approach_rate(setup, -0.8) == pytest.approx(-0.5)
    assert approach_rate(setup, 5.0) == 1.0 and approach_rate(setup, -5.0) == -1.0
    off = dataclasses.replace(setup, modes=dataclasses.replace(
        setup.modes, controller=dataclasses.replace(setup.controller, approach_speed_mps=0.0)))
    assert approach_rate(off, 5.0) == 0.0
