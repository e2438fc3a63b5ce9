"""`empowernav/CrowdNav-v0`: one CrowdNav world, the robot driven by the agent's actions."""

import gymnasium as gym
import numpy as np

from . import _args, _worlds


class CrowdNavEnv(gym.Env):
    """CrowdNav's environment with CrowdNav's semantics (scenes, ORCA humans, reward, ends).

    Observation (obs_type="sac"): the SAC robot's (the ONNX policy contract), float32 [5 + 7 m]:
    the robot's distance to its goal, v_pref, radius and velocity in the frame whose x axis points
    to the goal, then the m nearest humans (position, velocity, radius, distance, radius sum),
    nearest first. obs_type="sac-walls" (contract 2; the one a scenario with walls takes): the same,
    then 16 distances (m, at most 4) from the robot to the first wall, the first ray towards the
    goal, the rest evenly round counter-clockwise: float32 [5 + 7 m + 16]. obs_type="joint": CrowdNav's joint state, a Dict of "robot" (px, py, vx, vy,
    radius, gx, gy, v_pref, theta) and "humans" [n, 5] (px, py, vx, vy, radius), world frame. Action: (vx, vy) in units of v_pref in the world frame, scaled down to norm <= 1.
    Reward: CrowdNav's. `terminated` on success or collision, `truncated` on timeout.

    `info`: outcome (None while running), min_gap (m) and, per human, gaps (m), discomfort (gap
    below discomfort_dist) and, with empowerment=True, empowerment (nats, of the state the step
    started from) and the exact references reach, options_free and map_exact (`measures` picks:
    e.g. measures="reach" or ("paper", "map_exact")); at the end, episode: the episode's
    `episodes.csv` row as a dict.
    """

    metadata = {"render_modes": []}

    def __init__(self, humans=5, scenario="circle", visible=False, empowerment=True, config=None,
                 humans_observed=5, obs_type="sac", record_episodes=False, measures=None, render_mode=None):
        if render_mode is not None:
            raise ValueError(f"render_mode = {render_mode!r} is out of range: allowed None "
                             "(watch episodes in `empowernav gui`)")
        self._worlds = _worlds.make_worlds(1, humans, scenario, visible, empowerment, config, humans_observed,
                                           obs_type, record_episodes, measures)
        self._obs_type = obs_type
        self.observation_space = _worlds.observation_space(obs_type, self._worlds.observation_width,
                                                           self._worlds.humans)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.render_mode = None

    def _one(self, obs):
        return {k: v[0] for k, v in obs.items()} if isinstance(obs, dict) else obs[0]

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
            obs = self._worlds.reset(seed=seed)
            scene = {"seed": seed}
        return self._one(_worlds.observation(obs, self._obs_type, self._worlds.humans, 1)), scene

    def step(self, action):
        obs, rewards, terminated, truncated, many = _worlds.step(self._worlds, action, 1, self._obs_type, False)
        info = {
            "outcome": many["outcome"][0],
            "min_gap": float(many["min_gap"][0]),
            "gaps": many["gaps"][0],
            "discomfort": many["discomfort"][0],
        }
        for name in ("empowerment", "reach", "options_free", "map_exact"):
            if name in many:
                info[name] = many[name][0]
        if "episode" in many:
            info["episode"] = many["episode"][0]
        return self._one(obs), float(rewards[0]), bool(terminated[0]), bool(truncated[0]), info

    def summary(self):
        """CrowdNav's summary of every episode this env has finished (as `eval`'s summary.json);
        needs record_episodes=True (kept off so a training loop's episodes do not pile up)."""
        return _worlds.summary(self._worlds)
