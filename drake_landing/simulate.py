"""Runs one landing scenario: ``python -m drake_landing.simulate [--scenario FILE] ...``.

Writes ``DIR/result.json`` (a summary, with the resolved scenario), ``DIR/log.csv`` (one
row per outer-loop period, plus the final state) and, on request, camera snapshots
``DIR/camera_<t>s.png``, a Meshcat session (``--meshcat``) and a self-contained replay
(``--html``: ``DIR/replay.html``).
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.math import RotationMatrix
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import EventStatus

from . import paths
from .config import ConfigError, Scenario, load_scenario, scenario_to_dict
from .diagram import LandingDiagram, build_landing_diagram, set_initial_conditions

LOG_COLUMNS = (
    "t",
    "uav_x", "uav_y", "uav_z", "uav_roll", "uav_pitch", "uav_yaw",
    "uav_vx", "uav_vy", "uav_vz",
    "platform_x", "platform_y", "platform_z", "platform_yaw", "platform_vx", "platform_vy",
    "rel_forward", "rel_side", "rel_up",
    "cmd_roll", "cmd_pitch", "cmd_yaw", "cmd_throttle",
)
# Below this height of its underside the UAV has hit the ground (m).
GROUND_CONTACT_TOLERANCE_M = 0.01


@dataclass
class RunOptions:
    output_dir: Path
    meshcat: bool = False
    html: bool = False
    snapshot_times_s: list[float] = field(default_factory=list)
    quiet: bool = False


def relative_to_pad(uav_xyz, platform_state) -> np.ndarray:
    """UAV centre relative to the pad centre in the platform frame P: [forward, side (left),
    up]."""
    R_WP = RotationMatrix.MakeZRotation(platform_state[3])
    return R_WP.inverse().multiply(np.asarray(uav_xyz) - platform_state[:3])


def log_rows(times, uav, platform, command) -> list[list[float]]:
    rows = []
    for k, t in enumerate(times):
        x, p, u = uav[:, k], platform[:, k], command[:, k]
        rel = relative_to_pad(x[:3], p)
        rows.append([t, *x[:9], p[0], p[1], p[2], p[3], p[4], p[5], *rel, *u])
    return rows


def _write_log(path: Path, rows) -> None:
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(LOG_COLUMNS)
        for row in rows:
            writer.writerow([f"{v:.6g}" for v in row])


def _save_snapshot(landing: LandingDiagram, context, path: Path) -> None:
    import cv2
    image = landing.diagram.GetOutputPort("color_image").Eval(context)
    cv2.imwrite(str(path), cv2.cvtColor(np.asarray(image.data), cv2.COLOR_RGBA2BGR))


def run(scenario: Scenario, options: RunOptions) -> dict:
    """Builds and simulates the scenario; writes the outputs; returns the result summary."""
    out = Path(options.output_dir)
    out.mkdir(parents=True, exist_ok=True)

    meshcat = None
    if options.meshcat or options.html:
        from pydrake.geometry import StartMeshcat
        meshcat = StartMeshcat()
    landing = build_landing_diagram(scenario, meshcat=meshcat)
    simulator = Simulator(landing.diagram)
    ApplySimulatorConfig(scenario.simulator, simulator)
    if options.meshcat:
        simulator.set_target_realtime_rate(1.0)
    context = simulator.get_mutable_context()
    set_initial_conditions(landing, context, scenario)

    ground_z = scenario.uav.body_size_m[2] / 2 - GROUND_CONTACT_TOLERANCE_M
    termination = {"reason": "duration"}

    def monitor(root_context):
        x = landing.plant.GetMyContextFromRoot(root_context).get_continuous_state_vector()
        if x[2] < ground_z:
            termination["reason"] = "ground_contact"
            return EventStatus.ReachedTermination(landing.diagram, "UAV hit the ground")
        return EventStatus.Succeeded()

    simulator.set_monitor(monitor)
    if landing.visualizer is not None and options.html:
        landing.visualizer.StartRecording()

    wall_start = time.perf_counter()
    simulator.Initialize()
    snapshots = []
    for t_snap in sorted(options.snapshot_times_s):
        if t_snap > scenario.duration_s or termination["reason"] != "duration":
            break
        status = simulator.AdvanceTo(t_snap)
        if status.reason() == status.ReturnReason.kReachedTerminationCondition:
            break
        path = out / f"camera_{t_snap:g}s.png"
        _save_snapshot(landing, context, path)
        snapshots.append(path.name)
    if termination["reason"] == "duration":
        simulator.AdvanceTo(scenario.duration_s)
    wall_time = time.perf_counter() - wall_start
    sim_time = context.get_time()

    # Histories at the outer-loop rate, then the final state as the last row.
    uav_log = landing.uav_log.FindLog(context)
    platform_log = landing.platform_log.FindLog(context)
    command_log = landing.command_log.FindLog(context)
    times = uav_log.sample_times()
    rows = log_rows(times, uav_log.data(), platform_log.data(), command_log.data())
    x_final = landing.plant.state_output_port().Eval(
        landing.plant.GetMyContextFromRoot(context))
    p_final = landing.platform.platform_state_output_port().Eval(
        landing.platform.GetMyContextFromRoot(context))
    u_final = landing.autopilot.command_input_port().Eval(
        landing.autopilot.GetMyContextFromRoot(context))
    if len(times) == 0 or sim_time > times[-1] + 1e-9:
        rows += log_rows([sim_time], x_final[:, None], p_final[:, None], u_final[:, None])
    _write_log(out / "log.csv", rows)

    if landing.visualizer is not None and options.html:
        landing.visualizer.StopRecording()
        landing.visualizer.PublishRecording()
        (out / "replay.html").write_text(meshcat.StaticHtml())

    rel = relative_to_pad(x_final[:3], p_final)
    result = {
        "termination": termination["reason"],
        "sim_time_s": sim_time,
        "wall_time_s": wall_time,
        "realtime_factor": sim_time / wall_time if wall_time > 0 else math.inf,
        "final_uav_position_m": [float(v) for v in x_final[:3]],
        "final_uav_rpy_rad": [float(v) for v in x_final[3:6]],
        "final_relative_to_pad_m": {"forward": float(rel[0]), "side": float(rel[1]),
                                    "up": float(rel[2])},
        "snapshots": snapshots,
        "scenario": scenario_to_dict(scenario),
    }
    (out / "result.json").write_text(json.dumps(result, indent=2) + "\n")
    if options.meshcat and sys.stdin.isatty():
        print(f"Meshcat is serving at {meshcat.web_url()}; press Ctrl-C to exit.")
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return result


def _default_output_dir(scenario_file: Path) -> Path:
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S-%f")
    return Path("runs") / f"{stamp}_{scenario_file.stem}"


def _resolve_scenario_file(name: str | None) -> Path:
    if name is None:
        return paths.scenario_path(paths.DEFAULT_SCENARIO)
    path = Path(name)
    if path.is_file():
        return path
    try:
        return paths.scenario_path(name)
    except FileNotFoundError:
        raise ConfigError("", f"scenario file not found: {name}")


def _nonnegative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}")
    if not (value >= 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a time >= 0 s, got {text!r}")
    return value


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m drake_landing.simulate", description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", help="scenario YAML file, or the name of a shipped one "
                        f"(default: {paths.DEFAULT_SCENARIO})")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="'key.sub: value'", help="override a scenario field "
                        "(repeatable), e.g. --set 'platform.speed_mps: 8.5'")
    parser.add_argument("--output", type=Path, help="output folder (default: a new folder "
                        "under runs/)")
    parser.add_argument("--meshcat", action="store_true", help="serve a Meshcat view "
                        "(simulates at real time)")
    parser.add_argument("--html", action="store_true",
                        help="write a self-contained Meshcat replay, DIR/replay.html")
    parser.add_argument("--snapshot", dest="snapshots", action="append", default=[],
                        type=_nonnegative_float, metavar="T",
                        help="save the camera image at T seconds (repeatable)")
    parser.add_argument("--quiet", action="store_true", help="print only the output folder")
    return parser


def main(argv: list[str] | None = None) -> int:
    args = make_parser().parse_args(argv)
    try:
        scenario_file = _resolve_scenario_file(args.scenario)
        scenario = load_scenario(scenario_file, args.overrides)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    output_dir = args.output or _default_output_dir(scenario_file)
    result = run(scenario, RunOptions(output_dir=output_dir, meshcat=args.meshcat,
                                      html=args.html, snapshot_times_s=args.snapshots,
                                      quiet=args.quiet))
    if not args.quiet:
        rel = result["final_relative_to_pad_m"]
        print(f"{scenario_file.name}: {result['termination']} at t = "
              f"{result['sim_time_s']:.2f} s; UAV at forward {rel['forward']:+.2f} m, side "
              f"{rel['side']:+.2f} m, up {rel['up']:+.2f} m from the pad centre; real-time "
              f"factor {result['realtime_factor']:.1f}")
    print(output_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
