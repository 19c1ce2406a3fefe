"""The head-to-head of the guidances (analysis/guidance_comparison.py): the paper's vertical
cue, the industry's pad marker (a camera looking down, PX4's precision landing) and both
fused, on the same vehicle, camera, platforms and seeds.

Each cell is a Monte-Carlo sweep (seeded starts, one run per seed) of one condition, flown
by each guidance from two starts: the cell's own (the paper's: on the ground behind the
pad, or astern of a ship) and a hand-over 5 m above the pad and up to 1.5 m off it, where
a GNSS approach leaves a precision landing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from drake_landing.studies import envelope

TABLE2 = ("stationary_yaw45", "straight_0.5mps", "straight_2mps", "straight_4mps",
          "straight_6mps", "straight_8.5mps", "circle_1mps", "circle_2mps", "s_pattern_1mps",
          "s_pattern_2mps")
# The flight envelope's dimensions, one hard value each: latency, braking, turbulence.
ENVELOPE = (("latency_s", 0.2), ("latency_s", 0.4), ("braking_mps2", 3.0),
            ("turbulence_intensity_mps", 2.0))
SEA_STATES = (4, 5)
VARIANTS = {
    "vertical_cue": ["guidance.kind: vertical_cue"],
    # The camera looking down sits under the centre of mass, as on precision-landing rigs
    # (the fused guidance's second camera too: guidance.pad_camera_offset_forward_m).
    "pad_marker": ["guidance.kind: pad_marker", "camera.pitch_deg: -90",
                   "camera.offset_forward_m: 0"],
    "fused": ["guidance.kind: fused"],
}
HANDOVER_HEIGHT_M = 5.0
STARTS = {
    "own": [],
    "handover": [f"initial.altitude_m: {HANDOVER_HEIGHT_M}",
                 f"controller.takeoff_altitude_m: {HANDOVER_HEIGHT_M}",
                 "initial.forward_m: 0", "initial.side_m: 0", "initial.yaw_deg: 0",
                 "monte_carlo.initial_forward_m: [-1.5, 1.5]",
                 "monte_carlo.initial_side_m: [-1.5, 1.5]",
                 "monte_carlo.initial_yaw_deg: [-10, 10]"],
}


@dataclass(frozen=True)
class Cell:
    """One condition: its group (table2, envelope, ship), name, the shipped scenario it
    starts from and the overrides that make it."""
    group: str
    name: str
    scenario: str
    overrides: list[str] = field(default_factory=list)


def cells() -> list[Cell]:
    """Every condition of the study, in its tables' order."""
    out = [Cell("table2", name, name, ["duration_s: 60"]) for name in TABLE2]
    by_key = {(c.dimension, c.value): c for c in envelope.cells()}
    for key in ENVELOPE:
        c = by_key[key]
        out.append(Cell("envelope", c.name, c.scenario, list(c.overrides)))
    for sea_state in SEA_STATES:
        out.append(Cell("ship", f"ship_ss{sea_state}_5mps", "ship_ss4_5mps",
                        [f"platform.sea_state: {sea_state}"]))
    return out


def variant_overrides(cell: Cell, variant: str) -> list[str]:
    """A guidance's overrides in a cell. On a ship the marker, printed on the rolling deck,
    is still read by the level solve: seen from above, the deck's tilt is second order in
    its image (sea state 5, a hand-over: 5 of 6 landed level, 0 of 6 with the 6-DoF
    solve, whose tilt ambiguity at 5 m throws the pose by half a metre)."""
    return list(VARIANTS[variant])


def _median(values) -> float | None:
    values = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.median(values)) if values else None


def _p95(values) -> float | None:
    values = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.percentile(values, 95)) if values else None


def cell_row(cell: Cell, variant: str, start: str, rows: list[dict]) -> dict:
    """guidance_comparison.json's row of one cell, guidance and start from its runs.csv
    rows: landed (inside the box on the pad), safe (the physics judge), the median time to
    the threshold, the landing error's median and p95 (landed runs), the median detection
    range (the UAV's distance from the pad at its first pose) and share of the final metre
    with a pose, cue losses and searches per run, and runs that never touched down."""
    n = len(rows)
    landed = [r for r in rows if r["landed"]]

    def per_run(key):
        return sum(float(r.get(key) or 0) for r in rows) / n if n else None

    return {"group": cell.group, "cell": cell.name, "guidance": variant, "start": start,
            "runs": n, "landed": len(landed),
            "safe": sum(bool(r.get("safe_touchdown")) for r in rows),
            "time_to_threshold_median_s": _median(r.get("time_to_threshold_s") for r in rows),
            "landing_error_median_m": _median(r.get("landing_error_m") for r in landed),
            "landing_error_p95_m": _p95(r.get("landing_error_m") for r in landed),
            "detection_range_median_m": _median(r.get("detection_range_m") for r in rows),
            "final_metre_valid_share_median": _median(
                r.get("final_metre_valid_share") for r in rows),
            "cue_lost_per_run": per_run("cue_lost_events"),
            "searches_per_run": per_run("searches"),
            "no_touchdown": sum(r.get("touchdown_time_s") in (None, "") for r in rows)}


