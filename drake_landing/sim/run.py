"""One landing: build the diagram, simulate it, write its outputs.

Writes ``DIR/result.json`` (the outcome, with the resolved scenario), ``DIR/log.csv`` (one
row per outer-loop period, the last row the touchdown state), the paper's figures as PNGs
and, on request, camera snapshots ``DIR/camera_<t>s.png``, a Meshcat session and a
self-contained replay (``DIR/replay.html``), and the estimator's frames as a video.
"""

from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.geometry import MeshcatVisualizerParams

from drake_landing.camera import renderer as camera_lib
from drake_landing.camera.calibration_file import write_calibration
from drake_landing.common.settings import ConfigError
from drake_landing.control.flight_modes import MODE_NAMES, forward_setpoint_m
from drake_landing.monitor.landing_monitor import relative_to_pad
from drake_landing.scenario.loading import scenario_to_dict
from drake_landing.scenario.schema import Scenario
from drake_landing.sim.diagram import LandingDiagram, build_landing_diagram, make_simulator
from drake_landing.sim.log import (
    LOG_COLUMNS,
    add_loss_columns,
    false_pose_count,
    final_approach_sign_changes,
    guidance_metrics,
    log_rows,
    mode_segments,
    write_log,
)
from drake_landing.sim.replay import add_chase_view, initial_camera, record_touchdown
from drake_landing.touchdown.phase import (
    TOUCHDOWN_COLUMNS,
    TouchdownRecord,
    TouchdownStart,
    model_key,
    simulate_touchdown,
    touchdown_rows,
)
from drake_landing.vehicle.dynamics import InnerLoop, dynamics_kernel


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
    # Stream the estimator's LANDING_TARGETs to this MAVLink link (pymavlink's connection
    # string), in this frame, the simulation paced at real time.
    mavlink: str | None = None
    mavlink_frame: str = "body_frd"


def _save_snapshot(landing: LandingDiagram, context, path: Path) -> None:
    import cv2
    image = landing.diagram.GetOutputPort("color_image").Eval(context)
    cv2.imwrite(str(path), cv2.cvtColor(np.asarray(image.data), cv2.COLOR_RGBA2BGR))


def _mode_names(landing: LandingDiagram, context, n: int) -> list[str]:
    if landing.mode_log is None:
        return ["script"] * n
    codes = landing.mode_log.FindLog(context).data()[0]
    return [MODE_NAMES[int(c)] for c in codes[:n]]


def touchdown_start(landing: LandingDiagram, context, scenario: Scenario) -> TouchdownStart:
    """Where the touchdown phase starts: the flight's end (first contact) in the root
    context at the end of a run."""
    def port_value(system, port):
        return port.Eval(system.GetMyContextFromRoot(context))

    x = np.asarray(port_value(landing.plant, landing.plant.state_output_port()), float)
    command = np.asarray(port_value(landing.autopilot, landing.autopilot.command_input_port()),
                         float)
    inner = InnerLoop.from_params(scenario.uav, scenario.autopilot)
    thrusts = np.empty(4)
    dynamics_kernel.rotor_thrusts(inner.kernel_params(), x, command, thrusts)
    air = np.zeros(3)
    if landing.wind is not None:
        air = np.asarray(port_value(landing.wind, landing.wind.wind_velocity_output_port()))
    platform = landing.platform
    return TouchdownStart(
        key=model_key(scenario, landing.monitor.geometry), inner_loop=inner,
        uav=scenario.uav, path=platform.path_in(platform.GetMyContextFromRoot(context)),
        t_contact=context.get_time(), x_contact=x, thrusts_n=thrusts, air_velocity_mps=air)


def touchdown_phase(landing: LandingDiagram, context, scenario: Scenario,
                    touchdown) -> TouchdownRecord:
    """The touchdown's physics from the flight's end (first contact) with the physics
    judge; the outcome alone where the first contact is the ground (``missed_deck``) or
    the cue (``struck_cue``)."""
    if touchdown.kind not in ("pad", "deck"):
        return TouchdownRecord(
            outcome="missed_deck" if touchdown.kind == "ground" else "struck_cue",
            impact_speed_mps=-touchdown.relative_vz_mps, peak_foot_load_n=math.nan,
            slide_m=0.0, time_to_rest_s=None, duration_s=0.0)
    return simulate_touchdown(touchdown_start(landing, context, scenario), scenario.landing)


