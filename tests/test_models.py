"""The scene and the touchdown's contact see the same models (models/*.sdf): the surfaces
the camera renders and Meshcat draws are the surfaces the feet touch, the UAV drawn is the
UAV whose feet carry it, and the replay shows the touchdown."""

import numpy as np
import pytest
from pydrake.geometry import Box, Role, Sphere

from drake_landing.common import paths
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.diagram import build_landing_diagram
from drake_landing.sim.simulator import make_simulator
from drake_landing.touchdown.model import touchdown_model
from drake_landing.touchdown.phase import model_key
from drake_landing.vehicle.geometry import X_WB_from_state


def _boxes(inspector, geometries) -> dict:
    """name -> (box size, pose in its frame) of the boxes among geometries."""
    out = {}
    for g in geometries:
        shape = inspector.GetShape(g)
        if isinstance(shape, Box):
            name = inspector.GetName(g).split("::")[-1]
            out[name] = (np.array(shape.size()), inspector.GetPoseInFrame(g).translation())
    return out


@pytest.mark.parametrize("name,parts", [
    ("straight_8.5mps", {"pad", "deck", "body"}),
    ("ship_ss4_5mps", {"pad", "deck", "hull"}),
])
def test_the_feet_touch_the_boxes_the_scene_draws(name, parts):
    from drake_landing.monitor.landing_monitor import TouchdownGeometry
    scenario = load_scenario(paths.scenario_path(name), ["camera.kind: rendered"])
    landing = build_landing_diagram(scenario)
    inspector = landing.scene_graph.model_inspector()
    frame = landing.diagram.GetSubsystemByName("platform_geometry").frame_id
    drawn = _boxes(inspector, inspector.GetGeometries(frame, Role.kPerception))
    assert parts <= set(drawn), sorted(drawn)
    model = touchdown_model(model_key(scenario, TouchdownGeometry.from_scenario(scenario)))
    contact = model.plant.GetCollisionGeometriesForBody(model.deck)
    touched = _boxes(model.scene_graph.model_inspector(), contact)

    def top(box):
        return box[1][2] + box[0][2] / 2

    def footprint(box):
        (sx, sy, _), (cx, cy, _) = box
        return np.array([cx - sx / 2, cx + sx / 2, cy - sy / 2, cy + sy / 2])

    # The pad's top is the platform frame's origin (where the monitor's touchdown is), on
    # the drawn pad's footprint; the box reaches through the deck under it.
    pad, deck = touched.pop("pad"), drawn["deck"]
    assert top(pad) == pytest.approx(0.0, abs=1e-12) == top(drawn["pad"])
    np.testing.assert_allclose(footprint(pad), footprint(drawn["pad"]), atol=1e-12)
    assert top(pad) - pad[0][2] <= top(deck) - deck[0][2] + 1e-12
    assert pad[0][0] == pytest.approx(scenario.platform.pad_size_m)
    if "hull" in parts:
        hull = touched.pop("hull")
        np.testing.assert_allclose(hull[0], drawn["hull"][0], atol=1e-12)
        np.testing.assert_allclose(hull[1], drawn["hull"][1], atol=1e-12)
    # The rest tile the drawn deck's top around the pad: at its height, inside it, their
    # areas and the pad's the deck's.
    assert set(touched) == {"deck_rear", "deck_front", "deck_left", "deck_right"}
    area = pad[0][0] * pad[0][1]
    x0, x1, y0, y1 = footprint(deck)
    for strip in touched.values():
        assert top(strip) == pytest.approx(top(deck), abs=1e-12)
        xa, xb, ya, yb = footprint(strip)
        assert x0 - 1e-12 <= xa < xb <= x1 + 1e-12 and y0 - 1e-12 <= ya < yb <= y1 + 1e-12
        area += strip[0][0] * strip[0][1]
    assert area == pytest.approx(deck[0][0] * deck[0][1], rel=1e-12)


