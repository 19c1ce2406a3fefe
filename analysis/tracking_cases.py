"""The paper's tracking cases, rerun: straight 0.5 and 8.5 m/s, S-pattern 1 m/s, circle 1 m/s,
and the stationary platform with a 45-degree initial yaw, with the rendered camera.

    python analysis/tracking_cases.py --output DIR [--camera rendered|keypoints]
                                      [--set 'key: value' ...]

Each case's outputs (result.json, log.csv, the figures trajectory_top.png,
trajectory_side.png and relative_distances.png) go to DIR/<case>/; DIR/tracking_cases.md
and DIR/tracking_cases.json put the outcomes beside the paper's (15 x 15 cm threshold).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.run import RunOptions, run

# The paper's Cases 1-4: time to the threshold (s) and final forward / side deviation (cm).
CASES = {
    "straight_0.5mps": {"paper": "Case 1", "time_s": 4.4, "fwd_cm": 2, "side_cm": 11},
    "straight_8.5mps": {"paper": "Case 2", "time_s": 23.0, "fwd_cm": 12, "side_cm": 11},
    "s_pattern_1mps": {"paper": "Case 3", "time_s": 7.8, "fwd_cm": 9, "side_cm": 13},
    "circle_1mps": {"paper": "Case 4", "time_s": 15.7, "fwd_cm": 8, "side_cm": 14},
    "stationary_yaw45": {"paper": "-", "time_s": None, "fwd_cm": None, "side_cm": None},
}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--camera", choices=("rendered", "keypoints"), default="rendered")
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args(argv)
    rows = []
    for name, paper in CASES.items():
        try:
            scenario = load_scenario(paths.scenario_path(name),
                                     [f"camera.kind: {args.camera}", *args.overrides])
        except ConfigError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        result = run(scenario, RunOptions(output_dir=args.output / name))
        row = {"case": name, "paper_case": paper["paper"], "landed": result["landed"],
               "time_to_threshold_s": result["time_to_threshold_s"],
               "landing_error_m": result["landing_error_m"],
               "landing_error_forward_m": result["landing_error_forward_m"],
               "landing_error_side_m": result["landing_error_side_m"],
               "final_approach_sign_changes": result["final_approach_sign_changes"],
               "realtime_factor": result["realtime_factor"], "paper": paper}
        rows.append(row)
        print(f"{name}: landed {row['landed']}, time to threshold "
              f"{row['time_to_threshold_s']}, error {row['landing_error_m']}", flush=True)
    (args.output / "tracking_cases.json").write_text(json.dumps(rows, indent=2) + "\n")

    def cm(v):
        return "-" if v is None else f"{100 * abs(v):.1f}"

    lines = [f"Tracking cases, {args.camera} camera, 15 x 15 cm threshold "
             "(paper's values in brackets).", "",
             "| case | landed | time to threshold (s) | forward dev. (cm) | side dev. (cm) | "
             "sign changes < 1.5 m | real-time factor |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        p = {k: ("-" if v is None else v) for k, v in r["paper"].items()}
        ttt = "-" if r["time_to_threshold_s"] is None else f"{r['time_to_threshold_s']:.1f}"
        lines.append(
            f"| {r['case']} ({p['paper']}) | {'yes' if r['landed'] else 'no'} | {ttt} "
            f"({p['time_s']}) | {cm(r['landing_error_forward_m'])} ({p['fwd_cm']}) | "
            f"{cm(r['landing_error_side_m'])} ({p['side_cm']}) | "
            f"{r['final_approach_sign_changes']} | {r['realtime_factor']:.1f} |")
    (args.output / "tracking_cases.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
