"""Monte-Carlo sweeps: determinism across executors, resume, failures, statistics."""

import csv
import json

import mc_helpers
import pytest

from drake_landing.cli.monte_carlo import main
from drake_landing.scenario.loading import load_scenario
from drake_landing.sweeps.monte_carlo import (
    RUN_COLUMNS,
    SweepOptions,
    draw_run,
    read_runs,
    run_monte_carlo,
    summarize,
)

FAST = ["camera.kind: keypoints", "platform.speed_mps: 2.0", "duration_s: 30",
        "monte_carlo.thresholds_m: [0.15, 0.25]"]


def scenario():
    return load_scenario(None, FAST)


def comparable(rows):
    # Measurements of the machine, not of the landing.
    return [{k: v for k, v in r.items() if k not in ("wall_time_s", "worker_rss_mb")}
            for r in rows]


def test_draws_are_seeded_per_run_and_cycle_the_cells():
    s = scenario()
    assert draw_run(s, 3, 5) == draw_run(s, 3, 5)
    assert draw_run(s, 3, 5) != draw_run(s, 4, 5)
    assert [draw_run(s, 0, i)["landing.threshold_m"] for i in range(4)] == [0.15, 0.25] * 2
    d = draw_run(s, 0, 7)
    mc = s.monte_carlo
    assert mc.initial_side_m[0] <= d["initial.side_m"] <= mc.initial_side_m[1]


@pytest.mark.slow
def test_process_pool_and_dask_give_the_same_results(tmp_path):
    distributed = pytest.importorskip("distributed")
    pool = run_monte_carlo(scenario(), SweepOptions(tmp_path / "pool", runs=3, seed=11,
                                                    workers=2, quiet=True))
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False,
                                  dashboard_address=None) as cluster:
        dask = run_monte_carlo(scenario(), SweepOptions(
            tmp_path / "dask", runs=3, seed=11, scheduler=cluster.scheduler_address,
            quiet=True))
    rows_pool = sorted(read_runs(tmp_path / "pool" / "runs.csv"), key=lambda r: r["run"])
    rows_dask = sorted(read_runs(tmp_path / "dask" / "runs.csv"), key=lambda r: r["run"])
    assert comparable(rows_pool) == comparable(rows_dask)
    assert pool["landed"] == dask["landed"] == 3  # Every run lands.
    for r in rows_pool:
        assert r["landing_error_m"] <= r["threshold_m"] * 2 ** 0.5


def test_a_recorded_run_replays_exactly(tmp_path):
    run_monte_carlo(scenario(), SweepOptions(tmp_path, runs=2, seed=5, workers=1, quiet=True))
    row = read_runs(tmp_path / "runs.csv")[0]
    from drake_landing.cli.simulate import main as simulate
    assert simulate(["--scenario", str(tmp_path / "configs" / f"run_{row['run']:05d}.yaml"),
                     "--output", str(tmp_path / "replay"), "--quiet", "--no-figures"]) == 0
    replay = json.loads((tmp_path / "replay" / "result.json").read_text())
    assert replay["landing_error_m"] == pytest.approx(row["landing_error_m"], rel=1e-5)