def _touchdown_fields(touchdown, record: TouchdownRecord | None, scenario: Scenario) -> dict:
    """result.json's ``touchdown`` and ``safe_touchdown`` under the scenario's judge."""
    geometric_safe = bool(touchdown is not None and touchdown.safe)
    if record is None:
        return {"touchdown": None, "safe_touchdown": geometric_safe,
                "safe_touchdown_geometric": geometric_safe}
    safe = bool(touchdown.landed and record.outcome == "settled"
                and record.impact_speed_mps <= scenario.landing.max_touchdown_vz_mps)
    return {"touchdown": record.summary(), "safe_touchdown": safe,
            "safe_touchdown_geometric": geometric_safe}


def _finite_or_none(v):
    return None if v is None or not math.isfinite(v) else float(v)


def _timed_touchdown(landing, context, scenario, touchdown, wall_time_s):
    start = time.perf_counter()
    record = touchdown_phase(landing, context, scenario, touchdown)
    return record, wall_time_s + time.perf_counter() - start


def collect_result(landing: LandingDiagram, context, scenario: Scenario, terminated: bool,
                   wall_time_s: float, record: TouchdownRecord | None = None
                   ) -> tuple[dict, list]:
    """result.json's content (but for the files a run writes: ``snapshots``, ``video``) and
    log.csv's rows, from the root context at the end of a run; terminated: whether it ended
    at touchdown (the simulator's termination condition). With the physics judge the
    touchdown phase is flown here (record: one already flown)."""
    sim_time = context.get_time()
    # Histories at the outer-loop rate, then the final (touchdown) state as the last row.
    logs = [landing.uav_log, landing.platform_log, landing.estimate_log, landing.command_log]
    uav, platform, estimate, command = (log.FindLog(context).data() for log in logs)
    times = landing.uav_log.FindLog(context).sample_times()
    n = len(times)
    modes = _mode_names(landing, context, n)
    kf = None if landing.kf_log is None else landing.kf_log.FindLog(context).data()
    rows = log_rows(scenario, times, uav, platform, estimate, modes, command, kf)

    def port_value(system, port):
        return port.Eval(system.GetMyContextFromRoot(context))

    x_final = port_value(landing.plant, landing.plant.state_output_port())
    p_final = port_value(landing.platform, landing.platform.platform_state_output_port())
    e_final = port_value(landing.estimator, landing.estimator.cue_pose_output_port())
    kf_final = None
    if landing.relative_state is not None:
        e_final = port_value(landing.relative_state,
                             landing.relative_state.cue_pose_output_port())
        kf_final = port_value(landing.relative_state,
                              landing.relative_state.kf_log_output_port())[:, None]
    u_final = port_value(landing.autopilot, landing.autopilot.command_input_port())
    mode_final = modes[-1] if modes else "script"
    if landing.selector is not None:
        mode_final = MODE_NAMES[int(port_value(landing.selector,
                                               landing.selector.mode_output_port())[0])]
    if n == 0 or sim_time > times[-1] + 1e-9:
        rows += log_rows(scenario, [sim_time], x_final[:, None], p_final[:, None],
                         e_final[:, None], [mode_final], u_final[:, None], kf_final)
    loss = add_loss_columns(rows)
    touchdown = landing.monitor.evaluate(landing.monitor.GetMyContextFromRoot(context)) \
        if terminated else None
    timing = [math.nan, math.nan, 0.0, 0.0]
    if landing.selector is not None:
        timing = port_value(landing.selector, landing.selector.timing_output_port())
    tracking_start, threshold_t = float(timing[0]), float(timing[1])
    rel = relative_to_pad(x_final[:3], p_final)
    if touchdown is not None and record is None and scenario.landing.judge == "physics":
        record, wall_time_s = _timed_touchdown(landing, context, scenario, touchdown,
                                               wall_time_s)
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
        **_touchdown_fields(touchdown, record, scenario),
        "time_to_threshold_s": _finite_or_none(threshold_t - tracking_start),
        "tracking_start_s": _finite_or_none(tracking_start),
        "touchdown_time_s": sim_time if terminated else None,
        "waveoffs": int(timing[2]), "searches": int(timing[3]),
        **guidance_metrics(rows),
        "final_approach_sign_changes": final_approach_sign_changes(
            rows, forward_setpoint_m(scenario)),
        **loss,
        **dict(zip(("valid_estimates", "false_poses"), false_pose_count(
            rows, scenario.controller.directional_range_m))),
        "sim_time_s": sim_time,
        "wall_time_s": wall_time_s,
        "realtime_factor": sim_time / wall_time_s if wall_time_s > 0 else math.inf,
        "modes": mode_segments([r[0] for r in rows], [r[LOG_COLUMNS.index("mode")]
                                                      for r in rows]),
        "final_uav_position_m": [float(v) for v in x_final[:3]],
        "final_relative_to_pad_m": {"forward": float(rel[0]), "side": float(rel[1]),
                                    "up": float(rel[2])},
        "scenario": scenario_to_dict(scenario),
    }
    return result, rows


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
    link = _open_link(options.mavlink)
    try:
        landing = build_landing_diagram(
            scenario, meshcat=meshcat, controller=controller,
            record_video=out / "camera.avi" if options.video else None,
            follow_camera=options.meshcat, landing_target_link=link,
            landing_target_frame=options.mavlink_frame)
        return _simulate(landing, scenario, options, out, meshcat, link)
    finally:
        if link is not None:
            link.close()


