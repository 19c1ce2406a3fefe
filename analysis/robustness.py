"""The fault matrix: how landings at 2 m/s (15 cm threshold) survive camera faults, wind and
platform disturbances.

    python analysis/robustness.py --output DIR [--runs 20] [--wind-runs 100]
                                  [--rendered-runs 3] [--workers K] [--only NAME ...]
                                  [--set 'key: value' ...]

Each row is a Monte-Carlo sweep (``drake_landing.monte_carlo``: seeded initial positions and
headings, one run per seed) of the shipped ``straight_2mps`` scenario with one fault switched
on; the camera faults, wind and platform disturbances with the keypoint camera, the image
degradations (and the distractor board) with the rendered camera on fewer runs. Writes
``DIR/robustness.json`` (per row: the fault, its level, runs, success rate, median landing
error, false poses among the accepted estimates, the longest cue loss) and
``DIR/robustness.md``, ``DIR/robustness.png`` (each row's success rate), and each sweep's
runs under ``DIR/<row>/``. A false pose is an
accepted (valid) estimate more than 0.5 m off in forward or vertical distance, or in side
within ``controller.directional_range_m`` (6 m; beyond it the side is known to be weak and
the flight modes do not use it).

Then ``--vision-frames`` (2000) single rendered frames through the estimator, each with one
image fault, the cue out of view, or the cue occluded, and the distractor board always in
the scene (``drake_landing.studies.vision.fault_sweep``): the false poses the estimator itself
accepts, frame by frame (``vision_fault_sweep`` in robustness.json). ``--only vision`` runs
just that.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario
from drake_landing.sweeps.monte_carlo import SweepOptions, read_runs, run_monte_carlo

BASE = ["duration_s: 60", "monte_carlo.speeds_mps: [2.0]", "monte_carlo.thresholds_m: [0.15]"]
BLACKOUT = ["faults.blackout_start_s: 4.0"]
WIND = ["wind.gust_amplitude_mps: 3.0", "wind.gust_length_s: 2.0", "wind.gust_interval_s: 5.0"]

# (row name, fault, level as printed, overrides, camera, runs option)
ROWS = [
    ("none", "none", "-", [], "keypoints", "runs"),
    *[(f"latency_{v:g}", "faults.latency_s", f"{v:g} s", [f"faults.latency_s: {v}"],
       "keypoints", "runs") for v in (0.1, 0.2, 0.3, 0.4)],
    ("latency_random_0.2", "faults.latency_random_s", "0-0.2 s",
     ["faults.latency_random_s: 0.2"], "keypoints", "runs"),
    *[(f"drop_{v:g}", "faults.drop_probability", f"{v:g}", [f"faults.drop_probability: {v}"],
       "keypoints", "runs") for v in (0.05, 0.1, 0.2, 0.3)],
    *[(f"blackout_{v:g}", "faults.blackout_duration_s", f"{v:g} s at 4 s",
       [*BLACKOUT, f"faults.blackout_duration_s: {v}"], "keypoints", "runs") for v in (2.0, 4.0)],
    ("occlusion_0.25", "faults.occlusion_fraction", "0.25", ["faults.occlusion_fraction: 0.25"],
     "keypoints", "runs"),
    *[(f"wind_5_gusts_{d}", "wind.speed_mps", f"5 m/s + 3 m/s gusts, towards {d} deg",
       ["wind.speed_mps: 5.0", f"wind.direction_deg: {d}", *WIND], "keypoints", "wind_runs")
      for d in (0, 90, 180, 270)],
    ("brake_to_0", "platform.speed_step_mps", "0 m/s at 6 s, 3 m/s^2",
     ["platform.speed_step_time_s: 6.0", "platform.speed_step_mps: 0.0",
      "platform.speed_step_accel_mps2: 3.0"], "keypoints", "runs"),
    ("surge_to_4", "platform.speed_step_mps", "4 m/s at 6 s, 2 m/s^2",
     ["platform.speed_step_time_s: 6.0", "platform.speed_step_mps: 4.0",
      "platform.speed_step_accel_mps2: 2.0"], "keypoints", "runs"),
    ("rendered_none", "none (rendered)", "-", [], "rendered", "rendered_runs"),
    ("noise_8", "faults.pixel_noise_std", "8 grey levels", ["faults.pixel_noise_std: 8.0"],
     "rendered", "rendered_runs"),
    ("salt_pepper_0.005", "faults.salt_pepper_fraction", "0.5 %",
     ["faults.salt_pepper_fraction: 0.005"], "rendered", "rendered_runs"),
    ("motion_blur", "faults.motion_blur", "20 ms shutter", ["faults.motion_blur: true"],
     "rendered", "rendered_runs"),
    ("under_exposed", "faults.exposure", "0.4", ["faults.exposure: 0.4"], "rendered",
     "rendered_runs"),
    ("over_exposed", "faults.exposure", "2.0", ["faults.exposure: 2.0"], "rendered",
     "rendered_runs"),
    ("jpeg_20", "faults.jpeg_quality", "20", ["faults.jpeg_quality: 20"], "rendered",
     "rendered_runs"),
    ("occlusion_0.25_rendered", "faults.occlusion_fraction", "0.25 (rendered)",
     ["faults.occlusion_fraction: 0.25"], "rendered", "rendered_runs"),
    ("distractor", "faults.distractor", "5 x 5 board beside the cue", ["faults.distractor: true"],
     "rendered", "rendered_runs"),
]


def row_summary(name, fault, level, camera, rows) -> dict:
    """One table row from a sweep's runs.csv rows."""
    landed = [r for r in rows if r["landed"]]
    errors = [r["landing_error_m"] for r in landed if r["landing_error_m"] is not None]
    lost = [r["max_cue_lost_s"] or 0.0 for r in rows]
    return {"row": name, "fault": fault, "level": level, "camera": camera, "runs": len(rows),
            "landed": len(landed), "success_rate": len(landed) / len(rows) if rows else None,
            "median_landing_error_m": float(np.median(errors)) if errors else None,
            "valid_estimates": int(sum(r["valid_estimates"] or 0 for r in rows)),
            "false_poses": int(sum(r["false_poses"] or 0 for r in rows)),
            "median_max_cue_lost_s": float(np.median(lost)) if lost else None,
            "failed_runs": sum(bool(r["error"]) for r in rows),
            "surfaces": {s: sum(r["touchdown_surface"] == s for r in rows)
                         for s in sorted({r["touchdown_surface"] or "none" for r in rows})}}