@pytest.mark.slow
def test_resume_after_a_kill_runs_only_what_is_missing(tmp_path):
    run_monte_carlo(scenario(), SweepOptions(tmp_path, runs=3, seed=2, workers=2, quiet=True))
    full = {r["run"]: r for r in read_runs(tmp_path / "runs.csv")}
    # Simulate a kill after runs 0 and 2 finished: only their rows are in the file.
    with (tmp_path / "runs.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=RUN_COLUMNS)
        writer.writeheader()
        for i in (0, 2):
            writer.writerow({k: "" if full[i][k] is None else full[i][k] for k in RUN_COLUMNS})
    before = {r["run"]: r for r in read_runs(tmp_path / "runs.csv")}
    summary = run_monte_carlo(scenario(), SweepOptions(tmp_path, runs=4, seed=2, workers=2,
                                                       resume=True, quiet=True))
    after = read_runs(tmp_path / "runs.csv")
    assert sorted(r["run"] for r in after) == [0, 1, 2, 3]  # Each once.
    by_run = {r["run"]: r for r in after}
    assert by_run[0] == before[0] and by_run[2] == before[2]  # Untouched.
    assert comparable([by_run[1]]) == comparable([full[1]])  # Recomputed identically.
    assert summary["runs"] == 4


def test_a_failing_run_is_recorded_and_the_sweep_goes_on(tmp_path):
    summary = run_monte_carlo(scenario(), SweepOptions(tmp_path, runs=3, seed=0, workers=2,
                                                       quiet=True),
                              runner=mc_helpers.corrupt_second)
    rows = {r["run"]: r for r in read_runs(tmp_path / "runs.csv")}
    assert rows[1]["landed"] is False and "camera.kind" in rows[1]["error"]
    assert rows[0]["error"] is None and rows[2]["error"] is None
    assert rows[0]["landed"] and rows[2]["landed"]
    assert summary["failed"] == 1 and summary["landed"] == 2
    assert summary["success_rate"] == pytest.approx(2 / 3)


def test_summary_statistics_of_a_hand_made_runs_file(tmp_path):
    rows = [
        dict(run=0, seed=1, landed=True, landing_error_m=0.01, time_to_threshold_s=4.0,
             wall_time_s=10.0, speed_mps=2.0, threshold_m=0.15, error=None),
        dict(run=1, seed=2, landed=True, landing_error_m=0.03, time_to_threshold_s=6.0,
             wall_time_s=10.0, speed_mps=2.0, threshold_m=0.15, error=None),
        dict(run=2, seed=3, landed=False, landing_error_m=0.4, time_to_threshold_s=None,
             wall_time_s=10.0, speed_mps=8.5, threshold_m=0.15, error=None),
        dict(run=3, seed=4, landed=False, landing_error_m=None, time_to_threshold_s=None,
             wall_time_s=6.0, speed_mps=8.5, threshold_m=0.15, error="RuntimeError: x"),
    ]
    with (tmp_path / "runs.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=RUN_COLUMNS)
        writer.writeheader()
        for r in rows:
            writer.writerow({k: "" if r.get(k) is None else r.get(k) for k in RUN_COLUMNS})
    summary = summarize(read_runs(tmp_path / "runs.csv"))
    assert (summary["runs"], summary["landed"], summary["failed"]) == (4, 2, 1)
    assert summary["success_rate"] == 0.5
    assert summary["landing_error_m"]["p50"] == pytest.approx(0.02)  # landed runs only
    assert summary["landing_error_m"]["max"] == pytest.approx(0.03)
    assert summary["time_to_threshold_s"] == {"mean": 5.0, "std": 1.0}
    assert summary["landings_per_hour"] == pytest.approx(2 / (36.0 / 3600))
    groups = {(g["speed_mps"], g["threshold_m"]): g for g in summary["groups"]}
    assert groups[(2.0, 0.15)]["success_rate"] == 1.0
    assert groups[(8.5, 0.15)]["failed"] == 1


def test_cli_rejects_bad_arguments(tmp_path, capsys):
    assert main(["--runs", "0", "--output", str(tmp_path)]) == 2
    assert "--runs" in capsys.readouterr().err
    assert main(["--runs", "2", "--set", "monte_carlo.initial_side_m: [2, 1]",
                 "--output", str(tmp_path)]) == 2
    assert "monte_carlo.initial_side_m" in capsys.readouterr().err


def test_rows_record_the_workers_resident_memory(tmp_path):
    """Each row has its worker's resident set size after the run (pydrake keeps every
    diagram, so this is how a sweep shows the growth)."""
    run_monte_carlo(scenario(), SweepOptions(tmp_path, runs=2, seed=4, workers=1, quiet=True))
    rows = sorted(read_runs(tmp_path / "runs.csv"), key=lambda r: r["run"])
    assert all(50 < r["worker_rss_mb"] < 4000 for r in rows)
    assert rows[1]["worker_rss_mb"] >= rows[0]["worker_rss_mb"] - 5  # one worker, in order
