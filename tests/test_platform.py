"""Platform trajectories: speed, start-up acceleration and path curvature as configured."""

import math

import numpy as np
import pytest

from drake_landing.world.platform_path import PlatformPath
from drake_landing.world.platform_trajectory import PlatformTrajectory
from drake_landing.world.settings import PlatformConfig


def sample(config, t_end=40.0, dt=0.01):
    path = PlatformPath(config, t_end)
    t = np.arange(0.0, t_end, dt)
    return t, np.array([path.state(ti) for ti in t])


def measured_speed(t, states):
    return np.hypot(np.gradient(states[:, 0], t), np.gradient(states[:, 1], t))


def measured_curvature(t, states):
    """From positions only: |x' y'' - y' x''| / |v|^3."""
    x, y = states[:, 0], states[:, 1]
    dx, dy = np.gradient(x, t), np.gradient(y, t)
    ddx, ddy = np.gradient(dx, t), np.gradient(dy, t)
    return (dx * ddy - dy * ddx) / np.hypot(dx, dy) ** 3


def test_straight_accelerates_then_cruises():
    cfg = PlatformConfig(kind="straight", speed_mps=8.5, accel_mps2=1.0, heading_deg=30.0)
    t, s = sample(cfg, 20.0)
    v = measured_speed(t, s)
    ramp = (t > 0.5) & (t < 8.0)
    accel = np.polyfit(t[ramp], v[ramp], 1)[0]
    assert accel == pytest.approx(1.0, rel=1e-3)
    assert v[t > 9.0].min() == pytest.approx(8.5, rel=1e-3)
    assert v[t > 9.0].max() == pytest.approx(8.5, rel=1e-3)
    heading = np.arctan2(s[1:, 1] - s[:-1, 1], s[1:, 0] - s[:-1, 0])
    np.testing.assert_allclose(heading[t[1:] > 1.0], math.radians(30.0), atol=1e-9)
    np.testing.assert_allclose(s[:, 3], math.radians(30.0))
    # Reported velocity matches the motion, and it moves from t = 0.
    np.testing.assert_allclose(np.hypot(s[:, 4], s[:, 5])[t > 0.1], v[t > 0.1], rtol=2e-3)
    assert s[0, 0] == 0.0 and s[10, 0] > 0.0


def test_circle_curvature_and_speed():
    cfg = PlatformConfig(kind="circle", speed_mps=1.0, circle_radius_m=8.0)
    t, s = sample(cfg, 40.0)
    cruise = (t > 2.0) & (t < 39.0)
    assert measured_speed(t, s)[cruise] == pytest.approx(1.0, rel=1e-3)
    np.testing.assert_allclose(measured_curvature(t, s)[cruise], 1 / 8.0, rtol=1e-3)
    # Stays on the circle centred 8 m to the left of the start.
    np.testing.assert_allclose(np.hypot(s[:, 0], s[:, 1] - 8.0), 8.0, rtol=1e-12)
    np.testing.assert_allclose(s[cruise, 7], 1.0 / 8.0)  # yaw rate = v / R
    # Heading follows the velocity direction.
    np.testing.assert_allclose(np.arctan2(s[cruise, 5], s[cruise, 4]),
                               np.angle(np.exp(1j * s[cruise, 3])), atol=1e-9)


def test_s_pattern_curvature_and_speed():
    cfg = PlatformConfig(kind="s_pattern", speed_mps=1.0, s_amplitude_deg=30.0,
                         s_wavelength_m=20.0)
    t, s = sample(cfg, 45.0)
    cruise = (t > 2.0) & (t < 44.0)
    assert measured_speed(t, s)[cruise] == pytest.approx(1.0, rel=1e-3)
    kappa = measured_curvature(t, s)[cruise]
    expected_peak = math.radians(30.0) * 2 * math.pi / 20.0
    assert kappa.max() == pytest.approx(expected_peak, rel=1e-2)
    assert kappa.min() == pytest.approx(-expected_peak, rel=1e-2)
    assert np.degrees(s[:, 3]).max() == pytest.approx(30.0, abs=0.01)
    # Over whole wavelengths the net lateral motion is zero (it weaves about its heading).
    path = PlatformPath(cfg, 45.0)
    assert abs(path.position_at_s(40.0)[1]) < 1e-6


def test_stationary_stays_put():
    t, s = sample(PlatformConfig(kind="stationary", speed_mps=0.0), 5.0)
    np.testing.assert_array_equal(s[:, :2], 0.0)
    np.testing.assert_array_equal(s[:, 4:], 0.0)


def test_system_outputs_the_path():
    cfg = PlatformConfig(kind="circle", speed_mps=2.0)
    system = PlatformTrajectory(cfg, 30.0)
    context = system.CreateDefaultContext()
    context.SetTime(7.3)
    state = system.platform_state_output_port().Eval(context)
    np.testing.assert_array_equal(state, system.path.state(7.3))
    X_WP = system.X_WP_output_port().Eval(context)
    np.testing.assert_allclose(X_WP.translation(), state[:3])
    assert X_WP.rotation().ToRollPitchYaw().yaw_angle() == pytest.approx(
        math.remainder(state[3], 2 * math.pi))
    assert state[2] == cfg.deck_height_m  # The pad surface.


def test_speed_step_brakes_and_surges_continuously():
    from drake_landing.world.platform_path import SpeedProfile
    brake = SpeedProfile(4.0, 1.0, step_time_s=6.0, step_speed_mps=0.0, step_accel_mps2=3.0)
    assert brake.speed_at(5.0) == 4.0 and brake.speed_at(7.0) == pytest.approx(1.0)
    assert brake.speed_at(8.0) == 0.0 and brake.accel_at(6.5) == -3.0
    # distance: 8 m of ramp, 8 m cruising, 4 * 4/3 - 1.5 * (4/3)^2 = 8/3 m braking
    assert brake.distance(20.0) == pytest.approx(8 + 8 + 8 / 3)
    # A step during the first ramp: from 2 m/s at t = 2 up to 6 m/s at 2 m/s^2.
    surge = SpeedProfile(4.0, 1.0, step_time_s=2.0, step_speed_mps=6.0, step_accel_mps2=2.0)
    assert surge.speed_at(3.0) == pytest.approx(4.0) and surge.speed_at(10.0) == 6.0
    for profile in (brake, surge):
        for t in np.linspace(0.05, 15, 60):  # the distance's derivative is the speed
            rate = (profile.distance(t + 1e-6) - profile.distance(t - 1e-6)) / 2e-6
            assert rate == pytest.approx(profile.speed_at(t), abs=1e-5)
