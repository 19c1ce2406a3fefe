"""The relative-state Kalman filter (pure core): the planar ambiguity's mirror, the
measurement noise's geometry, a turning platform tracked, frames fused at their capture time,
false and mirrored poses gated; and the odometry's noise model."""

import dataclasses
import math

import numpy as np
import pytest

from drake_landing.estimation import platform_motion as pm
from drake_landing.estimation import relative_state as rs
from drake_landing.estimation.settings import KalmanConfig
from drake_landing.vehicle import odometry as odo
from drake_landing.vehicle.settings import OdometryConfig

# A track trusted at its first frame (confirm_frames 1) unless a test asks otherwise.
P = rs.KfParams(period_s=0.1, camera_forward_m=0.08, camera_up_m=0.0, drag_linear=0.01,
                drag_quadratic=0.005, mass_kg=0.32, cue_ahead_m=1.0,
                kalman=KalmanConfig(confirm_frames=1))
RADIUS, SPEED = 8.0, 2.0
TURN = SPEED / RADIUS


WEAVE_M = {"amplitude": 0.5}


def truth(t):
    """A platform on an 8 m circle at 2 m/s (its turning point), the cue 1 m ahead of it,
    the UAV 3 m behind the cue weaving sideways (0.5 m, 1 rad/s): (pad heading, cue, UAV)."""
    th = TURN * t
    pad = np.array([RADIUS * math.sin(th), RADIUS * (1 - math.cos(th)), 0.0])
    heading = np.array([math.cos(th), math.sin(th), 0.0])
    cue = pad + 1.0 * heading + [0, 0, 1.0]
    uav = cue - 3.0 * heading - [0, 0, 0.2] + [0, WEAVE_M["amplitude"] * math.sin(t), 0]
    return th, cue, uav


def odometry_at(t):
    th, _, uav = truth(t)
    v = (truth(t + 1e-4)[2] - truth(t - 1e-4)[2]) / 2e-4
    a = (truth(t + 1e-3)[2] - 2 * uav + truth(t - 1e-3)[2]) / 1e-6
    yaw = th + 0.1
    drag = (P.drag_linear + P.drag_quadratic * math.hypot(*v[:2])) * v[:2] / P.mass_kg
    at = a[:2] + drag
    c, s = math.cos(yaw), math.sin(yaw)
    forward, left = c * at[0] + s * at[1], -s * at[0] + c * at[1]
    return np.array([-math.atan(left / 9.81), math.atan(forward / 9.81), yaw, v[0], v[1],
                     v[2], uav[2]])


def frame_at(t, rng):
    """The cue pose a camera at the UAV sees at t, with noise drawn from the model's R."""
    th, cue, uav = truth(t)
    x = np.zeros(rs.N)
    x[:3], x[rs.HEADING] = cue - uav, th
    z, _ = rs.measure(P, x, th + 0.1)
    return z + np.linalg.cholesky(rs.measurement_noise(P, z)) @ rng.normal(size=4)


def run(latency_ticks=1, ticks=300, seed=1, transform=None, stamp_on_arrival=False,
        params=P):
    """The filter over the circle; frames latency_ticks old (stamp_on_arrival: fused as if
    captured the tick before they arrive, no latency compensation)."""
    rng = np.random.default_rng(seed)
    state, out = rs.empty_state(params), []
    for k in range(ticks):
        frame = capture = None
        if k >= latency_ticks:
            capture = k - latency_ticks
            frame = frame_at(capture * 0.1, rng)
            if transform is not None:
                frame = transform(k, frame)
            if stamp_on_arrival:
                capture = k - 1
        r = rs.step(params, state, k, odometry_at(k * 0.1), frame, capture)
        state = r.state
        out.append(r)
    return out


def test_the_mirror_keeps_the_line_of_sight_and_is_an_involution():
    z = np.array([5.0, 2.0, -0.1, 0.3])
    m = rs.mirrored(z)
    assert m[0] == z[0] and m[1] == -z[1] and m[2] == z[2]
    np.testing.assert_allclose(rs.mirrored(m), z, atol=1e-12)

    def line_of_sight(pose):  # the cue's bearing from the camera's heading: yaw - phi
        return pose[3] - math.atan2(pose[1], pose[0])
    assert line_of_sight(m) == pytest.approx(line_of_sight(z))
    assert math.hypot(m[0], m[1]) == pytest.approx(math.hypot(z[0], z[1]))


def test_a_yaw_error_moves_the_side_distance_with_it():
    """Head-on at 5 m the board's yaw error dominates: side and yaw are correlated nearly
    one to one, side's spread r times yaw's."""
    R = rs.measurement_noise(P, [5.0, 0.0, 0.0, 0.0])
    corr = R[1, 3] / math.sqrt(R[1, 1] * R[3, 3])
    assert corr > 0.95
    yaw_noise_rad = math.radians(P.kalman.yaw_noise_deg + 5 * P.kalman.yaw_noise_deg_per_m)
    assert math.sqrt(R[1, 1]) == pytest.approx(5.0 * yaw_noise_rad, rel=0.05)


