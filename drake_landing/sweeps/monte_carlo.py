"""Monte-Carlo landings (the engine of ``python -m drake_landing.monte_carlo``).

Each run is one independent landing: the scenario plus a per-run draw (initial position and
heading within ``monte_carlo``'s ranges, the keypoint noise through the run's seed, and the
platform speed and landing threshold cycling through ``monte_carlo``'s sweep lists), seeded
from (seed, run index). Each run's resolved scenario is written to ``DIR/configs/`` so any
single run replays exactly with ``python -m drake_landing.simulate --scenario`` on it.

A worker builds one diagram per cell (the scenario but for its seed and initial pose) and
rewinds it for each run (:func:`fly`): the same landing as a fresh diagram's, without the
2 MB that pydrake keeps of every diagram built. Runs execute on a local process pool by
default (``--workers``, default all cores; each
worker is replaced after ``--runs-per-worker`` runs, and a worker that dies is replaced and
its run retried once: :mod:`drake_landing.sweeps.worker_pool`), or on an existing dask.distributed
cluster (``--scheduler tcp://HOST:PORT``, one retry too). Workers get plain configs and return
plain results (Drake objects do not pickle). Results are appended to ``DIR/runs.csv`` as runs
finish, each row fsync'd before the next (``attempts`` says how many tries it took);
``--resume`` skips runs already there; a run that raises, or whose worker died twice, is
recorded with its error and the sweep goes on. ``DIR/summary.json`` (written whole, then
renamed into place) has the statistics, overall and per (speed, threshold).
"""

from __future__ import annotations

import copy
import csv
import json
import math
import os
import sys
import threading
import time
import traceback
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario, scenario_to_dict
from drake_landing.scenario.schema import Scenario
from drake_landing.scenario.validation import validate
from drake_landing.sweeps.worker_pool import RecyclingPool

RUN_COLUMNS = ("run", "seed", "landed", "landing_error_m", "landing_error_forward_m",
               "landing_error_side_m", "time_to_threshold_s", "wall_time_s", "error",
               "speed_mps", "threshold_m", "initial_forward_m", "initial_side_m",
               "initial_yaw_deg", "touchdown_surface", "sim_time_s", "modes_scanning",
               "modes_directional", "modes_collision", "worker_rss_mb", "attempts",
               "cue_lost_events", "max_cue_lost_s", "valid_estimates", "false_poses",
               "touchdown_relative_vz_mps", "touchdown_deck_roll_deg",
               "touchdown_deck_pitch_deg", "safe_touchdown", "safe_touchdown_geometric",
               "touchdown_outcome", "touchdown_impact_speed_mps",
               "touchdown_peak_foot_load_n", "touchdown_slide_m", "touchdown_time_to_rest_s",
               "tracking_start_s", "touchdown_time_s", "waveoffs", "searches",
               "detection_range_m", "final_metre_valid_share")


def run_seed(seed: int, index: int) -> int:
    """The run's own seed, from the sweep's seed and the run index (stable across machines)."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0] % (2**31 - 1))


def draw_run(scenario: Scenario, seed: int, index: int) -> dict:
    """The per-run overrides (dotted keys) for run `index` of a sweep seeded `seed`."""
    mc = scenario.monte_carlo
    rng = np.random.default_rng([seed, index])
    draw = {
        "seed": run_seed(seed, index),
        "initial.forward_m": float(rng.uniform(*mc.initial_forward_m)),
        "initial.side_m": float(rng.uniform(*mc.initial_side_m)),
        "initial.yaw_deg": float(rng.uniform(*mc.initial_yaw_deg)),
    }
    speeds = mc.speeds_mps or [scenario.platform.speed_mps]
    thresholds = mc.thresholds_m or [scenario.landing.threshold_m]
    cell = index % (len(speeds) * len(thresholds))
    draw["platform.speed_mps"] = float(speeds[cell // len(thresholds)])
    draw["landing.threshold_m"] = float(thresholds[cell % len(thresholds)])
    return draw


def run_scenario(scenario: Scenario, seed: int, index: int) -> Scenario:
    """The scenario of run `index` of a sweep seeded `seed`: the scenario with its draw."""
    resolved = copy.deepcopy(scenario)
    for key, value in draw_run(scenario, seed, index).items():
        *parents, name = key.split(".")
        node = resolved
        for part in parents:
            node = getattr(node, part)
        setattr(node, name, value)
    validate(resolved)  # A draw must be a valid scenario as much as a file is.
    return resolved


def run_config(scenario: Scenario, seed: int, index: int) -> dict:
    """The plain-data scenario of one run (what a worker receives and what is recorded)."""
    return scenario_to_dict(run_scenario(scenario, seed, index))


def resident_mb() -> float | None:
    """This process's resident set size (MB), from /proc (None where there is none)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return None


