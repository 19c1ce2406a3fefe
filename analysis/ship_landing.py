"""Landing on a ship's deck in a seaway: sea states x ship speeds x (stabilised cue /
deck-fixed cue), with the keypoint camera.

    python analysis/ship_landing.py --output DIR [--runs 50] [--sea-states 3 4 5 6]
                                    [--speeds 2.5 5 7.5] [--workers K] [--seed 0]
                                    [--set 'key: value' ...]

Each cell is a Monte-Carlo sweep (``drake_landing.monte_carlo``: seeded start positions and
headings astern, and a seeded sea: each run's seed draws its own wave phases) of the
shipped ``ship_ss4_5mps`` scenario with the cell's sea state, speed and cue mounting (the
deck-fixed cue read with the 6-DoF solve, ``estimator.level_camera: false``; ``--set
'estimator.level_camera: true'`` reads it with the level camera's 4-DoF solve).
Writes ``DIR/ship_landing.json`` (per cell: runs, landed, safe, landing error and touchdown
closing-speed percentiles, the deck attitude at touchdown, the share of valid frames; the
deck motion of each cell; the single-frame deck-attitude sensitivity), ``DIR/ship_landing.md``
(the tables), ``DIR/safe_rate.png``, ``DIR/closing_speed.png``, ``DIR/deck_motion.png``
(60 s of sea state 4 at 5 m/s) and ``DIR/deck_attitude_sensitivity.png`` (and descents on
the sea model alone, in a lull and riding the heave: ``lull_benefit``), and each cell's
runs under ``DIR/ss<S>_<speed>mps_<stabilised|deck_fixed>/``.
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
from pathlib import Path

import numpy as np

from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.scenario.loading import load_scenario
from drake_landing.studies.ship import (
    SEA_STATES,
    SPEEDS_MPS,
    cell_overrides,
    cell_summary,
    deck_attitude_sensitivity,
    lull_benefit,
    markdown,
    sea_state_table,
)
from drake_landing.studies.touchdown import judges_markdown
from drake_landing.sweeps.monte_carlo import SweepOptions, read_runs, run_monte_carlo

SCENARIO = "ship_ss4_5mps"
ROLL_GRID_DEG = (-6, -4, -3, -2, -1.5, -1, -0.5, 0, 0.5, 1, 1.5, 2, 3, 4, 6)


def cell_name(sea_state: int, speed: float, stabilized: bool) -> str:
    return f"ss{sea_state}_{speed:g}mps_{'stabilised' if stabilized else 'deck_fixed'}"


def safe_rate_figure(cells):
    from matplotlib.figure import Figure
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    speeds = sorted({c["speed_mps"] for c in cells})
    colours = dict(zip(speeds, ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")))
    for speed in speeds:
        for stabilized, style in ((True, "-o"), (False, "--x")):
            pts = sorted((c["sea_state"], 100 * c["summary"]["safe_rate"]) for c in cells
                         if c["speed_mps"] == speed and c["stabilized"] == stabilized)
            if pts:
                ax.plot(*zip(*pts), style, color=colours.get(speed),
                        label=f"{speed:g} m/s, {'stabilised' if stabilized else 'deck-fixed'}")
    ax.axhline(95, color="k", ls=":", lw=0.8)
    ax.set_xlabel("sea state")
    ax.set_ylabel("safe landings (%)")
    ax.set_ylim(-5, 105)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def closing_speed_figure(rows_by_cell, limit_mps):
    from matplotlib.figure import Figure
    fig = Figure(figsize=(6, 4))
    ax = fig.subplots()
    for name, rows in rows_by_cell.items():
        v = [-r["touchdown_relative_vz_mps"] for r in rows
             if r["touchdown_relative_vz_mps"] is not None]
        if v:
            ax.hist(v, bins=20, histtype="step", label=name)
    ax.axvline(limit_mps, color="r", ls="--", label="limit")
    ax.set_xlabel("touchdown closing speed (m/s)")
    ax.set_ylabel("landings")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def sensitivity_figure(sensitivity, max_reprojection_px):
    from matplotlib.figure import Figure
    fig = Figure(figsize=(12, 4))
    ax_valid, ax_rms, ax_err = fig.subplots(1, 3)
    for stabilized, style in ((True, "-o"), (False, "--x")):
        for axis, colour in (("roll", "r"), ("pitch", "k")):
            other = "pitch_deg" if axis == "roll" else "roll_deg"
            pts = sorted((s[f"{axis}_deg"], s) for s in sensitivity
                         if s["stabilized"] == stabilized and s[other] == 0)
            x = [p[0] for p in pts]
            label = f"{axis}, {'stabilised' if stabilized else 'deck-fixed'}"
            ax_valid.plot(x, [100 * p[1]["accepted_share"] for p in pts], style, color=colour,
                          label=label)
            ax_rms.plot(x, [p[1]["fit_rms_px"] for p in pts], style, color=colour, label=label)
            ax_err.plot(x, [p[1]["fit_yaw_error_deg"] for p in pts], style, color=colour,
                        label=label)
    ax_rms.axhline(max_reprojection_px, color="m", ls=":", label="acceptance limit")
    ax_valid.set_ylabel("frames accepted (%)")
    ax_rms.set_ylabel("level fit RMS reprojection error (px)")
    ax_rms.set_yscale("log")
    ax_err.set_ylabel("level fit |yaw error| (deg), checks off")
    for ax in (ax_valid, ax_rms, ax_err):
        ax.set_xlabel("deck attitude (deg)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle("One frame at the hover point: the level-camera (4-DoF) estimate of the cue")
    fig.tight_layout()
    return fig


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True, metavar="DIR")
    parser.add_argument("--runs", type=int, default=50, help="landings per cell (default 50)")
    parser.add_argument("--sea-states", type=int, nargs="+", default=list(SEA_STATES))
    parser.add_argument("--speeds", type=float, nargs="+", default=list(SPEEDS_MPS))
    parser.add_argument("--workers", type=int, default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        help="a scenario override for every cell, after the cell's own")
    args = parser.parse_args(argv)
    if args.runs < 1:
        print("error: --runs must be >= 1", file=sys.stderr)
        return 2
    cells, rows_by_cell = [], {}
    try:
        base = load_scenario(paths.scenario_path(SCENARIO),
                             ["camera.kind: keypoints", *args.overrides])
        scenarios = {(ss, v, stab): load_scenario(paths.scenario_path(SCENARIO),
                                                  [*cell_overrides(ss, v, stab),
                                                   *args.overrides])
                     for ss in args.sea_states for v in args.speeds for stab in (True, False)}
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    args.output.mkdir(parents=True, exist_ok=True)
    motion = sea_state_table(base, args.sea_states, args.speeds, args.seed)
    report = {"scenario": SCENARIO, "runs_per_cell": args.runs, "seed": args.seed,
              "limits": {"max_touchdown_vz_mps": base.landing.max_touchdown_vz_mps,
                         "max_deck_roll_deg": base.landing.max_deck_roll_deg,
                         "max_deck_pitch_deg": base.landing.max_deck_pitch_deg,
                         "threshold_m": base.landing.threshold_m},
              "deck_motion": motion, "cells": cells}
    for (ss, speed, stabilized), scenario in scenarios.items():
        name = cell_name(ss, speed, stabilized)
        out = args.output / name
        run_monte_carlo(scenario, SweepOptions(out, runs=args.runs, seed=args.seed,
                                               workers=args.workers, quiet=True))
        rows = read_runs(out / "runs.csv")
        rows_by_cell[name] = rows
        summary = cell_summary(rows)
        cells.append({"name": name, "sea_state": ss, "speed_mps": speed,
                      "stabilized": stabilized, "summary": summary})
        print(f"{name:28s} safe {summary['safe']:3d}/{summary['runs']:<3d} landed "
              f"{summary['landed']:3d}", flush=True)
        (args.output / "ship_landing.json").write_text(json.dumps(report, indent=2) + "\n")

    grid = [(r, 0.0) for r in ROLL_GRID_DEG] + [(0.0, p) for p in ROLL_GRID_DEG if p != 0]
    report["deck_attitude_sensitivity"] = deck_attitude_sensitivity(base, grid, seed=args.seed)
    report["lull_benefit"] = lull = {}
    for ss in args.sea_states:
        sea = copy.deepcopy(base)
        sea.platform.sea_state = ss
        lull[str(ss)] = lull_benefit(sea)
    (args.output / "ship_landing.json").write_text(json.dumps(report, indent=2) + "\n")

    md = [f"# Ship landing: {args.runs} landings per cell (`{SCENARIO}`, keypoint camera)", "",
          f"Safe touchdown (the physics judge): within {100 * base.landing.threshold_m:.0f} cm "
          f"of the pad centre, closing at most {base.landing.max_touchdown_vz_mps:g} m/s, and "
          "at rest on the deck after the touchdown's contact physics; the geometric judge "
          f"asks instead for the deck's roll within {base.landing.max_deck_roll_deg:g} deg "
          f"and pitch within {base.landing.max_deck_pitch_deg:g} deg at first contact.", "",
          markdown(cells), "The two judges, and the landings they call differently:", "",
          judges_markdown(rows_by_cell),
          "Deck motion (model scale, significant single amplitudes):", "",
          "| sea state | speed | Hs (m) | Tp (s) | pad heave (m) | pad vertical speed (m/s) | "
          "roll (deg) | pitch (deg) |", "|---|---|---|---|---|---|---|---|"]
    for m in motion:
        md.append(f"| {m['sea_state']} | {m['speed_mps']:g} m/s | {m['hs_m']:.2f} | "
                  f"{m['tp_s']:.1f} | {m['pad_heave_m']:.2f} | {m['pad_vz_mps']:.2f} | "
                  f"{m['roll_deg']:.1f} | {m['pitch_deg']:.1f} |")
    md += ["", f"Descents on the sea model alone ({base.platform.speed_mps:g} m/s, 40 records "
           "of 120 s, a descent started every 0.1 s; `studies.ship.lull_benefit`): the share "
           "closing faster than the limit, started at any instant, in a lull (15 cm, 0.4 "
           "m/s; the share of the instants that are one) and at any instant riding 0.8 of "
           "the heave:", "", "| sea state | any instant | in a lull | lull instants | "
           "riding the heave |", "|---|---|---|---|---|"]
    for ss, b in lull.items():
        md.append(f"| {ss} | {100 * b['all']['closing_share']:.1f} % | "
                  f"{100 * b['lull']['closing_share']:.1f} % | "
                  f"{100 * b['lull']['starts'] / b['all']['starts']:.0f} % | "
                  f"{100 * b['ride']['closing_share']:.1f} % |")
    md += ["", "One frame at the hover point, 0.3 px corner noise, 20 draws: frames accepted by "
           "the level-camera PnP; with its checks off, the level fit's RMS reprojection error "
           "and mean |side| (cm), |vert| (cm) and |yaw| (deg) errors:", "",
           "| mounting | roll (deg) | pitch (deg) | accepted | fit RMS (px) | side (cm) | "
           "vert (cm) | yaw (deg) |", "|---|---|---|---|---|---|---|---|"]
    for s in report["deck_attitude_sensitivity"]:
        md.append(f"| {'stabilised' if s['stabilized'] else 'deck-fixed'} | {s['roll_deg']:g} | "
                  f"{s['pitch_deg']:g} | {100 * s['accepted_share']:.0f} % | "
                  f"{s['fit_rms_px']:.2f} | {100 * s['fit_side_error_m']:.1f} | "
                  f"{100 * s['fit_vert_error_m']:.2f} | {s['fit_yaw_error_deg']:.2f} |")
    (args.output / "ship_landing.md").write_text("\n".join(md) + "\n")

    from drake_landing.sim.figures import deck_motion_figure
    from drake_landing.world.sea_state import DeckMotion, ShipParams, pad_offset
    safe_rate_figure(cells).savefig(args.output / "safe_rate.png", dpi=100)
    closing_speed_figure({n: r for n, r in rows_by_cell.items() if "stabilised" in n},
                         base.landing.max_touchdown_vz_mps).savefig(
        args.output / "closing_speed.png", dpi=100)
    dm = DeckMotion(ShipParams.from_platform(base.platform), args.seed)
    t = np.arange(0.0, 60.0, 0.05)
    pad = [pad_offset(dm, ti, 0.0) for ti in t]
    deck_motion_figure(t, [p[0][2] for p in pad], [p[2][0] for p in pad],
                       [p[2][1] for p in pad], [p[1][2] for p in pad],
                       limits_deg=(base.landing.max_deck_roll_deg,
                                   base.landing.max_deck_pitch_deg),
                       title=f"Deck motion at the pad: sea state {base.platform.sea_state}, "
                             f"{base.platform.speed_mps:g} m/s (model scale)").savefig(
        args.output / "deck_motion.png", dpi=100)
    sensitivity_figure(report["deck_attitude_sensitivity"],
                       base.estimator.max_reprojection_error_px).savefig(
        args.output / "deck_attitude_sensitivity.png", dpi=100)
    print(args.output / "ship_landing.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
