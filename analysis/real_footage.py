"""The real-footage tools measured against rendered ground truth.

    python analysis/real_footage.py --output DIR [--views 16] [--seeds 4]

1. Calibration: board views rendered through two known lenses (a pinhole 1280 x 960 camera
   with an off-centre principal point and non-square pixels; the simulator's 1280 x 720
   camera with a barrel lens, 111 px of distortion at the corners) calibrated by
   ``python -m drake_landing.calibrate``; the intrinsics' errors, each pixel's ray against
   the truth, the distortion field against the lens's.
2. Footage: straight 2 m/s approaches flown with the rendered camera and recorded
   (``simulate --video``), pinhole and through the barrel lens (``camera.calibration``),
   from starts drawn from each seed, then ``python -m drake_landing.estimate`` on the
   videos: the offline estimate against the log's truth beside the in-loop estimator's,
   and on the distorted footage with the true lens, the recovered one and the distortion
   ignored; each flight's landing.
3. A camera that is not level: tilted views of the paper's cue, the 6-DoF solve's position,
   roll and pitch errors, and what the level-camera solve makes of the same views; and the
   6-DoF solve flown in the loop (the gimbal's level camera, keypoints, 5 seeds).

Writes ``DIR/real_footage.json``, ``DIR/real_footage.md`` (the tables of
docs/real_footage.md) and ``DIR/footage_errors.png`` (the offline estimates' median and 90 %
forward and side errors: the pinhole footage, and the barrel lens's through each lens model).
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np
from pydrake.math import RigidTransform, RotationMatrix

from drake_landing.camera.calibration_file import (
    CameraCalibration,
    read_calibration,
    write_calibration,
)
from drake_landing.cli import calibrate as calibrate_cli
from drake_landing.cli import estimate as estimate_cli
from drake_landing.cli import simulate
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose.estimator import EstimatorSetup, measure_frame
from drake_landing.scenario.loading import load_scenario
from drake_landing.studies.board_views import BoardViewRenderer
from drake_landing.studies.footage import (
    distortion_field_error,
    errors_against_truth,
    intrinsics_error,
    ray_error_px,
    read_rows,
    render_views,
)

LENSES = {
    "pinhole_1280x960": (np.array([[1000.0, 0, 641.3], [0, 1003.0, 477.8], [0, 0, 1]]),
                         np.zeros(5), 1280, 960),
    "barrel_1280x720": (np.array([[930.0, 0, 641.5], [0, 932.0, 358.5], [0, 0, 1]]),
                        np.array([-0.2, 0.05, 0.0, 0.0, 0.0]), 1280, 720),
}
TILTED_DEG = [(0.0, 0.0, 0.0), (11.5, -14.3, 0.0), (-17.2, 8.6, 20.1), (5.7, -17.2, -28.6),
              (0.0, 11.5, 40.0), (20.0, -25.0, 15.0)]


def calibration_study(out: Path, views: int) -> dict:
    result = {}
    for name, (K, D, w, h) in LENSES.items():
        folder = out / "views" / name
        render_views(folder, K, w, h, D, views, seed=2)
        for suffix, extra in (("", []), ("_fix_k3", ["--fix-k3"])):
            calib_file = out / f"{name}{suffix}.yaml"
            start = time.perf_counter()
            if calibrate_cli.main([str(folder), "--board", "9x6", "--square-mm", "30",
                                   "--output", str(calib_file), "--quiet", *extra]) != 0:
                raise RuntimeError(f"calibration of {name} failed")
            calib = read_calibration(calib_file)
            result[name + suffix] = {
                "views": len(calib.views), "rms_px": calib.avg_reprojection_error,
                "seconds": time.perf_counter() - start,
                "intrinsics_relative_error": intrinsics_error(K, calib),
                "intrinsics_std_px": [float(s) for s in calib.intrinsics_std],
                "ray_error_central_px": ray_error_px(K, D, calib, w, h),
                "ray_error_px": ray_error_px(K, D, calib, w, h, fraction=1.0),
                "distortion_field": distortion_field_error(K, D, calib, w, h)}
    return result


def fly(out: Path, seed: int, overrides: list[str]) -> dict:
    """A straight 2 m/s approach from a start drawn from the seed (the rendered camera is
    deterministic: the start is what differs between flights)."""
    rng = np.random.default_rng(seed)
    start = (f"initial.forward_m: {rng.uniform(-4.0, -2.5):.3f}\n"
             f"initial.side_m: {rng.uniform(-1.5, 1.5):.3f}\n"
             f"initial.yaw_deg: {rng.uniform(-15, 15):.1f}")
    args = ["--scenario", "straight_2mps", "--video", "--no-figures", "--quiet", "--output",
            str(out), "--set", f"seed: {seed}", "--set", start]
    for o in overrides:
        args += ["--set", o]
    if simulate.main(args) != 0:
        raise RuntimeError(f"flight {out} failed")
    return json.loads((out / "result.json").read_text())


def estimate(video: Path, calib: Path, out: Path) -> list[dict]:
    if estimate_cli.main([str(video), "--calibration", str(calib), "--output", str(out),
                          "--no-annotated", "--quiet"]) != 0:
        raise RuntimeError(f"estimate on {video} failed")
    return read_rows(out / "poses.csv")


def stats(errors: np.ndarray) -> dict:
    scale = np.array([100, 100, 100, 180 / math.pi])  # cm, cm, cm, deg
    return {"frames": len(errors),
            "median": (np.median(errors, axis=0) * scale).round(2).tolist(),
            "p90": (np.percentile(errors, 90, axis=0) * scale).round(2).tolist()}


def footage_study(out: Path, seeds: int, barrel_file: Path, recovered_file: Path,
                  overrides: list[str] = ()) -> dict:
    K, _, w, h = LENSES["barrel_1280x720"]
    ignored_file = out / "barrel_ignored.yaml"
    recovered = read_calibration(recovered_file)
    write_calibration(ignored_file, CameraCalibration(w, h, recovered.camera_matrix,
                                                      np.zeros(5), 0.0))
    flights = {"pinhole": [], "barrel": []}
    errors = {k: [] for k in ("pinhole_in_loop", "pinhole_offline", "barrel_in_loop",
                              "barrel_true_lens", "barrel_recovered_lens",
                              "barrel_distortion_ignored")}
    for seed in range(seeds):
        run = out / f"flight_pinhole_{seed}"
        result = fly(run, seed, ["duration_s: 15", *overrides])
        flights["pinhole"].append({"seed": seed, "landed": result["landed"],
                                   "error_cm": 100 * (result["landing_error_m"] or math.nan)})
        log = read_rows(run / "log.csv")
        poses = estimate(run / "camera.avi", run / "camera_calibration.yaml", run / "estimate")
        errors["pinhole_offline"].append(errors_against_truth(poses, log))
        errors["pinhole_in_loop"].append(errors_against_truth(poses, log, in_loop=True))

        run = out / f"flight_barrel_{seed}"
        result = fly(run, seed, ["duration_s: 15", f"camera.calibration: {barrel_file}",
                                 *overrides])
        flights["barrel"].append({"seed": seed, "landed": result["landed"],
                                  "error_cm": 100 * (result["landing_error_m"] or math.nan)})
        log = read_rows(run / "log.csv")
        for key, calib in (("barrel_true_lens", barrel_file),
                           ("barrel_recovered_lens", recovered_file),
                           ("barrel_distortion_ignored", ignored_file)):
            poses = estimate(run / "camera.avi", calib, run / key)
            errors[key].append(errors_against_truth(poses, log))
        errors["barrel_in_loop"].append(errors_against_truth(poses, log, in_loop=True))
    return {"flights": flights,
            "errors": {k: stats(np.concatenate(v)) for k, v in errors.items()}}


def tilted_study() -> dict:
    K = np.array([[930.0, 0, 640.0], [0, 930.0, 360.0], [0, 0, 1]])
    renderer = BoardViewRenderer((3, 3), 0.12, K, 1280, 720)
    rows = []
    for level in (False, True):
        s = load_scenario(None, [f"estimator.level_camera: {str(level).lower()}"])
        setup = EstimatorSetup.from_scenario(s, K, np.zeros(5))
        for yaw, pitch, roll in TILTED_DEG:
            R_QC = pnp.rotation_from_yaw_pitch_roll(*np.radians([yaw, pitch, roll]))
            p_QC = -R_QC @ np.array([0.1, -0.05, 3.0])
            image = renderer.render(RigidTransform(RotationMatrix(R_QC), p_QC))
            pose, _ = measure_frame(setup, cv2.cvtColor(image, cv2.COLOR_RGB2GRAY), None,
                                    None)
            row = {"solve": "level (4-DoF)" if level else "6-DoF", "yaw_deg": yaw,
                   "pitch_deg": pitch, "roll_deg": roll, "valid": pose is not None}
            if pose is not None:
                truth = np.array([-p_QC[2], -p_QC[0], -p_QC[1]])
                row["position_error_cm"] = float(100 * np.abs(
                    [pose.fwd, pose.side, pose.vert] - truth).max())
                row["angle_error_deg"] = float(np.degrees(np.abs(np.array(
                    [pose.yaw, pose.pitch, pose.roll]) - np.radians([yaw, pitch, roll]))).max())
                row["reprojection_error_px"] = pose.reprojection_error_px
            rows.append(row)
    flights = []
    for seed in range(1, 6):
        out = Path(tempfile.mkdtemp())
        code = simulate.main(["--scenario", "straight_2mps", "--set", "camera.kind: keypoints",
                              "--set", "estimator.level_camera: false", "--set",
                              f"seed: {seed}", "--no-figures", "--quiet", "--output",
                              str(out)])
        result = json.loads((out / "result.json").read_text()) if code == 0 else {}
        shutil.rmtree(out)
        flights.append({"seed": seed, "landed": bool(result.get("landed")),
                        "surface": result.get("touchdown_surface"),
                        "error_cm": 100 * (result.get("landing_error_m") or math.nan)})
    return {"views": rows, "six_dof_in_loop": flights}


LENS_LABELS = {"pinhole_1280x960": "pinhole 1280 x 960", "barrel_1280x720": "barrel 1280 x 720"}
ESTIMATE_LABELS = {"pinhole_in_loop": "pinhole camera, in the loop",
                   "pinhole_offline": "pinhole camera, offline",
                   "barrel_in_loop": "barrel lens, in the loop",
                   "barrel_true_lens": "barrel lens, offline with the true lens",
                   "barrel_recovered_lens": "barrel lens, offline with the recovered lens",
                   "barrel_distortion_ignored": "barrel lens, offline, distortion ignored"}


def _calibration_rows(calibration: dict) -> list[str]:
    lines = ["| lens | RMS px | fx, fy, cx, cy error % | ray error: central 80 %, whole image "
             "(px) | distortion field error: central 80 %, whole image (px) |",
             "|---|---|---|---|---|"]
    for name, c in calibration.items():
        e, f = c["intrinsics_relative_error"], c["distortion_field"]
        lens = ("... `--fix-k3`" if name.endswith("_fix_k3") else LENS_LABELS.get(name, name))
        share = (f" ({100 * f['max_fraction']:.1f} % of its {f['true_max_px']:.0f} px)"
                 if f["true_max_px"] >= 1 else " (the lens has none)")
        lines.append(f"| {lens} | {c['rms_px']:.3f} | "
                     + ", ".join(f"{100 * e[k]:+.3f}" for k in ("fx", "fy", "cx", "cy"))
                     + f" | {c['ray_error_central_px']:.1f}, {c['ray_error_px']:.1f} | "
                       f"{f['central_max_px']:.2f}, {f['max_px']:.1f}{share} |")
    return lines


def _tilted_rows(views: list[dict]) -> list[str]:
    lines = ["| yaw, pitch, roll (deg) | 6-DoF: position / angle error | the level (4-DoF) "
             "solve |", "|---|---|---|"]

    def solve(r):
        if not r["valid"]:
            return "rejected"
        text = f"{r['position_error_cm']:.1f} cm / {r['angle_error_deg']:.2f} deg"
        if r["position_error_cm"] > 10:
            text = (f"accepted ({r['reprojection_error_px']:.2f} px) and "
                    f"{r['position_error_cm'] / 100:.1f} m off, {r['angle_error_deg']:.0f} deg")
        return text

    free = [r for r in views if r["solve"] == "6-DoF"]
    level = [r for r in views if r["solve"] != "6-DoF"]
    for f, g in zip(free, level):
        lines.append(f"| {f['yaw_deg']:g}, {f['pitch_deg']:g}, {f['roll_deg']:g} | {solve(f)} | "
                     f"{solve(g)} |")
    return lines


def markdown(result: dict) -> str:
    """The page's tables: the calibrations, the footage's errors, the tilted camera."""
    lines = ["Calibration (16 rendered views of a 9 x 6 board of 30 mm):", "",
             *_calibration_rows(result["calibration"]), "",
             "Footage of 2 m/s approaches (median / p90 |error| per frame: fwd, side, vert cm, "
             "yaw deg):", "", "| estimate | frames | median | p90 |", "|---|---|---|---|"]
    for name, s in result["footage"]["errors"].items():
        p90 = s["p90"]
        lines.append(f"| {ESTIMATE_LABELS.get(name, name)} | {s['frames']} | "
                     + ", ".join(f"{v:.2f}" for v in s["median"])
                     + f" | {p90[0]:.1f}, {p90[1]:.1f}, {p90[2]:.2f}, {p90[3]:.1f} |")
    lines += ["", "Landings of those flights: " + "; ".join(
        f"{kind}: " + ", ".join(f"{'yes' if f['landed'] else 'no'} {f['error_cm']:.1f} cm"
                                for f in flights)
        for kind, flights in result["footage"]["flights"].items()), "",
        "A camera that is not level (the paper's cue at 3 m):", "",
        *_tilted_rows(result["tilted"]["views"]), "",
        "The 6-DoF solve in the loop (keypoints, straight 2 m/s): " + ", ".join(
            f"seed {f['seed']} {'landed' if f['landed'] else 'not landed'} ({f['surface']}, "
            f"{f['error_cm']:.1f} cm)" for f in result["tilted"]["six_dof_in_loop"])]
    return "\n".join(lines) + "\n"


def write_figure(errors: dict, path: Path) -> None:
    """Median and 90th-percentile forward and side errors of the offline estimates of the
    recorded flights (cm, log scale): the pinhole footage, and the barrel lens's footage
    through the true lens, the recovered one and none."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    names = [n for n in errors if not n.endswith("in_loop")]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    x = np.arange(len(names))
    for ax, (column, label) in zip(axes, ((0, "forward"), (1, "side"))):
        ax.bar(x - 0.2, [errors[n]["median"][column] for n in names], 0.4, label="median")
        ax.bar(x + 0.2, [errors[n]["p90"][column] for n in names], 0.4, label="90 %")
        ax.set_xticks(x, [n.replace("_", " ") for n in names], rotation=30, ha="right",
                      fontsize=8)
        ax.set_title(f"{label} error, each frame estimated offline")
        ax.set_yscale("log")
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("|error| (cm)")
    axes[0].legend(fontsize=8)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output", type=Path, required=True, metavar="DIR")
    parser.add_argument("--views", type=int, default=16, help="calibration views per lens")
    parser.add_argument("--seeds", type=int, default=4, help="flights per camera")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        help="a scenario override for the flights (YAML, repeatable)")
    args = parser.parse_args(argv)
    out = args.output
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    K, D, w, h = LENSES["barrel_1280x720"]
    write_calibration(out / "barrel_true.yaml", CameraCalibration(w, h, K, D, 0.0))
    result = {"calibration": calibration_study(out, args.views)}
    result["footage"] = footage_study(out, args.seeds, out / "barrel_true.yaml",
                                      out / "barrel_1280x720.yaml", args.overrides)
    result["tilted"] = tilted_study()
    result["seconds"] = time.perf_counter() - start
    (out / "real_footage.json").write_text(json.dumps(result, indent=2))
    text = markdown(result)
    (out / "real_footage.md").write_text(text)
    write_figure(result["footage"]["errors"], out / "footage_errors.png")
    print(text)
    print(f"{result['seconds'] / 60:.1f} min: {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
