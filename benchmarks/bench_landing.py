"""Times one reference landing three ways in one process: where the wall time goes.

    python benchmarks/bench_landing.py [--json FILE] [--markdown FILE] [--profile DIR]
                                       [--only NAME ...]

The reference landing is the shipped straight_8.5mps scenario (15 cm threshold, seed 0),
flown with (a) the default rendered camera at 1280x720 (``rendered_720p``: the realistic
look, the default render window, only the pixels around the tracked cue;
``rendered_720p_full_frame`` renders every frame whole; ``rendered_720p_realistic`` sets the
look explicitly, ``rendered_720p_ideal`` one ray a pixel and no noise), (b) the rendered
camera at 640x360 (``rendered_360p``) and (c) the keypoint camera (``keypoints``). For each
it prints
the real-time factor (simulated s per wall s) and the wall ms per 0.1 s step split into

- ``render``: producing the frame (the RgbdSensor's VTK render, or the keypoint projection),
- ``detection``: ``corner_detection.detect_corners``; ``pose``: ``pnp.estimate_pose``;
  ``filter``: ``pose_filter.filter_step``;
- ``control``: the ScheduledPid and FlightModeSelector updates;
- ``python_overhead``: the rest of the estimator's update (colour conversion, state);
- ``dynamics``: everything else (integrator, UavPlant and Autopilot, geometry, witness
  functions, logging),

and the peak resident memory of that landing. The ``baseline`` is measured in the same run:
the naive per-frame pipeline a first prototype would run (a 720p frame rendered, full-frame
``findChessboardCorners``, ``cornerSubPix``, ``solvePnPRansac`` + ``solvePnP``), so ratios to it
compare across machines. ``--json FILE`` writes ``{"rendered_720p": {...}, "rendered_360p":
{...}, "keypoints": {...}, "baseline": {...}}``, each with ``realtime_factor``,
``ms_per_step`` (per stage) and ``peak_rss_mb``, and ``whole_process_default``: the default
command, ``python -m drake_landing.simulate``, timed as a process from start to exit
(``sim_s``, ``wall_s``, ``realtime_factor``: what a user waits for, imports and figures
included), ``touchdown``: a keypoint landing's wall time with the geometric judge and
with the touchdown's physics (``geometric_s``, ``physics_s``, ``ratio``), and
``gym_steps_per_s``: the Gymnasium environment (keypoints, the PID as its
policy, 20 episodes of the paper's Case 1; ``benchmarks/bench_gym.py`` has the rest).
``--markdown FILE`` writes the tables of docs/performance.md.
``--pytest`` adds ``pytest_s``: the README's test command's wall seconds (about 5 min).
``--profile DIR`` also writes a pyinstrument profile per configuration
(``pip install pyinstrument``).
"""

from __future__ import annotations

import argparse
import functools
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from drake_landing.common import paths
from drake_landing.control.flight_mode_selector import FlightModeSelector
from drake_landing.control.scheduled_pid import ScheduledPid
from drake_landing.cue_pose import pose as pnp
from drake_landing.cue_pose import pose_filter
from drake_landing.cue_pose.estimator import CuePoseEstimator
from drake_landing.cues import corner_detection
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.run import RunOptions, run

REPO = Path(__file__).resolve().parents[1]
STAGES = ("render", "detection", "pose", "filter", "control", "python_overhead", "dynamics")
CONFIGS = {
    # The default camera (camera.realism: realistic).
    "rendered_720p": ["camera.kind: rendered", "camera.width: 1280", "camera.height: 720"],
    "rendered_720p_ideal": ["camera.kind: rendered", "camera.width: 1280",
                            "camera.height: 720", "camera.realism: ideal"],
    "rendered_720p_full_frame": ["camera.kind: rendered", "camera.width: 1280",
                                 "camera.height: 720", "camera.render_window: false"],
    "rendered_360p": ["camera.kind: rendered", "camera.width: 640", "camera.height: 360"],
    "rendered_720p_realistic": ["camera.kind: rendered", "camera.width: 1280",
                                "camera.height: 720", "camera.realism: realistic"],
    "keypoints": ["camera.kind: keypoints"],
}


class StageClock:
    """Wall seconds accumulated per stage by the wrappers :func:`instrument` installs."""

    def __init__(self):
        self.seconds = dict.fromkeys((*STAGES, "estimator_update"), 0.0)

    def timed(self, stage, fn):
        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds[stage] += time.perf_counter() - t0
        return wrapper


