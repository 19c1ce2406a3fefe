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

Then the numeric cores, compiled against their NumPy references in the same process
(microseconds a call, median): the level-camera pose solve on the frames' tracked corners
(with the yaw prior; the largest difference between the two poses, mm and mrad), the
moving-window filter's step, and the relative-state filter's predict (``propagate``) and
update (``kalman_update``).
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

from drake_landing.common import paths
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose import pose_filter
from drake_landing.cue_pose.estimator import measure_frame
from drake_landing.estimation import relative_state as rs
from drake_landing.estimation.relative_state_estimator import RelativeStateSetup
from drake_landing.field.footage import OfflineEstimator
from drake_landing.scenario.loading import load_scenario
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


def per_call_us(fn, calls: int = 200) -> float:
    """Median microseconds a call over a few batches of calls."""
    batches = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        batches.append((time.perf_counter() - t0) / calls * 1e6)
    return float(np.median(batches))


def numeric_cores(setup, frames) -> dict:
    """The compiled kernels against their NumPy references, on this run's frames."""
    views = []  # the cue's points as the estimator solves on them (all 25 where seen)
    for grey, prior in frames:
        detection = setup.cue.detect(grey, prior, setup.detector)
        if detection is not None and np.isfinite(detection.corners).all():
            views.append(detection.corners)
    p_Q = setup.corners_Q
    out, worst_mm, worst_mrad = {}, 0.0, 0.0
    fast_us, numpy_us = [], []
    prior = (0.05, math.radians(3.0))  # a tracker's yaw prior
    for uv in views:
        fast = pnp.estimate_pose(setup.K, p_Q, uv, setup.pose, prior)
        ref = pnp.estimate_pose(setup.K, p_Q, uv, setup.pose, prior, reference=True)
        if fast is not None and ref is not None:
            d = np.abs(fast.as_array() - ref.as_array())
            worst_mm, worst_mrad = max(worst_mm, 1e3 * d[:3].max()), max(worst_mrad,
                                                                         1e3 * d[3])
        fast_us.append(per_call_us(lambda uv=uv: pnp.estimate_pose(
            setup.K, p_Q, uv, setup.pose, prior), 20))
        numpy_us.append(per_call_us(lambda uv=uv: pnp.estimate_pose(
            setup.K, p_Q, uv, setup.pose, prior, reference=True), 5))
    out["level_solve"] = {"compiled_us": float(np.median(fast_us)),
                          "numpy_us": float(np.median(numpy_us)), "views": len(views),
                          "max_difference_mm": worst_mm, "max_difference_mrad": worst_mrad}
    params = setup.filter
    state = pose_filter.initial_state(params.window)
    for k in range(params.window):
        state, _ = pose_filter.filter_step(state, np.array([5 - 0.1 * k, 0.2, -0.3, 0.05]),
                                           params, float(k), float(k))
    sample, t = np.array([3.9, 0.21, -0.3, 0.05]), float(params.window)
    out["window_filter_step"] = {
        "compiled_us": per_call_us(lambda: pose_filter.filter_step(state, sample, params, t,
                                                                   t)),
        "numpy_us": per_call_us(lambda: pose_filter.filter_step_numpy(state, sample, params,
                                                                      t, t))}
    kf = RelativeStateSetup.from_scenario(
        load_scenario(paths.scenario_path(paths.DEFAULT_SCENARIO))).kf
    rng = np.random.default_rng(3)
    x = rng.normal(size=rs.N) * 0.5
    A = rng.normal(size=(rs.N, rs.N)) * 0.1
    P, u = A @ A.T + np.eye(rs.N) * 0.01, rng.normal(size=3)
    z = np.array([6.0, 0.3, -0.2, 0.05])
    nu, S, H = rs.innovation(kf, x, P, z, 0.1)[:3]
    out["relative_state_predict"] = {
        "compiled_us": per_call_us(lambda: rs.propagate(kf, x, P, u)),
        "numpy_us": per_call_us(lambda: rs.propagate_numpy(kf, x, P, u))}
    out["relative_state_update"] = {
        "compiled_us": per_call_us(lambda: rs.kalman_update(x, P, nu, S, H)),
        "numpy_us": per_call_us(lambda: rs.kalman_update_numpy(x, P, nu, S, H))}
    return out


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
    cores = numeric_cores(setup, frames)
    print(f"{'numeric core':28s} {'compiled':>9s} {'numpy':>9s}  (us a call, median)")
    for name, r in cores.items():
        print(f"{name:28s} {r['compiled_us']:9.1f} {r['numpy_us']:9.1f}  "
              f"{r['numpy_us'] / r['compiled_us']:.1f}x")
    level = cores["level_solve"]
    print(f"level solve on {level['views']} tracked views: compiled and numpy poses within "
          f"{level['max_difference_mm']:.4f} mm, {level['max_difference_mrad']:.4f} mrad")
    results["numeric_cores"] = cores
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
