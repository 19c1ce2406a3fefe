"""The cue pose estimator on recorded footage or live video, its poses sent to an autopilot.

    python -m drake_landing.estimate flight.mp4 --calibration cam.yaml --output out/
    python -m drake_landing.estimate frames/ --calibration cam.yaml --board 9x6 \\
        --square-mm 25 --no-level-camera --output out/
    python -m drake_landing.estimate rtsp://192.168.42.1/live --calibration cam.yaml \\
        --mavlink udpout:127.0.0.1:14550 --output out/

Runs the simulator's own :class:`~drake_landing.cue_pose.estimator.CuePoseEstimator` (the
same detector, undistortion with the calibration, pose solver and filter), frame by frame,
its periodic update driven at each frame's time. Writes

- ``DIR/poses.csv``: ``frame, file, t, valid, fwd, side, vert, yaw, reprojection_error_px,
  roll, pitch, points`` per frame: distances in m from the camera to the centre of the
  cue's point grid (the inner corners) in the cue frame, angles in rad (roll and pitch
  only with ``--no-level-camera``), empty fields where the frame gave no pose;
  then ``capture_time_us`` (the frame's capture, Unix time; a recording's: its time in it),
  ``latency_ms`` (live: from the capture to the pose sent) and, with ``--mavlink`` or
  ``--pad-offset``, ``target_x, target_y, target_z, target_distance`` (m: the pad's
  centre from the vehicle in ``--mavlink-frame``), ``mavlink_sent``, ``position_valid``
  and ``vehicle_age_ms`` (the vehicle data's distance in time from the capture);
- ``DIR/annotated.mp4`` (a video) or ``DIR/annotated/`` (images): the detected points, the
  cue frame's axes and the numbers drawn on each frame;
- ``DIR/summary.json``: frames, poses, frames dropped, each reject reason's count, the
  capture-to-send latency, the link's counts, the libraries' own messages (written however
  the run ends, with its ``error``).

A frame that cannot be used (unreadable, corrupt, of another size or format) is a row with
its ``reject_reason`` and the run goes on. The libraries' own lines (OpenCV's, FFmpeg's,
libjpeg's) stay off the terminal unless ``--verbose``.

Live sources (a camera index or ``/dev/video0``, an ``rtsp://`` or ``http://`` stream, or a
file with ``--live``) are read as they come: the newest frame wins, the stale ones are
dropped and counted; Ctrl-C or the stream's end stops with poses.csv complete.

The board defaults to the scenario's cue (the paper's 4 x 4 squares of 120 mm: ``--board
3x3 --square-mm 120``); ``--board`` counts inner corners, as ``drake_landing.calibrate``
does. Exit status 2 with one line on bad input (a missing or unreadable file, a calibration
for another resolution, no cue in any frame).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from drake_landing.camera.calibration_file import CalibrationError, read_calibration
from drake_landing.common.library_messages import LibraryMessages
from drake_landing.common.settings import ConfigError
from drake_landing.field.calibration import parse_board
from drake_landing.field.estimate_run import estimate_footage
from drake_landing.field.footage import EstimateError
from drake_landing.mavlink.target import FRAMES, Mounting
from drake_landing.mavlink.telemetry import DEFAULT_MAX_AGE_S
from drake_landing.scenario import guidance
from drake_landing.scenario.loading import load_scenario, resolve_scenario_file
from drake_landing.scenario.schema import Scenario

EXAMPLES = """\
examples:
  python -m drake_landing.estimate flight.mp4 --calibration cam.yaml --output out/
      the paper's cue (4 x 4 squares of 120 mm) in a video: out/poses.csv, out/annotated.mp4
  python -m drake_landing.estimate frames/ --calibration cam.yaml --board 9x6 \
      --square-mm 25 --no-level-camera --fps 30 --output out/
      a folder of images of a 9 x 6 board, from a camera that is not level (6-DoF: roll
      and pitch reported), 30 frames a second
  python -m drake_landing.estimate flight.mp4 --calibration cam.yaml --no-filter \
      --no-annotated --quiet --output out/
      each frame's own estimate, poses.csv only, no progress bar
  python -m drake_landing.estimate flight.mp4 --calibration cam.yaml --level-camera \
      --scenario my_scenario.yaml --set 'estimator.filter_window: 40' --output out/
      the cue and estimator settings of a scenario (here the paper's 40-sample filter)
  python -m drake_landing.estimate /dev/video0 --calibration cam.yaml \
      --mavlink /dev/ttyUSB0,921600 --pad-offset=-1.0,0,0.25 --output out/
      a live camera, each frame's pad position sent to the autopilot as LANDING_TARGET
      (MAVLink 2, MAV_FRAME_BODY_FRD) on a serial port
  python -m drake_landing.estimate flight.mp4 --live --calibration cam.yaml \
      --mavlink udpout:127.0.0.1:14550 --mavlink-frame local_ned --output out/
      a recording played as a live camera at its frame rate; positions in the local NED
      frame from the vehicle's ATTITUDE and LOCAL_POSITION_NED (what PX4 reads)
  python -m drake_landing.estimate 0 --calibration cam.yaml --camera-pitch-deg -30 \
      --camera-offset 0.12,0,0.05 --mavlink tcp:127.0.0.1:5760 --output out/
      camera 0, fixed on the body 30 deg down (the 6-DoF solve), 12 cm ahead of and 5 cm
      below the vehicle's origin
  python -m drake_landing.estimate /dev/video0 --calibration cam.yaml --pad-marker 600,120 \
      --camera-pitch-deg -90 --mavlink udpout:127.0.0.1:14550 --output out/
      the industry's precision landing: a camera fixed looking down on an AprilTag 36h11
      on the pad (a 600 mm tag with a 120 mm one nested), LANDING_TARGET per frame
  python -m drake_landing.estimate rtsp://192.168.42.1/live --calibration fisheye.yaml \
      --mavlink udpout:127.0.0.1:14550 --mavlink-frame local_ned --max-vehicle-age-ms 50 \
      --verbose --output out/
      a fisheye calibration (calibrate --lens fisheye); a target's position only with the
      vehicle's telemetry within 50 ms of the frame's capture; FFmpeg's own messages shown

exit status 2 with one line on stderr for bad input (missing or unreadable input, a camera
or stream that does not open, a bad --mavlink link, a first frame of another resolution
than the calibration's, no cue in any frame of a recording). A frame that cannot be used
is a row of poses.csv, counted in summary.json; a link that fails while running does not
stop the estimate: its errors are counted in the summary; stale telemetry gives targets
with position_valid 0 (--max-vehicle-age-ms).
"""


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m drake_landing.estimate",
        description="Estimate the cue's pose in a video or a folder of images.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("input", metavar="INPUT",
                        help="a video file, a folder of images (sorted by name), a camera "
                             "(an index, /dev/video0) or a stream URL (rtsp://, http://)")
    parser.add_argument("--calibration", type=Path, required=True, metavar="FILE",
                        help="the camera's calibration (python -m drake_landing.calibrate)")
    parser.add_argument("--output", type=Path, required=True, metavar="DIR",
                        help="output folder (poses.csv, the annotated frames)")
    parser.add_argument("--board", metavar="COLSxROWS",
                        help="a checkerboard cue of this many inner corners (default: the "
                             "scenario's cue, the paper's 3x3 of 120 mm squares)")
    parser.add_argument("--square-mm", type=float, metavar="S",
                        help="its square size, mm (with --board)")
    parser.add_argument("--pad-marker", metavar="MM[,NESTED_MM]", type=_marker_sizes,
                        help="the cue is an AprilTag 36h11 on the pad, this many mm a side "
                             "(tag 0), or with a nested one (600,120: tag 77 with tag 0 at "
                             "its centre), read by a camera looking down (the precision "
                             "landing's marker; docs/guidance_comparison.md)")
    parser.add_argument("--no-filter", action="store_true",
                        help="each frame's own estimate (no moving-average filter)")
    parser.add_argument("--level-camera", action=argparse.BooleanOptionalAction, default=None,
                        help="assume a level (gimballed) camera: the 4-DoF solve (default, "
                             "the scenario's estimator.level_camera); --no-level-camera: "
                             "the full 6-DoF solution, roll and pitch reported")
    parser.add_argument("--fps", type=float, metavar="HZ",
                        help="frame rate (a folder of images: default 10; a video: its own)")
    parser.add_argument("--scenario", metavar="FILE",
                        help="scenario YAML (or a shipped scenario's name) for the cue and "
                             "estimator settings (default: the defaults)")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="KEY: VALUE", help="override a scenario setting (repeatable)")
    parser.add_argument("--no-annotated", action="store_true",
                        help="write poses.csv only")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--verbose", action="store_true",
                        help="let OpenCV's, FFmpeg's and libjpeg's own messages through to "
                             "stderr (default: counted in summary.json)")
    _add_live_options(parser.add_argument_group("live video and MAVLink"))
    return parser


def _add_live_options(live) -> None:
    live.add_argument("--live", action="store_true",
                      help="process frames as they come, the newest first (implied for "
                           "cameras and streams; a file is played at its frame rate)")
    live.add_argument("--mavlink", metavar="URL",
                      help="send a LANDING_TARGET per frame (and a 1 Hz HEARTBEAT): "
                           "udpout:HOST:PORT, udpin:HOST:PORT, tcp:HOST:PORT or "
                           "DEVICE,BAUD (needs the [mavlink] extra)")
    live.add_argument("--mavlink-frame", choices=FRAMES, default="body_frd",
                      help="the target's frame: body_frd (ArduPilot; default), local_frd "
                           "(heading-aligned, level), local_ned (PX4: the vehicle's "
                           "ATTITUDE and LOCAL_POSITION_NED from the link)")
    live.add_argument("--pad-offset", metavar="FWD,SIDE,DOWN", type=_triple,
                      help="the pad's centre from the cue's centre, m, in the cue's frame "
                           "(forward, right, down; default: the scenario's platform, "
                           "-1.0,0,0.25)")
    live.add_argument("--camera-pitch-deg", type=float, metavar="DEG",
                      help="a camera fixed on the body at this pitch (+ up, -90 straight "
                           "down; implies --no-level-camera); default: the calibration "
                           "file's mount_pitch_deg, else a level-stabilised camera")
    live.add_argument("--camera-offset", metavar="FWD,RIGHT,DOWN", type=_triple,
                      help="the camera from the vehicle's origin, m, body FRD (default: the "
                           "calibration file's mount_offset_m, else 0,0,0)")
    live.add_argument("--max-vehicle-age-ms", type=float, metavar="MS",
                      default=1000.0 * DEFAULT_MAX_AGE_S,
                      help="a target needing the vehicle's attitude or position goes out "
                           "with position_valid 1 only with telemetry this close to the "
                           "frame's capture (default %(default)g; docs/real_vehicle.md)")


def _marker_sizes(text: str) -> tuple[float, float]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) not in (1, 2) or not all(math.isfinite(v) and v > 0 for v in values):
        raise argparse.ArgumentTypeError(f"one or two sizes in mm > 0, separated by a comma "
                                         f"(got {text!r})")
    return values[0], values[1] if len(values) == 2 else 0.0


def _triple(text: str) -> tuple[float, float, float]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"three numbers separated by commas (got {text!r})")
    return values


def scenario_for(args) -> Scenario:
    """The scenario (cue and estimator settings) the options describe."""
    overrides = list(args.overrides)
    if args.board is not None:
        if args.square_mm is None:
            raise EstimateError("--board needs --square-mm")
        try:
            cols, rows = parse_board(args.board)
        except CalibrationError as e:
            raise EstimateError(str(e)) from None
        if not args.square_mm > 0:
            raise EstimateError(f"--square-mm must be > 0 (got {args.square_mm:g})")
        overrides += [f"cue.kind: checkerboard\ncue.cols: {cols + 1}\ncue.rows: {rows + 1}\n"
                      f"cue.square_m: {args.square_mm / 1000.0!r}"]
    elif args.square_mm is not None:
        raise EstimateError("--square-mm needs --board")
    if args.pad_marker is not None:
        if args.board is not None:
            raise EstimateError("--pad-marker and --board name two cues: give one")
        outer_mm, nested_mm = args.pad_marker
        overrides += ["guidance.kind: pad_marker", f"cue.pad_marker_m: {outer_mm / 1000.0!r}",
                      f"cue.pad_nested_marker_m: {nested_mm / 1000.0!r}"]
        pitch = fixed_pitch_deg(args)
        if pitch is not None and -90.0 <= pitch <= 0.0:
            # Solved in the body's frame (its roll and pitch reported, a camera looking
            # straight down has no yaw of its own to read).
            overrides += ["camera.mount: body", f"camera.pitch_deg: {float(pitch)!r}"]
    if args.level_camera is not None:
        overrides.append(f"estimator.level_camera: {str(args.level_camera).lower()}")
    if args.fps is not None and not args.fps > 0:
        raise EstimateError(f"--fps must be > 0 (got {args.fps:g})")
    # Footage of any board at any distance: not the checks of a flown landing.
    scenario = load_scenario(None if args.scenario is None else resolve_scenario_file(
        args.scenario), overrides, flight=False)
    return guidance.views(scenario)[0]  # the cue the camera reads


def _calibration(args):
    try:
        return read_calibration(args.calibration)
    except CalibrationError as e:
        raise EstimateError(str(e)) from None


def fixed_pitch_deg(args) -> float | None:
    """The pitch of a camera fixed on the body (the option, else the calibration file's
    mount_pitch_deg), None for a level-stabilised one."""
    if args.camera_pitch_deg is not None:
        return args.camera_pitch_deg
    return _calibration(args).mount_pitch_deg


def mounting_for(args, scenario: Scenario) -> Mounting:
    """The camera's mounting and the pad's offset: the options, else the calibration
    file's mount_*, else a level camera at the origin and the scenario's platform."""
    pitch = fixed_pitch_deg(args)
    offset = args.camera_offset or _calibration(args).mount_offset_m
    pad = args.pad_offset or (-scenario.cue.forward_offset_m, 0.0, scenario.cue.height_m)
    try:
        return Mounting(level=pitch is None, pitch_deg=pitch or 0.0, p_BC_m=tuple(offset),
                        body_pose=pitch is not None and scenario.camera.mount == "body",
                        pad_offset_m=tuple(pad))
    except ValueError as e:
        raise EstimateError(str(e)) from None


def make_sink(args, scenario: Scenario):
    """The LANDING_TARGET sink the options ask for (None: poses.csv's own columns only)."""
    if args.mavlink is None and args.pad_offset is None:
        return None
    from drake_landing.mavlink.sink import LandingTargetSink, streams_needed  # noqa: PLC0415
    if not (math.isfinite(args.max_vehicle_age_ms) and args.max_vehicle_age_ms > 0):
        raise EstimateError(f"--max-vehicle-age-ms must be > 0 (got "
                            f"{args.max_vehicle_age_ms:g})")
    mounting = mounting_for(args, scenario)
    link = None
    if args.mavlink is not None:
        try:
            from drake_landing.mavlink.link import LinkError, MavlinkLink, check_url  # noqa: PLC0415
        except ImportError:
            raise EstimateError("--mavlink needs pymavlink: pip install "
                                "'drake_landing[mavlink]'") from None
        try:
            check_url(args.mavlink)
            link = MavlinkLink(args.mavlink,
                               streams=streams_needed(args.mavlink_frame, mounting))
        except LinkError as e:
            raise EstimateError(str(e)) from None
    return LandingTargetSink(mounting, args.mavlink_frame, link,
                             max_age_s=args.max_vehicle_age_ms / 1000.0)


def print_summary(result: dict) -> None:
    print(f"{result['valid']} of {result['frames']} frames with a pose: {result['poses_csv']}")
    if result["live"]:
        lat = result.get("latency_ms", {})
        first = result.get("first_pose_s")
        print(f"live: {result['frames']} frames processed at {result['processed_fps']:.1f} "
              f"frames/s, {result['dropped']} dropped; capture to send p50 "
              f"{lat.get('p50', math.nan):.1f} ms, p95 {lat.get('p95', math.nan):.1f} ms; "
              "first pose " + ("none" if first is None else f"{first:.2f} s")
              + (" (interrupted)" if result["interrupted"] else ""))
    link = result.get("mavlink")
    if link:
        print(f"mavlink {link['url']}: {link['landing_targets']} LANDING_TARGET, "
              f"{link['heartbeats']} HEARTBEAT sent, {link['errors']} failed, "
              f"{link['received']} received")


def main(argv: list[str] | None = None) -> int:
    args = make_parser().parse_args(argv)
    started = time.time()
    result = None
    with LibraryMessages(passthrough=args.verbose) as messages:
        try:
            result = _estimate(args)
        except (EstimateError, ConfigError) as e:
            print(f"error: {e}", file=sys.stderr)
    _note_library_messages(args.output / "summary.json", messages, started)
    if result is None:
        return 2
    print_summary(result)
    return 0


def _estimate(args) -> dict:
    sink = None
    try:
        if fixed_pitch_deg(args) is not None:  # a camera fixed on the body is not level
            if args.level_camera:
                raise EstimateError("a camera fixed at a pitch (--camera-pitch-deg, the "
                                    "calibration's mount_pitch_deg) is not level: drop "
                                    "--level-camera")
            args.level_camera = False
        scenario = scenario_for(args)
        sink = make_sink(args, scenario)
        return estimate_footage(args.input, args.calibration, args.output, scenario,
                                filtered=not args.no_filter, fps=args.fps,
                                annotate_frames=not args.no_annotated, quiet=args.quiet,
                                live=args.live, sink=sink)
    finally:
        if sink is not None:
            sink.close()


def _note_library_messages(path: Path, messages: LibraryMessages, started: float) -> None:
    """The libraries' lines, counted in the summary.json this run wrote."""
    if path.is_file() and path.stat().st_mtime >= started - 1.0:
        summary = json.loads(path.read_text())
        summary["library_messages"] = messages.summary()
        path.write_text(json.dumps(summary, indent=2) + "\n")
