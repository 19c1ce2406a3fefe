"""Every cue plug-in through the same rendered accuracy, range and occlusion study, one
table, so a user can choose.

    python analysis/cue_comparison.py --output DIR [--poses 180] [--seed 0]
                                      [--set 'camera.supersample: 2' ...]

For each registered cue kind (``drake_landing.cues.CUES``): the vision validation
(``studies.vision.validate``: random known poses at 1-25 m, tracked estimates without the
filter, median absolute errors per distance bin), the head-on detection range
(``studies.vision.max_range``), and the share of poses within 10 m that still give a pose with
the top-left quarter of the pattern painted over (``studies.vision.occlusion_trial``), with
that pose's median forward error. Writes ``DIR/cue_comparison.json``,
``DIR/cue_comparison.md`` and ``DIR/cue_errors.png`` (each cue's median side and forward
error and its detection rate against the distance).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from drake_landing.common.settings import ConfigError
from drake_landing.cues.registry import CUES
from drake_landing.studies.vision import (
    CueRenderer,
    max_range,
    occlusion_trial,
    sample_poses,
    validate,
)


def occlusion(renderer: CueRenderer, n: int, seed: int) -> dict:
    poses = [p for p in sample_poses(renderer, n, np.random.default_rng(seed + 1))
             if p[0] <= 10.5]
    errors, valid = [], 0
    for pose in poses:
        estimate, truth, _ = occlusion_trial(renderer, pose)
        if estimate is not None:
            valid += 1
            errors.append(np.abs(estimate.as_array() - truth))
    errors = np.array(errors).reshape(-1, 4)
    return {"poses": len(poses), "valid_share": valid / len(poses) if poses else None,
            "fwd_err_median_m": float(np.median(errors[:, 0])) if valid else None,
            "side_err_median_m": float(np.median(errors[:, 1])) if valid else None,
            "fwd_err_max_m": float(np.max(errors[:, 0])) if valid else None}


def markdown(results: dict) -> str:
    kinds = list(results)
    lines = ["Median absolute error of a tracked single-frame estimate (no filter) per "
             "distance; detection rate; head-on range; a quarter of the pattern occluded.", "",
             "| distance | " + " | ".join(kinds) + " |", "|---|" + "---|" * len(kinds)]
    bins = [b["distance_m"] for b in results[kinds[0]]["validation"]["bins"]]
    for i, d in enumerate(bins):
        cells = []
        for k in kinds:
            b = results[k]["validation"]["bins"][i]
            if b["fwd_err_median_m"] is None:
                cells.append(f"detected {100 * b['detection_rate']:.0f} %")
                continue
            cells.append(f"fwd {100 * b['fwd_err_median_m']:.1f} / side "
                         f"{100 * b['side_err_median_m']:.1f} / vert "
                         f"{100 * b['vert_err_median_m']:.2f} cm, yaw "
                         f"{b['yaw_err_median_deg']:.2f} deg; {100 * b['detection_rate']:.0f} %")
        lines.append(f"| {d:g} m | " + " | ".join(cells) + " |")
    lines.append("| head-on range | " + " | ".join(
        f"{results[k]['range_m']:g} m" for k in kinds) + " |")
    occl = []
    for k in kinds:
        o = results[k]["occlusion"]
        err = "-" if o["fwd_err_median_m"] is None else (
            f"fwd {100 * o['fwd_err_median_m']:.1f} cm, max {100 * o['fwd_err_max_m']:.0f}; "
            f"side {100 * o['side_err_median_m']:.1f} cm")
        occl.append(f"{100 * o['valid_share']:.0f} % of {o['poses']} poses ({err})")
    lines.append("| quarter occluded, <= 10 m | " + " | ".join(occl) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True, metavar="DIR")
    parser.add_argument("--poses", type=int, default=180)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args(argv)
    results = {}
    for kind in CUES:
        try:
            renderer = CueRenderer(overrides=[*args.overrides, f"cue.kind: {kind}"])
        except ConfigError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        validation = validate(renderer, args.poses, args.seed)
        range_m, _ = max_range(renderer)
        results[kind] = {"validation": validation, "range_m": range_m,
                         "occlusion": occlusion(renderer, args.poses, args.seed)}
        b5 = next(b for b in validation["bins"] if math.isclose(b["distance_m"], 5.0))
        print(f"{kind:14s} range {range_m:g} m; at 5 m fwd {b5['fwd_err_median_m']:.3f} m; "
              f"quarter occluded valid {results[kind]['occlusion']['valid_share']:.2f}",
              flush=True)
    args.output.mkdir(parents=True, exist_ok=True)
    (args.output / "cue_comparison.json").write_text(json.dumps(results, indent=2) + "\n")
    (args.output / "cue_comparison.md").write_text(markdown(results))
    write_figure(results, args.output / "cue_errors.png")
    print(args.output / "cue_comparison.md")
    return 0


def write_figure(results: dict, path: Path) -> None:
    """Per cue against the distance: the median side and forward errors of a tracked
    single-frame estimate (log scale) and the detection rate."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.6))
    for i, (kind, result) in enumerate(results.items()):
        bins = result["validation"]["bins"]
        d = [b["distance_m"] for b in bins]
        for ax, key in zip(axes[:2], ("side_err_median_m", "fwd_err_median_m")):
            ax.plot(d, [np.nan if b[key] is None else 100 * b[key] for b in bins], "o-",
                    color=f"C{i}", label=kind)
        axes[2].plot(d, [100 * b["detection_rate"] for b in bins], "o-", color=f"C{i}",
                     label=kind)
    for ax, label in zip(axes, ("median side error (cm)", "median forward error (cm)",
                                "detected (%)")):
        ax.set_xlabel("distance (m)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_yscale("log")
    axes[1].set_yscale("log")
    axes[2].set_ylim(-5, 105)
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
