"""Many landings at once: a Gymnasium vector environment of LandingEnvs in worker
processes, several to a worker.

Gymnasium's ``AsyncVectorEnv`` runs one environment a process and exchanges every step
with each: on two cores its pipes and wake-ups cost about as much as a landing's step (a
few ms), and two processes flew 1.3 times one. Here each worker steps its share of the
environments in turn and answers once a step for all of them, so the exchange is paid once
per worker, not once per environment.
"""

from __future__ import annotations

import multiprocessing
import os
import traceback

import numpy as np
from gymnasium.vector import VectorEnv
from gymnasium.vector.utils import batch_space
from gymnasium.vector.vector_env import AutoresetMode


def _serve(pipe, count: int, env_kwargs: dict) -> None:
    """A worker: `count` LandingEnvs, stepped in turn, answering once a command."""
    from drake_landing.gym.env import LandingEnv
    try:
        envs = [LandingEnv(**env_kwargs) for _ in range(count)]
        pipe.send(("ready", (envs[0].observation_space, envs[0].action_space,
                             envs[0].metadata, envs[0].render_mode)))
        done = [False] * count
        while True:
            command, data = pipe.recv()
            if command == "reset":
                seeds, options = data
                out = [env.reset(seed=seed, options=options) for env, seed in zip(envs, seeds)]
                done = [False] * count
                pipe.send(("ok", out))
            elif command == "step":
                out = []
                for k, (env, action) in enumerate(zip(envs, data)):
                    if done[k]:  # Gymnasium's next-step autoreset
                        obs, info = env.reset()
                        out.append((obs, 0.0, False, False, info))
                        done[k] = False
                    else:
                        obs, reward, terminated, truncated, info = env.step(action)
                        done[k] = terminated or truncated
                        out.append((obs, reward, terminated, truncated, info))
                pipe.send(("ok", out))
            elif command == "render":
                pipe.send(("ok", [env.render() for env in envs]))
            elif command == "close":
                for env in envs:
                    env.close()
                pipe.send(("ok", None))
                return
    except Exception:  # the message reaches the caller, not a silent dead worker
        pipe.send(("error", traceback.format_exc()))


class LandingVectorEnv(VectorEnv):
    """``num_envs`` :class:`~drake_landing.gym.env.LandingEnv` s (each built from
    ``env_kwargs``: scenario, overrides, obs, ...) in ``workers`` processes (default: one
    a core), stepped in lockstep; Gymnasium's next-step autoreset (the step after an
    episode ends resets that environment: reward 0, not done). ``reset(seed=s)`` seeds
    environment i with s + i, as Gymnasium's vector environments do; a LandingEnv seeded s
    flies the Monte-Carlo sweep of seed s, each later reset its next run.
    ``gymnasium.make_vec("drake_landing/Landing-v0", num_envs=n,
    vectorization_mode="vector_entry_point", ...)`` builds one."""

    def __init__(self, num_envs: int = 2, *, workers: int | None = None,
                 context: str = "spawn", **env_kwargs):
        if not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1 (got {num_envs!r})")
        workers = min(num_envs, workers or os.cpu_count() or 1)
        if workers < 1:
            raise ValueError(f"workers must be >= 1 (got {workers!r})")
        self.num_envs = num_envs
        shares = [num_envs // workers + (i < num_envs % workers) for i in range(workers)]
        ctx = multiprocessing.get_context(context)
        self._pipes, self._processes, self._shares = [], [], shares
        for count in shares:
            parent, child = ctx.Pipe()
            process = ctx.Process(target=_serve, args=(child, count, env_kwargs), daemon=True)
            process.start()
            child.close()
            self._pipes.append(parent)
            self._processes.append(process)
        spaces = [self._receive(pipe) for pipe in self._pipes][0]
        self.single_observation_space, self.single_action_space, metadata, \
            self.render_mode = spaces
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.metadata = {**metadata, "autoreset_mode": AutoresetMode.NEXT_STEP}
        self.closed = False

    def _receive(self, pipe):
        try:
            status, data = pipe.recv()
        except EOFError:
            status, data = "error", "the worker process exited (with spawn, a script that "\
                "builds the environment needs an `if __name__ == \"__main__\":` guard)"
        if status == "error":
            self.close(terminate=True)
            raise RuntimeError(f"a LandingVectorEnv worker failed:\n{data}")
        return data

    def _gather(self) -> list:
        return [item for pipe in self._pipes for item in self._receive(pipe)]

    def _split(self, items) -> list[list]:
        out, start = [], 0
        for count in self._shares:
            out.append(list(items[start:start + count]))
            start += count
        return out

    def reset(self, *, seed: int | list | None = None, options: dict | None = None):
        if seed is None or isinstance(seed, (int, np.integer)):
            seeds = [None if seed is None else int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"{len(seeds)} seeds for {self.num_envs} environments")
        for pipe, part in zip(self._pipes, self._split(seeds)):
            pipe.send(("reset", (part, options)))
        results = self._gather()
        infos: dict = {}
        for i, (_, info) in enumerate(results):
            infos = self._add_info(infos, info, i)
        return np.stack([obs for obs, _ in results]), infos

    def step(self, actions):
        actions = np.asarray(actions)
        if actions.shape != self.action_space.shape:
            raise ValueError(f"actions must have the shape {self.action_space.shape} (got "
                             f"{actions.shape})")
        for pipe, part in zip(self._pipes, self._split(actions)):
            pipe.send(("step", part))
        results = self._gather()
        infos: dict = {}
        for i, result in enumerate(results):
            infos = self._add_info(infos, result[4], i)
        return (np.stack([r[0] for r in results]),
                np.array([r[1] for r in results], float),
                np.array([r[2] for r in results], bool),
                np.array([r[3] for r in results], bool), infos)

    def render(self):
        for pipe in self._pipes:
            pipe.send(("render", None))
        return self._gather()

    def close(self, *, terminate: bool = False, **kwargs):
        if getattr(self, "closed", True):
            return
        self.closed = True
        for pipe, process in zip(self._pipes, self._processes):
            if not terminate and process.is_alive():
                try:
                    pipe.send(("close", None))
                    pipe.recv()
                except (BrokenPipeError, EOFError):
                    pass
            process.join(timeout=5)
            if process.is_alive():
                process.terminate()
            pipe.close()


def make_vec(num_envs: int = 2, **kwargs) -> LandingVectorEnv:
    """A :class:`LandingVectorEnv` of num_envs environments (kwargs: ``workers`` and the
    LandingEnv's own)."""
    return LandingVectorEnv(num_envs, **kwargs)


__all__ = ["LandingVectorEnv", "make_vec"]
