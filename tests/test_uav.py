"""UAV plant + autopilot: hover, terminal speed, yaw rate, saturation, Linearize, and a
cross-check against Drake's own QuadrotorPlant."""

import math

import numpy as np
import pytest
from pydrake.examples import QuadrotorPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    Linearize,
    LogVectorOutput,
    TrajectorySource,
)
from pydrake.trajectories import PiecewisePolynomial

from drake_landing.common.constants import GRAVITY_MPS2
from drake_landing.scenario.schema import Scenario
from drake_landing.vehicle.autopilot import Autopilot
from drake_landing.vehicle.dynamics import (
    CommandRangeError,
    InnerLoop,
    RigidBodyModel,
    dynamics_kernel,
    x_layout,
)
from drake_landing.vehicle.plant import UavPlant


def inner_loop(scenario=None):
    s = scenario or Scenario()
    return InnerLoop.from_params(s.uav, s.autopilot)


def closed_loop(loop, breaks, commands):
    """Plant + autopilot flying a zero-order-hold command schedule, state logged at 100 Hz."""
    builder = DiagramBuilder()
    plant = builder.AddSystem(UavPlant(loop.model))
    autopilot = builder.AddSystem(Autopilot(loop))
    source = builder.AddSystem(TrajectorySource(
        PiecewisePolynomial.ZeroOrderHold(breaks, np.array(commands, float).T)))
    builder.Connect(source.get_output_port(), autopilot.command_input_port())
    builder.Connect(plant.state_output_port(), autopilot.uav_state_input_port())
    builder.Connect(autopilot.rotor_thrusts_output_port(), plant.rotor_thrusts_input_port())
    log = LogVectorOutput(plant.state_output_port(), builder, 0.01)
    return builder.Build(), plant, log


def fly(loop, breaks, commands, t_end, x0=None):
    diagram, plant, log = closed_loop(loop, breaks, commands)
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-6)
    context = simulator.get_mutable_context()
    start = np.zeros(12) if x0 is None else x0
    plant.GetMyMutableContextFromRoot(context).SetContinuousState(start)
    simulator.AdvanceTo(t_end)
    data = log.FindLog(context)
    return data.sample_times(), data.data()


def test_hover_holds_altitude_after_take_off():
    loop = inner_loop()
    x0 = np.zeros(12)
    x0[2] = 0.0325  # On the ground.
    # Take off at 50 % throttle for 1 s, then zero commands for 12 s.
    t, x = fly(loop, [0.0, 1.0, 20.0], [[0, 0, 0, 50], [0, 0, 0, 0], [0, 0, 0, 0]], 13.0, x0)
    assert x[2, t.searchsorted(1.0)] > 1.0  # It climbed.
    window = (t >= 3.0) & (t <= 13.0)  # 10 s, after the deceleration transient.
    z = x[2, window]
    assert z.max() - z.min() < 0.02
    assert np.abs(x[6:8, window]).max() < 1e-6  # No horizontal drift either.


def test_full_pitch_reaches_the_configured_terminal_speed():
    s = Scenario()
    loop = inner_loop(s)
    x0 = np.zeros(12)
    x0[2] = 10.0
    t, x = fly(loop, [0.0, 30.0], [[0, 100, 0, 0], [0, 100, 0, 0]], 25.0, x0)
    speed = np.hypot(x[6, -1], x[7, -1])
    assert speed == pytest.approx(s.uav.max_speed_mps, rel=0.10)
    assert math.degrees(x[4, -1]) == pytest.approx(s.autopilot.max_tilt_deg, abs=0.5)
    assert abs(x[2, -1] - 10.0) < 0.05  # Altitude held while pitched over.
    assert x[6, -1] > 0  # Positive pitch flies forward.


def test_yaw_command_gives_proportional_rate():
    s = Scenario()
    loop = inner_loop(s)
    x0 = np.zeros(12)
    x0[2] = 5.0
    t, x = fly(loop, [0.0, 10.0], [[0, 0, 50, 0], [0, 0, 50, 0]], 5.0, x0)
    yaw = np.unwrap(x[5])
    late = t >= 3.0
    rate = np.polyfit(t[late], yaw[late], 1)[0]
    # Positive yaw is to the right: clockwise from above, a negative rate about +z.
    assert -rate == pytest.approx(0.5 * math.radians(s.autopilot.max_yaw_rate_deg_s), rel=0.05)


