"""Times the cue pose estimator alone on a fixed set of rendered 1280x720 frames.

    python benchmarks/bench_estimator.py [--frames 90] [--json FILE]

Three ways over the same frames, in one process: the naive baseline (full-frame
findChessboardCorners, cornerSubPix, solvePnPRansac + solvePnP, as a first prototype would
do), the estimator's full-frame search (no track), and its crop path (seeded with the box of
the corners seen from 5 % further away, as while tracking). Also frames with no cue in view
(the camera turned away), where a full-frame search costs the most; the crop path with a
lens's distortion removed from the points; and the offline estimator
(``python -m drake_landing.estimate``'s ``OfflineEstimator``: colour conversion and the
CuePoseEstimator's update, tracking) over a rendered straight approach, 12 m to 2 m. Prints
median, 95th percentile and maximum ms per frame, and each median as a ratio of the
baseline's.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from drake_landing.perception.cue_pose_estimator import measure_frame
from drake_landing.perception.footage import OfflineEstimator
from drake_landing.studies.vision import CueRenderer, sample_poses


def naive(setup, grey):
    found, corners = cv2.findChessboardCorners(grey, (3, 3), flags=cv2.CALIB_CB_ADAPTIVE_THRESH
                                               | cv2.CALIB_CB_NORMALIZE_IMAGE)
    if not found:
        return None
    corners = cv2.cornerSubPix(grey, corners, (5, 5), (-1, -1),
                               (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 1e-3))
    # The plain detector's 9 inner corners (the cue's leading points).
    obj = setup.corners_Q[:setup.cue.n_track_points].reshape(-1, 1, 3)
    ok, rvec, tvec, _ = cv2.solvePnPRansac(obj, corners, setup.K, None)
    if not ok:
        return None
    return cv2.solvePnP(obj, corners, setup.K, None, rvec, tvec, useExtrinsicGuess=True)


def time_ms(fn, repeats=3):
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best * 1e3


def summary(ms):
    ms = np.asarray(ms)
    return {"median_ms": float(np.median(ms)), "p95_ms": float(np.percentile(ms, 95)),
            "max_ms": float(ms.max()), "n": int(len(ms))}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=90)
    parser.add_argument("--json", type=Path)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args(argv)
    renderer = CueRenderer(overrides=args.overrides)
    setup = renderer.setup
    rng = np.random.default_rng(1)
    frames = []
    for pose in sample_poses(renderer, args.frames, rng):
        grey, truth = renderer.render(*pose)
        prior = renderer.tracking_box(np.array([pose[0] * 1.05, *pose[1:]]))
        frames.append((grey, prior))
    empty = [renderer.render(5.0, 0.0, 0.0, math.radians(a))[0] for a in (120, 150, 180, -150)]

    lens = dataclasses.replace(setup, distortion=np.array([-0.2, 0.05, 0.0, 0.0, 0.0]))
    approach = []
    for fwd in np.linspace(12.0, 2.0, 60):
        rgba_grey, _ = renderer.render(fwd, 0.3, -0.1, 0.05)
        approach.append(cv2.cvtColor(rgba_grey, cv2.COLOR_GRAY2BGR))
    offline = OfflineEstimator(setup)
    offline_ms = []
    for bgr in approach:  # a sequence: one pass, each frame's update after the last
        t0 = time.perf_counter()
        offline.step(bgr)
        offline_ms.append((time.perf_counter() - t0) * 1e3)

    results = {
        "baseline_naive_full_frame": summary([time_ms(lambda g=g: naive(setup, g))
                                              for g, _ in frames]),
        "full_frame": summary([time_ms(lambda g=g: measure_frame(setup, g, None, None))
                               for g, _ in frames]),
        "crop_tracking": summary([time_ms(lambda g=g, p=p: measure_frame(setup, g, None, p))
                                  for g, p in frames]),
        "no_cue_full_frame": summary([time_ms(lambda g=g: measure_frame(setup, g, None, None))
                                      for g in empty]),
        "crop_tracking_undistorted": summary([time_ms(lambda g=g, p=p: measure_frame(
            lens, g, None, p)) for g, p in frames]),
        "offline_estimator_approach": summary(offline_ms),
    }
    base = results["baseline_naive_full_frame"]["median_ms"]
    cam = renderer.scenario.camera
    print(f"estimator, {cam.width}x{cam.height}, supersample {cam.supersample}, "
          f"{len(frames)} frames (best of 3 per frame)")
    print(f"{'path':28s} {'median':>8s} {'p95':>8s} {'max':>8s}  ratio to baseline")
    for name, r in results.items():
        results[name]["ratio_to_baseline"] = r["median_ms"] / base
        print(f"{name:28s} {r['median_ms']:8.2f} {r['p95_ms']:8.2f} {r['max_ms']:8.2f}  "
              f"{r['median_ms'] / base:.2f}")
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
