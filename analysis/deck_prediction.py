"""The deck-motion predictor on the sea model: how far ahead the deck is predictable.

    python analysis/deck_prediction.py --output DIR [--seeds N] [--speed MPS]

For each sea state 3 to 6 (the ship of ``scenarios/ship_ss4_5mps.yaml`` at --speed, default
5 m/s), N seeded seas (default 10) of 180 s: the predictor (an autoregressive model fitted
online by recursive least squares, ``drake_landing.estimation.deck_prediction``) on the
cue's heave (what a stabilised cue shows) and on the pad's heave, roll and pitch (what a
deck-fixed cue or a view of the deck shows), each with its measurement noise, forecast 0.4
to 3 s ahead from every sample after the first 30 s. Writes DIR/deck_prediction.json,
DIR/deck_prediction.md (per sea state, signal and horizon: rms error over the signal's
spread, persistence's, the share within the forecast's 2-sigma band) and
DIR/deck_prediction.png (the error against the horizon).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from drake_landing.common import paths
from drake_landing.scenario.loading import load_scenario
from drake_landing.studies.ship import prediction_error

SEA_STATES = (3, 4, 5, 6)
HORIZONS_S = (0.4, 0.6, 1.0, 1.4, 2.0, 3.0)


def markdown(table: dict) -> str:
    lines = ["| sea state | signal | spread (1 sigma) | " + " | ".join(
        f"{h:g} s" for h in HORIZONS_S) + " |", "|---|---|---|" + "---|" * len(HORIZONS_S)]
    for sea_state, signals in table.items():
        for name, d in signals.items():
            unit = "m" if name.endswith("_m") else "deg"
            spread = d["sigma"] if unit == "m" else d["sigma"] * 57.29577951308232
            cells = [f"{h['error_rel']:.2f} ({h['persistence_rel']:.2f}; "
                     f"{100 * h['within_2_sigma']:.0f} %)" for h in d["horizons"]]
            lines.append(f"| {sea_state} | {name.removesuffix('_m').removesuffix('_rad')} | "
                         f"{spread:.3g} {unit} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def figure(table: dict):
    from matplotlib.figure import Figure
    fig = Figure(figsize=(8, 3.4))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, name in zip(axes, ("cue_heave_m", "pad_heave_m")):
        for sea_state, signals in table.items():
            h = signals[name]["horizons"]
            ax.plot([x["horizon_s"] for x in h], [x["error_rel"] for x in h], "o-",
                    label=f"sea state {sea_state}")
        ax.axhline(1.0, color="grey", lw=0.8, ls="--")
        ax.set_title(name.replace("_m", "").replace("_", " "), fontsize=10)
        ax.set_xlabel("horizon (s)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("rms error / spread")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", required=True, type=Path)
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--speed", type=float, default=5.0)
    args = parser.parse_args(argv)
    if args.seeds < 1:
        parser.error("--seeds must be at least 1")
    args.output.mkdir(parents=True, exist_ok=True)
    table = {}
    for sea_state in SEA_STATES:
        scenario = load_scenario(paths.scenario_path("ship_ss4_5mps"), [
            f"platform.sea_state: {sea_state}", f"platform.speed_mps: {args.speed}"])
        table[sea_state] = prediction_error(scenario, HORIZONS_S, seeds=args.seeds)
    (args.output / "deck_prediction.json").write_text(json.dumps(
        {str(k): v for k, v in table.items()}, indent=2) + "\n")
    text = markdown(table)
    (args.output / "deck_prediction.md").write_text(text)
    figure(table).savefig(args.output / "deck_prediction.png", dpi=100)
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
