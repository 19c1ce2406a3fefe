"""The flight envelope: how landings fare just outside the paper's cases (analysis/
flight_envelope.py). Each cell is a Monte-Carlo sweep (seeded starts, one run per seed) of
one condition: the platform's path and speed, the camera's latency, the platform braking,
Dryden turbulence; every other setting the defaults (15 cm box)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

SPEEDS_MPS = (0.5, 1.0, 1.5, 2.0, 2.5, 3.0)
PATHS = ("straight", "circle", "s_pattern")
LATENCIES_S = (0.0, 0.1, 0.2, 0.3, 0.4)
BRAKING_MPS2 = (1.0, 2.0, 3.0, 4.0, 5.0)
TURBULENCE_MPS = (0.0, 1.0, 2.0, 3.0)

# The scenario every cell starts from: the shipped one of its path, 60 s to land.
PATH_SCENARIOS = {"straight": "straight_2mps", "circle": "circle_1mps",
                  "s_pattern": "s_pattern_1mps"}
COMMON = ["duration_s: 60", "monte_carlo.thresholds_m: [0.15]"]
# Braking: up to 4 m/s at 1 m/s^2 by 4 s, then at 6 s to rest at the cell's deceleration.
BRAKE_FROM_MPS, BRAKE_AT_S = 4.0, 6.0


@dataclass(frozen=True)
class Cell:
    """One condition: its dimension and value (as envelope.json names them), the shipped
    scenario it starts from and the overrides that make it."""
    dimension: str
    value: float
    scenario: str
    overrides: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        return f"{self.dimension}_{self.value:g}"


def cells() -> list[Cell]:
    """Every cell of the study, in the order of envelope.json."""
    out = []
    for path in PATHS:
        for v in SPEEDS_MPS:
            out.append(Cell(f"{path}_speed_mps", v, PATH_SCENARIOS[path],
                            [*COMMON, f"monte_carlo.speeds_mps: [{v}]"]))
    for latency in LATENCIES_S:
        out.append(Cell("latency_s", latency, "straight_2mps",
                        [*COMMON, "monte_carlo.speeds_mps: [2.0]",
                         f"faults.latency_s: {latency}"]))
    for decel in BRAKING_MPS2:
        out.append(Cell("braking_mps2", decel, "straight_2mps",
                        [*COMMON, f"monte_carlo.speeds_mps: [{BRAKE_FROM_MPS}]",
                         f"platform.speed_step_time_s: {BRAKE_AT_S}",
                         "platform.speed_step_mps: 0.0",
                         f"platform.speed_step_accel_mps2: {decel}"]))
    for intensity in TURBULENCE_MPS:
        out.append(Cell("turbulence_intensity_mps", intensity, "straight_2mps",
                        [*COMMON, "monte_carlo.speeds_mps: [2.0]",
                         f"wind.turbulence: {'dryden' if intensity > 0 else 'none'}",
                         f"wind.turbulence_intensity_mps: {intensity}"]))
    return out


def _p95(values) -> float | None:
    values = [v for v in values if v is not None and math.isfinite(v)]
    return float(np.percentile(values, 95)) if values else None


def cell_row(cell: Cell, rows: list[dict]) -> dict:
    """envelope.json's row of a cell from its runs.csv rows: runs, landed, success rate,
    landing error p95 (every touchdown), cue strikes, false poses (accepted estimates
    more than 0.5 m off the truth, summed over the runs) and safe touchdowns under the
    physics and the geometric judge."""
    landed = sum(bool(r["landed"]) for r in rows)
    return {"dimension": cell.dimension, "value": cell.value, "runs": len(rows),
            "landed": landed, "success_rate": landed / len(rows) if rows else None,
            "landing_error_p95_m": _p95([r.get("landing_error_m") for r in rows]),
            "cue_strikes": sum(r.get("touchdown_surface") == "cue" for r in rows),
            "false_poses": int(sum(r.get("false_poses") or 0 for r in rows)),
            "safe": sum(bool(r.get("safe_touchdown")) for r in rows),
            "safe_geometric": sum(bool(r.get("safe_touchdown_geometric")) for r in rows)}


def markdown(rows: list[dict]) -> str:
    """The envelope as a Markdown table."""
    out = ["| dimension | value | landed / runs | success | error p95 (cm) | cue strikes | "
           "false poses | safe: physics / geometric |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        p95 = "-" if r["landing_error_p95_m"] is None else f"{100 * r['landing_error_p95_m']:.1f}"
        out.append(f"| {r['dimension']} | {r['value']:g} | {r['landed']} / {r['runs']} | "
                   f"{100 * r['success_rate']:.0f} % | {p95} | {r['cue_strikes']} | "
                   f"{r['false_poses']} | {r.get('safe', '-')} / "
                   f"{r.get('safe_geometric', '-')} |")
    return "\n".join(out) + "\n"


def envelope_figure(rows: list[dict]):
    """The success maps: the paths against speed, and latency, braking and turbulence."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(12, 7.5))
    axes = fig.subplots(2, 2)
    grid = np.full((len(PATHS), len(SPEEDS_MPS)), np.nan)
    for r in rows:
        for i, path in enumerate(PATHS):
            if r["dimension"] == f"{path}_speed_mps":
                grid[i, SPEEDS_MPS.index(r["value"])] = 100 * r["success_rate"]
    ax = axes[0, 0]
    image = ax.imshow(grid, vmin=0, vmax=100, cmap="RdYlGn", aspect="auto")
    for (i, j), v in np.ndenumerate(grid):
        if math.isfinite(v):
            ax.text(j, i, f"{v:.0f}", ha="center", va="center", fontsize=9)
    ax.set_xticks(range(len(SPEEDS_MPS)), [f"{v:g}" for v in SPEEDS_MPS])
    ax.set_yticks(range(len(PATHS)), PATHS)
    ax.set_xlabel("platform speed (m/s)")
    ax.set_title("landed within 15 cm (%)")
    fig.colorbar(image, ax=ax)
    for ax, (dimension, label) in zip(axes.ravel()[1:], (
            ("latency_s", "camera latency (s), straight 2 m/s"),
            ("braking_mps2", f"braking from {BRAKE_FROM_MPS:g} m/s (m/s^2)"),
            ("turbulence_intensity_mps", "Dryden turbulence intensity (m/s), 2 m/s"))):
        picked = [r for r in rows if r["dimension"] == dimension]
        ax.plot([r["value"] for r in picked], [100 * r["success_rate"] for r in picked], "o-")
        ax.set_ylim(-5, 105)
        ax.set_xlabel(label)
        ax.set_ylabel("landed (%)")
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig
