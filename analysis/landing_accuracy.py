"""The paper's landing-accuracy study: platform speeds x landing thresholds, many landings
per cell, the landing-points figure, the relative-distance histories and Table 2.

    python analysis/landing_accuracy.py --output DIR [--per-cell 100] [--seed 0]
        [--camera keypoints|rendered] [--workers K] [--scheduler ADDRESS] [--resume]

Runs drake_landing.monte_carlo over 0.5, 2, 4, 6, 8.5 m/s x 25, 15, 5 cm (run i takes cell
i mod 15), with the scenario's randomized initial conditions. Writes DIR/runs.csv and
DIR/summary.json (from the sweep), DIR/landing_points_{25,15,5}cm.png (the paper's
landing-accuracy figure: pad outline, points coloured by speed), DIR/relative_distance.png
(distance to the pad centre over time, one replayed run per speed and threshold) and
DIR/table2.md beside the paper's Table 2.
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

from drake_landing import paths
from drake_landing.config import ConfigError, load_scenario
from drake_landing.monte_carlo import SweepOptions, read_runs, run_config, run_monte_carlo
from drake_landing.plots import read_log
from drake_landing.simulate import RunOptions, run

SPEEDS = (0.5, 2.0, 4.0, 6.0, 8.5)
THRESHOLDS = (0.25, 0.15, 0.05)
PAPER_S = {(0.5, 0.05): 15.3, (0.5, 0.15): 4.6, (0.5, 0.25): 3.3, (2.0, 0.05): 25.6,
           (2.0, 0.15): 7.0, (2.0, 0.25): 6.8, (4.0, 0.05): 26.9, (4.0, 0.15): 13.8,
           (4.0, 0.25): 10.3, (6.0, 0.05): 28.6, (6.0, 0.15): 16.4, (6.0, 0.25): 16.2,
           (8.5, 0.05): 35.2, (8.5, 0.15): 23.0, (8.5, 0.25): 22.9}
COLOURS = dict(zip(SPEEDS, ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")))


def plot_landing_points(rows, pad_size_m: float, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    for threshold in THRESHOLDS:
        fig, ax = plt.subplots(figsize=(5.5, 5.5))
        h = pad_size_m / 2
        ax.plot([-h, h, h, -h, -h], [-h, -h, h, h, -h], "g-", lw=2, label="landing pad")
        ax.plot([-threshold, threshold, threshold, -threshold, -threshold],
                [-threshold, -threshold, threshold, threshold, -threshold], "k--", lw=1,
                label="threshold")
        for speed in SPEEDS:
            pts = [(r["landing_error_side_m"], r["landing_error_forward_m"]) for r in rows
                   if r["threshold_m"] == threshold and r["speed_mps"] == speed
                   and r["landing_error_m"] is not None]
            if pts:
                pts = np.array(pts)
                # Side positive to the left: plot right as +x, as seen from behind.
                ax.plot(-pts[:, 0], pts[:, 1], "o", ms=4, color=COLOURS[speed],
                        label=f"{speed:g} m/s")
        ax.set_xlabel("side (m, right +)")
        ax.set_ylabel("forward (m)")
        ax.set_title(f"Landing points, {100 * threshold:.0f} x {100 * threshold:.0f} cm")
        ax.set_aspect("equal")
        ax.set_xlim(-h * 1.1, h * 1.1)
        ax.set_ylim(-h * 1.1, h * 1.1)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
        fig.tight_layout()
        fig.savefig(out / f"landing_points_{100 * threshold:.0f}cm.png", dpi=110)
        plt.close(fig)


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


def table2(summary: dict) -> str:
    cells = {(g["speed_mps"], g["threshold_m"]): g for g in summary["groups"]}
    lines = ["Mean time to the landing threshold (s) from the start of tracking, paper's Table 2 "
             "in brackets; success (landed / runs); landing error p50 / max (cm).", "",
             "| speed | 5 x 5 cm | 15 x 15 cm | 25 x 25 cm |", "|---|---|---|---|"]
    for speed in SPEEDS:
        row = [f"| {speed:g} m/s"]
        for threshold in (0.05, 0.15, 0.25):
            g = cells.get((speed, threshold))
            if g is None:
                row.append(" -")
                continue
            t = g["time_to_threshold_s"]
            e = g["landing_error_m"]
            time_text = "-" if t is None else f"{t['mean']:.1f}"
            error_text = "-" if e is None else f"{100 * e['p50']:.1f} / {100 * e['max']:.1f}"
            row.append(f" {time_text} ({PAPER_S[(speed, threshold)]}); "
                       f"{g['landed']}/{g['runs']}; {error_text}")
        lines.append(" |".join(row) + " |")
    return "\n".join(lines) + "\n"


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
    plot_landing_points(rows, scenario.platform.pad_size_m, args.output)
    if not args.no_histories:
        plot_relative_distance(scenario, args.seed, args.output)
    text = table2(summary)
    (args.output / "table2.md").write_text(text)
    print(text)
    print(json.dumps({k: summary[k] for k in ("runs", "landed", "failed", "success_rate",
                                              "landings_per_hour", "wall_time_s")}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
