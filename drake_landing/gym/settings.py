"""The learning environment's settings: what a policy sees, what it commands, what it earns."""

from __future__ import annotations

from dataclasses import dataclass, field

from drake_landing.common.settings import ConfigError, require, require_finite, schema_fields

OBSERVATION_KINDS = ("estimate", "image")
ACTION_UNITS = ("fraction", "percent")


@dataclass
class RewardConfig:
    """The terms of :func:`drake_landing.gym.rewards.step_reward`, each added once a step
    (the touchdown terms once, at touchdown)."""

    progress_per_m: float = 1.0  # per metre the horizontal distance to the pad centre shrinks
    time_per_s: float = -0.1  # per second of the episode
    cue_lost_per_s: float = -0.5  # per second without a valid cue estimate
    landed: float = 100.0  # touchdown inside the landing box (result.json's landed)
    pad: float = 20.0  # touchdown on the pad, outside the landing box
    deck: float = -20.0  # touchdown on the platform's deck, off the pad
    ground: float = -100.0  # touchdown on the ground
    cue_strike: float = -100.0  # the UAV hit the cue's board

    def validate(self, name: str = "reward") -> None:
        """Every term a finite number."""
        for key in schema_fields(RewardConfig):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f"{name}.{key}", f"must be a number (got {value!r})")
        require_finite(self, name)


@dataclass
class EnvConfig:
    """How the landing is offered as a Gymnasium task."""

    # estimate: the pose estimate, odometry and flight mode (a Box of 18 float32);
    # image: the camera's frame (a Box of uint8, height x width x 3; camera.kind rendered)
    obs: str = "estimate"
    image_downscale: int = 1  # obs image: the frame shrunk by this whole factor (area mean)
    # True: the action replaces the PID's command and the flight mode selector still
    # supervises it (take-off, scanning, safety, landing); False: the action flies the
    # autopilot directly.
    supervised: bool = True
    # fraction: each command in -1..1 (x 100 %, the range RL libraries expect); percent:
    # -100..100 %
    action_units: str = "fraction"
    reward: RewardConfig = field(default_factory=RewardConfig)

    def validate(self) -> None:
        """One-line ConfigErrors for bad settings."""
        require(self.obs in OBSERVATION_KINDS, "obs",
                f"must be one of {', '.join(OBSERVATION_KINDS)} (got {self.obs!r})")
        require(self.action_units in ACTION_UNITS, "action_units",
                f"must be one of {', '.join(ACTION_UNITS)} (got {self.action_units!r})")
        if not isinstance(self.image_downscale, int) or isinstance(self.image_downscale, bool) \
                or self.image_downscale < 1:
            raise ConfigError("image_downscale", "must be a whole number >= 1 (got "
                              f"{self.image_downscale!r})")
        require(isinstance(self.supervised, bool), "supervised",
                f"must be true or false (got {self.supervised!r})")
        if not isinstance(self.reward, RewardConfig):
            raise ConfigError("reward", "must be a RewardConfig or a mapping of its fields "
                              f"(got {type(self.reward).__name__})")
        self.reward.validate()