def instrument(clock: StageClock):
    """Wraps the estimator's stages and the controllers' updates with timers (before the
    diagram is built: the systems bind their update methods then). Returns an undo."""
    originals = [(corner_detection, "detect_corners"), (pnp, "estimate_pose"),
                 (pose_filter, "filter_step"), (CuePoseEstimator, "_update"),
                 (ScheduledPid, "_update"), (FlightModeSelector, "_update")]
    saved = [(owner, name, getattr(owner, name)) for owner, name in originals]
    corner_detection.detect_corners = clock.timed("detection", corner_detection.detect_corners)
    pnp.estimate_pose = clock.timed("pose", pnp.estimate_pose)
    pose_filter.filter_step = clock.timed("filter", pose_filter.filter_step)
    estimator_update = CuePoseEstimator._update

    def timed_estimator_update(self, context, discrete_state):
        t0 = time.perf_counter()
        self._input.Eval(context)  # renders (or projects) now; the update reads the cache
        t1 = time.perf_counter()
        estimator_update(self, context, discrete_state)
        clock.seconds["render"] += t1 - t0
        clock.seconds["estimator_update"] += time.perf_counter() - t0

    CuePoseEstimator._update = timed_estimator_update
    ScheduledPid._update = clock.timed("control", ScheduledPid._update)
    FlightModeSelector._update = clock.timed("control", FlightModeSelector._update)

    def undo():
        for owner, name, fn in saved:
            setattr(owner, name, fn)
    return undo


def reset_peak_rss() -> bool:
    """Resets the kernel's peak-RSS mark for this process (Linux); False if it cannot."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
        return True
    except OSError:
        return False


def peak_rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def bench_landing(name: str, profile_dir: Path | None = None) -> dict:
    scenario = load_scenario(paths.scenario_path("straight_8.5mps"),
                             [*CONFIGS[name], "landing.threshold_m: 0.15", "seed: 0"])
    clock = StageClock()
    undo = instrument(clock)
    profiler = None
    if profile_dir is not None:
        from pyinstrument import Profiler
        profiler = Profiler(interval=0.002)
    fresh_peak = reset_peak_rss()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            if profiler:
                profiler.start()
            result = run(scenario, RunOptions(output_dir=Path(tmp), figures=False, quiet=True))
            if profiler:
                profiler.stop()
    finally:
        undo()
    steps = result["sim_time_s"] / scenario.outer_loop_period_s
    s = clock.seconds
    s["python_overhead"] = s["estimator_update"] - (s["render"] + s["detection"] + s["pose"]
                                                    + s["filter"])
    s["dynamics"] = result["wall_time_s"] - s["estimator_update"] - s["control"]
    if profiler:
        profile_dir.mkdir(parents=True, exist_ok=True)
        (profile_dir / f"{name}.txt").write_text(profiler.output_text(unicode=False))
        (profile_dir / f"{name}.html").write_text(profiler.output_html())
    return {"realtime_factor": result["realtime_factor"], "landed": result["landed"],
            "sim_time_s": result["sim_time_s"], "wall_time_s": result["wall_time_s"],
            "ms_per_step": {k: 1e3 * s[k] / steps for k in STAGES},
            "ms_per_step_total": 1e3 * result["wall_time_s"] / steps,
            "peak_rss_mb": peak_rss_mb(), "peak_rss_is_this_run": fresh_peak}


def bench_baseline(frames: int = 20) -> dict:
    """The naive per-frame pipeline on 720p frames of the cue 2-10 m ahead: render, full-frame
    findChessboardCorners + cornerSubPix, solvePnPRansac + solvePnP."""
    from drake_landing.studies.vision import CueRenderer
    reset_peak_rss()
    # One ray a pixel, no sensor noise: the prototype's look, whatever the default camera.
    renderer = CueRenderer(overrides=["camera.width: 1280", "camera.height: 720",
                                      "camera.realism: ideal"])
    # The plain detector's 9 inner corners (the cue's leading points).
    K = renderer.setup.K
    obj = renderer.setup.corners_Q[:renderer.setup.cue.n_track_points].reshape(-1, 1, 3)
    seconds = dict.fromkeys(("render", "detection", "pose"), 0.0)
    renderer.render(5.0, 0.2, 0.0, 0.0)  # warm-up (the first render builds the pipeline)
    for k in range(frames):
        fwd = 2.0 + 8.0 * k / max(frames - 1, 1)
        t0 = time.perf_counter()
        grey, _ = renderer.render(fwd, 0.3 * np.sin(k), -0.1, 0.05 * np.cos(k))
        t1 = time.perf_counter()
        found, corners = cv2.findChessboardCorners(
            grey, (3, 3), flags=cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
        if found:
            corners = cv2.cornerSubPix(grey, corners, (5, 5), (-1, -1), (
                cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 1e-3))
        t2 = time.perf_counter()
        if found:
            ok, rvec, tvec, _ = cv2.solvePnPRansac(obj, corners, K, None)
            if ok:
                cv2.solvePnP(obj, corners, K, None, rvec, tvec, useExtrinsicGuess=True)
        t3 = time.perf_counter()
        seconds["render"] += t1 - t0
        seconds["detection"] += t2 - t1
        seconds["pose"] += t3 - t2
    ms = {k: 1e3 * v / frames for k, v in seconds.items()}
    total = sum(ms.values())
    return {"realtime_factor": 100.0 / total, "ms_per_step": ms, "ms_per_step_total": total,
            "peak_rss_mb": peak_rss_mb(), "frames": frames}


def bench_whole_process() -> dict:
    """The default command as a user runs it, timed from the process's start to its exit."""
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "drake_landing.simulate", "--output", out,
                        "--quiet"], check=True, stdout=subprocess.DEVNULL)
        wall = time.perf_counter() - start
        sim = float(json.loads((Path(out) / "result.json").read_text())["sim_time_s"])
    return {"sim_s": sim, "wall_s": wall, "realtime_factor": sim / wall}


