"""The recycling worker pool: replaced workers, dead workers, nothing lost."""

import csv

import mc_helpers
import pytest

from drake_landing.scenario.loading import load_scenario
from drake_landing.sweeps.monte_carlo import RUN_COLUMNS, SweepOptions, read_runs, run_monte_carlo
from drake_landing.sweeps.worker_pool import RecyclingPool, WorkerDied


def test_results_match_and_workers_are_replaced_after_their_quota():
    pool = RecyclingPool(workers=2, tasks_per_worker=2)
    out = {key: (value, err, n) for key, value, err, n in
           pool.imap_unordered(mc_helpers.square_and_pid, [(i, (i,)) for i in range(7)])}
    assert sorted(out) == list(range(7))
    assert all(out[i][0][0] == i * i and out[i][1] is None and out[i][2] == 1 for i in out)
    pids = {value[1] for value, _, _ in out.values()}
    # 7 tasks, 2 a worker: at least 4 processes, none ran more than 2 tasks.
    assert pool.started >= 4 and len(pids) >= 4
    assert max(sum(v[1] == pid for v, _, _ in out.values()) for pid in pids) <= 2


def test_a_killed_worker_is_replaced_and_its_task_retried_once(tmp_path):
    pool = RecyclingPool(workers=2, retries=1)
    out = {key: (value, err, n) for key, value, err, n in pool.imap_unordered(
        mc_helpers.die_once, [(i, (i, str(tmp_path))) for i in range(5)])}
    assert {k: v[0] for k, v in out.items()} == {i: i * i for i in range(5)}
    assert out[2][2] == 2 and all(out[i][2] == 1 for i in (0, 1, 3, 4))
    assert pool.deaths == [(2, -9)]  # SIGKILL


def test_a_task_that_always_kills_its_worker_fails_and_the_rest_complete():
    pool = RecyclingPool(workers=2, retries=1)
    tasks = [(i, (i, 3)) for i in range(6)] + [(-1, (-1, 3))]
    out = {key: (value, err, n) for key, value, err, n in
           pool.imap_unordered(mc_helpers.always_die_at, tasks)}
    assert isinstance(out[3][1], WorkerDied) and out[3][1].exitcode == -9 and out[3][2] == 2
    assert isinstance(out[-1][1], ValueError)  # an exception comes back, the worker lives
    assert {i: out[i][0] for i in (0, 1, 2, 4, 5)} == {i: i * i for i in (0, 1, 2, 4, 5)}
    assert len(pool.deaths) == 2


def test_bad_pool_arguments_are_rejected():
    with pytest.raises(ValueError, match="workers"):
        RecyclingPool(workers=0)
    with pytest.raises(ValueError, match="tasks_per_worker"):
        RecyclingPool(workers=1, tasks_per_worker=0)


def test_a_sweep_records_a_run_whose_worker_keeps_dying(tmp_path):
    """Run 1 kills its worker on both tries: it is recorded failed with the cause, the
    other runs land, and runs.csv is whole (every row parses, one per run)."""
    scenario = load_scenario(None, ["camera.kind: keypoints", "platform.speed_mps: 2.0",
                                    "duration_s: 30"])
    summary = run_monte_carlo(scenario, SweepOptions(tmp_path, runs=3, seed=5, workers=2,
                                                     quiet=True),
                              runner=mc_helpers.killed_run_one)
    rows = {r["run"]: r for r in read_runs(tmp_path / "runs.csv")}
    assert sorted(rows) == [0, 1, 2]
    assert rows[1]["landed"] is False and rows[1]["attempts"] == 2
    assert "WorkerDied" in rows[1]["error"] and "-9" in rows[1]["error"]
    assert rows[0]["landed"] and rows[2]["landed"] and rows[0]["attempts"] == 1
    assert summary["runs"] == 3 and summary["landed"] == 2
    with (tmp_path / "runs.csv").open() as f:
        assert list(csv.reader(f))[0] == list(RUN_COLUMNS)