def _open_link(url: str | None):
    """The MAVLink link of --mavlink (ConfigError for a bad one or without pymavlink)."""
    if url is None:
        return None
    try:
        from drake_landing.mavlink.link import LinkError, MavlinkLink
    except ImportError:
        raise ConfigError("mavlink", "--mavlink needs pymavlink: pip install "
                                     "'drake_landing[mavlink]'") from None
    try:
        return MavlinkLink(url)
    except LinkError as e:
        raise ConfigError("mavlink", str(e)) from None


def _simulate(landing: LandingDiagram, scenario: Scenario, options: RunOptions, out: Path,
              meshcat, link) -> dict:
    simulator = make_simulator(landing, scenario)
    if options.meshcat or link is not None:  # a link's listener sees the landing as flown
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
    video = {}
    if landing.frame_recorder is not None:
        landing.frame_recorder.close()
        # The footage's own (exact) calibration beside it.
        write_calibration(out / "camera_calibration.yaml",
                          camera_lib.simulated_calibration(scenario.camera))
        video = {"video": "camera.avi", "video_frames": landing.frame_recorder.frames_written,
                 "video_calibration": "camera_calibration.yaml"}

    record = None
    if terminated and scenario.landing.judge == "physics":
        touchdown = landing.monitor.evaluate(landing.monitor.GetMyContextFromRoot(context))
        record, wall_time = _timed_touchdown(landing, context, scenario, touchdown,
                                             wall_time)
        _write_touchdown(out / "touchdown.csv", record)
    result, rows = collect_result(landing, context, scenario, terminated, wall_time, record)
    write_log(out / "log.csv", rows)
    if landing.visualizer is not None and options.html:
        if record is not None:
            record_touchdown(landing, context, record,
                             MeshcatVisualizerParams().publish_period)
        landing.visualizer.StopRecording()
        landing.visualizer.PublishRecording()
        # The replay opens on the start of the landing; its script follows the approach.
        uav, platform = (log.FindLog(context).data() for log in (landing.uav_log,
                                                                   landing.platform_log))
        meshcat.SetCameraPose(*initial_camera(uav[:, 0], platform[:, 0], scenario.cue))
        (out / "replay.html").write_text(add_chase_view(meshcat.StaticHtml()))
    scenario_dict = result.pop("scenario")
    if link is not None:
        result["mavlink"] = {"url": link.url, "frame": options.mavlink_frame,
                             **link.stats.as_dict()}
    result.update(snapshots=snapshots, **video, scenario=scenario_dict)
    (out / "result.json").write_text(json.dumps(result, indent=2) + "\n")
    if options.figures:
        from drake_landing.sim.figures import write_figures
        write_figures(out / "log.csv", out, scenario)
    if options.meshcat and sys.stdin.isatty():
        print(f"Meshcat is serving at {meshcat.web_url()}; press Ctrl-C to exit.")
        try:
            while True:
                time.sleep(1.0)
        except KeyboardInterrupt:
            pass
    return result


def _write_touchdown(path: Path, record: TouchdownRecord) -> None:
    """touchdown.csv: the touchdown phase's histories (foot loads, the UAV on the deck,
    the rotors' thrust, the deck's motion), one row a contact step."""
    import csv
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(TOUCHDOWN_COLUMNS)
        writer.writerows([f"{v:.6g}" for v in row] for row in touchdown_rows(record))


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


def run_landing(scenario: Scenario, output_dir: str | Path, *, controller=None,
                **options) -> dict:
    """Flies one landing of `scenario` and writes its outputs to `output_dir`
    (result.json, log.csv, the figures); returns result.json's content.

    options: the fields of :class:`RunOptions` (``figures``, ``html``, ``meshcat``,
    ``snapshot_times_s``, ``video``, ``quiet``). controller: a Drake system to fly instead
    of the ScheduledPid (input ``cue_pose``, output ``pid_command``; see
    :func:`drake_landing.sim.diagram.build_landing_diagram`)."""
    return run(scenario, RunOptions(output_dir=Path(output_dir), **options), controller)