def test_the_uav_drawn_is_the_uav_on_its_feet():
    scenario = load_scenario(paths.scenario_path("straight_8.5mps"),
                             ["camera.kind: keypoints", "uav.rotor_x_m: 0.08",
                              "uav.rotor_y_m: 0.11"])
    from drake_landing.monitor.landing_monitor import TouchdownGeometry
    landing = build_landing_diagram(scenario, meshcat=_meshcat())
    inspector = landing.scene_graph.model_inspector()
    frame = landing.diagram.GetSubsystemByName("uav_geometry").frame_id
    drawn = inspector.GetGeometries(frame, Role.kIllustration)
    feet_drawn = sorted((inspector.GetName(g).split("::")[-1],
                         tuple(inspector.GetPoseInFrame(g).translation()))
                        for g in drawn if isinstance(inspector.GetShape(g), Sphere))
    assert len(feet_drawn) == 4
    model = touchdown_model(model_key(scenario, TouchdownGeometry.from_scenario(scenario)))
    np.testing.assert_allclose(sorted(p for _, p in feet_drawn),
                               sorted(map(tuple, model.foot_points_B)), atol=1e-12)
    # Under the rotor hubs, the lowest points on the body's underside.
    np.testing.assert_allclose(sorted({abs(p[0]) for _, p in feet_drawn}), [0.08])
    np.testing.assert_allclose(sorted({abs(p[1]) for _, p in feet_drawn}), [0.11])
    lowest = model.foot_points_B[:, 2] - model.foot_radius_m
    np.testing.assert_allclose(lowest, -scenario.uav.body_size_m[2] / 2, atol=1e-12)
    # Illustration only: the camera sits inside the UAV.
    assert not inspector.GetGeometries(frame, Role.kPerception)


def _meshcat():
    from pydrake.geometry import Meshcat
    return Meshcat()


def test_the_replay_records_the_touchdown_after_the_flight():
    from drake_landing.sim.replay import record_touchdown
    from drake_landing.sim.run import touchdown_phase
    scenario = load_scenario(paths.scenario_path("straight_8.5mps"),
                             ["camera.kind: keypoints"])
    landing = build_landing_diagram(scenario, meshcat=_meshcat())
    simulator = make_simulator(landing, scenario)
    landing.visualizer.StartRecording()
    simulator.Initialize()
    status = simulator.AdvanceTo(scenario.duration_s)
    assert status.reason() == status.ReturnReason.kReachedTerminationCondition
    context = simulator.get_mutable_context()
    t_flight_end = context.get_time()
    record = touchdown_phase(landing, context, scenario, landing.monitor.evaluate(
        landing.monitor.GetMyContextFromRoot(context)))
    assert record.outcome == "settled"
    frames = record_touchdown(landing, context, record, 1 / 64)
    # One frame each 1/64 s of the phase, the last within a frame of its end.
    times = record.t_first_contact_s + record.times_s
    assert frames == int((times[-1] - times[0]) * 64 + 1e-9) + 1
    assert context.get_time() > t_flight_end + 0.1
    assert times[-1] - 1 / 64 < context.get_time() <= times[-1]
    # The drawn UAV is the contact model's, at rest on the pad.
    geometry = landing.diagram.GetSubsystemByName("uav_geometry")
    poses = geometry.geometry_pose_output_port().Eval(geometry.GetMyContextFromRoot(context))
    x = landing.uav_state(context)
    assert poses.value(geometry.frame_id).IsNearlyEqualTo(X_WB_from_state(x), 1e-12)
    # Between the steps around the frame's time, where the deck has carried it.
    k = int(np.searchsorted(times, context.get_time()))
    around = np.asarray(record.uav_states)[[k - 1, k], :3]
    assert np.all(around.min(axis=0) - 1e-9 <= x[:3])
    assert np.all(x[:3] <= around.max(axis=0) + 1e-9)
    landing.visualizer.StopRecording()


def test_the_closed_form_checks_deck_has_the_platforms_contact():
    """tests/test_multibody.py checks Coulomb, tipping and the rebound on models/deck.sdf's
    plate: its contact properties are those of every box the feet touch in flight."""
    import re
    def properties(text):
        return re.findall(r"<drake:(\w+)>([^<]*)</drake:\1>", text)
    plate = properties((paths.models_dir() / "deck.sdf").read_text())
    assert len(plate) == 5
    for name in ("ground_vehicle.sdf", "ship.sdf"):
        text = (paths.models_dir() / name).read_text()
        boxes = text.count("<collision")
        assert boxes >= 2 and properties(text) == plate * boxes, name
