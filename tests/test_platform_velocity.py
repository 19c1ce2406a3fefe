"""The platform-velocity tracker behind the drag feedforward and the pitch/roll derivative:
a ramp without lag, and jumps of the estimate kept out."""

import numpy as np
import pytest

from drake_landing.control import scheduled_pid as sp
from drake_landing.scenario.schema import Scenario

SETUP = sp.PidSetup.from_scenario(Scenario())
T = SETUP.period_s


def hovering():
    return np.zeros(12)  # the UAV at rest, heading +x: platform velocity = the error rates


def test_alpha_beta_gains_are_the_critically_damped_pair():
    alpha, beta = sp.alpha_beta_gains(0.1, 1.0)
    lam = np.exp(-0.1)
    assert alpha == pytest.approx(1 - lam**2) and beta == pytest.approx((1 - lam) ** 2)


def test_tracks_an_accelerating_platform_without_lag():
    """A platform speeding up at 1 m/s^2: a first-order low-pass of memory tau lags by
    a tau = 1 m/s; the constant-acceleration tracker settles onto the ramp."""
    state = np.zeros(sp.PLATFORM_VELOCITY_STATE_SIZE)
    for k in range(100):
        v = 1.0 * k * T
        state = sp.platform_velocity_update(SETUP, state, hovering(), v, 0.0, False, (0, 0))
    assert state[1] == pytest.approx(1.0 * 99 * T, abs=0.01)
    assert state[5] == pytest.approx(1.0, abs=0.01)  # the acceleration


def test_a_jump_is_skipped_and_a_persistent_one_restarts_the_tracker():
    state = np.zeros(sp.PLATFORM_VELOCITY_STATE_SIZE)
    for _ in range(50):
        state = sp.platform_velocity_update(SETUP, state, hovering(), 2.0, 0.0, False, (0, 0))
    assert state[1] == pytest.approx(2.0, abs=1e-3)
    # A flipped estimate: the side error jumps by 3 m in one frame, a 30 m/s "rate".
    jumped = sp.platform_velocity_update(SETUP, state, hovering(), 2.0, 30.0, False, (0, 0))
    assert jumped[1:3] == pytest.approx(state[1:3], abs=1e-3) and jumped[7] == 1
    # While the pose filter restarts the tracker coasts, whatever is measured.
    coasting = sp.platform_velocity_update(SETUP, state, hovering(), -5.0, 9.0, False, (0, 0),
                                           trusted=False)
    assert coasting[1:3] == pytest.approx(state[1:3], abs=1e-3)
    # A real change that persists is taken after VELOCITY_GATE_RESTART updates.
    for _ in range(sp.VELOCITY_GATE_RESTART):
        state = sp.platform_velocity_update(SETUP, state, hovering(), 6.0, 0.0, False, (0, 0))
    assert state[1] == pytest.approx(6.0) and state[7] == 0


def test_the_first_estimate_after_a_dropped_frame_coasts():
    """Flying behind a 2 m/s platform at 5 m/s, one frame lost: the next estimate has no
    rate (fresh). The tracker coasts at 2 m/s; it used to restart from the UAV's own
    5 m/s (the rate taken as 0), and the approach it fed drove into the cue."""
    flying = hovering()
    flying[6] = 5.0
    state = np.zeros(sp.PLATFORM_VELOCITY_STATE_SIZE)
    for _ in range(50):  # closing at 3 m/s: the forward error's rate is -3 m/s
        state = sp.platform_velocity_update(SETUP, state, flying, -3.0, 0.0, False, (0, 0))
    assert state[1] == pytest.approx(2.0, abs=1e-3)
    after_gap = sp.platform_velocity_update(SETUP, state, flying, 0.0, 0.0, True, (0, 0))
    assert after_gap[1] == pytest.approx(2.0, abs=1e-3)


def test_disturbance_observer_finds_the_force_that_holds_a_level_uav_at_speed():
    """Level, flying steadily at 3 m/s along +x: still air would slow it by drag / m, so a
    push of exactly that (a tailwind) is what holds it. The observer converges on it in a
    few time constants and the feedforward tilts the nose up by atan(d / g)."""
    setup = sp.PidSetup.from_scenario(Scenario())
    x = np.zeros(12)
    x[6] = 3.0
    m = setup.modes
    drag = (m.drag_linear + m.drag_quadratic * 3.0) * 3.0 / m.mass_kg
    state = np.zeros(sp.DISTURBANCE_STATE_SIZE)
    for _ in range(int(5 * setup.disturbance_filter_s / setup.period_s)):
        state = sp.disturbance_update(setup, state, x)
    assert state[1] == pytest.approx(drag, rel=0.01) and state[2] == pytest.approx(0.0)
    roll, pitch = sp.disturbance_feedforward(setup, state, x)
    assert roll == pytest.approx(0.0, abs=1e-9)
    assert pitch == pytest.approx(-100 / m.max_tilt_rad * np.arctan(drag / 9.81), rel=0.01)