def bench_gym(episodes: int = 20) -> float:
    """Environment steps a second, the PID flying (bench_gym.py's ``keypoints_expert``)."""
    from drake_landing.gym import LandingEnv
    env = LandingEnv("straight_0.5mps", ["camera.kind: keypoints"])
    _, info = env.reset(seed=0)
    env.step(info["expert_command"])  # the first step builds the diagram
    steps, start = 0, time.perf_counter()
    for episode in range(episodes):
        _, info = env.reset(seed=0) if episode == 0 else env.reset()
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(info["expert_command"])
            done, steps = terminated or truncated, steps + 1
    return steps / (time.perf_counter() - start)


def bench_touchdown(reps: int = 15) -> dict:
    """The touchdown phase's cost: the keypoint landing of straight_8.5mps flown on one
    built diagram (as a sweep's worker flies it), judged geometrically and with the
    physics judge, alternately; medians of wall seconds a landing and their ratio."""
    from drake_landing.sweeps.monte_carlo import fly
    times = {"geometric": [], "physics": []}
    scenarios = {judge: load_scenario(paths.scenario_path("straight_8.5mps"), [
        "camera.kind: keypoints", f"landing.judge: {judge}", "seed: 0"]) for judge in times}
    for scenario in scenarios.values():
        fly(scenario)  # builds the diagrams (and the touchdown model) once
    for _ in range(reps):
        for judge, scenario in scenarios.items():
            start = time.perf_counter()
            fly(scenario)
            times[judge].append(time.perf_counter() - start)
    geometric, physics = (float(np.median(times[j])) for j in ("geometric", "physics"))
    return {"geometric_s": geometric, "physics_s": physics, "ratio": physics / geometric}


