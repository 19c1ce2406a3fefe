"""The simulate CLI end to end: outputs written, histories consistent with the physics."""

import csv
import json
import math

import numpy as np
import pytest
from pydrake.systems.framework import LeafSystem

from drake_landing.camera.image_downsampler import ImageDownsampler
from drake_landing.cli.simulate import main
from drake_landing.common import paths
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim import figures as plots
from drake_landing.sim.diagram import build_landing_diagram
from drake_landing.sim.log import LOG_COLUMNS
from drake_landing.sim.run import RunOptions, run
from drake_landing.world.platform_path import PlatformPath


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    status = main(["--set", "duration_s: 4.0", "--set", "control: script", "--output", str(out),
                   "--snapshot", "2.0", "--quiet"])
    assert status == 0
    return out


def read_log(path):
    """Header and the numeric columns (mode and event, names, read as NaN)."""
    with path.open() as f:
        reader = csv.reader(f)
        header = next(reader)
        text = {header.index("mode"), header.index("event")}
        rows = np.array([[math.nan if i in text else float(v) for i, v in enumerate(row)]
                         for row in reader])
    return header, rows


def test_result_json(default_run):
    result = json.loads((default_run / "result.json").read_text())
    assert result["termination"] == "timeout" and result["landed"] is False
    assert result["sim_time_s"] == pytest.approx(4.0)
    assert result["wall_time_s"] > 0
    assert result["realtime_factor"] == pytest.approx(
        result["sim_time_s"] / result["wall_time_s"])
    # The resolved scenario is recorded and reloads to the same thing.
    scenario = result["scenario"]
    assert scenario["platform"]["speed_mps"] == 0.5 and scenario["duration_s"] == 4.0
    assert result["snapshots"] == ["camera_2s.png"]


def test_log_csv_is_consistent(default_run):
    header, rows = read_log(default_run / "log.csv")
    assert tuple(header) == LOG_COLUMNS
    col = {name: i for i, name in enumerate(header)}
    t = rows[:, col["t"]]
    np.testing.assert_allclose(np.diff(t), 0.1, atol=1e-9)  # One row per outer-loop period.
    assert t[0] == 0.0 and t[-1] == pytest.approx(4.0)
    # The platform columns are the configured path (pad centre, on its surface).
    scenario = load_scenario(paths.scenario_path("straight_0.5mps"))
    path = PlatformPath(scenario.platform, 4.0)
    expected = np.array([path.state(ti) for ti in t])
    np.testing.assert_allclose(rows[:, col["platform_x"]], expected[:, 0], atol=1e-5)
    np.testing.assert_allclose(rows[:, col["platform_z"]], scenario.platform.deck_height_m)
    # Scripted take-off: climbs on 50 % throttle (2 m/s) and then holds altitude.
    z = rows[:, col["uav_z"]]
    assert z[0] == pytest.approx(scenario.uav.body_size_m[2] / 2)
    assert 0.8 < z[-1] < 1.3
    assert abs(z[-1] - z[-6]) < 0.02
    assert rows[0, col["cmd_throttle"]] == 50 and rows[-1, col["cmd_throttle"]] == 0
    # Relative position is the UAV in the pad frame.
    np.testing.assert_allclose(rows[:, col["rel_forward"]],
                               rows[:, col["uav_x"]] - rows[:, col["platform_x"]], atol=1e-5)


def test_snapshot_png_shows_the_scene(default_run):
    import cv2
    image = cv2.imread(str(default_run / "camera_2s.png"))
    assert image.shape == (720, 1280, 3)
    assert image.std() > 10  # Not blank.


def test_ground_contact_ends_the_run(tmp_path):
    status = main(["--set", "commands: [{t_s: 0, throttle_pct: -20}]", "--set",
                   "control: script", "--set", "duration_s: 5", "--output", str(tmp_path),
                   "--quiet", "--no-figures"])
    assert status == 0
    result = json.loads((tmp_path / "result.json").read_text())
    assert result["termination"] == "touchdown" and result["touchdown_surface"] == "ground"
    assert result["landed"] is False
    # Descending at 0.8 m/s from resting on the ground: the witness fires within a few ms.
    assert result["sim_time_s"] < 0.1
    _, rows = read_log(tmp_path / "log.csv")
    assert rows[-1, 0] == pytest.approx(result["sim_time_s"])  # Last row: the final state.


def test_html_replay(tmp_path):
    status = main(["--set", "duration_s: 1.0", "--output", str(tmp_path), "--html",
                   "--quiet", "--no-figures", "--set", "camera.kind: keypoints"])
    assert status == 0
    html = (tmp_path / "replay.html").read_text()
    assert html.startswith("<") and len(html) > 10_000 and "platform" in html


class _HoverController(LeafSystem):
    """A replacement controller that asks for nothing: every command 0 %."""

    def __init__(self):
        super().__init__()
        self.DeclareVectorInputPort("cue_pose", 10)
        self.DeclareVectorOutputPort("pid_command", 4, lambda context, out: out.SetZero())


def test_a_replacement_controller_is_flown_under_the_mode_selector(tmp_path):
    """build_landing_diagram(controller=...) flies the given system instead of the
    ScheduledPid: with all-zero commands the UAV takes off (the selector's take-off), then
    hovers where it is and never reaches the pad."""
    scenario = load_scenario(None, ["camera.kind: keypoints", "duration_s: 6",
                                    "platform.kind: stationary", "platform.speed_mps: 0"])
    result = run(scenario, RunOptions(output_dir=tmp_path, figures=False, quiet=True),
                 controller=_HoverController())
    assert result["termination"] == "timeout" and not result["landed"]
    log = plots.read_log(tmp_path / "log.csv")
    flying = np.array([m not in ("takeoff",) for m in log["mode"]])
    assert flying.any()
    # Tracking with the replacement's zero commands: the UAV holds its place.
    tracking = np.array([m == "tracking" for m in log["mode"]])
    assert tracking.any()
    assert np.all(np.abs(log["cmd_pitch"][tracking]) == 0.0)
    assert np.ptp(log["uav_x"][tracking]) < 0.2
    assert abs(log["uav_z"][-1] - scenario.controller.takeoff_altitude_m) < 0.1


def test_a_replacement_controller_needs_the_two_ports():
    scenario = load_scenario(None, ["camera.kind: keypoints"])
    with pytest.raises(ValueError, match="no input port named 'cue_pose'"):
        build_landing_diagram(scenario, controller=ImageDownsampler(1, 4, 4))


@pytest.mark.parametrize("module", ["simulate", "monte_carlo", "calibrate", "estimate"])
def test_help_has_an_example_for_every_option(module):
    """--help documents every option, and its examples section uses each one."""
    import importlib
    cli = importlib.import_module(f"drake_landing.cli.{module}")
    parser = cli.make_parser()
    examples = parser.epilog.split("examples:", 1)[1]
    for action in parser._actions:
        option = max(action.option_strings, key=len, default=None)
        if option is None or option == "--help":
            continue
        assert action.help, f"{option} has no help"
        assert option in examples, f"no example uses {option}"
