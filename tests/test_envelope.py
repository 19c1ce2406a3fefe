"""The flight-envelope study: its cells load, its rows are counted right, and the script
writes envelope.json with the documented fields."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from drake_landing.common import paths
from drake_landing.scenario.loading import load_scenario
from drake_landing.studies import envelope

REPO = Path(__file__).resolve().parents[1]
FIELDS = ["dimension", "value", "runs", "landed", "success_rate", "landing_error_p95_m",
          "cue_strikes", "false_poses", "safe", "safe_geometric"]


def test_every_cell_is_a_valid_scenario():
    cells = envelope.cells()
    assert len({c.name for c in cells}) == len(cells) == 18 + 5 + 5 + 4
    for cell in cells:
        s = load_scenario(paths.scenario_path(cell.scenario), cell.overrides)
        assert s.monte_carlo.thresholds_m == [0.15]
    braking = next(c for c in cells if c.name == "braking_mps2_3")
    s = load_scenario(paths.scenario_path(braking.scenario), braking.overrides)
    assert (s.platform.speed_step_mps, s.platform.speed_step_accel_mps2) == (0.0, 3.0)


def test_a_cells_row_counts_landings_strikes_and_false_poses():
    rows = [{"landed": True, "landing_error_m": 0.05, "touchdown_surface": "pad",
             "false_poses": 2, "safe_touchdown": False, "safe_touchdown_geometric": True},
            {"landed": False, "landing_error_m": 0.4, "touchdown_surface": "cue",
             "false_poses": 5},
            {"landed": False, "landing_error_m": None, "touchdown_surface": None,
             "false_poses": 0}]
    row = envelope.cell_row(envelope.Cell("latency_s", 0.2, "straight_2mps"), rows)
    assert list(row) == FIELDS
    assert (row["runs"], row["landed"], row["cue_strikes"], row["false_poses"]) == (3, 1, 1, 7)
    assert (row["safe"], row["safe_geometric"]) == (0, 1)
    assert row["success_rate"] == pytest.approx(1 / 3)
    assert row["landing_error_p95_m"] == pytest.approx(0.05 + 0.95 * (0.4 - 0.05))


@pytest.mark.slow
def test_the_script_writes_the_envelope(tmp_path):
    proc = subprocess.run([sys.executable, str(REPO / "analysis" / "flight_envelope.py"),
                           "--output", str(tmp_path), "--runs-per-cell", "1", "--only",
                           "turbulence_intensity_mps", "--workers", "1"],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    rows = json.loads((tmp_path / "envelope.json").read_text())
    assert [r["value"] for r in rows] == list(envelope.TURBULENCE_MPS)
    assert all(list(r) == FIELDS and r["runs"] == 1 for r in rows)
    assert (tmp_path / "envelope.png").stat().st_size > 10_000