# The diagrams this thread has built, by their scenario but for its seed and initial pose
# (what a reset sets): pydrake keeps every built diagram of Python systems, so a worker
# reuses one per cell instead of growing by one per run. Per thread: a Dask worker runs
# several landings at once, and a simulator is not to be shared between threads.
_BUILT = threading.local()
_MAX_DIAGRAMS = 64


def built_diagrams() -> dict[str, tuple]:
    """This thread's diagrams: key -> (LandingDiagram, Simulator)."""
    if not hasattr(_BUILT, "diagrams"):
        _BUILT.diagrams = {}
    return _BUILT.diagrams


def fly(scenario: Scenario, config: dict | None = None) -> dict:
    """One landing on this thread's diagram for the scenario (built on first use, then
    rewound: the same landing to the last bit as a fresh one); result.json's content but
    for the files of a run (``snapshots``, ``video``)."""
    from drake_landing.sim.diagram import build_landing_diagram, make_simulator
    from drake_landing.sim.run import collect_result
    from drake_landing.sim.simulator import diagram_key, reset_simulator
    key = diagram_key(scenario_to_dict(scenario) if config is None else config)
    diagrams = built_diagrams()
    if key not in diagrams:
        if len(diagrams) >= _MAX_DIAGRAMS:
            diagrams.clear()
        landing = build_landing_diagram(scenario)
        diagrams[key] = (landing, make_simulator(landing, scenario))
    landing, simulator = diagrams[key]
    reset_simulator(landing, simulator, scenario)
    start = time.perf_counter()
    simulator.Initialize()
    status = simulator.AdvanceTo(scenario.duration_s)
    terminated = status.reason() == status.ReturnReason.kReachedTerminationCondition
    result, _ = collect_result(landing, simulator.get_context(), scenario, terminated,
                               time.perf_counter() - start)
    return result


def simulate_one(index: int, config: dict) -> dict:
    """Runs one landing in this process; returns a runs.csv row (never raises)."""
    start = time.perf_counter()
    row = {"run": index, "seed": config["seed"], "landed": False, "error": "",
           "speed_mps": config["platform"]["speed_mps"],
           "threshold_m": config["landing"]["threshold_m"],
           "initial_forward_m": config["initial"]["forward_m"],
           "initial_side_m": config["initial"]["side_m"],
           "initial_yaw_deg": config["initial"]["yaw_deg"]}
    try:
        scenario = load_scenario(None, [yaml.safe_dump(config)])
        result = fly(scenario, config)
        modes = {}
        for segment in result["modes"]:
            modes[segment["mode"]] = modes.get(segment["mode"], 0) + 1
        row.update(landed=result["landed"], landing_error_m=result["landing_error_m"],
                   landing_error_forward_m=result["landing_error_forward_m"],
                   landing_error_side_m=result["landing_error_side_m"],
                   time_to_threshold_s=result["time_to_threshold_s"],
                   touchdown_surface=result["touchdown_surface"],
                   sim_time_s=result["sim_time_s"],
                   modes_scanning=modes.get("scanning", 0),
                   modes_directional=modes.get("directional", 0),
                   modes_collision=modes.get("collision", 0),
                   cue_lost_events=result["cue_lost_events"],
                   max_cue_lost_s=result["max_cue_lost_s"],
                   valid_estimates=result["valid_estimates"],
                   false_poses=result["false_poses"],
                   touchdown_relative_vz_mps=result["touchdown_relative_vz_mps"],
                   touchdown_deck_roll_deg=result["touchdown_deck_roll_deg"],
                   touchdown_deck_pitch_deg=result["touchdown_deck_pitch_deg"],
                   safe_touchdown=result["safe_touchdown"],
                   safe_touchdown_geometric=result["safe_touchdown_geometric"],
                   tracking_start_s=result["tracking_start_s"],
                   touchdown_time_s=result["touchdown_time_s"],
                   waveoffs=result["waveoffs"], searches=result["searches"],
                   detection_range_m=result["detection_range_m"],
                   final_metre_valid_share=result["final_metre_valid_share"],
                   **_touchdown_columns(result["touchdown"]))
    except Exception as e:  # Recorded, and the sweep goes on.
        row["error"] = f"{type(e).__name__}: {e}".replace("\n", " ")[:500]
        traceback.print_exc(file=sys.stderr)
    row["wall_time_s"] = time.perf_counter() - start
    row["worker_rss_mb"] = resident_mb()
    return row


