"""The flight envelope: landings just outside the paper's cases.

    python analysis/flight_envelope.py --output DIR [--runs-per-cell 20] [--seed 0]
        [--camera keypoints|rendered] [--workers K] [--only DIMENSION ...] [--set ...]

Each cell (``drake_landing.studies.envelope``) is a Monte-Carlo sweep through
``drake_landing.monte_carlo`` (seeded starts, one run per seed, the 15 cm box): straight,
circular (8 m radius) and S-pattern paths at 0.5-3 m/s, camera latency 0-400 ms at 2 m/s,
braking from 4 m/s at 1-5 m/s^2, Dryden turbulence of 0-3 m/s intensity at 2 m/s. Writes
``DIR/envelope.json`` (one row per cell: ``dimension``, ``value``, ``runs``, ``landed``,
``success_rate``, ``landing_error_p95_m``, ``cue_strikes``, ``false_poses``),
``DIR/envelope.md``, ``DIR/envelope.png`` (the success maps), ``DIR/touchdown_judges.md``
(safe touchdowns under the physics and the geometric judge, per cell, and the landings
they call differently) and each cell's sweep under
``DIR/cells/<dimension>_<value>/``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario
from drake_landing.studies import envelope
from drake_landing.studies.touchdown import judges_markdown
from drake_landing.sweeps.monte_carlo import read_runs, run_sweep


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--runs-per-cell", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--camera", choices=("keypoints", "rendered"), default="keypoints")
    parser.add_argument("--workers", type=int)
    parser.add_argument("--only", nargs="*", default=None, metavar="DIMENSION",
                        help="only these dimensions, e.g. circle_speed_mps latency_s")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        help="a scenario override applied to every cell")
    args = parser.parse_args(argv)
    if args.runs_per_cell < 1:
        print("error: --runs-per-cell must be >= 1", file=sys.stderr)
        return 2
    cells = [c for c in envelope.cells() if args.only is None or c.dimension in args.only]
    if not cells:
        print(f"error: --only matches no dimension (known: "
              f"{', '.join(sorted({c.dimension for c in envelope.cells()}))})", file=sys.stderr)
        return 2
    out = args.output
    rows, runs = [], {}
    try:
        for cell in cells:
            scenario = load_scenario(paths.scenario_path(cell.scenario), [
                *cell.overrides, f"camera.kind: {args.camera}", *args.overrides])
            folder = out / "cells" / cell.name
            run_sweep(scenario, folder, args.runs_per_cell, seed=args.seed,
                      workers=args.workers, quiet=True)
            runs[cell.name] = read_runs(folder / "runs.csv")
            row = envelope.cell_row(cell, runs[cell.name])
            rows.append(row)
            print(f"{cell.name:32s} {row['landed']:3d}/{row['runs']:<3d} landed, "
                  f"cue strikes {row['cue_strikes']}, false poses {row['false_poses']}",
                  flush=True)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    (out / "envelope.json").write_text(json.dumps(rows, indent=2) + "\n")
    (out / "envelope.md").write_text(envelope.markdown(rows))
    envelope.envelope_figure(rows).savefig(out / "envelope.png", dpi=110)
    (out / "touchdown_judges.md").write_text(judges_markdown(runs))
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
