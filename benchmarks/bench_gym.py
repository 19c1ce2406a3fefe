"""The Gymnasium environment's throughput and memory, against the plain simulator.

    python benchmarks/bench_gym.py [--episodes 500] [--baseline-runs 20] [--rendered-steps 100]
                                   [--vector-steps 400] [--json FILE] [--markdown FILE]

Keypoint camera, the shipped straight_0.5mps scenario (the paper's Case 1) with the
Monte-Carlo draws of ``reset(seed=0)`` and the sweep's next runs: ``--episodes`` episodes
flown by the PID as a policy (``info["expert_command"]``) in one process, reusing one diagram.
It prints the environment's steps per second (policy and reward included), that of its
first ``--baseline-runs`` episodes and of the same runs flown by ``simulate``'s code path
in the same process (a diagram built per run: the baseline), their ratio, a random
policy's steps per second, and the resident set size after each fiftieth episode with the
growth per episode fitted over the second half.
The rendered camera (640x360, the realistic look; ``obs: estimate`` and ``obs: image``) is
timed over ``--rendered-steps`` steps. The vector environments (keypoints, the PID as a
policy, ``--vector-steps`` steps each after 20 to warm up): ``make_vec`` with one
environment in one worker process (the baseline: the same exchange per step), then 2, 4 and
8 environments on 2 workers, and Gymnasium's ``AsyncVectorEnv`` with one process an
environment; each as environment steps per second and its ratio to the baseline.
``--json FILE`` writes the figures, ``--markdown FILE`` the table of docs/gymnasium.md.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from drake_landing.common import paths
from drake_landing.gym import LandingEnv
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.run import RunOptions, run
from drake_landing.sweeps.monte_carlo import run_scenario

SCENARIO = "straight_0.5mps"
KEYPOINTS = ["camera.kind: keypoints"]


def rss_mb() -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def expert_episodes(env: LandingEnv, episodes: int, every: int = 50) -> dict:
    steps, rss, wall, per_episode = 0, [], 0.0, []
    for episode in range(episodes):
        start = time.perf_counter()
        _, info = env.reset(seed=0) if episode == 0 else env.reset()
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(info["expert_command"])
            done = terminated or truncated
            steps += 1
        per_episode.append((steps, time.perf_counter() - start))
        wall += per_episode[-1][1]
        if (episode + 1) % every == 0:
            rss.append((episode + 1, rss_mb()))
    half = [r for r in rss if r[0] > episodes / 2]
    growth = float(np.polyfit(*zip(*half), 1)[0]) if len(half) >= 2 else float("nan")
    return {"episodes": episodes, "steps": steps, "steps_per_s": steps / wall,
            "rss_mb": rss, "rss_growth_mb_per_episode": growth, "per_episode": per_episode}


def simulate_baseline(runs: int) -> dict:
    """The same draws flown by simulate's run(), one diagram built per run."""
    base = load_scenario(paths.scenario_path(SCENARIO), KEYPOINTS)
    steps, wall = 0, 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(runs):
            scenario = run_scenario(base, 0, i)
            start = time.perf_counter()
            result = run(scenario, RunOptions(output_dir=Path(tmp), figures=False, quiet=True))
            wall += time.perf_counter() - start
            steps += int(np.ceil(result["sim_time_s"] / scenario.outer_loop_period_s - 1e-9))
    return {"runs": runs, "steps": steps, "steps_per_s": steps / wall}


def random_steps(env: LandingEnv, steps: int) -> float:
    env.action_space.seed(0)
    env.reset(seed=1)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - start)


def rendered_steps(obs: str, steps: int) -> float:
    env = LandingEnv(SCENARIO, ["camera.width: 640", "camera.height: 360"], obs=obs)
    _, info = env.reset(seed=0)
    start, n = time.perf_counter(), 0
    while n < steps:
        _, _, terminated, truncated, info = env.step(info["expert_command"])
        n += 1
        if terminated or truncated:
            _, info = env.reset()
    return n / (time.perf_counter() - start)


def vector_steps_per_s(envs, steps: int) -> float:
    """Environment steps a second of a vector environment flown by the PID."""
    _, info = envs.reset(seed=0)
    action = np.asarray(info["expert_command"])
    for k in range(20 + steps):
        if k == 20:
            start = time.perf_counter()
        _, _, _, _, info = envs.step(action)
        action = np.asarray(info["expert_command"])
    rate = envs.num_envs * steps / (time.perf_counter() - start)
    envs.close()
    return rate


def vector_scaling(steps: int) -> dict:
    import gymnasium

    from drake_landing.gym import make_vec
    kwargs = {"scenario": SCENARIO, "overrides": KEYPOINTS}
    one = vector_steps_per_s(make_vec(1, workers=1, **kwargs), steps)
    out = {"one_env_one_worker_steps_per_s": one}
    for n in (2, 4, 8):
        rate = vector_steps_per_s(make_vec(n, workers=2, **kwargs), steps)
        out[f"make_vec_{n}_envs_2_workers"] = {"steps_per_s": rate, "x_one": rate / one}
    rate = vector_steps_per_s(gymnasium.vector.AsyncVectorEnv(
        [lambda: LandingEnv(**kwargs)] * 2), steps)
    out["async_vector_env_2"] = {"steps_per_s": rate, "x_one": rate / one}
    return out


