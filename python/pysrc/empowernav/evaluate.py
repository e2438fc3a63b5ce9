"""`empowernav.evaluate`: a policy on CrowdNav's test cases, summarised as `empowernav eval` does."""

import json
import os

from . import _args, _worlds
from ._native import evaluate_onnx
from .env import CrowdNavEnv


def evaluate(policy, episodes=500, humans=5, scenario="circle", visible=False, empowerment=True, config=None,
             phase="test"):
    """Runs `policy` on the first `episodes` cases of `phase` (test: seeds 1000 + i, as `eval`).

    `policy`: a callable obs -> action (the observation and action of `CrowdNavEnv`), or the path of
    an ONNX file (the README's contract; run in Rust, in parallel). Returns (summary, rows): CrowdNav's
    success / collision / timeout rates, nav time, total reward and the rest of summary.json, with
    mean_empowerment (nats); and one dict per episode with the columns of episodes.csv.
    """
    episodes = _args.check_int("episodes", episodes, 1, 1000 if phase in ("test", "val") else 100_000)
    if isinstance(policy, (str, os.PathLike)):
        path = os.fspath(policy)
        summary, csv = evaluate_onnx(path, episodes, _args.check_int("humans", humans, 0, 50), scenario,
                                     _args.check_bool("visible", visible), _args.check_bool("empowerment", empowerment),
                                     None if config is None else str(config), phase)
        lines = csv.strip().split("\n")
        return json.loads(summary), [_worlds.episode_row(line, lines[0]) for line in lines[1:]]
    if not callable(policy):
        raise ValueError(f"policy = {policy!r} is out of range: allowed a callable obs -> action or an ONNX file's path")
    env = CrowdNavEnv(humans=humans, scenario=scenario, visible=visible, empowerment=empowerment, config=config,
                      record_episodes=True)
    rows = []
    for case in range(episodes):
        obs, _ = env.reset(options={"case": case, "phase": phase})
        while True:
            obs, _, terminated, truncated, info = env.step(policy(obs))
            if terminated or truncated:
                rows.append(info["episode"])
                break
    return env.summary(), rows
