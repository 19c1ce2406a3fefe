"""What the PID takes from the estimated platform motion (the relative-state filter's
``platform_motion`` and wind) and what the paper's chain flies without it."""

import dataclasses
import math
import warnings

import numpy as np
import pytest

from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.control import pid
from drake_landing.control import scheduled_pid as sp
from drake_landing.cue_pose.layout import CUE_POSE_SIZE, CuePoseVector
from drake_landing.scenario.loading import load_scenario
from drake_landing.scenario.schema import Scenario

SETUP = sp.PidSetup.from_scenario(Scenario())
T = SETUP.period_s


def at_rest():
    return np.zeros(12)  # the UAV at rest, heading +x


def pose(fwd, side=0.0, active=True):
    p = np.zeros(CUE_POSE_SIZE)
    CuePoseVector(p).valid, CuePoseVector(p).fwd, CuePoseVector(p).side = 1.0, fwd, side
    CuePoseVector(p).vert = SETUP.vert_setpoint_m
    CuePoseVector(p).filter_active = 1.0 if active else 0.0
    return p


def fly(poses, uav=None, motion=None, offsets=None):
    """The PID over a sequence of poses: the last step's (commands, diagnostics)."""
    states = np.zeros((4, pid.AXIS_STATE_SIZE))
    measured = None
    for k, p in enumerate(poses):
        offset = None if offsets is None else offsets[k]
        states, commands, diagnostics, measured = sp.pid_update(
            SETUP, states, p, None, None, k == 0, at_rest() if uav is None else uav, offset,
            measured, None, 0.0, motion)
    return commands, diagnostics


def derivative(diagnostics, axis):
    return diagnostics[4 * axis + 3]  # [level, P, I, D] per axis


def test_with_the_filters_motion_the_derivative_is_its_relative_velocity():
    """The pitch derivative term is kd times the filter's relative velocity (here closing at
    0.2 m/s inside the approach ramp's start), whatever the vision error did."""
    fwd = SETUP.fwd_setpoint_m + 0.1  # inside approach_start_m: no closing-speed reference
    motion = np.array([1.0, 0.0, 0.0, 0.0, 0.0, -0.2, 0.0])
    _, diagnostics = fly([pose(fwd + 0.05), pose(fwd)], motion=motion)
    level = SETUP.pitch_schedule.levels[int(diagnostics[4])]
    assert derivative(diagnostics, 1) == pytest.approx(level.kd * -0.2)


def test_the_paper_chain_differentiates_the_measured_error_not_the_setpoint():
    """Without the filter: the derivative is the measured forward error's difference; a
    setpoint step between the two frames does not kick it."""
    fwd = SETUP.fwd_setpoint_m + 0.1
    _, diagnostics = fly([pose(fwd + 0.02), pose(fwd)])
    level = SETUP.pitch_schedule.levels[int(diagnostics[4])]
    assert derivative(diagnostics, 1) == pytest.approx(level.kd * -0.02 / T)
    _, stepped = fly([pose(fwd), pose(fwd)],
                     offsets=[np.zeros(4), np.array([0.0, 0.05, 0.0, 0.0])])
    assert derivative(stepped, 1) == pytest.approx(0.0, abs=1e-9)


def test_drag_is_fed_forward_for_the_platforms_velocity_or_the_uavs_own():
    """Flying at 3 m/s beside a platform the filter says moves at 3 m/s: the pitch that
    holds 3 m/s against drag is fed forward; on the paper's chain the UAV's own 3 m/s
    gives the same hold."""
    uav = at_rest()
    uav[6] = 3.0
    hold = sp.drag_feedforward(SETUP, (3.0, 0.0))[1]
    assert hold > 5.0
    p = pose(SETUP.fwd_setpoint_m - sp.fall_back_m(SETUP.modes, uav))  # on the aim point
    with_filter, _ = fly([p, p], uav=uav, motion=np.array([3.0, 0.0, 0, 0, 0, 0, 0]))
    paper, _ = fly([p, p], uav=uav)
    assert with_filter[1] == pytest.approx(hold, abs=1e-6)
    assert paper[1] == pytest.approx(hold, abs=1e-6)


def test_the_turn_rate_is_fed_forward_to_yaw():
    """A platform turning left at 0.2 rad/s: yaw commands -100 x 0.2 / max yaw rate."""
    p = pose(SETUP.fwd_setpoint_m)
    commands, _ = fly([p, p], motion=np.array([2.0, 0.0, 0.2, 0.0, 0.4, 0.0, 0.0]))
    assert commands[2] == pytest.approx(-100 * 0.2 / SETUP.max_yaw_rate_rad_s, abs=1e-6)


def test_the_wind_is_tilted_against():
    """A 1 m/s^2 push forward (the filter's disturbance): nose up by atan(1 / g)."""
    roll, pitch = sp.tilt_against(SETUP, 1.0, 0.0)
    assert roll == pytest.approx(0.0)
    assert pitch == pytest.approx(-100 / SETUP.modes.max_tilt_rad * math.atan(1 / GRAVITY_MPS2),
                                  rel=1e-3)


@pytest.mark.parametrize("key", ["velocity_filter_s", "disturbance_filter_s", "latency_lead_s"])
def test_the_removed_trackers_keys_still_load_with_a_warning(key):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        s = load_scenario(None, [f"controller.{key}: 1.0"])
    assert any(key in str(w.message) and "ignored" in str(w.message) for w in caught)
    # The key is kept in the section (and said to be ignored); nothing reads it.
    ignored, default = sp.PidSetup.from_scenario(s), sp.PidSetup.from_scenario(Scenario())
    assert getattr(ignored.controller, key) == 1.0
    reset = dataclasses.replace(ignored.controller, **{key: getattr(default.controller, key)})
    assert reset == default.controller
    assert dataclasses.replace(ignored, modes=dataclasses.replace(ignored.modes,
                                                                 controller=reset)) == default