def markdown(out: dict) -> str:
    """docs/gymnasium.md's table of the figures."""
    expert, base = out["keypoints_expert"], out["simulate_baseline"]
    rss = expert["rss_mb"]
    lines = ["| | |", "|---|---|",
             f"| keypoints, the PID as a policy | {expert['steps_per_s']:.0f} steps/s over "
             f"{expert['episodes']} episodes ({expert['steps']:,} steps) |",
             f"| the first {base['runs']} episodes, and the same {base['runs']} runs flown by "
             f"`simulate`'s code (a diagram built per run) | "
             f"{out['env_same_runs_steps_per_s']:.0f} and {base['steps_per_s']:.0f} steps/s: "
             f"{out['env_over_simulate']:.2f}x |",
             f"| keypoints, a random policy | {out['keypoints_random_steps_per_s']:.0f} "
             "steps/s |",
             f"| resident memory over {expert['episodes']} episodes | {rss[0][1]:.0f} MB after "
             f"{rss[0][0]}, {rss[-1][1]:.0f} MB after {rss[-1][0]}: "
             f"{expert['rss_growth_mb_per_episode']:+.3f} MB an episode |"]
    for obs in ("estimate", "image"):
        key = f"rendered_360p_{obs}_steps_per_s"
        if key in out:
            lines.append(f"| rendered 640x360, realistic, `obs=\"{obs}\"` | {out[key]:.1f} "
                         "steps/s |")
    v = out.get("vector")
    if v:
        many = {k: r for k, r in v.items() if k.startswith("make_vec_")}
        counts = ", ".join(k.split("_")[2] for k in many)
        lines += [f"| `make_vec(1, workers=1)`: one environment in a worker process (the "
                  f"baseline) | {v['one_env_one_worker_steps_per_s']:.0f} steps/s |",
                  f"| `make_vec(n, workers=2)`, n = {counts} | "
                  + ", ".join(f"{r['steps_per_s']:.0f}" for r in many.values()) + " steps/s: "
                  + ", ".join(f"{r['x_one']:.2f}x" for r in many.values()) + " |",
                  f"| Gymnasium's `AsyncVectorEnv`, 2 processes | "
                  f"{v['async_vector_env_2']['steps_per_s']:.0f} steps/s: "
                  f"{v['async_vector_env_2']['x_one']:.2f}x |"]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--baseline-runs", type=int, default=20)
    parser.add_argument("--rendered-steps", type=int, default=100)
    parser.add_argument("--vector-steps", type=int, default=400)
    parser.add_argument("--json", type=Path)
    parser.add_argument("--markdown", type=Path, metavar="FILE")
    args = parser.parse_args(argv)
    env = LandingEnv(SCENARIO, KEYPOINTS)
    baseline = simulate_baseline(args.baseline_runs)
    expert = expert_episodes(env, args.episodes)
    # The same runs both ways: the baseline's are the environment's first episodes.
    first = expert.pop("per_episode")[:args.baseline_runs]
    same_runs = first[-1][0] / sum(t for _, t in first)
    out = {"keypoints_expert": expert, "simulate_baseline": baseline,
           "env_same_runs_steps_per_s": same_runs,
           "env_over_simulate": same_runs / baseline["steps_per_s"],
           "keypoints_random_steps_per_s": random_steps(env, 2000),
           "diagrams_built": len(env._built)}
    if args.rendered_steps:
        out["rendered_360p_estimate_steps_per_s"] = rendered_steps("estimate",
                                                                   args.rendered_steps)
        out["rendered_360p_image_steps_per_s"] = rendered_steps("image", args.rendered_steps)
    print(f"keypoints, the PID as a policy: {expert['steps_per_s']:.0f} steps/s over "
          f"{expert['episodes']} episodes ({expert['steps']} steps); on the first "
          f"{baseline['runs']} {same_runs:.0f} steps/s, simulate's path on the same runs "
          f"{baseline['steps_per_s']:.0f} ({out['env_over_simulate']:.2f}x)")
    print(f"keypoints, a random policy: {out['keypoints_random_steps_per_s']:.0f} steps/s")
    print("RSS (MB) by episode: " + ", ".join(f"{e}: {m:.0f}" for e, m in expert["rss_mb"])
          + f"; growth {expert['rss_growth_mb_per_episode']:+.3f} MB/episode over the "
          "second half")
    for key in ("rendered_360p_estimate_steps_per_s", "rendered_360p_image_steps_per_s"):
        if key in out:
            print(f"{key}: {out[key]:.1f}")
    if args.vector_steps:
        out["vector"] = vector_scaling(args.vector_steps)
        v = out["vector"]
        print(f"vector: one env in one worker {v['one_env_one_worker_steps_per_s']:.0f} steps/s; "
              + "; ".join(f"{k} {r['steps_per_s']:.0f} ({r['x_one']:.2f}x)"
                          for k, r in v.items() if isinstance(r, dict)))
    if args.json:
        args.json.write_text(json.dumps(out, indent=2) + "\n")
    if args.markdown:
        args.markdown.write_text(markdown(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
