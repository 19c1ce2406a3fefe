"""The UAV as a Drake multibody model (models/anafi.sdf): its mass and inertia are the
scenario's, and in free flight under the same rotor thrusts, drag and wind it flies the
UavPlant's trajectory (Drake's rigid-body dynamics against the package's Euler equations)."""

import math

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem
from pydrake.systems.primitives import ConstantVectorSource

from drake_landing.scenario.schema import Scenario
from drake_landing.vehicle.dynamics import InnerLoop
from drake_landing.vehicle.multibody import (
    UavWrench,
    add_uav,
    set_uav_inertia,
    set_uav_state,
    uav_state,
)
from drake_landing.vehicle.plant import UavPlant

SCENARIO = Scenario()


def _thrusts():
    """Hover thrust per rotor, a little uneven: the UAV climbs, rolls, pitches and yaws."""
    hover = SCENARIO.uav.mass_kg * 9.81 / 4
    return hover * np.array([1.02, 1.01, 1.03, 1.00])


def _fly_plant(x0, thrusts, wind, t_end):
    builder = DiagramBuilder()
    plant = builder.AddSystem(UavPlant(InnerLoop.from_params(SCENARIO.uav,
                                                             SCENARIO.autopilot).model))
    builder.Connect(builder.AddSystem(ConstantVectorSource(thrusts)).get_output_port(),
                    plant.rotor_thrusts_input_port())
    builder.Connect(builder.AddSystem(ConstantVectorSource(wind)).get_output_port(),
                    plant.wind_velocity_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    context.SetContinuousState(x0)
    simulator.get_mutable_integrator().set_target_accuracy(1e-10)
    simulator.AdvanceTo(t_end)
    return np.array(context.get_continuous_state_vector().CopyToVector())


def _fly_multibody(x0, thrusts, wind, t_end, params=SCENARIO.uav):
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, 0.0)
    body = add_uav(plant)
    plant.Finalize()
    model = InnerLoop.from_params(params, SCENARIO.autopilot).model
    wrench = builder.AddSystem(UavWrench(body, model))
    builder.Connect(plant.get_body_poses_output_port(), wrench.body_poses_input_port())
    builder.Connect(plant.get_body_spatial_velocities_output_port(),
                    wrench.body_spatial_velocities_input_port())
    builder.Connect(builder.AddSystem(ConstantVectorSource(thrusts)).get_output_port(),
                    wrench.rotor_thrusts_input_port())
    builder.Connect(builder.AddSystem(ConstantVectorSource(wind)).get_output_port(),
                    wrench.wind_velocity_input_port())
    builder.Connect(wrench.applied_spatial_force_output_port(),
                    plant.get_applied_spatial_force_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    set_uav_inertia(plant, context, body, params)
    set_uav_state(plant, context, body, x0)
    np.testing.assert_allclose(uav_state(plant, context, body), x0, atol=1e-15)
    simulator.get_mutable_integrator().set_target_accuracy(1e-10)
    simulator.AdvanceTo(t_end)
    return uav_state(plant, context, body), plant, scene_graph, context, body


def test_the_model_has_the_scenarios_mass_inertia_and_feet():
    params = Scenario().uav
    params.mass_kg, params.inertia_diag_kgm2 = 0.5, [2e-3, 1.5e-3, 3e-3]
    _, plant, scene_graph, context, body = _fly_multibody(
        np.r_[0, 0, 1, np.zeros(9)], np.zeros(4), np.zeros(3), 0.0, params)
    assert body.get_mass(context) == pytest.approx(0.5)
    inertia = body.CalcSpatialInertiaInBodyFrame(context)
    np.testing.assert_allclose(np.diag(inertia.CalcRotationalInertia().CopyToFullMatrix3()),
                               [2e-3, 1.5e-3, 3e-3], rtol=1e-12)
    np.testing.assert_allclose(inertia.get_com(), 0.0, atol=1e-15)
    # Four feet: contact geometry whose lowest points lie on the body's underside, under
    # the rotor hubs.
    inspector = scene_graph.model_inspector()
    feet = plant.GetCollisionGeometriesForBody(body)
    assert len(feet) == 4
    for g in feet:
        p = inspector.GetPoseInFrame(g).translation()
        assert (abs(p[0]), abs(p[1])) == pytest.approx((SCENARIO.uav.rotor_x_m,
                                                        SCENARIO.uav.rotor_y_m))
        assert p[2] - inspector.GetShape(g).radius() == pytest.approx(
            -SCENARIO.uav.body_size_m[2] / 2, abs=1e-12)
        assert inspector.GetProximityProperties(g).GetProperty("material",
                                                               "coulomb_friction") is not None


@pytest.mark.parametrize("wind", [np.zeros(3), np.array([3.0, -1.0, 0.5])])
def test_in_free_flight_the_multibody_uav_flies_the_uav_plants_trajectory(wind):
    """Within 1 mm and 1 mrad over 2 s, through a roll to -81 deg (measured: 2e-11)."""
    x0 = np.zeros(12)
    x0[2], x0[6], x0[9], x0[11] = 2.0, 1.5, 0.2, -0.3
    thrusts = _thrusts()
    reference = _fly_plant(x0, thrusts, wind, 2.0)
    multibody, *_ = _fly_multibody(x0, thrusts, wind, 2.0)
    assert np.linalg.norm(reference[:3] - x0[:3]) > 0.5  # it went somewhere
    assert abs(reference[5]) > math.radians(5)  # and turned
    np.testing.assert_allclose(multibody[:3], reference[:3], atol=1e-3)
    np.testing.assert_allclose(multibody[3:6], reference[3:6], atol=1e-3)
    np.testing.assert_allclose(multibody[6:], reference[6:], atol=1e-3)


def _on_inclined_deck(theta_rad: float, t_end: float, friction=None
                      ) -> tuple[float, float, float]:
    """(how far (m) the UAV, motors off, moves along the deck in t_end from rest on a
    static deck inclined by theta about its y axis, how far in the second half of it
    (once its compliant feet have settled: a slide, not their compression), its pitch then
    (rad)); SAP, 1 ms steps."""
    from pydrake.math import RigidTransform, RollPitchYaw
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig

    from drake_landing.world.deck_model import add_deck
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=1e-3, discrete_contact_approximation="sap"), builder)
    body = add_uav(plant, friction=friction)
    deck = add_deck(plant, friction=friction)
    R_WD = RollPitchYaw(0.0, theta_rad, 0.0)
    plant.WeldFrames(plant.world_frame(), deck.body_frame(), RigidTransform(R_WD, [0, 0, 0]))
    plant.Finalize()
    simulator = Simulator(builder.Build())
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    set_uav_inertia(plant, context, body, SCENARIO.uav)
    x0 = np.zeros(12)  # the underside on the deck, tilted with it
    x0[:3] = R_WD.ToRotationMatrix() @ [0.0, 0.0, SCENARIO.uav.body_size_m[2] / 2]
    x0[4] = theta_rad
    set_uav_state(plant, context, body, x0)
    tangent = R_WD.ToRotationMatrix().matrix()[:, :2].T
    simulator.AdvanceTo(t_end / 2)
    x_half = uav_state(plant, context, body)
    simulator.AdvanceTo(t_end)
    x = uav_state(plant, context, body)
    return (float(np.linalg.norm(tangent @ (x[:3] - x0[:3]))),
            float(np.linalg.norm(tangent @ (x[:3] - x_half[:3]))), float(x[4]))


