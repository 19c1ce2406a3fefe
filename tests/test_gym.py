"""The Gymnasium environment: Gymnasium's own checker, the PID flown as a policy against
simulate and monte_carlo, seeded resets, the action's authority with and without the
flight mode selector, and one-line errors."""

import math
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import drake_landing.gym  # noqa: F401  (registers drake_landing/Landing-v0)
from drake_landing.common import paths
from drake_landing.common.settings import ConfigError
from drake_landing.gym import LandingEnv, RewardConfig
from drake_landing.gym.observations import ESTIMATE_FIELDS, ESTIMATE_SIZE
from drake_landing.gym.rewards import StepOutcome, step_reward
from drake_landing.scenario.loading import load_scenario
from drake_landing.sim.run import run_landing
from drake_landing.sweeps.monte_carlo import run_config, simulate_one

KEYPOINTS = ["camera.kind: keypoints"]
SMALL_RENDER = ["camera.kind: rendered", "camera.width: 640", "camera.height: 360"]


def _checker_warnings(**kwargs) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gymnasium.make("drake_landing/Landing-v0", render_mode="rgb_array", **kwargs)
        check_env(env.unwrapped)
        env.close()
    return [str(w.message) for w in caught]


@pytest.mark.parametrize("obs,overrides", [
    ("estimate", KEYPOINTS),
    ("image", ["camera.width: 320", "camera.height: 180"]),  # the realistic rendered camera
])
@pytest.mark.slow
def test_gymnasiums_checker_passes_without_a_warning(obs, overrides):
    assert _checker_warnings(scenario="straight_0.5mps", overrides=overrides, obs=obs) == []


def test_the_checker_would_see_a_percent_action_box():
    # The negative control: the checker does report what it dislikes (why -1..1 is default).
    found = _checker_warnings(scenario="straight_0.5mps", overrides=KEYPOINTS,
                              action_units="percent")
    assert any("normalized" in w for w in found), found


def _fly_expert(env, **reset):
    obs, info = env.reset(**reset)
    total, steps = 0.0, 0
    while True:
        obs, reward, terminated, truncated, info = env.step(info["expert_command"])
        assert obs in env.observation_space
        total += reward
        steps += 1
        if terminated or truncated:
            return info, total, steps


@pytest.mark.parametrize("overrides,supervised", [
    (KEYPOINTS, True), (SMALL_RENDER, True),
    (KEYPOINTS, False),  # the expert is then the selector's command, flown unsupervised
])
@pytest.mark.slow
def test_the_pid_as_a_policy_lands_case_1_as_simulate_does(tmp_path, overrides, supervised):
    scenario = load_scenario(paths.scenario_path("straight_0.5mps"), overrides)
    expected = run_landing(scenario, tmp_path, figures=False, quiet=True)
    env = LandingEnv("straight_0.5mps", overrides, action_units="percent",
                     supervised=supervised)
    info, total, steps = _fly_expert(env, options={"draw": False})
    assert info["landed"] and expected["landed"]
    assert info["touchdown_surface"] == "pad"
    for key in ("landing_error_forward_m", "landing_error_side_m"):
        assert abs(info[key] - expected[key]) < 1e-3, key
    assert info["sim_time_s"] == pytest.approx(expected["sim_time_s"], abs=1e-6)
    assert steps == math.ceil(expected["sim_time_s"] / 0.1 - 1e-9)
    assert set(expected) - set(info) == set()  # result.json's fields, every one
    assert info["modes"] == expected["modes"]
    assert total > 100.0  # the landing's term, and the 3.3 m closed on the pad


def test_a_seeded_episode_is_the_sweeps_run_of_that_seed():
    scenario = load_scenario(paths.scenario_path("circle_1mps"), KEYPOINTS)
    env = LandingEnv(scenario)
    for seed, run in [(7, 0), (7, 3)]:
        info, _, _ = _fly_expert(env, seed=seed, options={"run": run})
        row = simulate_one(run, run_config(scenario, seed, run))
        assert info["run_seed"] == row["seed"]
        assert info["scenario"]["initial"]["forward_m"] == row["initial_forward_m"]
        assert info["landed"] == row["landed"]
        # The same landing: to rounding (the fraction's x 100 to % and back moves an ulp).
        assert abs(info["landing_error_m"] - row["landing_error_m"]) < 1e-6
    assert len(env._built) == 1  # one diagram, reused


