"""`empowernav.VectorEnv`: many CrowdNav worlds stepped at once in Rust, the GIL released."""

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from . import _args, _worlds


class VectorEnv(gym.vector.VectorEnv):
    """`num_envs` worlds of `CrowdNavEnv` (the same arguments) with next-step autoreset.

    `reset(seed=s)` starts world i on seed s + i; `reset(options={"case": c, "phase": p})` on
    CrowdNav's case c + i. An ended world is reset by the next `step` (its reward 0, info
    "_reset" True), on the next scene of its own sequence: seed (or case) + num_envs. So world i
    gives what a `CrowdNavEnv` reset on those seeds in turn gives, step for step.

    `info`: arrays over the worlds (read-only views of what the worlds returned; observations and
    rewards are the caller's own): min_gap, gaps [num_envs, humans], discomfort, empowerment
    (with empowerment=True; NaN where a world was reset), outcome (None while running), and
    "episode" (a list of the ended episodes' rows, None elsewhere).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs, humans=5, scenario="circle", visible=False, empowerment=False, config=None,
                 humans_observed=5, obs_type="sac", record_episodes=False, measures=None):
        self._worlds = _worlds.make_worlds(num_envs, humans, scenario, visible, empowerment, config, humans_observed,
                                           obs_type, record_episodes, measures)
        self._obs_type = obs_type
        self.num_envs = num_envs
        self.single_observation_space = _worlds.observation_space(obs_type, self._worlds.observation_width,
                                                                  self._worlds.humans)
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._started = False

    def reset(self, *, seed=None, options=None):
        case, phase = _args.check_options(options)
        if case is not None:
            obs = self._worlds.reset(case=case, phase=phase)
        else:
            if seed is None:
                seed = int(np.random.default_rng().integers(0, 2**31))
            elif isinstance(seed, (list, tuple)):
                raise ValueError("seed: allowed one integer (world i gets seed + i)")
            seed = _args.check_int("seed", seed, 0, 2**32 - self.num_envs)
            obs = self._worlds.reset(seed=seed)
        self._started = True
        return _worlds.observation(obs, self._obs_type, self._worlds.humans, self.num_envs), {}

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        return _worlds.step(self._worlds, actions, self.num_envs, self._obs_type, True)

    def summary(self):
        """CrowdNav's summary of every episode the worlds have finished (record_episodes=True)."""
        return _worlds.summary(self._worlds)