def test_roll_command_sign_and_tilt():
    loop = inner_loop()
    x0 = np.zeros(12)
    x0[2] = 5.0
    t, x = fly(loop, [0.0, 10.0], [[40, 0, 0, 0], [40, 0, 0, 0]], 3.0, x0)
    assert math.degrees(x[3, -1]) == pytest.approx(0.4 * 25.0, abs=0.2)
    assert x[7, -1] < -0.5  # Roll right flies towards -y (right of the nose).


def test_full_pitch_limits_the_other_axes():
    """The paper's Case 2 effect: a yaw + climb command that the rotors realize in level
    flight is cut once the UAV holds full forward pitch, because tilted rotors need more
    thrust just to hold altitude and saturate first."""
    s = Scenario()
    loop = inner_loop(s)
    mixer = loop.model.mixer

    def realized(cmd, pitch_rad):
        """(the rotors' wrench, the autopilot's laws' wrench at rest, rotors saturated)."""
        x = np.zeros(12)
        x[2], x[4] = 5.0, pitch_rad
        thrusts = np.zeros(4)
        saturated = dynamics_kernel.rotor_thrusts(loop.kernel_params(), x,
                                                  np.asarray(cmd, float), thrusts)
        m, (ixx, iyy, izz) = loop.model.mass_kg, loop.model.inertia_diag
        roll_d, pitch_d = (0.01 * c * loop.max_tilt_rad for c in cmd[:2])
        want = [m * (loop.model.gravity + loop.vertical_speed_gain * 0.01 * cmd[3]
                     * loop.max_vertical_speed_mps) / math.cos(pitch_rad),
                ixx * loop.attitude_kp * roll_d,
                iyy * loop.attitude_kp * (pitch_d - pitch_rad),
                izz * loop.yaw_rate_gain * -0.01 * cmd[2] * loop.max_yaw_rate_rad_s]
        return mixer @ thrusts, np.array(want), saturated

    got, want, saturated = realized([0, 0, 100, 55], 0.0)
    np.testing.assert_allclose(got, want, rtol=1e-9)  # Level: all of it is realized.
    assert saturated == 0
    full_tilt = math.radians(s.autopilot.max_tilt_deg)
    got, want, saturated = realized([0, 100, 100, 55], full_tilt)
    assert saturated >= 2
    assert abs(got[3]) < 0.9 * abs(want[3])  # Yaw torque cut (to 84 % here).
    assert got[0] < 0.98 * want[0]  # Climb thrust cut.


@pytest.mark.parametrize("bad", [[0, 101, 0, 0], [0, 0, -100.5, 0], [float("nan"), 0, 0, 0]])
def test_autopilot_rejects_commands_out_of_range(bad):
    loop = inner_loop()
    autopilot = Autopilot(loop)
    context = autopilot.CreateDefaultContext()
    autopilot.command_input_port().FixValue(context, bad)
    autopilot.uav_state_input_port().FixValue(context, np.zeros(12))
    with pytest.raises(CommandRangeError, match="outside"):
        autopilot.rotor_thrusts_output_port().Eval(context)


def test_autopilot_hover_thrust_is_weight():
    loop = inner_loop()
    autopilot = Autopilot(loop)
    context = autopilot.CreateDefaultContext()
    autopilot.command_input_port().FixValue(context, [0, 0, 0, 0])
    autopilot.uav_state_input_port().FixValue(context, np.zeros(12))
    thrusts = autopilot.rotor_thrusts_output_port().Eval(context)
    np.testing.assert_allclose(thrusts, loop.model.mass_kg * GRAVITY_MPS2 / 4, rtol=1e-12)
    assert autopilot.saturated_rotors_output_port().Eval(context)[0] == 0