@pytest.mark.parametrize("offset_deg", [-0.5, 0.5, 2.0])
def test_on_an_inclined_deck_the_uav_slides_exactly_when_tan_theta_exceeds_mu(offset_deg):
    """Coulomb: at rest while tan(theta) <= mu, else it slides down with
    a = g (sin theta - mu cos theta); checked 0.5 deg either side of atan(mu) (measured:
    below, 0.2 mm as the compliant feet settle, then 1.5 um in the next 0.5 s; above,
    50.0 mm in 1 s against 50.5 mm)."""
    from drake_landing.world.deck_model import DECK_FRICTION
    theta = math.atan(DECK_FRICTION) + math.radians(offset_deg)
    moved, late, _ = _on_inclined_deck(theta, 1.0)
    if offset_deg < 0:
        assert late < 1e-5 and moved < 1e-3
    else:
        a = 9.81 * (math.sin(theta) - DECK_FRICTION * math.cos(theta))
        assert moved == pytest.approx(0.5 * a, rel=0.02)


def test_with_high_friction_the_uav_tips_at_the_angle_its_feet_and_centre_of_mass_give():
    """Friction 3 (no slide before 71 deg): it stays on its feet while the deck's pitch is
    below atan(foot half-track / height of the centre of mass above the feet) =
    atan(0.07 / 0.0325) = 65.1 deg, and tips over its downhill feet above it (0.5 deg
    either side; measured: stands at 64.8 deg, 0.15 deg steeper than the deck on its
    compressed downhill feet, not moving along it after 0.5 s; tips at 65.4 deg)."""
    tip = math.atan(SCENARIO.uav.rotor_x_m / (SCENARIO.uav.body_size_m[2] / 2))
    for offset_deg, tips in ((-0.5, False), (0.5, True)):
        moved, late, pitch = _on_inclined_deck(tip + math.radians(offset_deg), 1.0,
                                               friction=3.0)
        if tips:
            assert abs(pitch - (tip + math.radians(offset_deg))) > math.radians(20)
        else:
            # On its feet: tilted with the deck but for its downhill feet's compression.
            assert late < 1e-5 and moved < 1e-3
            assert pitch == pytest.approx(tip + math.radians(offset_deg), abs=0.01)


