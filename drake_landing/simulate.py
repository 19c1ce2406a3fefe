"""Runs one landing scenario: ``python -m drake_landing.simulate [--scenario FILE] ...``.

Writes ``DIR/result.json`` (the outcome, with the resolved scenario), ``DIR/log.csv`` (one
row per outer-loop period, the last row the touchdown state), the paper's figures as PNGs
and, on request, camera snapshots ``DIR/camera_<t>s.png``, a Meshcat session
(``--meshcat``) and a self-contained replay (``--html``: ``DIR/replay.html``).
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

from . import camera as camera_lib
from . import cue_model, paths
from .calibration import write_calibration
from .config import ConfigError, Scenario, load_scenario, scenario_to_dict
from .cue_pose_estimator import I
from .diagram import LandingDiagram, build_landing_diagram, make_simulator
from .flight_modes import MODE_NAMES, forward_setpoint_m
from .gimbal_frame import X_WG_from_state
from .keypoint_camera import X_GC
from .landing_monitor import relative_to_pad
from .platform_trajectory import X_WQ_from_state

LOG_COLUMNS = (
    "t",
    "uav_x", "uav_y", "uav_z", "uav_roll", "uav_pitch", "uav_yaw",
    "uav_vx", "uav_vy", "uav_vz",
    "platform_x", "platform_y", "platform_z", "platform_yaw", "platform_vx", "platform_vy",
    "platform_vz", "platform_roll", "platform_pitch",
    "rel_forward", "rel_side", "rel_up",
    "est_valid", "est_fwd", "est_side", "est_vert", "est_yaw", "est_filter_active",
    "true_fwd", "true_side", "true_vert", "true_yaw",
    "mode",
    "cmd_roll", "cmd_pitch", "cmd_yaw", "cmd_throttle",
    "cue_lost_s", "event",
)


@dataclass
class RunOptions:
    """What a run writes and shows besides result.json and log.csv."""
    output_dir: Path
    meshcat: bool = False
    html: bool = False
    snapshot_times_s: list[float] = field(default_factory=list)
    quiet: bool = False
    figures: bool = True
    # Write the frames the estimator reads to DIR/camera.avi (lossless FFV1, one per
    # outer-loop tick): footage for python -m drake_landing.estimate.
    video: bool = False


def true_cue_pose(scenario: Scenario, uav_state, platform_state) -> np.ndarray:
    """Ground truth of what the estimator measures: [fwd, side, vert, yaw]."""
    X_WC = X_WG_from_state(uav_state, scenario.camera) @ X_GC
    X_WQ = X_WQ_from_state(platform_state, scenario.cue)
    return cue_model.relative_pose(X_WC, X_WQ)


def cue_loss_events(times, valid, modes, throttle_pct):
    """Per logged step: how long the cue has been lost (s since the last valid estimate; 0
    while valid or before it was first seen) and the event that step starts, if any:
    ``cue_lost`` (the first invalid frame after a valid one, outside take-off and the
    committed landing), ``cue_reacquired``, ``climb`` (scanning with a climb: lost in the
    final approach); and the duration of each loss (to reacquisition, or to the end).
    Returns (lost_s, events, durations)."""
    lost_s, events, durations = [], [], []
    last_valid, losing, climbing = None, False, False
    for t, v, mode, throttle in zip(times, valid, modes, throttle_pct):
        event = ""
        if v > 0.5:
            if losing:
                event = "cue_reacquired"
                durations[-1] = float(t - last_valid)
            losing, last_valid = False, t
        elif last_valid is not None and not losing and mode not in ("takeoff", "landing"):
            losing, event = True, "cue_lost"
            durations.append(0.0)
        if losing:
            durations[-1] = float(t - last_valid)
        lost_s.append(0.0 if last_valid is None or v > 0.5 else float(t - last_valid))
        climb = mode == "scanning" and throttle > 0
        if climb and not climbing and not event:
            event = "climb"
        climbing = (climbing or climb) and losing  # one climb a loss
        events.append(event)
    return lost_s, events, durations


FALSE_POSE_M = 0.5  # an accepted estimate further than this from the truth is a false pose


def false_pose_count(rows, side_range_m: float = math.inf) -> tuple[int, int]:
    """(valid estimates, of them false) in log rows: a false pose is off by more than
    FALSE_POSE_M in the forward or vertical distance, or in the side distance within
    side_range_m of the cue (beyond it, controller.directional_range_m, the side is known to
    be unreliable and the flight modes do not use it: README, Known limits)."""
    col = {c: LOG_COLUMNS.index(c) for c in ("est_valid", "est_fwd", "est_side", "est_vert",
                                             "true_fwd", "true_side", "true_vert")}
    valid = false = 0
    for r in rows:
        if r[col["est_valid"]] > 0.5:
            valid += 1
            off = [abs(r[col["est_fwd"]] - r[col["true_fwd"]]),
                   abs(r[col["est_vert"]] - r[col["true_vert"]])]
            if r[col["true_fwd"]] <= side_range_m:
                off.append(abs(r[col["est_side"]] - r[col["true_side"]]))
            false += bool(max(off) > FALSE_POSE_M)
    return int(valid), int(false)


def add_loss_columns(rows) -> dict:
    """Fills log rows' ``cue_lost_s`` and ``event`` columns (over the whole run, the final
    touchdown row included) and returns result.json's cue-loss fields: how many losses in
    flight, the longest (s), and how many climbs they caused."""
    col = {c: LOG_COLUMNS.index(c) for c in ("t", "est_valid", "mode", "cmd_throttle",
                                             "cue_lost_s", "event")}
    lost_s, events, durations = cue_loss_events(
        *([r[col[c]] for r in rows] for c in ("t", "est_valid", "mode", "cmd_throttle")))
    for r, lost, event in zip(rows, lost_s, events):
        r[col["cue_lost_s"]], r[col["event"]] = lost, event
    return {"cue_lost_events": events.count("cue_lost"),
            "max_cue_lost_s": max(durations, default=0.0),
            "climb_events": events.count("climb")}


def log_rows(scenario, times, uav, platform, estimate, modes, command) -> list[list]:
    """The rows of log.csv (LOG_COLUMNS) from the logged histories; cue_lost_s and event
    are left for :func:`add_loss_columns`, which needs the whole run."""
    rows = []
    for k, t in enumerate(times):
        x, p, e, u = uav[:, k], platform[:, k], estimate[:, k], command[:, k]
        rel = relative_to_pad(x[:3], p)
        truth = true_cue_pose(scenario, x, p)
        mode = modes[k]
        rows.append([t, *x[:9], p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[8], p[9], *rel,
                     e[I["valid"]], e[I["fwd"]], e[I["side"]], e[I["vert"]], e[I["yaw"]],
                     e[I["filter_active"]], *truth, mode, *u, 0.0, ""])
    return rows


def _write_log(path: Path, rows) -> None:
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(LOG_COLUMNS)
        for row in rows:
            writer.writerow([v if isinstance(v, str) else f"{v:.6g}" for v in row])


def _save_snapshot(landing: LandingDiagram, context, path: Path) -> None:
    import cv2
    image = landing.diagram.GetOutputPort("color_image").Eval(context)
    cv2.imwrite(str(path), cv2.cvtColor(np.asarray(image.data), cv2.COLOR_RGBA2BGR))


def mode_segments(times, modes) -> list[dict]:
    """[{"mode", "start_s", "duration_s"}] from the per-step mode names."""
    segments = []
    for t, mode in zip(times, modes):
        if not segments or segments[-1]["mode"] != mode:
            segments.append({"mode": mode, "start_s": float(t), "duration_s": 0.0})
        segments[-1]["duration_s"] = float(t) - segments[-1]["start_s"]
    return segments


def _mode_names(landing: LandingDiagram, context, n: int) -> list[str]:
    if landing.mode_log is None:
        return ["script"] * n
    codes = landing.mode_log.FindLog(context).data()[0]
    return [MODE_NAMES[int(c)] for c in codes[:n]]


def run(scenario: Scenario, options: RunOptions, controller=None) -> dict:
    """Builds and simulates the scenario; writes the outputs; returns the result summary.
    controller: a system to fly instead of the ScheduledPid (see build_landing_diagram)."""
    if options.snapshot_times_s and scenario.camera.kind != "rendered":
        raise ConfigError("camera.kind", "snapshots need the rendered camera (got "
                          f"{scenario.camera.kind!r})")
    if options.video and scenario.camera.kind != "rendered":
        raise ConfigError("camera.kind", "--video needs the rendered camera (got "
                          f"{scenario.camera.kind!r})")
    out = Path(options.output_dir)
    out.mkdir(parents=True, exist_ok=True)

    meshcat = None
    if options.meshcat or options.html:
        from pydrake.geometry import StartMeshcat
        meshcat = StartMeshcat()
    landing = build_landing_diagram(scenario, meshcat=meshcat, controller=controller,
                                    record_video=out / "camera.avi" if options.video else None)
    simulator = make_simulator(landing, scenario)
    if options.meshcat:
        simulator.set_target_realtime_rate(1.0)
    context = simulator.get_mutable_context()
    if landing.visualizer is not None and options.html:
        landing.visualizer.StartRecording()

    wall_start = time.perf_counter()
    simulator.Initialize()
    snapshots = []
    terminated = False
    for t_snap in sorted(options.snapshot_times_s):
        if t_snap > scenario.duration_s:
            break
        status = simulator.AdvanceTo(t_snap)
        if status.reason() == status.ReturnReason.kReachedTerminationCondition:
            terminated = True
            break
        path = out / f"camera_{t_snap:g}s.png"
        _save_snapshot(landing, context, path)
        snapshots.append(path.name)
    if not terminated:
        status = simulator.AdvanceTo(scenario.duration_s)
        terminated = status.reason() == status.ReturnReason.kReachedTerminationCondition
    wall_time = time.perf_counter() - wall_start
    sim_time = context.get_time()
    video = {}
    if landing.frame_recorder is not None:
        landing.frame_recorder.close()
        # The footage's own (exact) calibration beside it.
        write_calibration(out / "camera_calibration.yaml",
                          camera_lib.simulated_calibration(scenario.camera))
        video = {"video": "camera.avi", "video_frames": landing.frame_recorder.frames_written,
                 "video_calibration": "camera_calibration.yaml"}

    # Histories at the outer-loop rate, then the final (touchdown) state as the last row.
    logs = [landing.uav_log, landing.platform_log, landing.estimate_log, landing.command_log]
    uav, platform, estimate, command = (log.FindLog(context).data() for log in logs)
    times = landing.uav_log.FindLog(context).sample_times()
    n = len(times)
    modes = _mode_names(landing, context, n)
    rows = log_rows(scenario, times, uav, platform, estimate, modes, command)

    def port_value(system, port):
        return port.Eval(system.GetMyContextFromRoot(context))

    x_final = port_value(landing.plant, landing.plant.state_output_port())
    p_final = port_value(landing.platform, landing.platform.platform_state_output_port())
    e_final = port_value(landing.estimator, landing.estimator.cue_pose_output_port())
    u_final = port_value(landing.autopilot, landing.autopilot.command_input_port())
    mode_final = modes[-1] if modes else "script"
    if landing.selector is not None:
        mode_final = MODE_NAMES[int(port_value(landing.selector,
                                               landing.selector.mode_output_port())[0])]
    if n == 0 or sim_time > times[-1] + 1e-9:
        rows += log_rows(scenario, [sim_time], x_final[:, None], p_final[:, None],
                         e_final[:, None], [mode_final], u_final[:, None])
    loss = add_loss_columns(rows)
    _write_log(out / "log.csv", rows)

    if landing.visualizer is not None and options.html:
        landing.visualizer.StopRecording()
        landing.visualizer.PublishRecording()
        (out / "replay.html").write_text(meshcat.StaticHtml())

    touchdown = landing.monitor.evaluate(landing.monitor.GetMyContextFromRoot(context)) \
        if terminated else None
    timing = [math.nan, math.nan]
    if landing.selector is not None:
        timing = port_value(landing.selector, landing.selector.timing_output_port())
    tracking_start, threshold_t = float(timing[0]), float(timing[1])
    rel = relative_to_pad(x_final[:3], p_final)

    def finite_or_none(v):
        return None if v is None or not math.isfinite(v) else float(v)

    result = {
        "landed": bool(touchdown is not None and touchdown.landed),
        "termination": "touchdown" if terminated else "timeout",
        "touchdown_surface": None if touchdown is None else touchdown.kind,
        "landing_error_m": None if touchdown is None else touchdown.error_m,
        "landing_error_forward_m": None if touchdown is None else touchdown.forward_m,
        "landing_error_side_m": None if touchdown is None else touchdown.side_m,
        "touchdown_relative_vz_mps": None if touchdown is None else touchdown.relative_vz_mps,
        "touchdown_deck_roll_deg": None if touchdown is None else touchdown.deck_roll_deg,
        "touchdown_deck_pitch_deg": None if touchdown is None else touchdown.deck_pitch_deg,
        "safe_touchdown": bool(touchdown is not None and touchdown.safe),
        "time_to_threshold_s": finite_or_none(threshold_t - tracking_start),
        "tracking_start_s": finite_or_none(tracking_start),
        "touchdown_time_s": sim_time if terminated else None,
        "final_approach_sign_changes": final_approach_sign_changes(
            rows, forward_setpoint_m(scenario)),
        **loss,
        **dict(zip(("valid_estimates", "false_poses"), false_pose_count(
            rows, scenario.controller.directional_range_m))),
        "sim_time_s": sim_time,
        "wall_time_s": wall_time,
        "realtime_factor": sim_time / wall_time if wall_time > 0 else math.inf,
        "modes": mode_segments([r[0] for r in rows], [r[LOG_COLUMNS.index("mode")]
                                                      for r in rows]),
        "final_uav_position_m": [float(v) for v in x_final[:3]],
        "final_relative_to_pad_m": {"forward": float(rel[0]), "side": float(rel[1]),
                                    "up": float(rel[2])},
        "snapshots": snapshots,
        **video,
        "scenario": scenario_to_dict(scenario),
    }
    (out / "result.json").write_text(json.dumps(result, indent=2) + "\n")
    if options.figures:
        from .plots import write_figures
        write_figures(out / "log.csv", out, scenario)
    if options.meshcat and sys.stdin.isatty():
        print(f"Meshcat is serving at {meshcat.web_url()}; press Ctrl-C to exit.")
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return result


def final_approach_sign_changes(rows, fwd_setpoint_m: float, within_m: float = 1.5) -> int:
    """Sign changes of the true forward error (camera to cue minus setpoint) over the final
    approach: from the last entry inside within_m to the end. 0 or 1: no oscillation."""
    col = LOG_COLUMNS.index("true_fwd")
    errors = np.array([r[col] for r in rows]) - fwd_setpoint_m
    outside = np.nonzero(np.abs(errors) >= within_m)[0]
    tail = errors[outside[-1] + 1:] if len(outside) else errors
    signs = np.sign(tail[np.abs(tail) > 1e-3])
    return int(np.sum(signs[1:] != signs[:-1]))


def summary_line(name: str, result: dict) -> str:
    """The one-line outcome printed after a run."""
    modes = ", ".join(f"{m['mode']} {m['duration_s']:.1f} s" for m in result["modes"]
                      if m["duration_s"] > 0)
    if result["termination"] == "touchdown":
        outcome = (f"landed {'yes' if result['landed'] else 'no'} "
                   f"({result['touchdown_surface']}), error "
                   f"{100 * result['landing_error_m']:.1f} cm (fwd "
                   f"{100 * result['landing_error_forward_m']:+.1f}, side "
                   f"{100 * result['landing_error_side_m']:+.1f})")
    else:
        outcome = "landed no (timeout)"
    ttt = result["time_to_threshold_s"]
    ttt_text = "-" if ttt is None else f"{ttt:.1f} s"
    return (f"{name}: {outcome}; time to threshold {ttt_text}; modes: {modes}; "
            f"real-time factor {result['realtime_factor']:.1f}")


def _default_output_dir(scenario_file: Path) -> Path:
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S-%f")
    return Path("runs") / f"{stamp}_{scenario_file.stem}"


def resolve_scenario_file(name: str | None) -> Path:
    """A scenario argument as a file: a path, or a shipped scenario's name."""
    if name is None:
        return paths.scenario_path(paths.DEFAULT_SCENARIO)
    path = Path(name)
    if path.is_file():
        return path
    try:
        return paths.scenario_path(name)
    except FileNotFoundError:
        raise ConfigError("", f"scenario file not found: {name}") from None


