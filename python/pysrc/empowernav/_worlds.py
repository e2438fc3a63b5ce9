"""What both environments share: their worlds made from checked arguments, the observations,
infos and episode rows read from the bytes the worlds return, and the summary."""

import json

import numpy as np

from . import _args
from ._native import Worlds

COLUMNS = Worlds.episode_columns()
# `Worlds.step`'s outcome bytes, by code (0: none yet): what each names, and whether it ends the
# episode (terminated) or cuts it (truncated).
OUTCOMES = np.array([None, *Worlds.outcomes()], dtype=object)
TERMINATES = np.array([o in ("success", "collision") for o in OUTCOMES])
TRUNCATES = np.array([o == "timeout" for o in OUTCOMES])
# Made once: numpy parses a dtype given as a string on every call (about a microsecond each).
F4, F8, U8 = np.dtype("<f4"), np.dtype("<f8"), np.dtype(np.uint8)


def make_worlds(num_envs, humans, scenario, visible, empowerment, config, humans_observed, obs_type,
                record_episodes, measures=None):
    """`Worlds` from the environments' arguments, each checked (ValueError naming it). `measures`:
    None (with empowerment: paper, reach and map_exact; without: none), or names such as
    ("reach", "map_exact") or "paper,reach"."""
    if measures is not None and not isinstance(measures, str):
        if not all(isinstance(m, str) for m in measures):
            raise ValueError(f"measures = {measures!r} is out of range: allowed names of paper, reach, map_exact")
        measures = ",".join(measures)
    humans = _args.check_int("humans", humans, 0, 50)
    if not isinstance(scenario, str):
        # The names themselves are checked by the Rust side, whose list they are (ScenarioKind).
        raise ValueError(f"scenario = {scenario!r} is out of range: allowed a scenario's name, such as \"circle\" or \"doorway\"")
    return Worlds(_args.check_int("num_envs", num_envs, 1, 1024), humans, scenario, _args.check_bool("visible", visible),
                  _args.check_bool("empowerment", empowerment), None if config is None else str(config),
                  _args.check_int("humans_observed", humans_observed, 1, 50), _args.check_obs_type(obs_type),
                  _args.check_bool("record_episodes", record_episodes), measures)


def episode_row(row, columns):
    """An ended episode's `episodes.csv` row as a dict (numbers as floats, empty cells as None)."""
    out = {}
    for name, cell in zip(columns.split(","), row.strip().split(",")):
        if cell == "":
            out[name] = None
        elif name == "outcome":
            out[name] = cell
        elif name == "visible":
            out[name] = cell == "true"
        elif name in ("case", "seed", "steps", "danger_steps"):
            out[name] = int(cell)
        else:
            out[name] = float(cell)
    return out


def observation_space(obs_type, width, humans):
    """One world's observation space: SAC's Box, or the joint state's Dict (robot, humans)."""
    import gymnasium as gym
    if obs_type in ("sac", "sac-walls"):
        return gym.spaces.Box(-np.inf, np.inf, (width,), np.float32)
    return gym.spaces.Dict({
        "robot": gym.spaces.Box(-np.inf, np.inf, (9,), np.float32),
        "humans": gym.spaces.Box(-np.inf, np.inf, (humans, 5), np.float32),
    })


def observation(flat, obs_type, humans, worlds=None):
    """The observation(s) from the float32 bytes the worlds return (`worlds`: a batch of them)."""
    a = np.frombuffer(flat, dtype=F4)
    lead = () if worlds is None else (worlds,)
    a = a.reshape(lead + (-1,)).copy()
    if obs_type in ("sac", "sac-walls"):
        return a
    return {"robot": a[..., :9], "humans": a[..., 9:].reshape(lead + (humans, 5))}


def step(worlds, actions, n, obs_type, autoreset):
    """Steps the worlds; (observations, rewards, terminated, truncated, info) over the n worlds:
    info holds outcome, gaps, min_gap, discomfort, empowerment (if scored), reach, options_free and
    map_exact (those asked for; the exact references of the state the step started from), _reset,
    and episode (a row per world that ended, None elsewhere) where any ended. The info's arrays
    are read-only views of what the worlds returned; observations and rewards are copies."""
    obs, numbers, codes, empowerment, rows, exact, measures = worlds.step(_args.actions_of(actions, n), autoreset)
    humans = worlds.humans
    numbers, codes = np.frombuffer(numbers, dtype=F8), np.frombuffer(codes, dtype=U8)
    gaps = numbers[n:n + n * humans].reshape(n, humans)
    info = {
        "min_gap": numbers[n + n * humans:],
        "gaps": gaps,
        "discomfort": codes[2 * n:].view(bool).reshape(n, humans),
        "_reset": codes[n:2 * n].view(bool),
    }
    if rows is None:
        # No world ended (most steps): no outcome, nothing terminated or truncated.
        info["outcome"] = np.full(n, None, dtype=object)
        terminated, truncated = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    else:
        outcomes = codes[:n]
        info["outcome"] = OUTCOMES[outcomes]
        info["episode"] = [None if r is None else episode_row(r, COLUMNS) for r in rows]
        terminated, truncated = TERMINATES[outcomes], TRUNCATES[outcomes]
    if empowerment is not None:
        info["empowerment"] = np.frombuffer(empowerment, dtype=F4).reshape(n, humans)
    if exact is not None:
        exact = np.frombuffer(exact, dtype=F8).reshape(n, humans, 3)
        for i, name in enumerate(("reach", "options_free", "map_exact")):
            if name in measures or name == "options_free":
                info[name] = exact[..., i].copy()
    return observation(obs, obs_type, humans, n), numbers[:n].copy(), terminated, truncated, info


def summary(worlds):
    """CrowdNav's summary (as `eval`'s summary.json) of the episodes the worlds kept."""
    return json.loads(worlds.summary())
