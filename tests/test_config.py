"""Scenario loading and validation: shipped scenarios load, overrides apply, and every invalid
input is a one-line error naming the field (exit status 2 from the CLI, no traceback)."""

import subprocess
import sys

import pytest

from drake_landing.cli.simulate import main
from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario, scenario_to_dict
from drake_landing.scenario.schema import Scenario

SHIPPED = {"straight_0.5mps": ("straight", 0.5), "straight_2mps": ("straight", 2.0),
           "straight_4mps": ("straight", 4.0), "straight_6mps": ("straight", 6.0),
           "straight_8.5mps": ("straight", 8.5), "s_pattern_1mps": ("s_pattern", 1.0),
           "circle_1mps": ("circle", 1.0), "stationary_yaw45": ("stationary", 0.0)}


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenarios_load(name):
    s = load_scenario(paths.scenario_path(name))
    assert (s.platform.kind, s.platform.speed_mps) == SHIPPED[name]
    assert s.landing.threshold_m == 0.15


def test_shipped_scenario_values():
    s = load_scenario(paths.scenario_path("stationary_yaw45"))
    assert (s.platform.kind, s.platform.speed_mps, s.initial.yaw_deg) == ("stationary", 0, 45)
    assert load_scenario(paths.scenario_path("circle_1mps")).platform.circle_radius_m == 8.0


def test_defaults_are_the_contract():
    s = Scenario()
    assert (s.initial.forward_m, s.initial.side_m, s.initial.yaw_deg) == (-3.0, 1.5, 0.0)
    assert s.platform.accel_mps2 == 1.0
    assert s.landing.threshold_m == 0.15
    assert (s.camera.kind, s.camera.width, s.camera.height, s.camera.hfov_deg) == (
        "rendered", 1280, 720, 69.0)
    assert s.uav.mass_kg == 0.320
    assert paths.DEFAULT_SCENARIO == "straight_0.5mps.yaml"


def test_overrides_use_dotted_names_and_later_ones_win():
    s = load_scenario(paths.scenario_path("straight_0.5mps"),
                      ["platform.speed_mps: 8.5", "camera.width: 640", "camera.height: 360",
                       "platform.speed_mps: 6.0", "{seed: 7, duration_s: 12.5}"])
    assert s.platform.speed_mps == 6.0
    assert (s.camera.width, s.camera.height) == (640, 360)
    assert (s.seed, s.duration_s) == (7, 12.5)
    # Untouched fields keep the file's and the defaults' values.
    assert s.platform.kind == "straight" and s.initial.side_m == 1.5


def test_round_trip_through_dict():
    import yaml
    s = load_scenario(None, ["platform.kind: circle", "commands: [{t_s: 0, throttle_pct: 20}]"])
    again = load_scenario(None, [yaml.safe_dump(scenario_to_dict(s))])
    assert scenario_to_dict(again) == scenario_to_dict(s)


INVALID = [
    ("platform.sped: 1", "platform.sped"),
    ("bogus: 1", "bogus"),
    ("platform.speed_mps: fast", "platform.speed_mps"),
    ("seed: 1.5", "seed"),
    ("camera.width: true", "camera.width"),
    ("platform: 3", "platform"),
    ("platform.speed_mps: -1", "platform.speed_mps"),
    ("landing.threshold_m: 0", "landing.threshold_m"),
    ("landing.threshold_m: -0.1", "landing.threshold_m"),
    ("landing.threshold_m: 0.6", "landing.threshold_m"),
    ("camera.width: 0", "camera.width"),
    ("camera.height: 0", "camera.height"),
    ("camera.hfov_deg: 0", "camera.hfov_deg"),
    ("camera.hfov_deg: 180", "camera.hfov_deg"),
    ("camera.hfov_deg: -20", "camera.hfov_deg"),
    ("cue.square_m: 0.3", "cue.square_m"),
    ("camera.kind: fisheye", "camera.kind"),
    ("platform.kind: zigzag", "platform.kind"),
    ("platform.accel_mps2: 0", "platform.accel_mps2"),
    ("duration_s: 0", "duration_s"),
    ("uav.mass_kg: -0.3", "uav.mass_kg"),
    ("uav.inertia_diag_kgm2: [1.0e-3, 1.0e-3]", "uav.inertia_diag_kgm2"),
    ("uav.max_rotor_thrust_n: 0.5", "uav.max_rotor_thrust_n"),
    ("autopilot.max_tilt_deg: 75", "autopilot.max_tilt_deg"),
    ("initial.yaw_deg: 270", "initial.yaw_deg"),
    ("platform.speed_mps: .nan", "platform.speed_mps"),
    ("commands: [{t_s: 0, pitch_pct: 120}]", "commands[0].pitch_pct"),
    ("commands: [{t_s: 1}, {t_s: 0.5}]", "commands[1].t_s"),
    ("simulator.accuracy: x", "simulator.accuracy"),
]


@pytest.mark.parametrize("override,field_name", INVALID)
def test_invalid_override_names_the_field(override, field_name):
    with pytest.raises(ConfigError) as info:
        load_scenario(None, [override])
    message = str(info.value)
    assert message.startswith(field_name + ":"), message
    assert "\n" not in message