def _touchdown_columns(touchdown: dict | None) -> dict:
    """runs.csv's touchdown_* columns from result.json's ``touchdown`` (physics judge)."""
    if touchdown is None:
        return {}
    return {"touchdown_outcome": touchdown["outcome"],
            "touchdown_impact_speed_mps": touchdown["impact_speed_mps"],
            "touchdown_peak_foot_load_n": touchdown["peak_foot_load_n"],
            "touchdown_slide_m": touchdown["slide_m"],
            "touchdown_time_to_rest_s": touchdown["time_to_rest_s"]}


def _format(value) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return str(value)


def read_runs(path: Path) -> list[dict]:
    """runs.csv as dicts with numbers parsed (empty cells: None)."""
    if not path.is_file():
        return []
    rows = []
    with path.open(newline="") as f:
        for raw in csv.DictReader(f):
            row = {}
            for key, value in raw.items():
                if value == "":
                    row[key] = None
                elif key in ("error", "touchdown_surface", "touchdown_outcome"):
                    row[key] = value
                elif key in ("landed", "safe_touchdown", "safe_touchdown_geometric"):
                    row[key] = value == "True"
                else:
                    row[key] = float(value)
            row["run"] = int(row["run"])
            rows.append(row)
    return rows


def _percentiles(values) -> dict | None:
    if not values:
        return None
    v = np.asarray(values, float)
    return {"p50": float(np.percentile(v, 50)), "p95": float(np.percentile(v, 95)),
            "p99": float(np.percentile(v, 99)), "max": float(v.max())}


def _stats(rows: list[dict], wall_time_s: float | None) -> dict:
    landed = [r for r in rows if r["landed"]]
    failed = [r for r in rows if r.get("error")]
    times = [r["time_to_threshold_s"] for r in rows if r.get("time_to_threshold_s") is not None]
    run_time = sum(r["wall_time_s"] or 0.0 for r in rows)
    hours = (wall_time_s if wall_time_s else run_time) / 3600.0
    outcomes: dict = {}
    for r in rows:
        if r.get("touchdown_outcome"):
            outcomes[r["touchdown_outcome"]] = outcomes.get(r["touchdown_outcome"], 0) + 1
    return {"runs": len(rows), "landed": len(landed), "failed": len(failed),
            "success_rate": len(landed) / len(rows) if rows else None,
            "safe": sum(bool(r.get("safe_touchdown")) for r in rows),
            "safe_geometric": sum(bool(r.get("safe_touchdown_geometric")) for r in rows),
            "touchdown_outcomes": outcomes,
            "landing_error_m": _percentiles([r["landing_error_m"] for r in landed]),
            "time_to_threshold_s": None if not times else {
                "mean": float(np.mean(times)), "std": float(np.std(times))},
            "landings_per_hour": len(landed) / hours if hours > 0 else None}


def summarize(rows: list[dict], wall_time_s: float | None = None) -> dict:
    """Statistics over the runs, and per (speed, threshold) group."""
    summary = _stats(rows, wall_time_s)
    groups = {}
    for r in rows:
        groups.setdefault((r["speed_mps"], r["threshold_m"]), []).append(r)
    summary["groups"] = [{"speed_mps": s, "threshold_m": t, **_stats(g, None)}
                         for (s, t), g in sorted(groups.items())]
    return summary


@dataclass
class SweepOptions:
    """How to run a sweep: where, how many runs, seed, workers or Dask scheduler, resume."""
    output_dir: Path
    runs: int
    seed: int = 0
    workers: int | None = None
    scheduler: str | None = None
    resume: bool = False
    quiet: bool = False
    # Local workers are replaced after this many runs (0: never), which bounds the memory
    # pydrake keeps from each landing (about 1.4 MB) in a long sweep.
    runs_per_worker: int = 50