def bench_pytest() -> float:
    """The README's test command (``python -m pytest``) in this checkout, wall seconds."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"],
                   cwd=REPO, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def report(name: str, r: dict, baseline: dict | None) -> str:
    parts = ", ".join(f"{k} {v:.2f}" for k, v in r["ms_per_step"].items())
    ratio = ""
    if baseline is not None and name != "baseline":
        ratio = f"; {r['ms_per_step_total'] / baseline['ms_per_step_total']:.2f}x the baseline"
    return (f"{name:14s} real-time factor {r['realtime_factor']:6.2f}; "
            f"{r['ms_per_step_total']:7.2f} ms/step{ratio}; peak RSS {r['peak_rss_mb']:.0f} MB"
            f"\n{'':14s} ms/step: {parts}")


LABELS = {"baseline": "baseline (naive, per frame, ideal look)",
          "rendered_720p": "rendered 1280x720, the default (realistic) camera",
          "rendered_720p_ideal": "rendered 1280x720, `camera.realism: ideal`",
          "rendered_720p_full_frame": "rendered 1280x720 realistic, every frame whole",
          "rendered_360p": "rendered 640x360 (realistic)",
          "rendered_720p_realistic": "rendered 1280x720, `camera.realism: realistic` set",
          "keypoints": "keypoints"}


def markdown(results: dict) -> str:
    """docs/performance.md's tables: each configuration's stages, the whole process."""
    def ms(r, stage, digits=1):
        v = r["ms_per_step"].get(stage)
        return "-" if not v or v < 0.005 else f"{v:.{digits}f}"

    base = results["baseline"]["ms_per_step_total"]
    lines = ["| configuration | real-time factor | ms / step | x baseline | render | detection "
             "| pose | filter | control | Python glue | dynamics | peak RSS (MB) |",
             "|" + "---|" * 12]
    for name, label in LABELS.items():
        if name in results:
            r = results[name]
            lines.append(f"| {label} | {r['realtime_factor']:.2f} | {r['ms_per_step_total']:.1f}"
                         f" | {r['ms_per_step_total'] / base:.2f} | {ms(r, 'render')} | "
                         f"{ms(r, 'detection')} | {ms(r, 'pose')} | {ms(r, 'filter', 2)} | "
                         f"{ms(r, 'control')} | {ms(r, 'python_overhead')} | "
                         f"{ms(r, 'dynamics')} | {r['peak_rss_mb']:.0f} |")
    w = results["whole_process_default"]
    lines += ["", "| | |", "|---|---|",
              f"| the default command as a whole process (`whole_process_default`) | "
              f"{w['sim_s']:.1f} s simulated in {w['wall_s']:.1f} s of wall time "
              f"({w['realtime_factor']:.2f}x real time) |",
              f"| a keypoint landing on a built diagram, geometric judge / physics judge "
              f"(`touchdown`) | {1e3 * results['touchdown']['geometric_s']:.0f} ms / "
              f"{1e3 * results['touchdown']['physics_s']:.0f} ms "
              f"({100 * (results['touchdown']['ratio'] - 1):+.0f} %) |",
              f"| the Gymnasium environment (`gym_steps_per_s`) | "
              f"{results['gym_steps_per_s']:.0f} steps/s |"]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, help="write the results here")
    parser.add_argument("--markdown", type=Path, metavar="FILE",
                        help="write docs/performance.md's tables here")
    parser.add_argument("--profile", type=Path, metavar="DIR",
                        help="write a pyinstrument profile per configuration here")
    parser.add_argument("--only", nargs="*", choices=list(CONFIGS), default=list(CONFIGS))
    parser.add_argument("--pytest", action="store_true",
                        help="also time the README's test command (pytest_s)")
    args = parser.parse_args(argv)
    results = {"baseline": bench_baseline()}
    print(report("baseline", results["baseline"], None), flush=True)
    for name in args.only:
        results[name] = bench_landing(name, args.profile)
        print(report(name, results[name], results["baseline"]), flush=True)
    results["whole_process_default"] = bench_whole_process()
    w = results["whole_process_default"]
    print(f"{'whole process':14s} the default command: {w['sim_s']:.1f} s simulated in "
          f"{w['wall_s']:.1f} s of wall time (real-time factor {w['realtime_factor']:.2f})",
          flush=True)
    results["touchdown"] = bench_touchdown()
    td = results["touchdown"]
    print(f"{'touchdown':14s} a keypoint landing {1e3 * td['geometric_s']:.0f} ms judged "
          f"geometrically, {1e3 * td['physics_s']:.0f} ms with the touchdown's physics "
          f"({100 * (td['ratio'] - 1):+.0f} %)", flush=True)
    results["gym_steps_per_s"] = bench_gym()
    print(f"{'gym':14s} {results['gym_steps_per_s']:.0f} environment steps/s (keypoints, "
          "the PID as its policy)", flush=True)
    if args.pytest:
        results["pytest_s"] = bench_pytest()
        print(f"{'pytest':14s} python -m pytest: {results['pytest_s']:.0f} s", flush=True)
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    if args.markdown:
        args.markdown.write_text(markdown(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
