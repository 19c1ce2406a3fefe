"""The touchdown phase's contact solver, chosen by convergence, and a touchdown's figure.

    python analysis/touchdown.py --output DIR [--seeds N] [--scenario-runs M]

Flies N seeded landings (default 4) of each of a set of scenarios (the shipped ground
vehicle's paths and speeds, braking, the ship in sea states 4 and 5) to first contact,
adds five touchdowns on a vehicle braking at 5 to 10 m/s^2 just after contact, then
flies each touchdown with Drake's discrete contact approximations (sap: the feet's
Kelvin-Voigt dissipation; lagged and similar: their Hunt-Crossley one) at time steps from
0.5 to 5 ms against the same approximation at 0.25 ms: outcomes that differ, and the
slide, time to rest and peak foot load differences; draws DIR/touchdown.png (foot loads,
slide and deck motion against time of one sea-state-5 touchdown). Then flies M randomized
landings (default 20, the keypoint camera, seed 0) of every shipped scenario with the
physics judge: the safe touchdowns under both judges and the landings they call
differently (each scenario's sweep in DIR/scenarios/<name>/). Writes DIR/touchdown.json
and DIR/touchdown.md (the tables of docs/touchdown.md).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from drake_landing.common import paths
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.figures import touchdown_figure
from drake_landing.studies.touchdown import (
    braking_vehicle,
    convergence,
    disagreements,
    flown_start,
    judges_markdown,
    synthetic_start,
)
from drake_landing.sweeps.monte_carlo import read_runs, run_scenario, run_sweep
from drake_landing.touchdown.phase import TOUCHDOWN_COLUMNS, simulate_touchdown, touchdown_rows

SCENARIOS = [
    ("straight_8.5mps", []), ("straight_0.5mps", []), ("circle_2mps", []),
    ("s_pattern_2mps", []), ("stationary_yaw45", []),
    ("straight_8.5mps", ["platform.speed_step_time_s: 12.0", "platform.speed_step_mps: 0.0",
                         "platform.speed_step_accel_mps2: 4.0"]),
    ("ship_ss4_5mps", []), ("ship_ss4_5mps", ["platform.sea_state: 5"]),
]
APPROXIMATIONS = ("sap", "lagged", "similar")
TIME_STEPS_S = (0.0005, 0.001, 0.002, 0.005)
REFERENCE_STEP_S = 0.00025


def starts(seeds: int):
    """The flown first contacts: (label, start, scenario) of every landing on the deck."""
    out = []
    for name, overrides in SCENARIOS:
        base = load_scenario(f"scenarios/{name}.yaml", ["camera.kind: keypoints", *overrides])
        for i in range(seeds):
            scenario = run_scenario(base, 1, i)
            start, _ = flown_start(scenario)
            if start is not None:
                out.append((f"{name}{'+' if overrides else ''} #{i}", start, scenario))
    # Braking under a UAV that has just touched down: held, sliding, sliding off.
    for accel, forward in ((5.0, 0.0), (7.0, 0.0), (8.0, 0.0), (8.0, 0.3), (10.0, 0.0)):
        scenario = braking_vehicle(accel, 10.15)
        out.append((f"braking {accel:g} m/s^2, {forward:g} m ahead",
                    synthetic_start(scenario, 10.0, forward_m=forward), scenario))
    return out


def markdown(table: dict) -> str:
    lines = ["| approximation | step (ms) | outcomes differing | slide diff median / max "
             "(mm) | time to rest diff max (ms) | peak foot load diff median / max (%) | "
             "steps a touchdown |", "|---|---|---|---|---|---|---|"]
    for r in table["solvers"]:
        def mm(d):
            return "-" if d["median"] is None else f"{1e3 * d['median']:.2f} / " \
                                                   f"{1e3 * d['max']:.2f}"
        rest = r["time_to_rest_s"]["max"]
        load = r["peak_foot_load_rel"]
        lines.append(
            f"| {r['approximation']} | {1e3 * r['time_step_s']:g} | "
            f"{r['outcomes_differing']} of {table['touchdowns']} | {mm(r['slide_m'])} | "
            f"{'-' if rest is None else f'{1e3 * rest:.0f}'} | "
            f"{100 * load['median']:.0f} / {100 * load['max']:.0f} | "
            f"{r['steps_mean']:.0f} |")
    return "\n".join(lines) + "\n"


def write_figure(flown, path: Path) -> dict:
    """touchdown.png of the first sea-state-5 touchdown, flown with the shipped solver;
    returns its summary."""
    label, start, scenario = next(f for f in flown if f[0].startswith("ship_ss4_5mps+"))
    record = simulate_touchdown(start, scenario.landing)
    rows = np.array(touchdown_rows(record))
    columns = {name: rows[:, i] for i, name in enumerate(TOUCHDOWN_COLUMNS)}
    fig = touchdown_figure(columns, f"Touchdown in sea state 5 at 5 m/s ({label}): "
                                    f"{record.outcome}")
    fig.savefig(path, dpi=100)
    return {"landing": label, **record.summary()}


def scenario_judges(out: Path, runs: int) -> dict:
    """Every shipped scenario's sweep under the physics judge: its runs.csv rows by name."""
    rows = {}
    for path in sorted(paths.scenarios_dir().glob("*.yaml")):
        scenario = load_scenario(path, ["camera.kind: keypoints"])
        folder = out / "scenarios" / path.stem
        run_sweep(scenario, folder, runs, seed=0, quiet=True)
        rows[path.stem] = read_runs(folder / "runs.csv")
    return rows


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", required=True, type=Path)
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--scenario-runs", type=int, default=20)
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    flown = starts(args.seeds)
    landing = flown[0][2].landing
    table = convergence([s for _, s, _ in flown], landing, list(TIME_STEPS_S),
                        list(APPROXIMATIONS), REFERENCE_STEP_S)
    table["landings"] = [label for label, _, _ in flown]
    out = {"convergence": table, "figure": write_figure(flown, args.output / "touchdown.png"),
           "scenarios": {}}
    text = markdown(table)
    if args.scenario_runs > 0:
        runs = scenario_judges(args.output, args.scenario_runs)
        out["scenarios"] = {name: disagreements(rows) for name, rows in runs.items()}
        text += "\n" + judges_markdown(runs)
    (args.output / "touchdown.json").write_text(json.dumps(out, indent=2) + "\n")
    (args.output / "touchdown.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
