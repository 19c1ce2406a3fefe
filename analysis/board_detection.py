"""Where the estimator and `calibrate` find a board, against OpenCV's own detectors, on real
photographs and on hard cases.

    python analysis/board_detection.py --output DIR [--views 20]

The sets (:mod:`drake_landing.studies.hard_views`): OpenCV's 12 calibration photographs
(tests/data/opencv_left: a real lens, 9 x 6 inner corners), the same made dark and noisy
(24: under-exposed to 0.18 and 0.3, sensor noise, JPEG), and rendered views of a lab's
13 x 12 board through a strong barrel lens and through a fisheye (OpenCV's fisheye model,
150 deg across the diagonal), with their true calibrations.

For each set: how many views OpenCV's classic detector (``findChessboardCorners``) and its
sector-based one (``findChessboardCornersSB``) read; ``calibrate``'s views used, its RMS
reprojection error and (rendered) its intrinsics against the truth, beside OpenCV's classic
pipeline (``findChessboardCorners``, ``cornerSubPix`` with an 11 x 11 window,
``calibrateCamera`` or ``cv2.fisheye.calibrate``) on the same photographs; the estimator's
poses (``estimate --no-level-camera --no-filter`` with ``calibrate``'s calibration) with
the board-presence test and without it, the frames the full search reads that the presence
test misses, and (rendered) the median error of the camera-to-board distance.

Writes ``DIR/board_detection.json``, ``DIR/board_detection.md`` (the table of
docs/board_detection.md) and ``DIR/detection_rates.png`` (each set's share of views read by
each detector and by the estimator).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
from pathlib import Path

import cv2
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from drake_landing.camera import camera_model  # noqa: E402
from drake_landing.camera.calibration_file import read_calibration  # noqa: E402
from drake_landing.cli import calibrate as calibrate_cli  # noqa: E402
from drake_landing.cli import estimate as estimate_cli  # noqa: E402
from drake_landing.cues import corner_detection  # noqa: E402
from drake_landing.field.calibration import board_points  # noqa: E402
from drake_landing.field.images import image_files  # noqa: E402
from drake_landing.studies.footage import read_rows  # noqa: E402
from drake_landing.studies.hard_views import ViewSet, build_all  # noqa: E402

REAL_SET = Path(__file__).resolve().parents[1] / "tests" / "data" / "opencv_left"
_CB_FLAGS = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
_SB_FLAGS = cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_EXHAUSTIVE | cv2.CALIB_CB_ACCURACY
_SUBPIX = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.001)


def opencv_detections(views: ViewSet) -> dict:
    """Per image, whether each OpenCV detector reads the whole board; the classic corners
    refined as OpenCV's tutorial does (an 11 x 11 window)."""
    out = {"classic": [], "sb": [], "classic_corners": [], "size": None}
    for f in image_files(views.folder):
        grey = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)
        out["size"] = grey.shape[::-1]
        found, corners = cv2.findChessboardCorners(grey, views.board, flags=_CB_FLAGS)
        out["classic"].append(bool(found))
        if found:
            out["classic_corners"].append(cv2.cornerSubPix(grey, corners, (11, 11), (-1, -1),
                                                           _SUBPIX))
        out["sb"].append(bool(cv2.findChessboardCornersSB(grey, views.board,
                                                          flags=_SB_FLAGS)[0]))
    return out


def classic_pipeline(views: ViewSet, corners: list, size) -> dict:
    """OpenCV's classic calibration of the views its classic detector reads."""
    obj = board_points(views.board, views.square_m)
    if views.lens == "fisheye":
        flags = cv2.fisheye.CALIB_RECOMPUTE_EXTRINSIC | cv2.fisheye.CALIB_FIX_SKEW
        rms, K, D, _, _ = cv2.fisheye.calibrate(
            [obj.reshape(-1, 1, 3).astype(np.float64)] * len(corners),
            [c.reshape(-1, 1, 2).astype(np.float64) for c in corners], size, None, None,
            flags=flags, criteria=(cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 100, 1e-9))
    else:
        rms, K, D, _, _ = cv2.calibrateCamera([obj] * len(corners), corners, size, None, None)
    return {"views": len(corners), "rms_px": float(rms), "K": K.tolist(),
            "distortion": D.ravel().tolist()}


def intrinsics_error(K: np.ndarray, truth: Path | None) -> dict | None:
    """The focal lengths' error (%) and the principal point's (px) against the truth."""
    if truth is None:
        return None
    T = read_calibration(truth).camera_matrix
    return {"focal_pct": float(100 * max(abs(K[0, 0] / T[0, 0] - 1), abs(K[1, 1] / T[1, 1] - 1))),
            "principal_point_px": float(np.hypot(K[0, 2] - T[0, 2], K[1, 2] - T[1, 2]))}


def run_quietly(module, args: list) -> int:
    with contextlib.redirect_stdout(io.StringIO()):
        return module.main([str(a) for a in args])


def estimator_poses(views: ViewSet, calibration: Path, out: Path, presence: bool) -> dict:
    args = [views.folder, "--calibration", calibration, "--board",
            f"{views.board[0]}x{views.board[1]}", "--square-mm", f"{views.square_m * 1000:g}",
            "--no-level-camera", "--no-filter", "--no-annotated", "--quiet", "--output", out]
    if not presence:
        args += ["--set", "estimator.presence_test: false"]
    run_quietly(estimate_cli, args)
    rows = read_rows(out / "poses.csv")
    return {"found": [r["valid"] == "1" for r in rows], "rows": rows}