def test_linearize_plant_and_autopilot_at_hover():
    loop = inner_loop()
    builder = DiagramBuilder()
    plant = builder.AddSystem(UavPlant(loop.model))
    autopilot = builder.AddSystem(Autopilot(loop))
    builder.Connect(plant.state_output_port(), autopilot.uav_state_input_port())
    builder.Connect(autopilot.rotor_thrusts_output_port(), plant.rotor_thrusts_input_port())
    builder.ExportInput(autopilot.command_input_port(), "command")
    builder.ExportOutput(plant.state_output_port(), "state")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    x0 = np.zeros(12)
    x0[2] = 2.0
    context.SetContinuousState(x0)
    diagram.get_input_port(0).FixValue(context, np.zeros(4))
    linear = Linearize(diagram, context)
    A, B = linear.A(), linear.B()
    assert A.shape == (12, 12) and B.shape == (12, 4)
    assert np.all(np.isfinite(A)) and np.all(np.isfinite(B))
    g = GRAVITY_MPS2
    assert A[6, 4] == pytest.approx(g)  # vx_dot / pitch
    assert A[7, 3] == pytest.approx(-g)  # vy_dot / roll
    # Inner loops: attitude stiffness, vertical-speed gain, commands in % of the limits.
    s = Scenario()
    wn = s.autopilot.attitude_bandwidth_rad_s
    assert A[9, 3] == pytest.approx(-wn * wn)
    assert B[10, 1] == pytest.approx(wn * wn * math.radians(s.autopilot.max_tilt_deg) / 100)
    assert B[8, 3] == pytest.approx(
        s.autopilot.vertical_speed_gain_per_s * s.autopilot.max_vertical_speed_mps / 100)
    # The closed inner loop is stable except for the free position and yaw integrators.
    eig = np.linalg.eigvals(A)
    assert np.sum(np.abs(eig) < 1e-9) == 4 and np.all(eig.real < 1e-9)


@pytest.mark.slow
def test_matches_drake_quadrotor_plant():
    """Same mass, inertia and arm; Drake's "+" rotors mapped onto our "x" layout through the
    wrench they produce; drag off. The same thrust sequence gives the same trajectory."""
    m, L, kM = 0.5, 0.175, 0.0245
    inertia = (0.0023, 0.0023, 0.0040)
    a = L / math.sqrt(2)
    model = RigidBodyModel(mass_kg=m, inertia_diag=inertia, rotor_xy_m=x_layout(a, a),
                           yaw_torque_per_thrust_m=kM, drag_linear=0.0, drag_quadratic=0.0)
    # Drake's rotors: 0 at +x, 1 at +y, 2 at -x, 3 at -y; yaw torque kM (u0 - u1 + u2 - u3).
    plus_mixer = np.array([[1, 1, 1, 1], [0, L, 0, -L], [-L, 0, L, 0], [kM, -kM, kM, -kM]])
    plus_to_x = np.linalg.solve(model.mixer, plus_mixer)

    hover = m * GRAVITY_MPS2 / 4
    breaks = np.linspace(0.0, 2.0, 21)
    rng = np.random.default_rng(3)
    u_plus = hover * (1 + 0.15 * rng.standard_normal((4, len(breaks))))
    u_plus[:, -1] = u_plus[:, -2]
    u_x = plus_to_x @ u_plus
    trajectories = {}
    for name, system, u in (("drake", QuadrotorPlant(m, L, np.diag(inertia), 1.0, kM), u_plus),
                            ("ours", UavPlant(model), u_x)):
        builder = DiagramBuilder()
        plant = builder.AddSystem(system)
        source = builder.AddSystem(TrajectorySource(
            PiecewisePolynomial.FirstOrderHold(breaks, u)))
        builder.Connect(source.get_output_port(), plant.get_input_port(0))
        diagram = builder.Build()
        simulator = Simulator(diagram)
        simulator.get_mutable_integrator().set_target_accuracy(1e-10)
        simulator.AdvanceTo(2.0)
        trajectories[name] = plant.GetMyContextFromRoot(
            simulator.get_context()).get_continuous_state_vector().CopyToVector()
    drake_x, our_x = trajectories["drake"], trajectories["ours"]
    assert np.linalg.norm(drake_x[:3]) > 0.05 and np.abs(drake_x[3:6]).max() > 0.05  # Non-trivial.
    np.testing.assert_allclose(our_x[:3], drake_x[:3], atol=1e-3)
    np.testing.assert_allclose(our_x[3:6], drake_x[3:6], atol=1e-3)