def test_tracks_a_turning_platform():
    out = run()
    late = out[50:]
    assert all(r.fused for r in late)
    speed_errors = [r.x[rs.SPEED] - SPEED for r in late]
    assert np.sqrt(np.mean(np.square(speed_errors))) < 0.25  # 0.15 m/s measured
    assert np.mean([r.x[rs.TURN] for r in late]) == pytest.approx(TURN, abs=0.03)
    errors = [np.linalg.norm(r.x[:3] - (truth(k * 0.1)[1] - truth(k * 0.1)[2]))
              for k, r in enumerate(out) if k >= 50]
    assert np.sqrt(np.mean(np.square(errors))) < 0.05


def test_a_late_frame_corrects_the_present(monkeypatch):
    """The UAV weaving 2 m at 1 rad/s (up to 2 m/s across the line of sight), frames 0.4 s
    old fused at their capture against the odometry history: the estimate now stays within
    about 12 cm (4 cm with frames a tick old); fused as if fresh it is where the cue was,
    44 cm rms."""
    monkeypatch.setitem(WEAVE_M, "amplitude", 2.0)
    def rms(out):
        errors = [np.linalg.norm(r.x[:2] - (truth(k * 0.1)[1] - truth(k * 0.1)[2])[:2])
                  for k, r in enumerate(out) if k >= 50]
        return float(np.sqrt(np.mean(np.square(errors))))
    prompt, late = rms(run(latency_ticks=1)), rms(run(latency_ticks=4))
    naive = rms(run(latency_ticks=4, stamp_on_arrival=True))
    assert prompt < 0.06 and late < 0.16
    assert naive > 3.0 * late


def test_false_poses_are_refused_and_mirrored_ones_fused_on_their_branch():
    """One frame in ten 2 m off, one in ten on the planar ambiguity's other branch: the
    false ones are refused, the mirrored ones seen well off the line of sight fused on
    their true branch (nearly head-on the two branches are one), and the estimate's
    lateral error stays under 15 cm (9 cm measured)."""
    angle = {}

    def corrupt(k, frame):
        if k % 10 == 0:
            return frame + [2.0, 0.0, 0.0, 0.0]
        if k % 10 == 5:
            angle[k] = abs(math.atan2(frame[1], frame[0]))
            return rs.mirrored(frame)
        return frame
    out = run(transform=corrupt)
    late = list(enumerate(out))[50:]
    assert all(r.refused for k, r in late if k % 10 == 0)
    apart = [r.mirrored for k, r in late if k % 10 == 5 and angle[k] > math.radians(6)]
    assert len(apart) >= 5 and all(apart)
    errors = [abs(r.x[rs.RY] - (truth(k * 0.1)[1] - truth(k * 0.1)[2])[1]) for k, r in late]
    assert max(errors) < 0.15


def test_a_reacquisition_is_tentative_until_frames_agree():
    """The cue lost for 6 s (the prediction's position spread grows past 2 m: its gate
    passes anything), then one frame 3 m off and true ones: trusted at once, the false
    frame is the estimate; with confirmation it only starts a tentative track, the true
    frames restart it and confirm it on the third."""
    def regain(k, frame):
        if 100 <= k < 160:
            return None
        return frame + [0.0, 3.0, 0.0, 0.0] if k == 160 else frame

    def error(k, r):
        return float(np.linalg.norm(r.x[:2] - (truth(k * 0.1)[1] - truth(k * 0.1)[2])[:2]))
    trusting = run(transform=regain, ticks=170)
    assert math.sqrt(trusting[159].P[rs.RX, rs.RX] + trusting[159].P[rs.RY, rs.RY]) > 2.0
    assert trusting[160].fused and trusting[160].confirmed and error(160, trusting[160]) > 2
    out = run(transform=regain, ticks=170,
              params=dataclasses.replace(P, kalman=KalmanConfig(confirm_frames=3)))
    assert [out[k].confirmed for k in range(159, 165)] == [True, False, False, False, True,
                                                           True]
    assert error(163, out[163]) < 0.3
    # Before the loss nothing changes: a track followed all along stays confirmed.
    assert all(r.confirmed for r in out[:100])


def test_repeated_tick_returns_the_stored_estimate():
    state = rs.empty_state(P)
    r1 = rs.step(P, state, 0, odometry_at(0.0))
    r2 = rs.step(P, r1.state, 0, odometry_at(0.0))
    assert r2.repeated and np.array_equal(r2.x, r1.x)


