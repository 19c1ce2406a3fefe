"""Gym: the landing as a Gymnasium reinforcement-learning environment.

``env`` (:class:`LandingEnv`: the diagram of ``simulate``, one step a 0.1 s frame, reset to
a Monte-Carlo run's draw without a rebuild), ``vector`` (:class:`LandingVectorEnv`, from
:func:`make_vec`: many of them in worker processes, several to a worker),
``observations`` (the estimate observation's layout, units and bounds; the image
observation), ``rewards`` (the reward, a pure function)
and ``settings`` (:class:`EnvConfig`, :class:`RewardConfig`). Importing it registers
``drake_landing/Landing-v0`` with Gymnasium (``pip install -e ".[rl]"``)::

    import gymnasium, drake_landing.gym
    env = gymnasium.make("drake_landing/Landing-v0", scenario="circle_1mps.yaml")

May import: drake_landing.sim, drake_landing.sweeps, drake_landing.scenario,
drake_landing.control, drake_landing.monitor, drake_landing.cue_pose, drake_landing.camera,
drake_landing.common.
"""

import gymnasium

from drake_landing.gym.env import LandingEnv
from drake_landing.gym.settings import EnvConfig, RewardConfig
from drake_landing.gym.vector import LandingVectorEnv, make_vec

ENV_ID = "drake_landing/Landing-v0"

if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="drake_landing.gym.env:LandingEnv",
                       vector_entry_point="drake_landing.gym.vector:LandingVectorEnv")

__all__ = ["ENV_ID", "EnvConfig", "LandingEnv", "LandingVectorEnv", "RewardConfig",
           "make_vec"]