def markdown(results: list[dict]) -> str:
    """The robustness table."""
    lines = ["| fault | level | camera | runs | success | median error (cm) | false poses / "
             "accepted estimates | median longest loss (s) |", "|---|---|---|---|---|---|---|---|"]
    for r in results:
        err = "-" if r["median_landing_error_m"] is None else \
            f"{100 * r['median_landing_error_m']:.1f}"
        lines.append(f"| {r['fault']} | {r['level']} | {r['camera']} | {r['runs']} | "
                     f"{100 * r['success_rate']:.0f} % | {err} | {r['false_poses']} / "
                     f"{r['valid_estimates']} | {r['median_max_cue_lost_s']:.1f} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--runs", type=int, default=20, help="runs per keypoint row")
    parser.add_argument("--wind-runs", type=int, default=100, help="runs per wind row")
    parser.add_argument("--rendered-runs", type=int, default=3, help="runs per rendered row")
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--vision-frames", type=int, default=2000)
    parser.add_argument("--only", nargs="*", choices=[r[0] for r in ROWS] + ["vision"])
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        help="a scenario override for every row, after the row's own")
    args = parser.parse_args(argv)
    counts = {"runs": args.runs, "wind_runs": args.wind_runs, "rendered_runs": args.rendered_runs}
    results = []
    for name, fault, level, overrides, camera, count in ROWS:
        if args.only is not None and name not in args.only:
            continue
        try:
            scenario = load_scenario(paths.scenario_path("straight_2mps"),
                                     [*BASE, f"camera.kind: {camera}", *overrides,
                                      *args.overrides])
        except ConfigError as e:
            print(f"error: {name}: {e}", file=sys.stderr)
            return 2
        out = args.output / name
        summary = run_monte_carlo(scenario, SweepOptions(out, runs=counts[count], seed=args.seed,
                                                         workers=args.workers, quiet=True))
        rows = read_runs(out / "runs.csv")
        result = row_summary(name, fault, level, camera, rows)
        result["landings_per_hour"] = summary.get("landings_per_hour")
        results.append(result)
        print(f"{name:24s} {result['landed']:3d}/{result['runs']:<3d} landed, false poses "
              f"{result['false_poses']}/{result['valid_estimates']}", flush=True)
        args.output.mkdir(parents=True, exist_ok=True)  # written as it goes
        (args.output / "robustness.json").write_text(json.dumps({"rows": results}, indent=2)
                                                     + "\n")
        (args.output / "robustness.md").write_text(markdown(results))
    total_false = sum(r["false_poses"] for r in results)
    total_valid = sum(r["valid_estimates"] for r in results)
    print(f"in flight: false poses {total_false} of {total_valid} accepted estimates")
    report = {"rows": results}
    md = markdown(results) if results else ""
    if args.vision_frames > 0 and (not args.only or "vision" in args.only):
        from drake_landing.studies.vision import fault_sweep
        sweep = fault_sweep(args.vision_frames, args.seed)
        report["vision_fault_sweep"] = sweep
        md += ("\nSingle rendered frames (720p, the distractor in every frame): kind, frames, "
               "accepted, false\n\n| kind | frames | accepted | false |\n|---|---|---|---|\n")
        for kind, s in sweep["per_kind"].items():
            md += f"| {kind} | {s['frames']} | {s['accepted']} | {s['false']} |\n"
        t = sweep["total"]
        md += f"| all | {t['frames']} | {t['accepted']} | {t['false']} |\n"
        print(f"single frames: {t['false']} false of {t['accepted']} accepted "
              f"({t['frames']} frames)")
    args.output.mkdir(parents=True, exist_ok=True)
    (args.output / "robustness.json").write_text(json.dumps(report, indent=2) + "\n")
    (args.output / "robustness.md").write_text(md)
    if results:
        write_figure(results, args.output / "robustness.png")
    print(args.output / "robustness.md")
    return 0


def write_figure(results: list[dict], path: Path) -> None:
    """Each row's success rate as a bar (keypoint rows blue, rendered orange), its false
    poses written beside it."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 0.22 * len(results) + 1.2))
    y = np.arange(len(results))[::-1]
    ax.barh(y, [100 * (r["success_rate"] or 0.0) for r in results],
            color=["C0" if r["camera"] == "keypoints" else "C1" for r in results])
    for yi, r in zip(y, results):
        ax.text(101, yi, f"{r['landed']}/{r['runs']}"
                + (f", {r['false_poses']} false" if r["false_poses"] else ""),
                va="center", fontsize=7)
    ax.set_yticks(y, [f"{r['fault']} {r['level']}" for r in results], fontsize=7)
    ax.set_xlim(0, 125)
    ax.set_xlabel("landed within 15 cm (%); blue: keypoints, orange: rendered")
    ax.grid(axis="x", alpha=0.3)
    fig.savefig(path, dpi=110, bbox_inches="tight")  # the long row names whole
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
