"""The paper's Table 1 re-measured: maximum continuous detection range of the cue.

    python analysis/detection_range.py --output DIR [--set 'camera.supersample: 2' ...]

For each resolution (540p, 720p, 1080p, 2160p at HFOV 69 deg) and square size (80, 120 mm)
the camera starts 2 m from the cue, head-on (0.1 m to the side, level with it), and backs
away in steps while the estimator tracks the cue (crop path, seeded by the previous frame).
The range is the last distance before the first frame with no accepted pose or with wrong
corners (any more than 3 px from where the corners really are); the forward error there is
reported too. Writes
``DIR/detection_range.json`` (``{"rows": [{"height_px", "square_mm", "max_range_m"}, ...]}``)
, ``DIR/detection_range.md`` beside the paper's numbers and ``DIR/detection_range.png``
(the range against the resolution, per square size, beside the paper's).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from drake_landing.studies.vision import CueRenderer, max_range

RESOLUTIONS = {540: (960, 540), 720: (1280, 720), 1080: (1920, 1080), 2160: (3840, 2160)}
SQUARES_MM = (80, 120)
PAPER_M = {(540, 80): 13, (540, 120): 15.5, (720, 80): 14, (720, 120): 17.5,
           (1080, 80): 15, (1080, 120): 19, (2160, 80): 17, (2160, 120): 25}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--heights", type=int, nargs="*", default=list(RESOLUTIONS))
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    rows = []
    for height in args.heights:
        w, h = RESOLUTIONS[height]
        for square_mm in SQUARES_MM:
            renderer = CueRenderer(overrides=[*args.overrides, f"camera.width: {w}",
                                              f"camera.height: {h}",
                                              f"cue.square_m: {square_mm / 1000}"])
            reach, trace = max_range(renderer)
            rows.append({"height_px": height, "square_mm": square_mm, "max_range_m": reach,
                         "paper_m": PAPER_M[(height, square_mm)],
                         "supersample": renderer.scenario.camera.supersample,
                         "fwd_err_at_range_m": next((t["fwd_err_m"] for t in reversed(trace)
                                                     if t["ok"]), None)})
            paper = PAPER_M[(height, square_mm)]
            print(f"{height}p {square_mm} mm: {reach:.2f} m (paper {paper} m)", flush=True)
    (args.output / "detection_range.json").write_text(json.dumps({"rows": rows}, indent=2) + "\n")
    lines = ["| resolution | 80 mm squares (paper) | 120 mm squares (paper) |", "|---|---|---|"]
    for height in args.heights:
        cells = []
        for square_mm in SQUARES_MM:
            r = next(r for r in rows if r["height_px"] == height and r["square_mm"] == square_mm)
            cells.append(f"{r['max_range_m']:.1f} m ({r['paper_m']} m)")
        lines.append(f"| {height}p | {cells[0]} | {cells[1]} |")
    (args.output / "detection_range.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    write_figure(rows, args.output / "detection_range.png")
    return 0


def write_figure(rows: list[dict], path: Path) -> None:
    """Maximum range against the image height, one line per square size, the paper's
    dashed."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4))
    for i, square_mm in enumerate(SQUARES_MM):
        mine = sorted((r["height_px"], r["max_range_m"], r["paper_m"]) for r in rows
                      if r["square_mm"] == square_mm)
        if not mine:
            continue
        heights, reach, paper = zip(*mine)
        ax.plot(heights, reach, "o-", color=f"C{i}", label=f"{square_mm} mm squares")
        ax.plot(heights, paper, "s--", color=f"C{i}", mfc="none",
                label=f"{square_mm} mm, the paper")
    ax.set_xlabel("image height (px), HFOV 69 deg")
    ax.set_ylabel("continuous detection range (m)")
    ax.set_title("Detection range of the cue")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
