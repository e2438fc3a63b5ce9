"""`empowernav/CrowdNav-v0`: one CrowdNav world, the robot driven by the agent's actions."""

import gymnasium as gym
import numpy as np

from . import _args
from ._native import Worlds


class CrowdNavEnv(gym.Env):
    """CrowdNav's environment with CrowdNav's semantics (scenes, ORCA humans, reward, ends).

    Observation (obs_type="sac"): the SAC robot's (the ONNX policy contract), float32 [5 + 7 m]:
    the robot's distance to its goal, v_pref, radius and velocity in the frame whose x axis points
    to the goal, then the m nearest humans (position, velocity, radius, distance, radius sum),
    nearest first. obs_type="joint": CrowdNav's joint state, a Dict of "robot" (px, py, vx, vy,
    radius, gx, gy, v_pref, theta) and "humans" [n, 5] (px, py, vx, vy, radius), world frame. Action: (vx, vy) in units of v_pref in the world frame, scaled down to norm <= 1.
    Reward: CrowdNav's. `terminated` on success or collision, `truncated` on timeout.

    `info`: outcome (None while running), min_gap (m) and, per human, gaps (m), discomfort (gap
    below discomfort_dist) and, with empowerment=True, empowerment (nats, of the state the step
    started from); at the end, episode: the episode's `episodes.csv` row as a dict.
    """

    metadata = {"render_modes": []}

    def __init__(self, humans=5, scenario="circle", visible=False, empowerment=True, config=None,
                 humans_observed=5, obs_type="sac", record_episodes=False, render_mode=None):
        if render_mode is not None:
            raise ValueError(f"render_mode = {render_mode!r} is out of range: allowed None "
                             "(watch episodes in `empowernav gui`)")
        humans = _args.check_int("humans", humans, 0, 50)
        if scenario not in ("circle", "square"):
            raise ValueError(f"scenario = {scenario!r} is out of range: allowed \"circle\" or \"square\"")
        visible = _args.check_bool("visible", visible)
        empowerment = _args.check_bool("empowerment", empowerment)
        if config is not None and not isinstance(config, str):
            config = str(config)
        humans_observed = _args.check_int("humans_observed", humans_observed, 1, 50)
        self._obs_type = _args.check_obs_type(obs_type)
        self._worlds = Worlds(1, humans, scenario, visible, empowerment, config, humans_observed, obs_type,
                              _args.check_bool("record_episodes", record_episodes))
        self._columns = Worlds.episode_columns()
        self._humans = humans
        self.observation_space = _args.observation_space(obs_type, self._worlds.observation_width, humans)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.render_mode = None

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            seed = _args.check_int("seed", seed, 0, 2**32 - 1)
        case, phase = _args.check_options(options)
        super().reset(seed=seed)
        if case is not None:
            obs = self._worlds.reset(case=case, phase=phase)
            scene = {"case": case, "phase": phase}
        else:
            # No seed: the next from the environment's generator (seeded by the first reset).
            if seed is None:
                seed = int(self.np_random.integers(0, 2**32 - 1))
            seed = _args.check_int("seed", seed, 0, 2**32 - 1)
            obs = self._worlds.reset(seed=seed)
            scene = {"seed": seed}
        return _args.observation(obs, self._obs_type, self._humans), scene

    def step(self, action):
        actions = _args.actions_of(action, 1)
        obs, rewards, outcomes, gaps, empowerment, rows, _ = self._worlds.step(actions)
        outcome = outcomes[0]
        gaps = np.frombuffer(gaps, dtype="<f8").copy()
        info = {
            "outcome": outcome,
            "min_gap": float(gaps.min()) if gaps.size else float("inf"),
            "gaps": gaps,
            "discomfort": gaps < self._worlds.discomfort_dist,
        }
        if empowerment is not None:
            info["empowerment"] = np.frombuffer(empowerment, dtype="<f4").copy()
        if rows[0] is not None:
            info["episode"] = _args.episode_row(rows[0], self._columns)
        terminated = outcome in ("success", "collision")
        truncated = outcome == "timeout"
        reward = float(np.frombuffer(rewards, dtype="<f8")[0])
        return _args.observation(obs, self._obs_type, self._humans), reward, terminated, truncated, info

    def summary(self):
        """CrowdNav's summary of every episode this env has finished (as `eval`'s summary.json);
        needs record_episodes=True (kept off so a training loop's episodes do not pile up)."""
        import json
        return json.loads(self._worlds.summary())
