"""The paper's motion-capture validation, with the simulator as ground truth.

    python analysis/vision_validation.py --output DIR [--poses 300] [--seed 0]
                                         [--set 'camera.supersample: 2' ...]

Renders the cue from random known poses (forward 1-25 m, side +-2 m, vertical +-1 m, yaw
+-30 deg; only poses with the whole board in view), runs the estimator without the filter,
and writes ``DIR/vision_validation.json``: one bin per distance (1, 2, 3, 5, 7.5, 10, 15, 20,
25 m) with detection rates, absolute errors, yaw flips (errors > 10 deg) and accepted
wrong-grid detections (accepted corners more than 3 px from where the corners really are).
Each pose is estimated twice: cold (full-frame search, as at first sight) and tracked (the
crop path, seeded with the box of the corners as seen from a pose 5 % further away, as in
flight); errors are those of the tracked estimate. Also writes ``DIR/approach.png``, the
paper's validation figures: estimate vs truth along an approach, with and without the
moving-average filter, and ``DIR/vision_validation.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from drake_landing import pose_filter, vision
from drake_landing.cue_pose_estimator import measure_frame
from drake_landing.vision_study import CueRenderer

BINS_M = (1.0, 2.0, 3.0, 5.0, 7.5, 10.0, 15.0, 20.0, 25.0)
WRONG_GRID_PX = 3.0


def sample_poses(renderer: CueRenderer, n: int, rng: np.random.Generator) -> list[tuple]:
    """n poses spread over the distance bins, each with the whole board in view."""
    poses = []
    per_bin = int(math.ceil(n / len(BINS_M)))
    for d in BINS_M:
        got = 0
        while got < per_bin:
            fwd = d * rng.uniform(0.97, 1.03)
            pose = (fwd, rng.uniform(-2, 2), rng.uniform(-1, 1), math.radians(rng.uniform(-30, 30)))
            if renderer.board_in_view(*pose):
                poses.append(pose)
                got += 1
    return poses


def measure(renderer: CueRenderer, pose, prior_box):
    grey, truth = renderer.render(*pose)
    t0 = time.perf_counter()
    estimate, corners = measure_frame(renderer.setup, grey, None, prior_box)
    elapsed_ms = (time.perf_counter() - t0) * 1e3
    wrong = False
    if corners is not None:
        wrong = bool(np.max(np.linalg.norm(
            corners - renderer.projected_corners(truth), axis=1)) > WRONG_GRID_PX)
    return estimate, truth, elapsed_ms, wrong


def validate(renderer: CueRenderer, n_poses: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    records = []
    for pose in sample_poses(renderer, n_poses, rng):
        # The prior a tracker would hold: the corners seen from 5 % further away.
        farther = (pose[0] * 1.05, *pose[1:])
        prior = vision.corner_box(renderer.projected_corners(np.array(farther)))
        cold, truth, cold_ms, cold_wrong = measure(renderer, pose, None)
        tracked, _, tracked_ms, tracked_wrong = measure(renderer, pose, prior)
        records.append(dict(pose=pose, truth=truth, cold=cold, tracked=tracked,
                            cold_ms=cold_ms, tracked_ms=tracked_ms,
                            wrong=cold_wrong or tracked_wrong))
    bins = []
    for d in BINS_M:
        rs = [r for r in records if abs(r["pose"][0] / d - 1) < 0.05]
        errors = np.array([r["tracked"].as_array() - r["truth"] for r in rs
                           if r["tracked"] is not None]).reshape(-1, 4)
        absolute = np.abs(errors)

        def stat(column, fn, scale=1.0, absolute=absolute):
            return float(fn(absolute[:, column]) * scale) if len(absolute) else None

        bins.append({
            "distance_m": d, "n": len(rs),
            "detection_rate": float(np.mean([r["tracked"] is not None for r in rs])),
            "cold_detection_rate": float(np.mean([r["cold"] is not None for r in rs])),
            "fwd_err_median_m": stat(0, np.median), "fwd_err_max_m": stat(0, np.max),
            "side_err_median_m": stat(1, np.median), "side_err_max_m": stat(1, np.max),
            "vert_err_median_m": stat(2, np.median), "vert_err_max_m": stat(2, np.max),
            "yaw_err_median_deg": stat(3, np.median, 180 / math.pi),
            "yaw_err_max_deg": stat(3, np.max, 180 / math.pi),
            "flips": int(np.sum(absolute[:, 3] > math.radians(10))) if len(absolute) else 0,
            "wrong_grid_accepted": int(sum(r["wrong"] for r in rs)),
            "cold_ms_median": float(np.median([r["cold_ms"] for r in rs])),
            "tracked_ms_median": float(np.median([r["tracked_ms"] for r in rs])),
        })
    cam = renderer.scenario.camera
    return {"resolution": [cam.width, cam.height], "hfov_deg": cam.hfov_deg,
            "supersample": cam.supersample, "square_m": renderer.scenario.cue.square_m,
            "n_poses": len(records), "seed": seed,
            "max_frame_ms": float(max(max(r["cold_ms"], r["tracked_ms"]) for r in records)),
            "bins": bins}


def approach(renderer: CueRenderer, seconds: float = 12.0) -> dict:
    """A flown approach at 10 Hz: 12 m to 1 m ahead, weaving sideways and in yaw."""
    params = renderer.setup.filter
    t = np.arange(0.0, seconds, 0.1)
    s = t / seconds
    fwd = 12.0 - 11.0 * s
    side = 0.6 * np.sin(2 * math.pi * 0.15 * t) * (0.3 + 0.7 * (fwd / 12))
    vert = 0.15 * np.sin(2 * math.pi * 0.1 * t)
    yaw = np.radians(8.0 * np.sin(2 * math.pi * 0.12 * t + 0.5))
    state = pose_filter.initial_state(params.window)
    truth, raw, filtered = [], [], []
    prior = None
    for k in range(len(t)):
        grey, tr = renderer.render(fwd[k], side[k], vert[k], yaw[k])
        estimate, corners = measure_frame(renderer.setup, grey, None, prior)
        truth.append(tr)
        if estimate is None:
            raw.append(np.full(4, np.nan))
            filtered.append(np.full(4, np.nan))
            prior = None
            continue
        prior = vision.corner_box(corners)
        state, out = pose_filter.filter_step(state, estimate.as_array(), params)
        raw.append(estimate.as_array())
        filtered.append(out.value if out.active else np.full(4, np.nan))
    return {"t": t, "truth": np.array(truth), "raw": np.array(raw),
            "filtered": np.array(filtered)}


def plot_approach(track: dict, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = [("forward Z (m)", 1.0), ("sideward X (m)", 1.0), ("vertical Y (m)", 1.0),
             ("relative yaw (deg)", 180 / math.pi)]
    fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    for i, (ax, (name, scale)) in enumerate(zip(axes, names)):
        ax.plot(track["t"], track["truth"][:, i] * scale, "b-", label="ground truth")
        ax.plot(track["t"], track["raw"][:, i] * scale, "r.", ms=3, label="estimate (raw)")
        ax.plot(track["t"], track["filtered"][:, i] * scale, "g-",
                label="estimate (moving-average filter)")
        ax.set_ylabel(name)
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8)
    axes[-1].set_xlabel("time (s): approach from 12 m to 1 m")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def markdown(result: dict) -> str:
    w, h = result["resolution"]
    lines = [f"Vision validation, {w}x{h}, HFOV {result['hfov_deg']} deg, supersample "
             f"{result['supersample']}, {result['n_poses']} poses (seed {result['seed']}). "
             "Errors are absolute, tracked estimates, no filter.", "",
             "| distance (m) | n | detected (tracked / cold) | fwd med / max (cm) | "
             "side med / max (cm) | vert med / max (cm) | yaw med / max (deg) | flips | "
             "wrong grids |", "|---|---|---|---|---|---|---|---|---|"]

    def cm(v):
        return "-" if v is None else f"{100 * v:.1f}"

    for b in result["bins"]:
        yaw = "-" if b["yaw_err_median_deg"] is None else (
            f"{b['yaw_err_median_deg']:.2f} / {b['yaw_err_max_deg']:.2f}")
        lines.append(
            f"| {b['distance_m']:g} | {b['n']} | {100 * b['detection_rate']:.0f} % / "
            f"{100 * b['cold_detection_rate']:.0f} % | {cm(b['fwd_err_median_m'])} / "
            f"{cm(b['fwd_err_max_m'])} | {cm(b['side_err_median_m'])} / "
            f"{cm(b['side_err_max_m'])} | {cm(b['vert_err_median_m'])} / "
            f"{cm(b['vert_err_max_m'])} | {yaw} | {b['flips']} | {b['wrong_grid_accepted']} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--poses", type=int, default=306)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    parser.add_argument("--no-approach", action="store_true")
    args = parser.parse_args(argv)
    from drake_landing.config import ConfigError
    try:
        renderer = CueRenderer(overrides=args.overrides)
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    args.output.mkdir(parents=True, exist_ok=True)
    result = validate(renderer, args.poses, args.seed)
    (args.output / "vision_validation.json").write_text(json.dumps(result, indent=2) + "\n")
    table = markdown(result)
    (args.output / "vision_validation.md").write_text(table)
    print(table)
    if not args.no_approach:
        plot_approach(approach(renderer), args.output / "approach.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