def test_reset_is_deterministic_and_walks_the_sweeps_runs():
    env = LandingEnv("straight_2mps", KEYPOINTS)

    def first_steps(**reset):
        obs, info = env.reset(**reset)
        out = [obs]
        for _ in range(25):
            obs, _, terminated, truncated, info = env.step(info["expert_command"])
            assert not (terminated or truncated)
            out.append(obs)
        return np.array(out), info

    a, info_a = first_steps(seed=42)
    b, info_b = first_steps()
    c, _ = first_steps(seed=42)
    d, info_d = first_steps()
    e, info_e = first_steps(seed=42, options={"run": 1})
    np.testing.assert_array_equal(a, c)
    np.testing.assert_array_equal(b, d)
    np.testing.assert_array_equal(b, e)
    assert not np.array_equal(a, b)
    assert (info_a["run"], info_b["run"], info_d["run"], info_e["run"]) == (0, 1, 1, 1)
    assert a.shape == (26, ESTIMATE_SIZE) and a.dtype == np.float32


def test_the_action_flies_the_autopilot_only_when_unsupervised():
    climb = np.array([0.0, 0.0, 0.0, 1.0], np.float32)
    heights = {}
    for supervised in (True, False):
        env = LandingEnv("straight_0.5mps", KEYPOINTS, supervised=supervised)
        env.reset(seed=0)
        for _ in range(20):
            obs = env.step(climb)[0]
        heights[supervised] = obs[[f[0] for f in ESTIMATE_FIELDS].index("odometry_altitude_m")]
    scenario = load_scenario(paths.scenario_path("straight_0.5mps"), KEYPOINTS)
    # Unsupervised: full throttle for 2 s climbs near the autopilot's vertical speed limit.
    vz = scenario.autopilot.max_vertical_speed_mps
    assert 0.75 * 2.0 * vz < heights[False] < 2.0 * vz + 0.1
    # Supervised: the selector's take-off flies its own climb, whatever the action says.
    assert heights[True] < 0.8 * heights[False]


def test_the_reward_adds_its_documented_terms():
    config = RewardConfig()
    flying = StepOutcome(distance_before_m=3.0, distance_after_m=2.9, duration_s=0.1,
                         cue_valid=False)
    assert step_reward(config, flying) == pytest.approx(0.1 - 0.01 - 0.05)
    landed = StepOutcome(1.0, 0.98, 0.05, True, touchdown="pad", landed=True)
    assert step_reward(config, landed) == pytest.approx(0.02 - 0.005 + 100.0)
    struck = StepOutcome(1.0, 1.0, 0.1, True, touchdown="cue")
    assert step_reward(RewardConfig(cue_strike=-7.0, time_per_s=0.0), struck) == -7.0
    with pytest.raises(ValueError, match="unknown touchdown surface"):
        step_reward(config, StepOutcome(1.0, 1.0, 0.1, True, touchdown="roof"))


@pytest.mark.parametrize("kwargs,match", [
    ({"obs": "pixels"}, "obs: must be one of estimate, image"),
    ({"obs": "image"}, "camera.kind: obs image needs the rendered camera"),
    ({"image_downscale": 0}, "image_downscale: must be a whole number >= 1"),
    ({"action_units": "deg"}, "action_units: must be one of fraction, percent"),
    ({"reward": {"landing": 5.0}}, "reward: .*landing"),
    ({"reward": {"landed": "lots"}}, "reward.landed: must be a number"),
    ({"render_mode": "human"}, "render_mode: must be None or rgb_array"),
])
def test_bad_settings_are_one_line_errors(kwargs, match):
    with pytest.raises(ConfigError, match=match) as error:
        LandingEnv("straight_0.5mps", KEYPOINTS, **kwargs)
    assert "\n" not in str(error.value)


def test_bad_steps_are_refused_not_clamped():
    env = LandingEnv("straight_0.5mps", KEYPOINTS)
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(4))
    env.reset(seed=0)
    for action in ([0.0, 0.0, 0.0, 1.5], [0.0, np.nan, 0.0, 0.0], [0.0, 0.0, 0.0]):
        with pytest.raises(ValueError, match="4 finite commands in \\[-1, 1\\]"):
            env.step(np.array(action))
    with pytest.raises(ValueError, match="unknown reset options"):
        env.reset(options={"runs": 2})
    with pytest.raises(ValueError, match="run index >= 0"):
        env.reset(options={"run": -1})
    with pytest.raises(ValueError, match="must be true or false"):
        env.reset(options={"draw": "no"})


def test_render_returns_the_camera_frame():
    env = LandingEnv("straight_0.5mps", KEYPOINTS, render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(30):
        env.step(np.zeros(4, np.float32))
    frame = env.render()
    scenario = load_scenario(paths.scenario_path("straight_0.5mps"), KEYPOINTS)
    assert frame.shape == (scenario.camera.height, scenario.camera.width, 3)
    assert frame.dtype == np.uint8 and frame.max() == 255  # the cue's points drawn
