"""The frequency-domain model: Drake's linearization against the analytic rigid body, margins
against a textbook loop, the filter as an FIR, the targets of the default gains, and the
linear closed loop against the full nonlinear diagram."""

import math

import control
import numpy as np
import pytest

from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.cue_pose import pose_filter
from drake_landing.cue_pose.settings import EstimatorConfig
from drake_landing.loop import analysis as la
from drake_landing.loop import steps as loop_steps
from drake_landing.scenario.schema import Scenario
from drake_landing.vehicle.dynamics import drag_coefficients


def test_hover_pitch_to_forward_is_a_double_integrator_times_g():
    """Linearize on the Drake plant + autopilot: x / pitch% = g theta_max/100 times the inner
    attitude loop wn^2 / (s^2 + 2 zeta wn s + wn^2) over s (s + c1 / m): a double
    integrator times g, with the drag's linear term as the only damping at hover."""
    s = Scenario()
    plant = la.linearize_uav(s, 0.0)
    x_per_pitch = plant[0, 1]
    ap = s.autopilot
    wn, zeta = ap.attitude_bandwidth_rad_s, ap.attitude_damping_ratio
    c1, _ = drag_coefficients(s.uav, ap.max_tilt_deg)
    a = c1 / s.uav.mass_kg
    gain = GRAVITY_MPS2 * math.radians(ap.max_tilt_deg) / 100.0
    for w in (0.1, 0.5, 1.0, 2.0, 5.0, 20.0):
        jw = 1j * w
        analytic = gain * wn**2 / (jw**2 + 2 * zeta * wn * jw + wn**2) / (jw * (jw + a))
        assert complex(x_per_pitch(jw)) == pytest.approx(analytic, rel=1e-6)
    # Far below the attitude loop and above the drag pole: g theta_max/100 / s^2.
    w = 1.0
    assert abs(complex(x_per_pitch(1j * w))) * w**2 == pytest.approx(gain, rel=0.05)


def test_forward_flight_trim_holds_the_speed():
    s = Scenario()
    x0, u0 = la.trim(s, 8.5)
    c1, c2 = drag_coefficients(s.uav, s.autopilot.max_tilt_deg)
    assert math.tan(x0[4]) * s.uav.mass_kg * GRAVITY_MPS2 == pytest.approx(
        (c1 + c2 * 8.5) * 8.5)
    assert 0 < u0[1] < 100
    with pytest.raises(ValueError, match="speed_mps"):
        la.trim(s, 2 * s.uav.max_speed_mps)


@pytest.mark.slow
def test_margins_of_a_delayed_discrete_integrator():
    """L(z) = k T / (z (z - 1)): an integrating process with one sample of delay. Its phase
    is -(3 w T / 2 + pi / 2), so GM = 1 / (k T) at w = pi / (3 T), and
    PM = 90 deg - 3 asin(k T / 2) at w = (2 / T) asin(k T / 2)."""
    k, T = 2.0, 0.1
    loop = control.tf2ss(control.tf([k * T], [1.0, -1.0, 0.0], T))
    m = la.transfer_margins(loop)
    assert m["gain_margin_db"] == pytest.approx(20 * math.log10(1 / (k * T)), abs=1e-3)
    assert m["phase_crossover_rad_s"] == pytest.approx(math.pi / (3 * T), rel=1e-4)
    w_gc = 2 / T * math.asin(k * T / 2)
    assert m["gain_crossover_rad_s"] == pytest.approx(w_gc, rel=1e-4)
    pm = 90 - 3 * math.degrees(math.asin(k * T / 2))
    assert m["phase_margin_deg"] == pytest.approx(pm, abs=1e-3)
    assert m["delay_margin_s"] == pytest.approx(math.radians(pm) / w_gc, rel=1e-4)


@pytest.mark.parametrize("trend,degree", [(True, 2), (True, 1), (False, 1)])
def test_filter_is_the_fir_of_its_taps(trend, degree):
    params = EstimatorConfig(filter_window=10, band_fwd_m=1e9, band_side_m=1e9, band_vert_m=1e9,
                             band_yaw_deg=1e9, filter_trend=trend, filter_trend_degree=degree)
    taps = pose_filter.fir_taps(10, trend, degree)
    assert taps.sum() == pytest.approx(1.0)
    rng = np.random.default_rng(3)
    samples = rng.normal(size=(14, 4))
    state = pose_filter.initial_state(10)
    for k, sample in enumerate(samples):
        state, out = pose_filter.filter_step(state, sample, params)
        if k >= 9:
            assert out.value == pytest.approx(taps @ samples[k - 9:k + 1], abs=1e-9)


def test_sensitivities_follow_the_conventions():
    """Through the cue geometry and scheduled_pid.errors: moving forward closes the forward
    error, moving left makes the side error positive (roll right), and so on."""
    s = Scenario()
    assert la.sensitivities(s, "pitch", 0.0).h_pos == pytest.approx(-1.0)
    assert la.sensitivities(s, "roll", 0.0).h_pos == pytest.approx(1.0)
    assert la.sensitivities(s, "yaw", 0.0).h_pos == pytest.approx(1.0)
    assert la.sensitivities(s, "throttle", 0.0).h_pos == pytest.approx(-1.0)


