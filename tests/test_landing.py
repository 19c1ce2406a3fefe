"""Closed-loop landings (keypoint camera) and the touchdown monitor."""

import json

import numpy as np
import pytest

from drake_landing.cli.simulate import main
from drake_landing.monitor.landing_monitor import CONTACT_TOLERANCE_M
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.diagram import build_landing_diagram, make_simulator


def test_monitor_stops_at_touchdown_on_the_moving_pad():
    scenario = load_scenario(None, ["camera.kind: keypoints", "control: script",
                                    "platform.speed_mps: 2.0", "duration_s: 5",
                                    "commands: [{t_s: 0, throttle_pct: -25}]"])
    landing = build_landing_diagram(scenario)
    simulator = make_simulator(landing, scenario)
    context = simulator.get_mutable_context()
    # Start 0.3 m above the pad centre, moving with the platform (at rest at t = 0), 4 cm
    # forward and 3 cm left of the centre.
    x = np.zeros(12)
    x[:3] = [0.04, 0.03, scenario.platform.deck_height_m + 0.3]
    landing.set_uav_state(context, x)
    status = simulator.AdvanceTo(scenario.duration_s)
    assert status.reason() == status.ReturnReason.kReachedTerminationCondition
    touchdown = landing.monitor.evaluate(landing.monitor.GetMyContextFromRoot(context))
    assert touchdown.kind == "pad" and touchdown.landed
    # The platform moved off underneath (it accelerates), so the UAV lands behind the centre.
    t = context.get_time()
    assert touchdown.forward_m == pytest.approx(0.04 - 0.5 * 1.0 * t**2, abs=0.01)
    assert touchdown.side_m == pytest.approx(0.03, abs=1e-6)
    # The witness located the contact: underside at the pad surface within a millimetre.
    z = landing.uav_state(context)[2]
    underside = z - scenario.uav.body_size_m[2] / 2
    assert underside - scenario.platform.deck_height_m == pytest.approx(-CONTACT_TOLERANCE_M,
                                                                         abs=1e-3)
    # 25 % throttle asks for -1 m/s, reached with the vertical-speed loop's 4 /s first-order
    # response, vz(t) = -(1 - exp(-4 t)), a little slower for the drag (0.04 N at 0.85 m/s).
    gain = scenario.autopilot.vertical_speed_gain_per_s
    ideal = -(1 - np.exp(-gain * t))
    assert ideal < touchdown.relative_vz_mps < ideal + 0.04


@pytest.mark.parametrize("name", ["straight_0.5mps", "straight_2mps"])
def test_closed_loop_landing_with_the_keypoint_camera(name, tmp_path):
    status = main(["--scenario", name, "--set", "camera.kind: keypoints", "--output",
                   str(tmp_path), "--quiet", "--no-figures"])
    assert status == 0
    result = json.loads((tmp_path / "result.json").read_text())
    threshold = result["scenario"]["landing"]["threshold_m"]
    assert result["landed"] is True and result["touchdown_surface"] == "pad"
    assert abs(result["landing_error_forward_m"]) <= threshold
    assert abs(result["landing_error_side_m"]) <= threshold
    assert result["time_to_threshold_s"] > 0
    assert [m["mode"] for m in result["modes"]][:2] == ["takeoff", "tracking"] or \
        result["modes"][1]["mode"] == "directional"
    assert result["modes"][-1]["mode"] == "landing"


@pytest.mark.parametrize("name", ["straight_8.5mps", "circle_1mps"])
@pytest.mark.slow
def test_fixed_step_default_lands_where_error_control_does(name, tmp_path):
    """The default fixed 20 ms RK3 steps give the landing of an error-controlled RK3 at
    accuracy 1e-5 (max step 10 ms) to a tenth of a millimetre, touching down at the same
    instant: the speed-up costs no accuracy."""
    results = {}
    for label, overrides in (("fixed", []), ("controlled", [
            "simulator.use_error_control: true", "simulator.max_step_size: 0.01"])):
        out = tmp_path / label
        assert main(["--scenario", name, "--set", "camera.kind: keypoints", *sum(
            (["--set", o] for o in overrides), []), "--output", str(out), "--quiet",
            "--no-figures"]) == 0
        results[label] = json.loads((out / "result.json").read_text())
    assert results["fixed"]["scenario"]["simulator"]["use_error_control"] is False
    for key in ("landing_error_forward_m", "landing_error_side_m"):
        assert results["fixed"][key] == pytest.approx(results["controlled"][key], abs=1e-4)
    assert results["fixed"]["touchdown_time_s"] == pytest.approx(
        results["controlled"]["touchdown_time_s"], abs=1e-3)