def test_odometry_noise_is_the_seeds_and_turns_with_the_heading_bias():
    config = OdometryConfig()
    a = odo.tick_noise(config, 3, 10, 0.1)
    assert np.array_equal(a, odo.tick_noise(config, 3, 10, 0.1))
    assert not np.array_equal(a, odo.tick_noise(config, 4, 10, 0.1))
    state = np.zeros(12)
    state[5], state[6] = 0.0, 2.0  # heading +x at 2 m/s
    reading = odo.measure(state, np.zeros(6), math.radians(10.0), 0.0)
    # The velocity measured along the body, reported in a frame turned by the bias.
    assert reading[2] == pytest.approx(math.radians(10.0))
    assert reading[3:5] == pytest.approx([2.0 * math.cos(math.radians(10)),
                                          2.0 * math.sin(math.radians(10))])


def test_odometry_system_draws_its_noise_each_tick_and_its_bias_walks():
    """The system's output is measure() of its input with the tick's noise; after 100 ticks
    the heading bias has walked about its random walk's spread, and the same seed gives
    the same readings."""
    config = OdometryConfig()

    def readings(seed):
        system = odo.UavOdometry(config, seed, 0.1)
        context = system.CreateDefaultContext()
        state = np.zeros(12)
        state[5], state[6] = 0.3, 2.0
        system.uav_state_input_port().FixValue(context, state)
        out, biases = [], []
        for _ in range(100):
            update = system.EvalUniquePeriodicDiscreteUpdate(context)
            context.SetDiscreteState(update.value())
            context.SetTime(context.get_time() + 0.1)
            noise = context.get_discrete_state(0).get_value()
            reading = system.odometry_output_port().Eval(context)
            np.testing.assert_allclose(reading, odo.measure(state, noise[1:], noise[0],
                                                            odo.scale_error(config, seed)))
            out.append(reading)
            biases.append(noise[0])
        return np.array(out), np.array(biases)

    a, bias = readings(5)
    np.testing.assert_array_equal(a, readings(5)[0])
    walk = math.radians(config.yaw_drift_deg_per_sqrt_s) * math.sqrt(10.0)
    assert 0.0 < abs(bias[-1]) < 4 * walk
    # The velocity reading's spread about the true 2 m/s is the flow noise (and scale).
    speeds = np.hypot(a[:, 3], a[:, 4])
    assert np.std(speeds) == pytest.approx(config.velocity_noise_mps, rel=0.35)


def test_a_late_first_frame_is_predicted_on_the_uavs_own_pace():
    # The UAV keeps pace with the platform (2 m/s); the first frame arrives 0.4 s late. On a
    # platform assumed at rest the cue would be predicted 0.8 m nearer than it is (a false
    # pose); started at the UAV's own speed along the cue's normal, it is where it is.
    # (Along the normal: across it one frame's yaw noise, 2.3 deg at 3 m, dominates.)
    first = next(r for r in run(latency_ticks=4, ticks=6) if r.initialized)
    th, cue, uav = truth(0.4)
    assert first.x[rs.SPEED] == pytest.approx(SPEED, abs=0.1)
    along = np.array([math.cos(th), math.sin(th), 0.0])
    assert abs((first.x[:3] - (cue - uav)) @ along) < 0.05


def test_the_first_frame_starts_on_the_branch_heading_the_uavs_way():
    # The first frame has no prediction to resolve the planar ambiguity with; solved on its
    # mirrored branch (the cue 10 deg off its normal: the board turned 21 deg the wrong
    # way), the filter still starts with the platform heading nearly the UAV's way.
    state = rs.empty_state(P)
    odometry = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0])
    state = rs.step(P, state, 0, odometry).state
    true_z = np.array([5.57, -1.02, 0.1, math.radians(1.3)])
    r = rs.step(P, state, 1, odometry, rs.mirrored(true_z), 0)
    assert r.initialized and r.fused
    assert math.degrees(r.x[rs.HEADING]) == pytest.approx(1.3, abs=1e-6)
    assert r.x[rs.RY] > 0.9  # the cue to the left (side -1.02 m), as seen


def test_the_rate_uncertainty_is_the_covariance_through_the_geometry():
    x = np.zeros(rs.N)
    x[rs.RX], x[rs.SPEED], x[rs.HEADING] = 3.0, 8.0, 0.2
    P_ = np.diag(np.full(rs.N, 1e-4))
    sigma_fwd, sigma_left = pm.rate_uncertainty(P, x, P_, 0.2)
    # Heading along the UAV's: the cross velocity's spread is v times the heading's (the
    # filter's and the odometry's); the forward one the speed's and the UAV's velocity's.
    assert sigma_left == pytest.approx(8.0 * math.hypot(0.01, P.odometry_yaw_sigma_rad))
    assert sigma_fwd == pytest.approx(math.sqrt(2e-4))