def _nonnegative_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not (value >= 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a time >= 0 s, got {text!r}")
    return value


EXAMPLES = """\
examples:
  python -m drake_landing.simulate
      the paper's Case 1 (straight, 0.5 m/s), rendered camera, output under runs/
  python -m drake_landing.simulate --scenario straight_8.5mps --output /tmp/case2
      a shipped scenario by name (scenarios/*.yaml), written to /tmp/case2
  python -m drake_landing.simulate --scenario my_scenario.yaml
      your own YAML file: only the fields that differ from the defaults (see README)
  python -m drake_landing.simulate --set 'camera.kind: keypoints' --set 'platform.speed_mps: 4'
      override any field by its dotted name; later --set wins
  python -m drake_landing.simulate --snapshot 2 --snapshot 8.5
      also save the camera image at 2 s and 8.5 s (DIR/camera_2s.png, ...)
  python -m drake_landing.simulate --meshcat
      watch it in a browser (Meshcat prints its URL; simulates at real time)
  python -m drake_landing.simulate --html --no-figures --quiet
      a self-contained DIR/replay.html, no PNGs, print only the output folder
  python -m drake_landing.simulate --scenario straight_2mps --video --output /tmp/flight
      also record the estimator's frames, /tmp/flight/camera.avi, and their calibration:
      python -m drake_landing.estimate /tmp/flight/camera.avi \
          --calibration /tmp/flight/camera_calibration.yaml --output /tmp/offline

writes DIR/result.json, DIR/log.csv and the figures; exit status 2 with one line on
stderr for a bad scenario or option.
"""


def make_parser() -> argparse.ArgumentParser:
    """The command line of python -m drake_landing.simulate."""
    parser = argparse.ArgumentParser(
        prog="python -m drake_landing.simulate", description=__doc__.splitlines()[0],
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", metavar="FILE", help="scenario YAML file, or the name "
                        "of a shipped one, e.g. straight_2mps "
                        f"(default: {paths.DEFAULT_SCENARIO})")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="'key.sub: value'", help="override a scenario field "
                        "(repeatable), e.g. --set 'platform.speed_mps: 8.5'")
    parser.add_argument("--output", type=Path, metavar="DIR", help="output folder, e.g. "
                        "--output /tmp/run1 (default: a new folder under runs/)")
    parser.add_argument("--meshcat", action="store_true", help="serve a Meshcat view "
                        "(simulates at real time)")
    parser.add_argument("--html", action="store_true",
                        help="write a self-contained Meshcat replay, DIR/replay.html")
    parser.add_argument("--snapshot", dest="snapshots", action="append", default=[],
                        type=_nonnegative_float, metavar="T",
                        help="save the camera image at T seconds as DIR/camera_<T>s.png "
                        "(repeatable; rendered camera), e.g. --snapshot 5")
    parser.add_argument("--video", action="store_true",
                        help="write the estimator's frames to DIR/camera.avi (lossless, one "
                        "per 0.1 s tick; rendered camera): footage for "
                        "python -m drake_landing.estimate")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument("--quiet", action="store_true", help="print only the output folder")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the CLI; exit status 0, or 2 with one line on stderr for bad input."""
    args = make_parser().parse_args(argv)
    try:
        scenario_file = resolve_scenario_file(args.scenario)
        scenario = load_scenario(scenario_file, args.overrides)
        missing = paths.missing_model_files()
        if missing:
            raise ConfigError("models", f"missing model files in {paths.models_dir()}: "
                                        f"{', '.join(missing)} (reinstall drake_landing)")
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    output_dir = args.output or _default_output_dir(scenario_file)
    try:
        result = run(scenario, RunOptions(output_dir=output_dir, meshcat=args.meshcat,
                                          html=args.html, snapshot_times_s=args.snapshots,
                                          quiet=args.quiet, figures=not args.no_figures,
                                          video=args.video))
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not args.quiet:
        print(summary_line(scenario_file.name, result))
    print(output_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
