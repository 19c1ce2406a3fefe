"""Monte-Carlo landings: ``python -m drake_landing.monte_carlo --scenario FILE --runs N ...``.

Each run is one independent landing: the scenario plus a per-run draw (initial position and
heading within ``monte_carlo``'s ranges, the keypoint noise through the run's seed, and the
platform speed and landing threshold cycling through ``monte_carlo``'s sweep lists), seeded
from (seed, run index); see :mod:`drake_landing.sweeps.monte_carlo`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from drake_landing.common import paths
from drake_landing.common.settings import ConfigError

EXAMPLES = """\
examples:
  python -m drake_landing.monte_carlo --runs 100 --camera keypoints --output /tmp/mc
      100 landings of the default scenario, keypoint camera, all cores
  python -m drake_landing.monte_carlo --scenario straight_2mps --runs 50 --seed 3 \\
      --set 'monte_carlo.thresholds_m: [0.05, 0.15]' --output /tmp/mc2
      cycle two thresholds, seed 3 (runs are reproducible from seed and index)
  python -m drake_landing.monte_carlo --runs 100 --output /tmp/mc --resume --quiet
      continue a killed sweep: runs already in runs.csv are skipped; no progress bar
  python -m drake_landing.monte_carlo --runs 30 --camera rendered --workers 1 --output /tmp/r
      the full pixel pipeline (slower), one process
  python -m drake_landing.monte_carlo --runs 2000 --runs-per-worker 20 --output /tmp/mc
      replace each worker after 20 runs (flatter memory, a second of start-up each time)
  python -m drake_landing.monte_carlo --runs 1000 --scheduler tcp://10.0.0.5:8786 --output DIR
      on an existing dask.distributed cluster (pip install -e ".[distributed]")

writes DIR/runs.csv (a row per run as it finishes), DIR/summary.json and DIR/configs/
(replay run i: python -m drake_landing.simulate --scenario DIR/configs/run_<i>.yaml).
"""


def make_parser() -> argparse.ArgumentParser:
    """The command line of python -m drake_landing.monte_carlo."""
    parser = argparse.ArgumentParser(prog="python -m drake_landing.monte_carlo",
                                     description=__doc__.splitlines()[0], epilog=EXAMPLES,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", metavar="FILE", help="scenario YAML file or shipped "
                        f"name (default: {paths.DEFAULT_SCENARIO})")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="'key.sub: value'", help="override a scenario field "
                        "(repeatable), e.g. --set 'monte_carlo.speeds_mps: [0.5, 2]'")
    parser.add_argument("--runs", type=int, required=True, metavar="N",
                        help="number of landings, e.g. --runs 1500")
    parser.add_argument("--seed", type=int, default=0, metavar="S",
                        help="sweep seed; run i draws from (S, i) (default 0)")
    parser.add_argument("--camera", choices=("rendered", "keypoints"),
                        help="override camera.kind, e.g. --camera keypoints (fast)")
    parser.add_argument("--workers", type=int, metavar="K",
                        help="local processes (default: all cores), e.g. --workers 2")
    parser.add_argument("--runs-per-worker", type=int, default=50, metavar="N",
                        help="replace each local worker after N runs, bounding its memory "
                        "(0: never; default 50), e.g. --runs-per-worker 20")
    parser.add_argument("--scheduler", metavar="ADDRESS", help="tcp://HOST:PORT (or "
                        "dask://...) of a dask scheduler; default: a local process pool")
    parser.add_argument("--resume", action="store_true", help="skip runs already in runs.csv")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--output", type=Path, required=True, metavar="DIR",
                        help="output folder, e.g. --output /tmp/mc")
    return parser


def main(argv=None) -> int:
    """Runs the CLI; exit status 0, or 2 with one line on stderr for bad input."""
    args = make_parser().parse_args(argv)
    # Drake and the diagram's blocks only once the command line is known (--help is fast).
    from drake_landing.scenario.loading import load_scenario, resolve_scenario_file
    from drake_landing.sweeps.monte_carlo import SweepOptions, run_monte_carlo
    try:
        if args.runs < 1:
            raise ConfigError("--runs", f"must be >= 1 (got {args.runs})")
        if args.seed < 0:
            raise ConfigError("--seed", f"must be >= 0 (got {args.seed})")
        if args.workers is not None and args.workers < 1:
            raise ConfigError("--workers", f"must be >= 1 (got {args.workers})")
        if args.runs_per_worker < 0:
            raise ConfigError("--runs-per-worker", f"must be >= 0 (got {args.runs_per_worker})")
        overrides = list(args.overrides)
        if args.camera:
            overrides.append(f"camera.kind: {args.camera}")
        scenario = load_scenario(resolve_scenario_file(args.scenario), overrides)
        summary = run_monte_carlo(scenario, SweepOptions(
            output_dir=args.output, runs=args.runs, seed=args.seed, workers=args.workers,
            scheduler=args.scheduler, resume=args.resume, quiet=args.quiet,
            runs_per_worker=args.runs_per_worker))
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    err = summary["landing_error_m"]
    print(f"{summary['landed']}/{summary['runs']} landed ({summary['failed']} failed), "
          f"landing error p50 {100 * err['p50']:.1f} cm, p95 {100 * err['p95']:.1f} cm"
          if err else f"{summary['landed']}/{summary['runs']} landed")
    print(args.output)
    return 0
