"""The vector environment: several LandingEnvs a worker process, each flying what a
LandingEnv of its seed flies, Gymnasium's next-step autoreset, and one-line errors."""

import gymnasium
import numpy as np
import pytest

import drake_landing.gym  # noqa: F401  (registers drake_landing/Landing-v0)
from drake_landing.gym import LandingEnv, LandingVectorEnv, make_vec

KEYPOINTS = ["camera.kind: keypoints"]
KWARGS = {"scenario": "straight_0.5mps", "overrides": KEYPOINTS}


def _single_episode(seed: int) -> tuple[list, list]:
    """(observations, rewards) of one LandingEnv episode of that seed, flown by the PID."""
    env = LandingEnv(**KWARGS)
    obs, info = env.reset(seed=seed)
    observations, rewards = [obs], []
    while True:
        obs, reward, terminated, truncated, info = env.step(info["expert_command"])
        observations.append(obs)
        rewards.append(reward)
        if terminated or truncated:
            return observations, rewards


@pytest.mark.slow
def test_each_environment_flies_the_landing_env_of_its_seed_then_resets():
    """Three environments on two workers: environment i of reset(seed=5) is LandingEnv's
    reset(seed=5 + i), step for step; the step after its episode ends starts its next."""
    envs = make_vec(3, workers=2, **KWARGS)
    try:
        assert envs.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
        assert envs.observation_space.shape == (3, *envs.single_observation_space.shape)
        obs, info = envs.reset(seed=5)
        singles = [_single_episode(5 + i) for i in range(3)]
        for i in range(3):
            np.testing.assert_array_equal(obs[i], singles[i][0][0])
        ended = [None] * 3
        for k in range(1, 400):
            obs, rewards, terminated, truncated, info = envs.step(info["expert_command"])
            for i in range(3):
                if ended[i] is None:
                    np.testing.assert_array_equal(obs[i], singles[i][0][k])
                    assert rewards[i] == pytest.approx(singles[i][1][k - 1], abs=1e-12)
                    if terminated[i] or truncated[i]:
                        ended[i] = k
                        assert info["landed"][i] and info["_landed"][i]
                elif ended[i] == k - 1:  # the reset step: no reward, not done, a new start
                    assert rewards[i] == 0.0 and not terminated[i] and not truncated[i]
                    assert info["run"][i] == 1 and info["sweep_seed"][i] == 5 + i
            if all(e is not None and e < k for e in ended):
                break
        assert all(e is not None for e in ended)
    finally:
        envs.close()


@pytest.mark.slow
def test_gymnasium_makes_it_from_the_registry():
    envs = gymnasium.make_vec("drake_landing/Landing-v0", num_envs=2,
                              vectorization_mode="vector_entry_point", **KWARGS)
    try:
        assert isinstance(envs.unwrapped, LandingVectorEnv) and envs.num_envs == 2
        obs, info = envs.reset(seed=0)
        assert obs.shape == (2, *envs.single_observation_space.shape)
        assert obs in envs.observation_space
    finally:
        envs.close()


@pytest.mark.slow
def test_bad_input_is_one_clear_error():
    with pytest.raises(ValueError, match="num_envs must be an integer >= 1"):
        LandingVectorEnv(0, **KWARGS)
    with pytest.raises(RuntimeError, match="a LandingVectorEnv worker failed"):
        LandingVectorEnv(1, scenario="straight_0.5mps", overrides=["camera.kind: fisheye"])
    envs = make_vec(1, **KWARGS)
    try:
        envs.reset(seed=0)
        with pytest.raises(ValueError, match="actions must have the shape"):
            envs.step(np.zeros(4))
        with pytest.raises(ValueError, match="2 seeds for 1 environments"):
            envs.reset(seed=[1, 2])
    finally:
        envs.close()