class _Braking(LeafSystem):
    """The deck's desired [position, velocity] along x: v0, then braking at a from t_b."""

    def __init__(self, v0: float, a: float, t_b: float):
        super().__init__()
        self._v0, self._a, self._t_b = v0, a, t_b
        self.DeclareVectorOutputPort("x_d", 2, self._calc)

    def _calc(self, context, output):
        t = context.get_time()
        tb = max(t - self._t_b, 0.0)
        output.SetFromVector([self._v0 * t - 0.5 * self._a * tb * tb,
                              self._v0 - self._a * tb])


def _on_braking_deck(a: float, v0: float = 8.0, settle_s: float = 0.3, t_s: float = 0.8):
    """How far (m) the UAV, motors off, slides along a deck that moves at v0 and brakes at a
    (driven by a stiff PD actuator on a prismatic joint, SAP) over t_s, after settle_s on
    it; and the deck's final speed."""
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
    from pydrake.multibody.tree import PdControllerGains, PrismaticJoint

    from drake_landing.world.deck_model import add_deck
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=1e-3, discrete_contact_approximation="sap"), builder)
    body, deck = add_uav(plant), add_deck(plant)
    joint = plant.AddJoint(PrismaticJoint("deck_x", plant.world_frame(), deck.body_frame(),
                                          [1.0, 0.0, 0.0]))
    plant.AddJointActuator("deck_x", joint).set_controller_gains(PdControllerGains(p=1e7,
                                                                                   d=1e5))
    plant.Finalize()
    braking = builder.AddSystem(_Braking(v0, a, settle_s))
    builder.Connect(braking.get_output_port(),
                    plant.get_desired_state_input_port(deck.model_instance()))
    simulator = Simulator(builder.Build())
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    set_uav_inertia(plant, context, body, SCENARIO.uav)
    joint.set_translation_rate(context, v0)
    x0 = np.zeros(12)
    x0[2], x0[6] = SCENARIO.uav.body_size_m[2] / 2, v0
    set_uav_state(plant, context, body, x0)

    def on_deck():
        return uav_state(plant, context, body)[0] - joint.get_translation(context)

    simulator.AdvanceTo(settle_s)
    start = on_deck()
    simulator.AdvanceTo(settle_s + t_s)
    return on_deck() - start, joint.get_translation_rate(context)


def test_on_a_braking_deck_the_uav_slides_exactly_when_a_exceeds_mu_g():
    """Coulomb again: it stays put while the deck brakes at a <= mu g, and slides forward
    at (a - mu g) relative to it above (0.1 m/s^2 either side of mu g = 5.886; measured:
    0.1 mm below, 36 mm in 0.8 s above; 162 mm against 160 mm at 0.5 m/s^2 above)."""
    from drake_landing.world.deck_model import DECK_FRICTION
    mu_g = DECK_FRICTION * 9.81
    below, v_deck = _on_braking_deck(mu_g - 0.1)
    assert v_deck == pytest.approx(8.0 - (mu_g - 0.1) * 0.8, abs=0.02)  # PD tracking
    assert abs(below) < 5e-4
    above, _ = _on_braking_deck(mu_g + 0.1)
    assert above > 0.02
    well_above, _ = _on_braking_deck(mu_g + 0.5)
    assert well_above == pytest.approx(0.5 * 0.5 * 0.8**2, rel=0.05)


