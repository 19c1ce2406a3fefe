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

Then the numeric cores, each compiled kernel against its own source run by the interpreter
in the same process (microseconds a call, median): the level-camera pose solve on the
frames' tracked corners (with the yaw prior; on how many views the two poses differ), the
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

from drake_landing.common import compiled, paths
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


def _kernels(name: str):
    """A kernel compiled, and its source run by the interpreter (the baseline)."""
    return compiled.load(name), compiled.load_source(name, name + "__bench_source")


def numeric_cores(setup, frames) -> dict:
    """The compiled kernels against their own sources run by the interpreter, on this run's
    frames: what the compiler buys, on the same code."""
    views = []  # the cue's points as the estimator solves on them (all 25 where seen)
    for grey, prior in frames:
        detection = setup.cue.detect(grey, prior, setup.detector)
        if detection is not None and np.isfinite(detection.corners).all():
            views.append(np.ascontiguousarray(detection.corners, float))
    p_Q = np.ascontiguousarray(setup.corners_Q, float)
    K = setup.K
    f = np.array([K[0, 0], K[1, 1], K[0, 2], K[1, 2]])
    prior_yaw, weight = 0.05, setup.estimator.corner_noise_px / math.radians(3.0)  # tracking
    kernels = _kernels("drake_landing.cue_pose.pose_kernel")
    timings, differs = ([], []), 0
    for uv in views:
        outs = []
        for kernel, us in zip(kernels, timings):
            out = np.empty(7)
            us.append(per_call_us(lambda k=kernel, o=out, uv=uv: k.solve_level(
                f, p_Q, uv, True, prior_yaw, weight, o), 20 if kernel is kernels[0] else 2))
            outs.append(out)
        differs += not np.array_equal(*outs)
    out = {"level_solve": {"compiled_us": float(np.median(timings[0])),
                           "source_us": float(np.median(timings[1])), "views": len(views),
                           "views_differing": differs}}
    params = setup.estimator
    state = pose_filter.initial_state(params.filter_window)
    for k in range(params.filter_window):
        state, _ = pose_filter.filter_step(state, np.array([5 - 0.1 * k, 0.2, -0.3, 0.05]),
                                           params, float(k), float(k))
    sample, t = np.array([3.9, 0.21, -0.3, 0.05]), float(params.filter_window)
    bands = pose_filter.bands(params)
    new_state, result = np.empty_like(state), np.empty(2 * pose_filter.N_QUANTITIES + 1)
    out["window_filter_step"] = _compiled_and_source(
        "drake_landing.cue_pose.filter_kernel", lambda k: k.filter_step(
            state, sample, params.filter_window, bands, params.filter_trend,
            params.filter_trend_degree, params.max_filter_rejections, t, t, new_state,
            result))
    kf = RelativeStateSetup.from_scenario(
        load_scenario(paths.scenario_path(paths.DEFAULT_SCENARIO))).kf
    rng = np.random.default_rng(3)
    x = rng.normal(size=rs.N) * 0.5
    A = rng.normal(size=(rs.N, rs.N)) * 0.1
    P, u = A @ A.T + np.eye(rs.N) * 0.01, rng.normal(size=3)
    nu, S, H = rs.innovation(kf, x, P, np.array([6.0, 0.3, -0.2, 0.05]), 0.1)[:3]
    packed, x_out, P_out = rs.kernel_params(kf), np.empty(rs.N), np.empty((rs.N, rs.N))
    work = np.empty((3 * rs.N + 8, rs.N))
    out["relative_state_predict"] = _compiled_and_source(
        "drake_landing.estimation.relative_state_kernel",
        lambda k: k.propagate(packed, x, P, u, x_out, P_out, work))
    out["relative_state_update"] = _compiled_and_source(
        "drake_landing.estimation.relative_state_kernel",
        lambda k: k.kalman_update(x, P, nu, S, H, 4, x_out, P_out, work))
    return out


def _compiled_and_source(name: str, call) -> dict:
    """Microseconds a call of one kernel function, compiled and as source."""
    fast, source = _kernels(name)
    return {"compiled_us": per_call_us(lambda: call(fast)),
            "source_us": per_call_us(lambda: call(source), 20)}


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
    print(f"{'numeric core':28s} {'compiled':>9s} {'source':>9s}  (us a call, median)")
    for name, r in cores.items():
        r["ratio"] = r["source_us"] / r["compiled_us"]
        print(f"{name:28s} {r['compiled_us']:9.1f} {r['source_us']:9.1f}  {r['ratio']:.1f}x")
    level = cores["level_solve"]
    print(f"level solve on {level['views']} tracked views: compiled and source poses differ "
          f"on {level['views_differing']}")
    results["numeric_cores"] = cores
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