def _fmt(value, scale: float = 1.0, digits: int = 1) -> str:
    return "-" if value is None else f"{scale * value:.{digits}f}"


def markdown(rows: list[dict]) -> str:
    """The comparison's tables: landed per cell, guidance and start (one table), and the
    details of every sweep (the other)."""
    keys = sorted({(r["guidance"], r["start"]) for r in rows},
                  key=lambda k: (list(STARTS).index(k[1]), list(VARIANTS).index(k[0])))
    by = {(r["cell"], r["guidance"], r["start"]): r for r in rows}
    cell_names = list(dict.fromkeys(r["cell"] for r in rows))
    out = ["| cell | " + " | ".join(f"{g}, {s} start" for g, s in keys) + " |",
           "|---|" + "---|" * len(keys)]
    for name in cell_names:
        out.append(f"| {name} | " + " | ".join(
            f"{by[(name, g, s)]['landed']} / {by[(name, g, s)]['runs']}"
            if (name, g, s) in by else "-" for g, s in keys) + " |")
    swept = [n for n in cell_names if "(rendered)" not in n]
    totals = [(sum(by[(n, g, s)]["landed"] for n in swept if (n, g, s) in by),
               sum(by[(n, g, s)]["runs"] for n in swept if (n, g, s) in by))
              for g, s in keys]
    out.append("| all, keypoints | " + " | ".join(f"{a} / {b}" for a, b in totals) + " |")
    out += ["", "| sweep | landed | safe | time to threshold (s) | error p50 / p95 (cm) | "
            "first pose at (m) | final metre with a pose | losses / searches a run | "
            "no touchdown |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(
            f"| {r['cell']}, {r['guidance']}, {r['start']} | {r['landed']} / {r['runs']} | "
            f"{r['safe']} | {_fmt(r['time_to_threshold_median_s'])} | "
            f"{_fmt(r['landing_error_median_m'], 100)} / {_fmt(r['landing_error_p95_m'], 100)} | "
            f"{_fmt(r['detection_range_median_m'])} | "
            f"{_fmt(r['final_metre_valid_share_median'], 100, 0)}"
            f"{'' if r['final_metre_valid_share_median'] is None else ' %'} | "
            f"{_fmt(r['cue_lost_per_run'])} / {_fmt(r['searches_per_run'])} | "
            f"{r['no_touchdown']} |")
    return "\n".join(out) + "\n"


def comparison_figure(rows: list[dict]):
    """Landed (%) per cell for each guidance and start, and the share of the final metre
    with a pose against the first pose's distance from the pad."""
    from matplotlib.figure import Figure

    keys = [(g, s) for s in STARTS for g in VARIANTS]
    names = list(dict.fromkeys(r["cell"] for r in rows))
    by = {(r["cell"], r["guidance"], r["start"]): r for r in rows}
    grid = np.full((len(names), len(keys)), np.nan)
    for i, name in enumerate(names):
        for j, key in enumerate(keys):
            r = by.get((name, *key))
            if r and r["runs"]:
                grid[i, j] = 100 * r["landed"] / r["runs"]
    fig = Figure(figsize=(12, 6.5))
    ax, ax2 = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.4, 1]})
    image = ax.imshow(grid, vmin=0, vmax=100, cmap="RdYlGn", aspect="auto")
    for (i, j), v in np.ndenumerate(grid):
        if math.isfinite(v):
            ax.text(j, i, f"{v:.0f}", ha="center", va="center", fontsize=8)
    ax.set_xticks(range(len(keys)), [f"{g}\n{s}" for g, s in keys], fontsize=8)
    ax.set_yticks(range(len(names)), names, fontsize=8)
    ax.set_title("landed in the box (%)")
    fig.colorbar(image, ax=ax)
    for variant, marker in zip(VARIANTS, "osd"):
        picked = [r for r in rows if r["guidance"] == variant
                  and r["detection_range_median_m"] is not None
                  and r["final_metre_valid_share_median"] is not None]
        ax2.plot([r["detection_range_median_m"] for r in picked],
                 [100 * r["final_metre_valid_share_median"] for r in picked], marker,
                 label=variant, alpha=0.7)
    ax2.set_xlabel("first pose at (m from the pad, median of a sweep)")
    ax2.set_ylabel("final metre with a pose (%, median)")
    ax2.set_ylim(-5, 105)
    ax2.grid(True, alpha=0.3)
    ax2.legend()
    fig.tight_layout()
    return fig