def _drop(v0: float, time_step_s: float) -> tuple[float, float]:
    """(rebound speed (m/s) as the feet leave the deck, the highest the feet rise after it
    (m)) of the UAV dropped flat onto a static deck at v0, motors off; SAP."""
    from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig

    from drake_landing.world.deck_model import add_deck
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(
        time_step=time_step_s, discrete_contact_approximation="sap", contact_model="point"),
        builder)
    body, deck = add_uav(plant), add_deck(plant)
    plant.WeldFrames(plant.world_frame(), deck.body_frame())
    plant.Finalize()
    simulator = Simulator(builder.Build())
    context = plant.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    set_uav_inertia(plant, context, body, SCENARIO.uav)
    half = SCENARIO.uav.body_size_m[2] / 2
    x0 = np.zeros(12)
    x0[2], x0[8] = half + 1e-5, -v0
    set_uav_state(plant, context, body, x0)
    heights, speeds = [], []
    for k in range(int(0.2 / time_step_s)):
        simulator.AdvanceTo((k + 1) * time_step_s)
        x = uav_state(plant, context, body)
        heights.append(x[2] - half)
        speeds.append(x[8])
    heights, speeds = np.array(heights), np.array(speeds)
    rising = int(np.argmax(speeds > 0))
    leaves = rising + int(np.argmax(heights[rising:] > 0))
    return float(speeds[leaves]), float(heights[rising:].max())


def _kelvin_voigt_restitution(v0: float) -> float:
    """The rebound of the feet's contact model integrated: four feet, each k x + tau k xdot
    (never pulling), k the feet's and deck's in series, tau their relaxation times summed
    (Drake's rules), from the models' files."""
    import re

    from scipy.integrate import solve_ivp

    from drake_landing.common import paths

    def prop(file, name):
        text = (paths.models_dir() / file).read_text()
        return float(re.search(rf"<drake:{name}>([^<]+)<", text).group(1))
    kf, kd = (prop(f, "point_contact_stiffness") for f in ("anafi.sdf", "deck.sdf"))
    k = kf * kd / (kf + kd)
    tau = prop("anafi.sdf", "relaxation_time") + prop("deck.sdf", "relaxation_time")
    m = SCENARIO.uav.mass_kg

    def f(_, y):
        depth, rate = -y[0], -y[1]
        return [y[1], -9.81 + 4 * max(k * depth + tau * k * rate, 0.0) / m if depth > 0
                else -9.81]

    def leaves(_, y):
        return y[0]
    leaves.terminal, leaves.direction = True, 1
    sol = solve_ivp(f, [0, 1], [-1e-12, -v0], events=leaves, rtol=1e-10, atol=1e-13,
                    max_step=1e-5)
    return float(sol.y_events[0][0][1] / v0)


def test_dropped_on_the_deck_it_rebounds_as_its_feet_dissipation_says_and_gains_no_energy():
    """Dropped flat at 1 m/s: the rebound converges on the feet's Kelvin-Voigt model's
    (e = 0.372 integrated; SAP measured 0.367 at 0.1 ms, 0.299 at the touchdown's 2 ms:
    a discrete step only dissipates more), and the feet rise no higher than that rebound's
    energy lifts them (measured: 6.8 mm against 7.1 mm at 0.1 ms; 4.6 mm at 2 ms), far
    below the 51 mm the impact's energy would."""
    v0 = 1.0
    e_model = _kelvin_voigt_restitution(v0)
    assert 0.2 < e_model < 0.6  # a landing gear's, not a rigid bounce or a dead stop
    fine, fine_height = _drop(v0, 1e-4)
    assert fine / v0 == pytest.approx(e_model, rel=0.03)
    coarse, coarse_height = _drop(v0, 2e-3)
    assert coarse < fine
    rebound_height = (e_model * v0)**2 / (2 * 9.81)
    assert coarse_height < fine_height <= rebound_height < v0**2 / (2 * 9.81)
