"""The paper's Table 2 and landing-accuracy study: straight-line platform speeds x landing
thresholds, time to reach the threshold and landing error.

    python analysis/landing_table.py --output DIR [--camera keypoints|rendered]
                                     [--seeds 1] [--set 'key: value' ...]

One landing per (speed, threshold, seed) from the shipped straight_*.yaml scenarios (the
seed changes the keypoint noise); writes DIR/landing_table.json, DIR/landing_table.md
beside the paper's Table 2 and DIR/time_to_threshold.png (each cell's time beside the
paper's). The randomized study is analysis/landing_accuracy.py.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.run import RunOptions, run

SPEEDS = ("0.5", "2", "4", "6", "8.5")
THRESHOLDS_M = (0.05, 0.15, 0.25)
PAPER_TABLE2_S = {"0.5": (15.3, 4.6, 3.3), "2": (25.6, 7.0, 6.8), "4": (26.9, 13.8, 10.3),
                  "6": (28.6, 16.4, 16.2), "8.5": (35.2, 23.0, 22.9)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--camera", choices=("rendered", "keypoints"), default="keypoints")
    parser.add_argument("--seeds", type=int, default=1)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    cells = []
    for speed in SPEEDS:
        for threshold in THRESHOLDS_M:
            runs = []
            for seed in range(args.seeds):
                try:
                    scenario = load_scenario(paths.scenario_path(f"straight_{speed}mps"), [
                        f"camera.kind: {args.camera}", f"landing.threshold_m: {threshold}",
                        f"seed: {seed}", "duration_s: 80", *args.overrides])
                except ConfigError as e:
                    print(f"error: {e}", file=sys.stderr)
                    return 2
                with tempfile.TemporaryDirectory() as tmp:
                    r = run(scenario, RunOptions(output_dir=Path(tmp), figures=False))
                runs.append(r)
            times = [r["time_to_threshold_s"] for r in runs if r["time_to_threshold_s"]]
            errors = [r["landing_error_m"] for r in runs if r["landed"]]
            cell = {"speed_mps": float(speed), "threshold_m": threshold, "runs": len(runs),
                    "landed": sum(r["landed"] for r in runs),
                    "time_to_threshold_mean_s": float(np.mean(times)) if times else None,
                    "landing_error_mean_m": float(np.mean(errors)) if errors else None,
                    "landing_error_max_m": float(np.max(errors)) if errors else None,
                    "paper_time_s": PAPER_TABLE2_S[speed][THRESHOLDS_M.index(threshold)]}
            cells.append(cell)
            print(cell, flush=True)
    (args.output / "landing_table.json").write_text(json.dumps(cells, indent=2) + "\n")
    lines = [f"Time to the landing threshold (s), {args.camera} camera, {args.seeds} run(s) "
             "per cell (paper's Table 2 in brackets); landing error mean / max (cm).", "",
             "| speed | 5 x 5 cm | 15 x 15 cm | 25 x 25 cm |", "|---|---|---|---|"]
    for speed in SPEEDS:
        row = [f"| {speed} m/s"]
        for threshold in THRESHOLDS_M:
            c = next(c for c in cells if c["speed_mps"] == float(speed)
                     and c["threshold_m"] == threshold)
            t = "-" if c["time_to_threshold_mean_s"] is None else \
                f"{c['time_to_threshold_mean_s']:.1f}"
            e = "-" if c["landing_error_mean_m"] is None else (
                f"{100 * c['landing_error_mean_m']:.1f} / {100 * c['landing_error_max_m']:.1f}")
            row.append(f" {t} ({c['paper_time_s']}); {e}; landed {c['landed']}/{c['runs']}")
        lines.append(" |".join(row) + " |")
    (args.output / "landing_table.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    write_figure(cells, args.output / "time_to_threshold.png", args.camera)
    return 0


def write_figure(cells: list[dict], path: Path, camera: str) -> None:
    """Time to the threshold per speed, one bar group per threshold, the paper's times as
    open markers."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    x = np.arange(len(SPEEDS))
    width = 0.26
    for i, threshold in enumerate(THRESHOLDS_M):
        row = [next(c for c in cells if c["speed_mps"] == float(v)
                    and c["threshold_m"] == threshold) for v in SPEEDS]
        ours = [np.nan if c["time_to_threshold_mean_s"] is None
                else c["time_to_threshold_mean_s"] for c in row]
        offset = (i - 1) * width
        ax.bar(x + offset, ours, width, label=f"{100 * threshold:g} cm", color=f"C{i}")
        ax.plot(x + offset, [c["paper_time_s"] for c in row], "o", mfc="none", mec="k",
                label="paper" if i == 0 else None)
    ax.set_xticks(x, [f"{v} m/s" for v in SPEEDS])
    ax.set_xlabel("platform speed")
    ax.set_ylabel("time to the threshold (s)")
    ax.set_title(f"Time to the landing threshold ({camera} camera) against the paper's")
    ax.grid(axis="y", alpha=0.3)
    ax.legend(ncol=4, fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
