"""The cue pose estimator on recorded footage: a video file or a folder of images.

    python -m drake_landing.estimate flight.mp4 --calibration cam.yaml --output out/
    python -m drake_landing.estimate frames/ --calibration cam.yaml --board 9x6 \\
        --square-mm 25 --no-level-camera --output out/

Runs the simulator's own :class:`~drake_landing.perception.cue_pose_estimator.CuePoseEstimator` (the
same detector, undistortion with the calibration, pose solver and filter), frame by frame,
its periodic update driven at the footage's frame rate. Writes

- ``DIR/poses.csv``: ``frame, file, t, valid, fwd, side, vert, yaw, reprojection_error_px,
  roll, pitch, points`` per frame: distances in m from the camera to the centre of the
  cue's point grid (the inner corners) in the cue frame, angles in rad (roll and pitch
  only with ``--no-level-camera``), empty fields where the frame gave no pose;
- ``DIR/annotated.mp4`` (a video) or ``DIR/annotated/`` (images): the detected points, the
  cue frame's axes and the numbers drawn on each frame.

The board defaults to the scenario's cue (the paper's 4 x 4 squares of 120 mm: ``--board
3x3 --square-mm 120``); ``--board`` counts inner corners, as ``drake_landing.calibrate``
does. Exit status 2 with one line on bad input (a missing or unreadable file, a calibration
for another resolution, no cue in any frame).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from drake_landing.common.settings import ConfigError
from drake_landing.perception.calibration import CalibrationError, parse_board
from drake_landing.perception.footage import EstimateError, estimate_footage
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

exit status 2 with one line on stderr for bad input (missing or unreadable input, a
calibration for another resolution, no cue in any frame).
"""


def make_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m drake_landing.estimate",
        description="Estimate the cue's pose in a video or a folder of images.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("input", type=Path, metavar="INPUT",
                        help="a video file, or a folder of images (sorted by name)")
    parser.add_argument("--calibration", type=Path, required=True, metavar="FILE",
                        help="the camera's calibration (python -m drake_landing.calibrate)")
    parser.add_argument("--output", type=Path, required=True, metavar="DIR",
                        help="output folder (poses.csv, the annotated frames)")
    parser.add_argument("--board", metavar="COLSxROWS",
                        help="a checkerboard cue of this many inner corners (default: the "
                             "scenario's cue, the paper's 3x3 of 120 mm squares)")
    parser.add_argument("--square-mm", type=float, metavar="S",
                        help="its square size, mm (with --board)")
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
    return parser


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
    if args.level_camera is not None:
        overrides.append(f"estimator.level_camera: {str(args.level_camera).lower()}")
    if args.fps is not None and not args.fps > 0:
        raise EstimateError(f"--fps must be > 0 (got {args.fps:g})")
    # Footage of any board at any distance: not the checks of a flown landing.
    return load_scenario(None if args.scenario is None else resolve_scenario_file(args.scenario),
                         overrides, flight=False)


def main(argv: list[str] | None = None) -> int:
    args = make_parser().parse_args(argv)
    try:
        scenario = scenario_for(args)
        result = estimate_footage(args.input, args.calibration, args.output, scenario,
                                  filtered=not args.no_filter, fps=args.fps,
                                  annotate_frames=not args.no_annotated, quiet=args.quiet)
    except (EstimateError, ConfigError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{result['valid']} of {result['frames']} frames with a pose: {result['poses_csv']}")
    return 0