def assert_margin_targets(s, gain_db=6.0, phase_deg=45.0):
    """Every level of every axis at hover and top speed: >= 6 dB, >= 45 deg, stable."""
    for speed in (0.0, 8.5):
        plant = la.linearize_uav(s, speed)
        for axis in la.AXES:
            for level in range(1, len(la.axis_levels(s, axis)) + 1):
                m = la.loop_margins(la.loop_model(s, axis, level, speed, plant), points=4000)
                where = f"{axis} level {level} at {speed} m/s"
                assert m["max_pole_magnitude"] < 1.0, where
                assert m["gain_margin_db"] is None or m["gain_margin_db"] >= gain_db, where
                assert m["phase_margin_deg"] >= phase_deg, where


def paper_chain() -> Scenario:
    """The default scenario with the paper's chain (estimator.filter: moving_average)."""
    import dataclasses
    s = Scenario()
    return dataclasses.replace(s, estimator=dataclasses.replace(s.estimator,
                                                                 filter="moving_average"))


@pytest.mark.slow
def test_default_gains_meet_the_margin_targets_at_hover_and_top_speed():
    """The default chain, the relative-state filter with the camera's and the odometry's
    noise it is tuned for, meets the targets. The paper's chain (its derivative of the
    filtered, frame-late vision error) is stable with less: 3.7 dB and 36 deg at worst
    (roll level 2 at hover, measured), guarded here against getting worse."""
    assert_margin_targets(Scenario())
    assert_margin_targets(paper_chain(), gain_db=3.5, phase_deg=35.0)


def test_the_filter_linearization_is_a_steady_state():
    """kalman_linear's covariance iteration converges: its gains do not depend on how many
    steps it took (with the short-form update they drifted, and the roll loop at 8.5 m/s
    read stable after 300 steps, unstable after 600)."""
    short, long = la.kalman_linear(Scenario(), 8.5, 300), la.kalman_linear(Scenario(), 8.5, 1200)
    np.testing.assert_allclose(short.K_v, long.K_v, atol=1e-9)
    np.testing.assert_allclose(short.K_o, long.K_o, atol=1e-9)


def test_paper_derivative_matches_the_old_structure():
    """The paper's chain without the drag feedforward is the paper's derivative of the
    vision error: its loop is the PID times filter times latency times plant, built
    independently here from tf blocks."""
    import dataclasses
    s = paper_chain()
    s = dataclasses.replace(s, controller=dataclasses.replace(
        s.controller, drag_feedforward_fraction=0.0))
    model = la.loop_model(s, "pitch", 2, 0.0)
    T = s.outer_loop_period_s
    plant = la.plant_channel(la.linearize_uav(s, 0.0), "pitch", T)
    g = s.controller.pitch_levels[1]
    z = control.tf([1, 0], [1], T)
    pid = g.kp + g.ki * T * z / (z - 1) + g.kd * (z - 1) / (T * z)
    omega = np.array([0.3, 1.0, 2.0, 5.0])
    zs = np.exp(1j * omega * T)
    p_pos = la._evaluate(control.ss(plant.A, plant.B, plant.C[[0]], plant.D[[0]], T), omega)
    expected = np.array([complex(pid(zk)) * complex(la.filter_tf(s)(zk)) / zk for zk in zs])
    expected = expected * p_pos  # h_pos = -1 and L = -(returned): the signs cancel
    assert model.loop_response(omega) == pytest.approx(expected, rel=1e-6)


def assert_step_matches(s):
    """A 0.2 m forward-setpoint step at hover, level 3 frozen, keypoint camera, flight modes
    on: overshoot and 90 % rise time of the linear closed loop within 15 % of the diagram's."""
    model = la.loop_model(s, "pitch", 3, 0.0)
    t_nl, y_nl = loop_steps.nonlinear_forward_step(s, 3, 0.0, step_m=0.2)
    t_lin, y_lin = loop_steps.linear_step(model, float(t_nl[-1]))
    lin, nl = loop_steps.step_metrics(t_lin, y_lin), loop_steps.step_metrics(t_nl, y_nl)
    assert nl.overshoot == pytest.approx(lin.overshoot, rel=0.15)
    assert nl.rise_time_s == pytest.approx(lin.rise_time_s, rel=0.15)
    assert nl.settled == pytest.approx(1.0, abs=0.1)


def test_linear_step_matches_the_full_diagram():
    assert_step_matches(paper_chain())


@pytest.mark.slow
def test_the_relative_state_filter_linearized_matches_the_full_diagram():
    """With estimator.filter kalman the loop model holds the filter at its steady-state gains
    (kalman_linear): a 0.2 m forward-setpoint step at hover, level 3 frozen, keypoint
    camera, flight modes on, without the camera's and odometry's noise (the step checks the
    linearization; at this step size the noise moves the diagram's overshoot by as much as
    the model predicts): overshoot and 90 % rise time within 15 % of the diagram's; every
    level of every axis keeps the margin targets at hover and top speed."""
    import dataclasses

    from drake_landing.vehicle.settings import OdometryConfig
    s = Scenario()
    s = dataclasses.replace(
        s, estimator=dataclasses.replace(s.estimator, filter="kalman"),
        camera=dataclasses.replace(s.camera, keypoint_noise_px=0.0),
        odometry=OdometryConfig(velocity_noise_mps=0.0, vertical_velocity_noise_mps=0.0,
                                velocity_scale_error=0.0, attitude_noise_deg=0.0,
                                yaw_noise_deg=0.0, yaw_drift_deg_per_sqrt_s=0.0))
    assert_step_matches(s)
    assert_margin_targets(s)
