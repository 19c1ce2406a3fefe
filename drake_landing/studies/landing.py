"""The paper's landing-accuracy design (platform speeds x landing thresholds) and its
outputs from a sweep's results: the landing-points figure and Table 2 beside the paper's
values. Compute-free; ``analysis/landing_accuracy.py`` runs the sweep and saves these, and
notebooks show them."""

from __future__ import annotations

SPEEDS_MPS = (0.5, 2.0, 4.0, 6.0, 8.5)
THRESHOLDS_M = (0.25, 0.15, 0.05)
# The paper's Table 2: mean time to the landing threshold (s) per (speed, threshold).
PAPER_TABLE2_S = {(0.5, 0.05): 15.3, (0.5, 0.15): 4.6, (0.5, 0.25): 3.3, (2.0, 0.05): 25.6,
                  (2.0, 0.15): 7.0, (2.0, 0.25): 6.8, (4.0, 0.05): 26.9, (4.0, 0.15): 13.8,
                  (4.0, 0.25): 10.3, (6.0, 0.05): 28.6, (6.0, 0.15): 16.4,
                  (6.0, 0.25): 16.2, (8.5, 0.05): 35.2, (8.5, 0.15): 23.0,
                  (8.5, 0.25): 22.9}
SPEED_COLOURS = dict(zip(SPEEDS_MPS, ("tab:blue", "tab:orange", "tab:green", "tab:red",
                                      "tab:purple")))


def landing_points_figure(rows: list[dict], pad_size_m: float, threshold_m: float):
    """The paper's landing-accuracy scatter for one threshold: where each run of
    ``monte_carlo.read_runs`` touched down relative to the pad centre, coloured by speed,
    with the pad and the threshold box. Returns a matplotlib Figure."""
    import numpy as np
    from matplotlib.figure import Figure
    fig = Figure(figsize=(5.5, 5.5))
    ax = fig.subplots()
    h = pad_size_m / 2
    ax.plot([-h, h, h, -h, -h], [-h, -h, h, h, -h], "g-", lw=2, label="landing pad")
    b = threshold_m
    ax.plot([-b, b, b, -b, -b], [-b, -b, b, b, -b], "k--", lw=1, label="threshold")
    speeds = sorted({r["speed_mps"] for r in rows})
    for speed in speeds:
        pts = [(r["landing_error_side_m"], r["landing_error_forward_m"]) for r in rows
               if r["threshold_m"] == threshold_m and r["speed_mps"] == speed
               and r["landing_error_m"] is not None]
        if pts:
            pts = np.array(pts)
            # Side positive to the left: plot right as +x, as seen from behind.
            ax.plot(-pts[:, 0], pts[:, 1], "o", ms=4, color=SPEED_COLOURS.get(speed),
                    label=f"{speed:g} m/s")
    ax.set_xlabel("side (m, right +)")
    ax.set_ylabel("forward (m)")
    ax.set_title(f"Landing points, {100 * b:.0f} x {100 * b:.0f} cm")
    ax.set_aspect("equal")
    ax.set_xlim(-h * 1.1, h * 1.1)
    ax.set_ylim(-h * 1.1, h * 1.1)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return fig


def table2_markdown(summary: dict) -> str:
    """Table 2 from a sweep's summary (``monte_carlo.summarize``): per cell the mean time to
    threshold with the paper's in brackets, landed / runs, landing error p50 / max."""
    cells = {(g["speed_mps"], g["threshold_m"]): g for g in summary["groups"]}
    lines = ["Mean time to the landing threshold (s) from the start of tracking, paper's Table 2 "
             "in brackets; success (landed / runs); landing error p50 / max (cm).", "",
             "| speed | 5 x 5 cm | 15 x 15 cm | 25 x 25 cm |", "|---|---|---|---|"]
    for speed in SPEEDS_MPS:
        row = [f"| {speed:g} m/s"]
        for threshold in sorted(THRESHOLDS_M):
            g = cells.get((speed, threshold))
            if g is None:
                row.append(" -")
                continue
            t = g["time_to_threshold_s"]
            e = g["landing_error_m"]
            time_text = "-" if t is None else f"{t['mean']:.1f}"
            error_text = "-" if e is None else f"{100 * e['p50']:.1f} / {100 * e['max']:.1f}"
            row.append(f" {time_text} ({PAPER_TABLE2_S[(speed, threshold)]}); "
                       f"{g['landed']}/{g['runs']}; {error_text}")
        lines.append(" |".join(row) + " |")
    return "\n".join(lines) + "\n"


def cells_at_or_below_paper(summary: dict) -> tuple[int, int]:
    """(cells whose mean time to threshold is at or below the paper's, cells with a time)."""
    good = total = 0
    for g in summary["groups"]:
        t = g["time_to_threshold_s"]
        key = (g["speed_mps"], g["threshold_m"])
        if t is None or key not in PAPER_TABLE2_S:
            continue
        total += 1
        good += t["mean"] <= PAPER_TABLE2_S[key]
    return good, total
