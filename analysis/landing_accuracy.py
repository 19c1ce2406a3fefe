"""The paper's landing-accuracy study: platform speeds x landing thresholds, many landings
per cell, the landing-points figure, the relative-distance histories and Table 2.

    python analysis/landing_accuracy.py --output DIR [--per-cell 100] [--seed 0]
        [--camera keypoints|rendered] [--workers K] [--scheduler ADDRESS] [--resume]

Runs drake_landing.monte_carlo over 0.5, 2, 4, 6, 8.5 m/s x 25, 15, 5 cm (run i takes cell
i mod 15), with the scenario's randomized initial conditions. Writes DIR/runs.csv and
DIR/summary.json (from the sweep), DIR/landing_points_{25,15,5}cm.png (the paper's
landing-accuracy figure: pad outline, points coloured by speed), DIR/relative_distance.png
(distance to the pad centre over time, one replayed run per speed and threshold),
DIR/table2.md beside the paper's Table 2, and DIR/touchdown_judges.md (safe touchdowns
under the physics and the geometric judge per speed, and the landings they call
differently).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.figures import read_log
from drake_landing.sim.run import RunOptions, run
from drake_landing.studies import landing as landing_study
from drake_landing.studies.touchdown import judges_markdown
from drake_landing.sweeps.monte_carlo import SweepOptions, read_runs, run_config, run_monte_carlo

SPEEDS, THRESHOLDS = landing_study.SPEEDS_MPS, landing_study.THRESHOLDS_M
COLOURS = landing_study.SPEED_COLOURS


def save_landing_points(rows, pad_size_m: float, out: Path) -> None:
    for threshold in THRESHOLDS:
        fig = landing_study.landing_points_figure(rows, pad_size_m, threshold)
        fig.savefig(out / f"landing_points_{100 * threshold:.0f}cm.png", dpi=110)


def plot_relative_distance(scenario, seed: int, out: Path) -> None:
    """Replays one run per (speed, threshold) with its log: distance to the pad centre."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), sharey=True)
    for ax, threshold in zip(axes, THRESHOLDS):
        for k, speed in enumerate(SPEEDS):
            index = k * len(THRESHOLDS) + THRESHOLDS.index(threshold)
            config = run_config(scenario, seed, index)
            with tempfile.TemporaryDirectory() as tmp:
                run(load_scenario(None, [yaml.safe_dump(config)]),
                    RunOptions(output_dir=Path(tmp), figures=False))
                log = read_log(Path(tmp) / "log.csv")
            start = next((i for i, m in enumerate(log["mode"]) if m not in ("takeoff",)), 0)
            t = log["t"][start:] - log["t"][start]
            d = np.hypot(log["rel_forward"], log["rel_side"])[start:]
            ax.plot(t, d, color=COLOURS[speed], label=f"{speed:g} m/s")
        ax.axhline(threshold * math.sqrt(2), color="k", ls="--", lw=0.8)
        ax.set_title(f"{100 * threshold:.0f} x {100 * threshold:.0f} cm threshold")
        ax.set_xlabel("time from the start of tracking (s)")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("distance to the pad centre (m)")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(out / "relative_distance.png", dpi=100)
    plt.close(fig)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--per-cell", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--camera", choices=("keypoints", "rendered"), default="keypoints")
    parser.add_argument("--workers", type=int)
    parser.add_argument("--scheduler")
    parser.add_argument("--resume", action="store_true")
    parser.add_argument("--quiet", action="store_true")
    parser.add_argument("--no-histories", action="store_true")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args(argv)
    try:
        scenario = load_scenario(paths.scenario_path("straight_0.5mps"), [
            f"camera.kind: {args.camera}", "duration_s: 80",
            f"monte_carlo.speeds_mps: {list(SPEEDS)}",
            f"monte_carlo.thresholds_m: {list(THRESHOLDS)}", *args.overrides])
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    runs = args.per_cell * len(SPEEDS) * len(THRESHOLDS)
    summary = run_monte_carlo(scenario, SweepOptions(
        output_dir=args.output, runs=runs, seed=args.seed, workers=args.workers,
        scheduler=args.scheduler, resume=args.resume, quiet=args.quiet))
    rows = read_runs(args.output / "runs.csv")
    save_landing_points(rows, scenario.platform.pad_size_m, args.output)
    if not args.no_histories:
        plot_relative_distance(scenario, args.seed, args.output)
    text = landing_study.table2_markdown(summary)
    (args.output / "table2.md").write_text(text)
    print(text)
    groups = {}
    for r in rows:
        groups.setdefault(f"{r['speed_mps']:g} m/s", []).append(r)
    judges = judges_markdown(groups)
    (args.output / "touchdown_judges.md").write_text(judges)
    print(judges)
    good, total = landing_study.cells_at_or_below_paper(summary)
    print(json.dumps({**{k: summary[k] for k in ("runs", "landed", "failed", "success_rate",
                                                 "landings_per_hour", "wall_time_s")},
                      "cells_at_or_below_paper": f"{good}/{total}"}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
