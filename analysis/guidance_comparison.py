"""The paper's vertical cue against the industry's pad marker, and both fused: one vehicle,
one camera, the same platforms and seeds.

    python analysis/guidance_comparison.py --output DIR [--runs-per-cell 20] [--seed 0]
        [--rendered-runs 5] [--workers K] [--only CELL ...] [--set ...]

Each cell (``drake_landing.studies.guidance``: the paper's Table 2 cases, the flight
envelope's latency, braking and turbulence, the ship in sea states 4 and 5) is flown by
each guidance (``guidance.kind``: vertical_cue with the forward camera, pad_marker with the
camera looking down, fused with both) from the cell's own start and from a hand-over 5 m
above the pad, as Monte-Carlo sweeps on the keypoint camera (the same seeds for every
guidance); ``--rendered-runs`` more of straight_2mps on the rendered, realistic camera.
Writes ``DIR/guidance_comparison.json`` (one row per cell, guidance and start),
``DIR/guidance_comparison.md``, ``DIR/guidance_comparison.png`` and each sweep under
``DIR/cells/<cell>/<guidance>_<start>/``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario
from drake_landing.studies import guidance as study
from drake_landing.sweeps.monte_carlo import read_runs, run_sweep

RENDERED_CELL = "straight_2mps"


def sweep(cell, variant, start, camera, runs, args, folder) -> dict:
    """One cell flown by one guidance from one start: its row."""
    scenario = load_scenario(paths.scenario_path(cell.scenario), [
        *cell.overrides, *study.variant_overrides(cell, variant), *study.STARTS[start],
        f"camera.kind: {camera}", *args.overrides])
    run_sweep(scenario, folder, runs, seed=args.seed, workers=args.workers, quiet=True)
    return study.cell_row(cell, variant, start, read_runs(folder / "runs.csv"))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--runs-per-cell", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--rendered-runs", type=int, default=5,
                        help=f"runs of {RENDERED_CELL} on the rendered camera per guidance "
                             "and start (0: none)")
    parser.add_argument("--workers", type=int)
    parser.add_argument("--only", nargs="*", default=None, metavar="CELL")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        help="a scenario override applied to every sweep")
    args = parser.parse_args(argv)
    if args.runs_per_cell < 1 or args.rendered_runs < 0:
        print("error: --runs-per-cell must be >= 1 and --rendered-runs >= 0", file=sys.stderr)
        return 2
    cells = [c for c in study.cells() if args.only is None or c.name in args.only]
    if not cells:
        print(f"error: --only matches no cell (known: "
              f"{', '.join(c.name for c in study.cells())})", file=sys.stderr)
        return 2
    out = args.output
    rows = []
    plan = [(c, "keypoints", args.runs_per_cell) for c in cells]
    plan += [(c, "rendered", args.rendered_runs) for c in cells
             if c.name == RENDERED_CELL and args.rendered_runs > 0]
    try:
        for cell, camera, runs in plan:
            for start in study.STARTS:
                for variant in study.VARIANTS:
                    folder = out / "cells" / (cell.name if camera == "keypoints"
                                              else f"{cell.name}_rendered") / \
                        f"{variant}_{start}"
                    row = sweep(cell, variant, start, camera, runs, args, folder)
                    if camera == "rendered":
                        row["cell"] = f"{cell.name} (rendered)"
                    rows.append(row)
                    print(f"{row['cell']:28s} {variant:13s} {start:9s} "
                          f"{row['landed']:3d}/{row['runs']:<3d} landed", flush=True)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    (out / "guidance_comparison.json").write_text(json.dumps(rows, indent=2) + "\n")
    (out / "guidance_comparison.md").write_text(study.markdown(rows))
    study.comparison_figure(rows).savefig(out / "guidance_comparison.png", dpi=110)
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