def _dask_results(options: SweepOptions, runner, tasks) -> Iterator[tuple]:
    try:
        from distributed import Client, as_completed
    except ImportError as e:
        raise ConfigError("--scheduler", "needs dask.distributed: pip install -e "
                          "'.[distributed]'") from e
    address = options.scheduler.replace("dask://", "tcp://", 1)
    with Client(address) as client:
        # retries=1: Dask resubmits a task whose worker died, once.
        futures = {client.submit(runner, *args, pure=False, retries=1): key
                   for key, args in tasks}
        for future in as_completed(futures):
            try:
                yield futures[future], future.result(), None, 1
            except Exception as e:
                yield futures[future], None, e, 2


def _results(options: SweepOptions, runner, tasks) -> Iterator[tuple]:
    """(run, row, error, attempts) as runs finish, on Dask or the local recycling pool."""
    if options.scheduler:
        yield from _dask_results(options, runner, tasks)
        return
    pool = RecyclingPool(options.workers or os.cpu_count() or 1,
                         options.runs_per_worker or None, retries=1)
    yield from pool.imap_unordered(runner, tasks)


def _failed_row(index: int, config: dict, error: BaseException) -> dict:
    """The runs.csv row of a run that never returned (its worker died twice, say)."""
    return {"run": index, "seed": config["seed"], "landed": False,
            "error": f"{type(error).__name__}: {error}".replace("\n", " ")[:500],
            "speed_mps": config["platform"]["speed_mps"],
            "threshold_m": config["landing"]["threshold_m"],
            "initial_forward_m": config["initial"]["forward_m"],
            "initial_side_m": config["initial"]["side_m"],
            "initial_yaw_deg": config["initial"]["yaw_deg"]}


def write_atomic(path: Path, text: str) -> None:
    """Writes text to path through a temporary file renamed over it (fsync'd): a reader or
    a crash sees the old file or the new one, never half of one."""
    tmp = path.with_name(f".{path.name}.tmp")
    with tmp.open("w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def run_monte_carlo(scenario: Scenario, options: SweepOptions, runner=simulate_one) -> dict:
    """Runs the sweep (see the module docstring); returns the summary. runner(index, config)
    -> row runs in the workers (a picklable top-level function)."""
    out = Path(options.output_dir)
    (out / "configs").mkdir(parents=True, exist_ok=True)
    runs_path = out / "runs.csv"
    done = {r["run"] for r in read_runs(runs_path)} if options.resume else set()
    if not options.resume and runs_path.exists():
        runs_path.unlink()
    todo = [i for i in range(options.runs) if i not in done]
    configs = {}
    for i in todo:
        configs[i] = run_config(scenario, options.seed, i)
        (out / "configs" / f"run_{i:05d}.yaml").write_text(yaml.safe_dump(configs[i]))

    new_file = not runs_path.exists()
    start = time.perf_counter()
    with runs_path.open("a", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=RUN_COLUMNS)
        if new_file:
            writer.writeheader()
        progress = None
        if not options.quiet:
            from tqdm import tqdm
            progress = tqdm(total=len(todo), unit="run", desc="landings")
        successes = 0
        tasks = [(i, (i, configs[i])) for i in todo]
        for i, row, error, attempts in _results(options, runner, tasks):
            if error is not None:
                row = _failed_row(i, configs[i], error)
            row["attempts"] = attempts
            writer.writerow({k: _format(row.get(k)) for k in RUN_COLUMNS})
            # Each row on disk before the next: a killed sweep loses only the runs in flight.
            f.flush()
            os.fsync(f.fileno())
            successes += bool(row.get("landed"))
            if progress is not None:
                progress.update(1)
                progress.set_postfix(landed=successes)
        if progress is not None:
            progress.close()
    wall = time.perf_counter() - start
    rows = sorted(read_runs(runs_path), key=lambda r: r["run"])
    summary = summarize(rows, wall if not done else None)
    summary["seed"] = options.seed
    summary["wall_time_s"] = wall
    write_atomic(out / "summary.json", json.dumps(summary, indent=2) + "\n")
    return summary


def run_sweep(scenario: Scenario, output_dir: str | Path, runs: int, **options) -> dict:
    """Runs `runs` randomized landings of `scenario` (each the scenario plus its draw of
    ``monte_carlo``'s ranges, seeded from (seed, run index)) and writes runs.csv,
    summary.json and configs/ to `output_dir`; returns summary.json's content.

    options: the other fields of :class:`SweepOptions` (``seed``, ``workers``,
    ``scheduler`` for a Dask cluster, ``resume``, ``quiet``, ``runs_per_worker``)."""
    return run_monte_carlo(scenario, SweepOptions(output_dir=Path(output_dir), runs=runs,
                                                  **options))
