"""The landing as a Gymnasium environment: one step a 0.1 s frame of the same diagram that
``simulate`` flies."""

from __future__ import annotations

import math
import time
from pathlib import Path

import gymnasium
import numpy as np

from drake_landing.common.settings import ConfigError
from drake_landing.control.flight_modes import MODE_NAMES
from drake_landing.gym import observations
from drake_landing.gym.rewards import StepOutcome, step_reward
from drake_landing.gym.settings import EnvConfig, RewardConfig
from drake_landing.monitor.landing_monitor import relative_to_pad
from drake_landing.scenario.loading import (
    load_scenario,
    resolve_scenario_file,
    scenario_to_dict,
)
from drake_landing.scenario.schema import Scenario
from drake_landing.sim.diagram import build_landing_diagram
from drake_landing.sim.run import collect_result
from drake_landing.sim.simulator import diagram_key, make_simulator, reset_simulator
from drake_landing.sweeps.monte_carlo import run_scenario

_SEED_LIMIT = 2**31 - 1


class LandingEnv(gymnasium.Env):
    """A vision-based landing as a reinforcement-learning task (``drake_landing/Landing-v0``).

    Built from any scenario (a shipped name or a YAML file, with ``--set``-style
    overrides), it flies the diagram of ``python -m drake_landing.simulate``, the same
    camera (rendered or keypoints) and estimator, one :meth:`step` per outer-loop period
    (0.1 s). The action (4: roll, pitch, yaw, throttle; ``action_units`` fraction: -1..1 of
    full command, percent: -100..100 %) replaces the PID's command into the flight mode
    selector, which still supervises it (take-off, scanning, safety, landing:
    ``supervised``), or flies the autopilot directly (``supervised=False``). The command it
    replaces, the PID's (or the selector's), is ``info["expert_command"]`` (in the action's
    units): a policy that returns it flies the scenario's own landing.

    Observations: ``obs="estimate"``, a float32 Box in the order of
    :data:`drake_landing.gym.observations.ESTIMATE_FIELDS` (the controllers' cue pose, the
    UAV's odometry, the flight mode), or ``obs="image"``, the camera's whole frame as
    uint8 RGB (shrunk ``image_downscale`` times; ``camera.kind: rendered``).

    ``reset(seed=s)`` flies run 0 of ``python -m drake_landing.monte_carlo --seed s`` on the
    same scenario (its initial pose, noise, faults, platform and cell), and each
    ``reset()`` after it the sweep's next run (``options={"run": i}``: run i): an episode
    and the sweep's run of that index are the same landing; ``options={"draw": False}``
    flies the scenario as written (its own seed and initial pose), as ``simulate`` does.
    One diagram is built per cell of the sweep (its platform speed and landing threshold:
    what a draw changes besides seed and initial pose) and reused: an episode rewinds its
    simulator (:func:`drake_landing.sim.simulator.reset_simulator`).

    ``terminated`` at touchdown, ``truncated`` at the scenario's ``duration_s``; at either,
    ``info`` holds result.json's fields. The reward is
    :func:`drake_landing.gym.rewards.step_reward` with ``reward``'s terms.
    ``render()`` (``render_mode="rgb_array"``) returns the camera's frame (the keypoint
    camera's points drawn on black).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, scenario: str | Path | Scenario | None = None, overrides=(), *,
                 obs: str = "estimate", image_downscale: int = 1, supervised: bool = True,
                 action_units: str = "fraction", reward: RewardConfig | dict | None = None,
                 render_mode: str | None = None):
        if isinstance(reward, dict):
            try:
                reward = RewardConfig(**reward)
            except TypeError as e:
                message = str(e).replace("RewardConfig.__init__() ", "")
                raise ConfigError("reward", message) from None
        self.config = EnvConfig(obs=obs, image_downscale=image_downscale,
                                supervised=supervised, action_units=action_units,
                                reward=RewardConfig() if reward is None else reward)
        self.config.validate()
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ConfigError("render_mode", "must be None or "
                              f"{', '.join(self.metadata['render_modes'])} (got {render_mode!r})")
        self.render_mode = render_mode
        if isinstance(scenario, Scenario):
            if overrides:
                raise ConfigError("overrides", "apply overrides when loading the scenario")
            self.scenario = scenario
        else:
            self.scenario = load_scenario(resolve_scenario_file(
                None if scenario is None else str(scenario)), list(overrides))
        s = self.scenario
        if s.control != "closed_loop":
            raise ConfigError("control", f"the environment flies control: closed_loop (got "
                              f"{s.control!r})")
        if obs == "image" and s.camera.kind != "rendered":
            raise ConfigError("camera.kind", "obs image needs the rendered camera (got "
                              f"{s.camera.kind!r})")
        self.period_s = s.outer_loop_period_s
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.period_s)}
        self._scale = 100.0 if action_units == "fraction" else 1.0
        limit = 100.0 / self._scale
        self.action_space = gymnasium.spaces.Box(-limit, limit, (4,), np.float32)
        if obs == "estimate":
            self.observation_space = gymnasium.spaces.Box(
                observations.ESTIMATE_LOW, observations.ESTIMATE_HIGH, dtype=np.float32)
        else:
            shape = observations.image_shape(s.camera.width, s.camera.height, image_downscale)
            self.observation_space = gymnasium.spaces.Box(0, 255, shape, np.uint8)
        self._built: dict[str, tuple] = {}  # diagram_key -> (landing, simulator)
        self.landing = self.simulator = self.run_scenario = None
        self.sweep_seed: int | None = None
        self.run_index = -1
        self._done = True

    # --- Gymnasium API -----------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        run = options.pop("run", None)
        draw_run = options.pop("draw", True)
        if not isinstance(draw_run, bool):
            raise ValueError(f"options['draw'] must be true or false (got {draw_run!r})")
        as_written = not draw_run
        if options:
            raise ValueError(f"unknown reset options {sorted(options)} (known: run, draw)")
        if seed is not None:
            if not 0 <= int(seed) < _SEED_LIMIT:
                raise ValueError(f"seed must be in [0, {_SEED_LIMIT}) (got {seed})")
            self.sweep_seed, self.run_index = int(seed), 0
        elif self.sweep_seed is None:
            self.sweep_seed, self.run_index = int(self.np_random.integers(_SEED_LIMIT)), 0
        else:
            self.run_index += 1
        if run is not None:
            if isinstance(run, bool) or not isinstance(run, (int, np.integer)) or run < 0:
                raise ValueError(f"options['run'] must be a run index >= 0 (got {run!r})")
            self.run_index = int(run)
        draw = self.scenario if as_written else run_scenario(self.scenario, self.sweep_seed,
                                                              self.run_index)
        self.run_scenario, self._as_written = draw, as_written
        key = diagram_key(scenario_to_dict(draw))  # one per cell of the sweep
        if key not in self._built:
            landing = build_landing_diagram(
                draw, action_replaces="pid_command" if self.config.supervised else "command")
            self._built[key] = (landing, make_simulator(landing, draw))
        self.landing, self.simulator = self._built[key]
        reset_simulator(self.landing, self.simulator, draw)
        context = self.simulator.get_mutable_context()
        self._action_port = self.landing.diagram.GetInputPort("action")
        self._action_port.FixValue(context, np.zeros(4))
        self._wall_start = time.perf_counter()
        self.simulator.Initialize()
        self.simulator.AdvancePendingEvents()  # the first frame's, at t = 0
        self._done = False
        self._step_index = 0
        self._distance_m = self._distance_to_pad()
        return self._observation(), self._info()

    def step(self, action):
        if self._done:
            raise RuntimeError("the episode is over (or never began): call reset()")
        action = np.asarray(action, dtype=float)
        if action.shape != (4,) or not np.all(np.isfinite(action)) or \
                np.any(np.abs(action) > self.action_space.high):
            raise ValueError(f"the action must be 4 finite commands in "
                             f"[{self.action_space.low[0]:g}, {self.action_space.high[0]:g}] "
                             f"(roll, pitch, yaw, throttle; got {action.tolist()})")
        context = self.simulator.get_mutable_context()
        self._action_port.FixValue(context, action * self._scale)
        start = context.get_time()
        # k x period, as Drake times the periodic events: a target a rounding error past an
        # event would run that event within this step, one tick early.
        self._step_index += 1
        end = min(self._step_index * self.period_s, self.run_scenario.duration_s)
        status = self.simulator.AdvanceTo(end)
        terminated = status.reason() == status.ReturnReason.kReachedTerminationCondition
        now = context.get_time()
        truncated = not terminated and now >= self.run_scenario.duration_s - 1e-9
        if not (terminated or truncated):
            # This tick's frame, estimate and PID update, as the diagram runs them before it
            # flies on: the observation sees them and the next action flies from now.
            self.simulator.AdvancePendingEvents()
        touchdown = None
        if terminated:
            monitor = self.landing.monitor
            touchdown = monitor.evaluate(monitor.GetMyContextFromRoot(context))
        distance = self._distance_to_pad()
        obs = self._observation()
        reward = step_reward(self.config.reward, StepOutcome(
            distance_before_m=self._distance_m, distance_after_m=distance,
            duration_s=now - start, cue_valid=bool(self._control_pose()[0] > 0.5),
            touchdown=None if touchdown is None else touchdown.kind,
            landed=bool(touchdown is not None and touchdown.landed)))
        self._distance_m = distance
        info = self._info()
        if terminated or truncated:
            self._done = True
            result, _ = collect_result(self.landing, context, self.run_scenario, terminated,
                                       time.perf_counter() - self._wall_start)
            scenario_dict = result.pop("scenario")
            info.update(result, snapshots=[], scenario=scenario_dict)
        return obs, reward, terminated, truncated, info

    def render(self):
        if self.render_mode is None or self.landing is None:
            return None
        return self.camera_frame()

    def close(self):
        self._built.clear()
        self.landing = self.simulator = None
        self._done = True

    # --- what the diagram shows -----------------------------------------------------------

    def camera_frame(self) -> np.ndarray:
        """The camera's whole frame now (RGB uint8; the keypoint camera's points drawn)."""
        context = self.simulator.get_context()
        cam = self.run_scenario.camera
        if cam.kind == "rendered":
            image = self.landing.diagram.GetOutputPort("color_image").Eval(context)
            return observations.image_observation(image.data, 1)
        keypoints = self.landing.keypoint_camera
        points = keypoints.keypoints_output_port().Eval(
            keypoints.GetMyContextFromRoot(context))
        return observations.keypoint_frame(points, cam.width, cam.height)

    def _port(self, system, port):
        return port.Eval(system.GetMyContextFromRoot(self.simulator.get_context()))

    def _control_pose(self) -> np.ndarray:
        source = self.landing.relative_state or self.landing.estimator
        return self._port(source, source.cue_pose_output_port())

    def _distance_to_pad(self) -> float:
        landing = self.landing
        rel = relative_to_pad(self._port(landing.plant, landing.plant.state_output_port())[:3],
                              self._port(landing.platform,
                                         landing.platform.platform_state_output_port()))
        return math.hypot(rel[0], rel[1])

    def _mode(self) -> int:
        selector = self.landing.selector
        return int(self._port(selector, selector.mode_output_port())[0])

    def _observation(self) -> np.ndarray:
        if self.config.obs == "image":
            return observations.image_observation(
                self.landing.diagram.GetOutputPort("color_image").Eval(
                    self.simulator.get_context()).data, self.config.image_downscale)
        context = self.simulator.get_context()
        odometry = self.landing.diagram.GetOutputPort("odometry").Eval(context)
        return observations.estimate_observation(self._control_pose(), odometry, self._mode())

    def _info(self) -> dict:
        context = self.simulator.get_context()
        expert = self.landing.diagram.GetOutputPort("expert_command").Eval(context)
        return {"time_s": context.get_time(), "mode": MODE_NAMES[self._mode()],
                "expert_command": np.array(expert, float) / self._scale,
                "distance_to_pad_m": self._distance_m,
                "cue_valid": bool(self._control_pose()[0] > 0.5),
                # None for the scenario as written (reset option draw False)
                "sweep_seed": None if self._as_written else self.sweep_seed,
                "run": None if self._as_written else self.run_index,
                "run_seed": self.run_scenario.seed}

