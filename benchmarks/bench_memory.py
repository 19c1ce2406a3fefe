"""Resident memory over many landings in one process: does it grow with the runs?

    python benchmarks/bench_memory.py [--runs 200] [--camera keypoints|rendered] [--rebuild]
                                      [--json FILE]
    python benchmarks/bench_memory.py --sweep [--runs 200] [--runs-per-worker 50]

Flies the Monte-Carlo study's runs one after another in this process as a sweep's worker
does (``simulate_one``: one diagram a cell of the study, rewound for each run) and prints
the resident set size after every tenth, the peak, and the growth per run fitted over the
second half (the first runs warm caches: VTK, OpenCV, imports, the cells' diagrams).
``--rebuild`` builds a diagram per run instead (``simulate``'s way): pydrake keeps every
diagram of Python systems alive, so that grows.

``--sweep`` runs the same landings as a Monte-Carlo sweep on the local recycling pool (2
workers, each replaced after ``--runs-per-worker`` runs) and reports each worker's resident
memory after each run (runs.csv's ``worker_rss_mb``): first, last and peak, and the growth
fitted over the second half of the sweep. ``--runs-per-worker 0`` is the unbounded case.
"""

from __future__ import annotations

import argparse
import gc
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from drake_landing.common import paths
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.run import RunOptions, run
from drake_landing.studies import landing as landing_study
from drake_landing.sweeps.monte_carlo import run_config, simulate_one


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no /proc/self/status: Linux only")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=200)
    parser.add_argument("--camera", choices=("keypoints", "rendered"), default="keypoints")
    parser.add_argument("--json", type=Path)
    parser.add_argument("--sweep", action="store_true",
                        help="run a sweep on the recycling pool instead of in this process")
    parser.add_argument("--runs-per-worker", type=int, default=50)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--rebuild", action="store_true",
                        help="build a diagram per run (simulate's way) instead of a worker's")
    args = parser.parse_args(argv)
    scenario = load_scenario(paths.scenario_path("straight_0.5mps"), [
        f"camera.kind: {args.camera}", "duration_s: 80",
        f"monte_carlo.speeds_mps: {list(landing_study.SPEEDS_MPS)}",
        f"monte_carlo.thresholds_m: {list(landing_study.THRESHOLDS_M)}"])
    if args.sweep:
        return sweep(scenario, args)
    samples, landed = [], 0
    start = time.perf_counter()
    for i in range(args.runs):
        config = run_config(scenario, 0, i)
        if args.rebuild:
            with tempfile.TemporaryDirectory() as tmp:
                result = run(load_scenario(None, [yaml.safe_dump(config)]),
                             RunOptions(output_dir=Path(tmp), figures=False, quiet=True))
        else:
            result = simulate_one(i, config)
            if result["error"]:
                raise RuntimeError(f"run {i}: {result['error']}")
        landed += result["landed"]
        gc.collect()
        samples.append(rss_mb())
        if (i + 1) % 10 == 0:
            print(f"run {i + 1:4d}: RSS {samples[-1]:7.1f} MB, landed {landed}/{i + 1}",
                  flush=True)
    half = len(samples) // 2
    slope = float(np.polyfit(np.arange(half, len(samples)), samples[half:], 1)[0]) \
        if len(samples) - half >= 2 else float("nan")
    summary = {"runs": args.runs, "camera": args.camera, "rebuild": args.rebuild,
               "landed": landed,
               "rss_first_mb": samples[0], "rss_last_mb": samples[-1],
               "rss_max_mb": max(samples), "growth_mb_per_run_second_half": slope,
               "wall_time_s": time.perf_counter() - start}
    print(json.dumps(summary, indent=2))
    if args.json:
        args.json.write_text(json.dumps({**summary, "rss_mb": samples}, indent=2) + "\n")
    return 0


def sweep(scenario, args) -> int:
    from drake_landing.sweeps.monte_carlo import SweepOptions, read_runs, run_monte_carlo
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        summary = run_monte_carlo(scenario, SweepOptions(
            Path(tmp), runs=args.runs, seed=0, workers=args.workers, quiet=True,
            runs_per_worker=args.runs_per_worker))
        wall = time.perf_counter() - start
        rows = sorted(read_runs(Path(tmp) / "runs.csv"), key=lambda r: r["run"])
    rss = [r["worker_rss_mb"] for r in rows]
    half = len(rss) // 2
    slope = float(np.polyfit(np.arange(half, len(rss)), rss[half:], 1)[0]) \
        if len(rss) - half >= 2 else float("nan")
    for i in range(9, len(rss), 10):
        print(f"run {i + 1:4d}: worker RSS {rss[i]:7.1f} MB", flush=True)
    result = {"runs": args.runs, "camera": args.camera, "workers": args.workers,
              "runs_per_worker": args.runs_per_worker, "landed": summary["landed"],
              "worker_rss_first_mb": rss[0], "worker_rss_last_mb": rss[-1],
              "worker_rss_max_mb": max(rss), "growth_mb_per_run_second_half": slope,
              "wall_time_s": wall, "landings_per_hour": 3600 * args.runs / wall}
    print(json.dumps(result, indent=2))
    if args.json:
        args.json.write_text(json.dumps({**result, "worker_rss_mb": rss}, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
