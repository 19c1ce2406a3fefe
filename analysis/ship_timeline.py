"""One sea-state-6 landing, second by second: the deck, the UAV riding its heave, the deck
predictor's forecast at the decision to descend, the touchdown and the feet's loads.

    python analysis/ship_timeline.py --output DIR [--scenario NAME] [--seeds N]

Flies ``scenarios/ship_ss6_5mps.yaml`` (keypoint camera) with seeds 0, 1, ... until one
decides to land at least 20 s after it first sees the cue (the predictor's warm-up), and
writes DIR/ship_timeline.png, DIR/ship_timeline.json (the run's result, the decision and
touchdown times, the forecast's error against the filter's later estimate) and the run's
own outputs under DIR/seed_<n>/.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from drake_landing.common import paths
from drake_landing.scenario.loading import load_scenario
from drake_landing.studies.ship import landing_timeline


def figure(timeline: dict):
    from matplotlib.figure import Figure
    fig = Figure(figsize=(8, 7))
    axes = fig.subplots(3, 1, sharex=True)
    t = timeline["t"]
    axes[0].plot(t, timeline["pad_z_m"], label="pad (truth)")
    axes[0].plot(t, timeline["uav_z_m"], label="UAV")
    axes[0].set_ylabel("height (m)")
    axes[1].plot(t, timeline["cue_heave_estimate_m"], label="cue heave, filter's estimate")
    ft, fm, fs = timeline["forecast_t"], timeline["forecast_m"], timeline["forecast_std_m"]
    axes[1].plot(ft, fm, "--", label="forecast at the decision")
    axes[1].fill_between(ft, fm - 2 * fs, fm + 2 * fs, alpha=0.25, label="2 sigma")
    axes[1].set_ylabel("heave (m)")
    loads = timeline["foot_loads_n"]
    for k, name in enumerate(("front left", "front right", "rear left", "rear right")):
        axes[2].plot(timeline["load_t"], loads[:, k], label=name)
    axes[2].set_ylabel("foot load (N)")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        ax.axvline(timeline["decision_s"], color="k", ls=":", lw=1)
        ax.axvline(timeline["touchdown_s"], color="r", ls=":", lw=1)
        ax.legend(loc="upper left", fontsize=7)
        ax.grid(alpha=0.3)
    axes[0].set_title(f"Sea state 6 at 5 m/s, seed {timeline['seed']}: decision (black), "
                      f"touchdown (red)")
    start = max(timeline["decision_s"] - 12.0, 0.0)
    axes[0].set_xlim(start, timeline["touchdown_s"] + 2.0)
    fig.tight_layout()
    return fig


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True, metavar="DIR")
    parser.add_argument("--scenario", default="ship_ss6_5mps")
    parser.add_argument("--seeds", type=int, default=20, help="seeds to try (default 20)")
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error(f"--seeds must be >= 1 (got {args.seeds})")
    scenario = load_scenario(paths.scenario_path(args.scenario), ["camera.kind: keypoints"])
    args.output.mkdir(parents=True, exist_ok=True)
    try:
        timeline = landing_timeline(scenario, args.output, range(args.seeds))
    except ValueError as e:
        print(f"ship_timeline: {e}", file=sys.stderr)
        return 2
    # The forecast against what the filter estimated once the time came.
    later = np.interp(timeline["forecast_t"], timeline["t"], timeline["cue_heave_estimate_m"])
    until = timeline["forecast_t"] <= timeline["touchdown_s"]
    report = {"seed": timeline["seed"], "decision_s": timeline["decision_s"],
              "touchdown_s": timeline["touchdown_s"],
              "descent_s": timeline["touchdown_s"] - timeline["decision_s"],
              "forecast_rms_error_to_touchdown_m": float(np.sqrt(np.mean(
                  (later[until] - timeline["forecast_m"][until]) ** 2))) if until.any()
              else None,
              "predictor_ready": timeline["predictor_ready"],
              "peak_foot_load_n": float(timeline["foot_loads_n"].max()),
              "result": {k: v for k, v in timeline["result"].items()
                         if isinstance(v, (int, float, str, bool)) or v is None}}
    (args.output / "ship_timeline.json").write_text(json.dumps(report, indent=2) + "\n")
    figure(timeline).savefig(args.output / "ship_timeline.png", dpi=100)
    print(json.dumps({k: report[k] for k in ("seed", "decision_s", "touchdown_s",
                                             "forecast_rms_error_to_touchdown_m")}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
