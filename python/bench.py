"""Steps per second of the Gymnasium environments (the Python package's benchmark).

    python python/bench.py [--seconds S]

Times a random policy through: the single env, `VectorEnv` with 16 worlds (empowerment off and on),
all with 5 humans; prints steps/s. The ratio to CrowdNav's own simulator needs CrowdNav measured on
the same machine in the same run: bench/crowdnav/run.sh does that (it calls these functions).
"""

import argparse
import os
import time

import gymnasium
import numpy as np

import empowernav


def timed(step_many, seconds):
    """Runs `step_many()` (which returns the steps it took) until `seconds` pass; steps/s."""
    step_many()  # warm-up
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        steps += step_many()
    return steps / (time.perf_counter() - start)


def single(empowerment, seconds):
    env = gymnasium.make("empowernav/CrowdNav-v0", humans=5, empowerment=empowerment)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(1000, 2)).astype(np.float32)

    def run():
        for a in actions:
            _, _, terminated, truncated, _ = env.step(a)
            if terminated or truncated:
                env.reset()
        return len(actions)

    return timed(run, seconds)


def vector(n, empowerment, seconds):
    env = empowernav.VectorEnv(n, humans=5, empowerment=empowerment)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(100, n, 2)).astype(np.float32)

    def run():
        for a in actions:
            env.step(a)
        return len(actions) * n

    return timed(run, seconds)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=3.0, help="time per measurement (default 3)")
    args = parser.parse_args()
    if not 0.1 <= args.seconds <= 600:
        parser.error(f"--seconds {args.seconds} is out of range: allowed 0.1..=600")
    print(f"{os.cpu_count()} cores (for the ratio to CrowdNav, run bench/crowdnav/run.sh)")
    print(f"{'case':<44} {'steps/s':>10}")
    for name, rate in [
        ("single env, 5 humans, empowerment off", single(False, args.seconds)),
        ("single env, 5 humans, empowerment on", single(True, args.seconds)),
        ("VectorEnv(16), 5 humans, empowerment off", vector(16, False, args.seconds)),
        ("VectorEnv(16), 5 humans, empowerment on", vector(16, True, args.seconds)),
    ]:
        print(f"{name:<44} {rate:>10,.0f}")


if __name__ == "__main__":
    main()
