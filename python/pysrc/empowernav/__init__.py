"""EmpowerNav: CrowdNav's crowd simulation as a Gymnasium environment, with each human's empowerment.

    import gymnasium, empowernav
    env = gymnasium.make("empowernav/CrowdNav-v0", humans=5)
    obs, info = env.reset(options={"case": 3})          # CrowdNav's test case 3 (seed 1003)
    obs, reward, terminated, truncated, info = env.step([0.0, 1.0])
    info["empowerment"]                                  # each human's, in nats

`empowernav.VectorEnv(16, humans=5)` steps 16 worlds at once in Rust; `empowernav.evaluate(policy)`
runs a policy (a callable obs -> action, or an ONNX file's path) on CrowdNav's test cases.
"""

from ._native import Worlds
from .env import CrowdNavEnv
from .vector import VectorEnv
from .evaluate import evaluate

import gymnasium as _gymnasium

ENV_ID = "empowernav/CrowdNav-v0"
if ENV_ID not in _gymnasium.registry:
    _gymnasium.register(id=ENV_ID, entry_point="empowernav.env:CrowdNavEnv")

__all__ = ["CrowdNavEnv", "VectorEnv", "Worlds", "evaluate", "ENV_ID"]