@pytest.mark.parametrize("override,field_name", INVALID)
def test_cli_exits_2_with_one_line(override, field_name, capsys, tmp_path):
    status = main(["--set", override, "--output", str(tmp_path / "out")])
    captured = capsys.readouterr()
    assert status == 2
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and field_name in lines[0], captured.err
    assert not (tmp_path / "out").exists()


def test_stationary_platform_must_not_have_a_speed():
    with pytest.raises(ConfigError, match=r"^platform\.speed_mps: must be 0"):
        load_scenario(None, ["platform.kind: stationary", "platform.speed_mps: 0.5"])


def test_bad_yaml_and_missing_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("platform: {speed_mps: 1\n")
    with pytest.raises(ConfigError, match="invalid YAML"):
        load_scenario(bad)
    with pytest.raises(ConfigError, match="not found"):
        load_scenario(tmp_path / "missing.yaml")
    assert main(["--scenario", str(tmp_path / "missing.yaml")]) == 2


@pytest.mark.slow
def test_cli_subprocess_prints_no_traceback(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "drake_landing.simulate", "--set", "camera.hfov_deg: 200",
         "--output", str(tmp_path / "o")], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "error: camera.hfov_deg: must be in (0, 180) deg (got 200.0)"]
    assert "Traceback" not in proc.stdout + proc.stderr


def test_bad_input_files_exit_2_with_one_line(tmp_path, capsys, monkeypatch):
    """Empty, undecodable and wrongly typed files, and missing model files: status 2 and
    one line naming the problem, no traceback, no output folder."""
    empty = tmp_path / "empty.yaml"
    empty.write_text("  \n")
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    typed = tmp_path / "typed.yaml"
    typed.write_text("platform: {speed_mps: fast}\n")
    cases = {empty: "scenario file is empty", binary: "cannot read scenario file",
             typed: "platform.speed_mps: expected a number", tmp_path: "not found"}
    for path, expected in cases.items():
        status = main(["--scenario", str(path), "--output", str(tmp_path / "out")])
        err = capsys.readouterr().err.strip().splitlines()
        assert status == 2 and len(err) == 1 and expected in err[0], (path, err)
    models = tmp_path / "models"
    models.mkdir()
    (models / "package.xml").write_text("<package/>")
    from drake_landing.common import paths
    monkeypatch.setattr(paths, "models_dir", lambda: models)
    status = main(["--output", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2 and len(err) == 1 and "missing model files" in err[0]
    assert "cue_checkerboard_4x4.png" in err[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("kind", ("straight", "s_pattern", "circle", "stationary", "ship"))
def test_every_platform_kind_switched_alone_loads_and_lands(kind, tmp_path):
    """The defaults, or the default scenario file, with only platform.kind changed: the
    kind's own defaults fill what the other kinds' values would trip (a ship's flight deck
    and airborne start, a stationary platform's speed), and the UAV lands."""
    from drake_landing.sim.run import run_landing
    for k, base in enumerate((None, paths.scenario_path(paths.DEFAULT_SCENARIO))):
        s = load_scenario(base, [f"platform.kind: {kind}", "camera.kind: keypoints"])
        assert s.platform.kind == kind
        result = run_landing(s, tmp_path / str(k), figures=False, quiet=True)
        assert result["landed"], (kind, base, result["termination"])


def test_kind_defaults_yield_to_values_given_with_or_after_the_kind():
    ship = load_scenario(None, ["platform.kind: ship"])
    assert (ship.platform.vehicle_length_m, ship.initial.altitude_m) == (2.0, 1.75)
    given = load_scenario(None, ["platform.kind: ship\nplatform.vehicle_length_m: 1.5"])
    assert given.platform.vehicle_length_m == 1.5
    later = load_scenario(None, ["platform.kind: ship", "initial.altitude_m: 2.0"])
    assert later.initial.altitude_m == 2.0
    # Set before the kind changed (by the file): the new kind's default replaces it ...
    stationary = load_scenario(paths.scenario_path("ship_ss4_5mps"),
                               ["platform.kind: stationary"])
    assert stationary.platform.speed_mps == 0.0
    # ... but a field the new kind has no default of keeps the file's value.
    assert stationary.platform.vehicle_length_m == 2.0
    # The resolved scenario reloads to itself (runs are reproducible from result.json).
    dumped = scenario_to_dict(stationary)
    import yaml
    assert scenario_to_dict(load_scenario(None, [yaml.safe_dump(dumped)])) == dumped


@pytest.mark.parametrize("override,suggestion", [
    ("platform.speed: 1.0", "did you mean platform.speed_mps?"),
    ("camera.filter_window: 5", "did you mean estimator.filter_window?"),
    ("platfrom.kind: ship", "did you mean platform?"),
    ("controller.pitch_levels: [{kp: 1, kd: 1, kii: 0}]", "did you mean "
                                                           "controller.pitch_levels[0].ki?"),
])
def test_an_unknown_key_suggests_the_nearest_known_one(override, suggestion):
    with pytest.raises(ConfigError) as info:
        load_scenario(None, [override])
    message = str(info.value)
    assert "unknown key" in message and suggestion in message and "\n" not in message
