"""The README's picture: one rendered landing (the paper's Case 1), a camera frame with the
corners the estimator detects in it, beside the top view of the trajectories.

    python analysis/overview_figure.py --output DIR [--time 2.0] [--set 'key: value' ...]

Writes DIR/overview.png (the README shows a copy, docs/overview.png) and the run's own
outputs in DIR/run/.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import cv2

from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.cues import corner_detection
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim import figures as plots
from drake_landing.sim.run import RunOptions, run


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--time", type=float, default=2.0, help="the frame's time (s)")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(paths.scenario_path("straight_0.5mps"), args.overrides)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    out = args.output / "run"
    result = run(scenario, RunOptions(output_dir=out, snapshot_times_s=[args.time],
                                      quiet=True))
    if not result["snapshots"]:
        print(f"error: --time: the run ended at {result['sim_time_s']:.1f} s",
              file=sys.stderr)
        return 2
    rgb = cv2.cvtColor(cv2.imread(str(out / result["snapshots"][0])), cv2.COLOR_BGR2RGB)
    detection = corner_detection.detect_corners(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY))
    fig = plots.overview_figure(rgb, None if detection is None else detection.corners,
                                plots.read_log(out / "log.csv"), args.time)
    fig.savefig(args.output / "overview.png", dpi=90)
    print(args.output / "overview.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
