"""Runs one landing scenario: ``python -m drake_landing.simulate [--scenario FILE] ...``.

Writes ``DIR/result.json`` (the outcome, with the resolved scenario), ``DIR/log.csv`` (one
row per outer-loop period, the last row the touchdown state), the paper's figures as PNGs
and, on request, camera snapshots ``DIR/camera_<t>s.png``, a Meshcat session
(``--meshcat``) and a self-contained replay (``--html``: ``DIR/replay.html``).
"""

from __future__ import annotations

import argparse
import datetime
import math
import sys
from pathlib import Path

from drake_landing.common import paths
from drake_landing.common.settings import ConfigError


def _default_output_dir(scenario_file: Path) -> Path:
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S-%f")
    return Path("runs") / f"{stamp}_{scenario_file.stem}"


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
      your own YAML file: only the fields that differ from the defaults
      (every key: docs/scenario_reference.md)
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
  python -m drake_landing.simulate --set 'camera.kind: keypoints' \
      --mavlink udpout:127.0.0.1:14550 --mavlink-frame local_ned
      stream the in-loop estimator's LANDING_TARGETs to a ground station or a companion
      pipeline listening on UDP 14550, at real time, in the local NED frame (PX4's)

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
    parser.add_argument("--mavlink", metavar="URL",
                        help="stream the estimator's LANDING_TARGETs (one a tick, simulated "
                        "time in time_usec) and a 1 Hz HEARTBEAT to this MAVLink link, e.g. "
                        "udpout:127.0.0.1:14550; paces the simulation at real time (needs "
                        "the [mavlink] extra)")
    parser.add_argument("--mavlink-frame", choices=("body_frd", "local_frd", "local_ned"),
                        default="body_frd", help="the LANDING_TARGET's frame (default "
                        "body_frd, ArduPilot's; local_ned: PX4's)")
    parser.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    parser.add_argument("--quiet", action="store_true", help="print only the output folder")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Runs the CLI; exit status 0, or 2 with one line on stderr for bad input."""
    args = make_parser().parse_args(argv)
    # Drake and the diagram's blocks only once the command line is known (--help is fast).
    from drake_landing.scenario.loading import load_scenario, resolve_scenario_file
    from drake_landing.sim.run import RunOptions, run, summary_line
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
                                          video=args.video, mavlink=args.mavlink,
                                          mavlink_frame=args.mavlink_frame))
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not args.quiet:
        print(summary_line(scenario_file.name, result))
    print(output_dir)
    return 0