def distance_error_cm(views: ViewSet, rows: list) -> float | None:
    """The median error of the camera-to-board distance against the rendered truth."""
    truth = views.folder.parent / f"{views.name}_poses.json"
    if not truth.is_file():
        return None
    distances = json.loads(truth.read_text())
    errors = [abs(np.linalg.norm([float(r[c]) for c in ("fwd", "side", "vert")])
                  - distances[r["file"]]) for r in rows if r["valid"] == "1"]
    return 100 * float(np.median(errors)) if errors else None


def presence_misses(views: ViewSet, calibration: Path) -> list[str]:
    """The images whose board the full-frame search reads but the presence test's misses."""
    calib = read_calibration(calibration)
    lens = camera_model.lens_or_none(calib.camera_matrix, calib.distortion_coefficients,
                                     calib.distortion_model)
    with_test = corner_detection.DetectorParams(level_camera=False, lens=lens)
    without = corner_detection.DetectorParams(level_camera=False, lens=lens,
                                              presence_test=False)
    missed = []
    for f in image_files(views.folder):
        grey = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)
        if corner_detection.detect_corners(grey, None, without, views.board) is not None \
                and corner_detection.detect_corners(grey, None, with_test, views.board) is None:
            missed.append(f.name)
    return missed


def study_set(views: ViewSet, out: Path) -> dict:
    opencv = opencv_detections(views)
    calibration = out / f"{views.name}.yaml"
    run_quietly(calibrate_cli, [views.folder, "--board", f"{views.board[0]}x{views.board[1]}",
                                "--square-mm", f"{views.square_m * 1000:g}", "--lens",
                                views.lens, "--output", calibration, "--quiet"])
    ours = read_calibration(calibration)
    classic = classic_pipeline(views, opencv["classic_corners"], opencv["size"])
    with_test = estimator_poses(views, calibration, out / f"{views.name}_poses", True)
    without = estimator_poses(views, calibration, out / f"{views.name}_full", False)
    n = len(opencv["classic"])
    return {
        "set": views.name, "board": list(views.board), "lens": views.lens, "images": n,
        "classic": sum(opencv["classic"]), "sb": sum(opencv["sb"]),
        "either": sum(a or b for a, b in zip(opencv["classic"], opencv["sb"])),
        "calibrate_views": len(ours.views), "calibrate_rms_px": ours.avg_reprojection_error,
        "classic_rms_px": classic["rms_px"], "classic_views": classic["views"],
        "calibrate_intrinsics": intrinsics_error(ours.camera_matrix, views.truth),
        "classic_intrinsics": intrinsics_error(np.asarray(classic["K"]), views.truth),
        "estimate": sum(with_test["found"]), "estimate_full_search": sum(without["found"]),
        "presence_misses": presence_misses(views, calibration),
        "distance_error_cm": distance_error_cm(views, with_test["rows"]),
    }


def markdown(results: list[dict]) -> str:
    lines = ["| set | images | OpenCV classic | OpenCV SB | `calibrate` views | RMS px "
             "(classic pipeline) | focal % / centre px (classic) | `estimate` poses | "
             "without the presence test | presence misses | distance error cm |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    def intr(v):
        return "-" if v is None else f"{v['focal_pct']:.2f} / {v['principal_point_px']:.1f}"

    for r in results:
        dist = "-" if r["distance_error_cm"] is None else f"{r['distance_error_cm']:.2f}"
        lines.append(
            f"| {r['set']} ({r['board'][0]}x{r['board'][1]}, {r['lens']}) | {r['images']} | "
            f"{r['classic']} | {r['sb']} | {r['calibrate_views']} | "
            f"{r['calibrate_rms_px']:.3f} ({r['classic_rms_px']:.3f}) | "
            f"{intr(r['calibrate_intrinsics'])} ({intr(r['classic_intrinsics'])}) | "
            f"{r['estimate']} | {r['estimate_full_search']} | {len(r['presence_misses'])} | "
            f"{dist} |")
    return "\n".join(lines) + "\n"


def figure(results: list[dict], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(8, 3.6))
    names = [r["set"] for r in results]
    x = np.arange(len(results))
    for i, (key, label) in enumerate((("classic", "OpenCV classic"), ("sb", "OpenCV SB"),
                                      ("calibrate_views", "calibrate"),
                                      ("estimate", "estimate"))):
        ax.bar(x + (i - 1.5) * 0.2, [100 * r[key] / r["images"] for r in results], 0.2,
               label=label)
    ax.set_xticks(x, names)
    ax.set_ylabel("views read (%)")
    ax.set_ylim(0, 105)
    ax.legend(loc="lower left", fontsize=8)
    ax.set_title("Boards read on real photographs and hard cases")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", type=Path, required=True)
    parser.add_argument("--views", type=int, default=20, help="rendered views a set")
    args = parser.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    sets = build_all(REAL_SET, args.output / "sets", args.views)
    results = [study_set(views, args.output) for views in sets]
    (args.output / "board_detection.json").write_text(json.dumps(results, indent=2) + "\n")
    table = markdown(results)
    (args.output / "board_detection.md").write_text(table)
    figure(results, args.output / "detection_rates.png")
    print(table)
    return 0


if __name__ == "__main__":
    sys.exit(main())
