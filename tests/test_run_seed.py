"""One built diagram flies any seed's run: the seed is a context parameter of the seeded
systems, and a reset simulator repeats a fresh diagram's run exactly."""

import numpy as np
import pytest

from drake_landing.common import paths
from drake_landing.common.seeded import SeededSystem
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.diagram import build_landing_diagram, make_simulator, reset_simulator
from drake_landing.world.platform_trajectory import PlatformTrajectory

KEYPOINT_STORM = ["camera.kind: keypoints", "duration_s: 8", "wind.speed_mps: 3",
                  "wind.gust_amplitude_mps: 2", "wind.gust_interval_s: 2",
                  "wind.turbulence: dryden", "faults.drop_probability: 0.2",
                  "faults.latency_random_s: 0.2"]


def _fly(landing, simulator, scenario):
    simulator.Initialize()
    simulator.AdvanceTo(scenario.duration_s)
    context = simulator.get_context()
    return (context.get_time(), landing.uav_log.FindLog(context).data().copy(),
            landing.estimate_log.FindLog(context).data().copy(),
            landing.mode_log.FindLog(context).data().copy())


def _assert_same_run(a, b):
    assert a[0] == b[0]
    for x, y in zip(a[1:], b[1:]):
        assert x.shape == y.shape
        np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("name,overrides", [
    ("ship_ss4_5mps", KEYPOINT_STORM),
    ("straight_0.5mps", ["camera.kind: rendered", "camera.width: 640", "camera.height: 360",
                         "duration_s: 1.5", "faults.drop_probability: 0.3",
                         "faults.pixel_noise_std: 3"]),
])
@pytest.mark.slow
def test_a_reset_diagram_flies_another_seeds_run_exactly(name, overrides):
    first = load_scenario(paths.scenario_path(name), overrides + ["seed: 3"])
    other = load_scenario(paths.scenario_path(name),
                          overrides + ["seed: 11", "initial.side_m: 1.2"])
    landing = build_landing_diagram(first)
    simulator = make_simulator(landing, first)
    run_first = _fly(landing, simulator, first)
    reset_simulator(landing, simulator, other)
    run_other = _fly(landing, simulator, other)
    fresh = build_landing_diagram(other)
    _assert_same_run(run_other, _fly(fresh, make_simulator(fresh, other), other))
    reset_simulator(landing, simulator, first)
    _assert_same_run(run_first, _fly(landing, simulator, first))
    # The two seeds are different runs: the draws did change.
    assert not np.array_equal(run_first[1][:, :10], run_other[1][:, :10])


@pytest.mark.parametrize("inner_loop,uav", [("compiled", ["UavFlight"]),
                                             ("continuous", ["Wind"])])
def test_the_seeded_systems_are_the_ones_that_draw(inner_loop, uav):
    """The compiled flight draws the wind itself (and the platform's path for its
    touchdown); the reference's Wind system draws it there."""
    scenario = load_scenario(paths.scenario_path("ship_ss4_5mps"),
                             KEYPOINT_STORM + [f"inner_loop: {inner_loop}"])
    landing = build_landing_diagram(scenario)
    seeded = sorted(type(s).__name__ for s in landing.diagram.GetSystems()
                    if isinstance(s, SeededSystem))
    assert seeded == sorted(["CameraFaults", "KeypointCamera", "PlatformTrajectory",
                             "UavOdometry", *uav])


def test_a_seed_changes_the_platforms_path_in_its_context_only():
    scenario = load_scenario(paths.scenario_path("ship_ss4_5mps"), ["seed: 1"])
    platform = PlatformTrajectory(scenario.platform, scenario.duration_s, seed=1)
    context = platform.CreateDefaultContext()
    context.SetTime(7.0)
    before = platform.platform_state_output_port().Eval(context).copy()
    platform.set_seed(context, 2)
    after = platform.platform_state_output_port().Eval(context)
    assert platform.seed(context) == 2
    assert not np.allclose(before[8:10], after[8:10])  # another sea: another deck roll, pitch
    other = PlatformTrajectory(scenario.platform, scenario.duration_s, seed=2)
    np.testing.assert_array_equal(after, other.path.state(7.0))
    np.testing.assert_array_equal(before, platform.path.state(7.0))  # the default's own
    with pytest.raises(ValueError, match="seed must be >= 0"):
        platform.set_seed(context, -1)


@pytest.mark.slow
def test_a_sweep_worker_flies_each_cell_on_one_diagram_as_a_fresh_one_would(tmp_path):
    import yaml

    from drake_landing.sim.run import RunOptions, run
    from drake_landing.sweeps import monte_carlo
    scenario = load_scenario(paths.scenario_path("straight_0.5mps"),
                             ["camera.kind: keypoints", "monte_carlo.speeds_mps: [0.5, 2.0]"])
    monte_carlo.built_diagrams().clear()
    for i in range(4):
        config = monte_carlo.run_config(scenario, 3, i)
        row = monte_carlo.simulate_one(i, config)
        fresh = run(load_scenario(None, [yaml.safe_dump(config)]),
                    RunOptions(output_dir=tmp_path / str(i), figures=False, quiet=True))
        assert row["error"] == "" and row["landed"] == fresh["landed"]
        assert row["landing_error_m"] == fresh["landing_error_m"]
        assert row["sim_time_s"] == fresh["sim_time_s"]
    assert len(monte_carlo.built_diagrams()) == 2  # one a speed
