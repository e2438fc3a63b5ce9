"""`empowernav.VectorEnv`: many CrowdNav worlds stepped at once in Rust, the GIL released."""

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from . import _args
from ._native import Worlds


class VectorEnv(gym.vector.VectorEnv):
    """`num_envs` worlds of `CrowdNavEnv` (the same arguments) with next-step autoreset.

    `reset(seed=s)` starts world i on seed s + i; `reset(options={"case": c, "phase": p})` on
    CrowdNav's case c + i. An ended world is reset by the next `step` (its reward 0, info
    "_reset" True), on the next scene of its own sequence: seed (or case) + num_envs. So world i
    gives what a `CrowdNavEnv` reset on those seeds in turn gives, step for step.

    `info`: arrays over the worlds: min_gap, gaps [num_envs, humans], discomfort, empowerment
    (with empowerment=True; NaN where a world was reset), outcome (None while running), and
    "episode" (a list of the ended episodes' rows, None elsewhere).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs, humans=5, scenario="circle", visible=False, empowerment=False, config=None,
                 humans_observed=5, obs_type="sac", record_episodes=False):
        num_envs = _args.check_int("num_envs", num_envs, 1, 1024)
        humans = _args.check_int("humans", humans, 0, 50)
        if scenario not in ("circle", "square"):
            raise ValueError(f"scenario = {scenario!r} is out of range: allowed \"circle\" or \"square\"")
        visible = _args.check_bool("visible", visible)
        empowerment = _args.check_bool("empowerment", empowerment)
        humans_observed = _args.check_int("humans_observed", humans_observed, 1, 50)
        self._obs_type = _args.check_obs_type(obs_type)
        self._worlds = Worlds(num_envs, humans, scenario, visible, empowerment,
                              None if config is None else str(config), humans_observed, obs_type,
                              _args.check_bool("record_episodes", record_episodes))
        self._columns = Worlds.episode_columns()
        self.num_envs = num_envs
        width = self._worlds.observation_width
        self.single_observation_space = _args.observation_space(obs_type, width, humans)
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._humans = self._worlds.humans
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
        return _args.observation(obs, self._obs_type, self._humans, self.num_envs), {}

    def step(self, actions):
        if not self._started:
            raise RuntimeError("call reset() before step()")
        n = self.num_envs
        obs, rewards, outcomes, gaps, empowerment, rows, resets = self._worlds.step(
            _args.actions_of(actions, n), autoreset=True)
        gaps = np.frombuffer(gaps, dtype="<f8").reshape(n, self._humans)
        info = {
            "outcome": np.array(outcomes, dtype=object),
            "min_gap": gaps.min(axis=1) if self._humans else np.full(n, np.inf),
            "gaps": gaps,
            "discomfort": gaps < self._worlds.discomfort_dist,
            "_reset": np.array(resets),
        }
        if empowerment is not None:
            info["empowerment"] = np.frombuffer(empowerment, dtype="<f4").reshape(n, self._humans)
        if any(r is not None for r in rows):
            info["episode"] = [None if r is None else _args.episode_row(r, self._columns) for r in rows]
        terminated = np.array([o in ("success", "collision") for o in outcomes])
        truncated = np.array([o == "timeout" for o in outcomes])
        return (_args.observation(obs, self._obs_type, self._humans, n),
                np.frombuffer(rewards, dtype="<f8").copy(), terminated, truncated, info)

    def summary(self):
        """CrowdNav's summary of every episode the worlds have finished (record_episodes=True)."""
        import json
        return json.loads(self._worlds.summary())
