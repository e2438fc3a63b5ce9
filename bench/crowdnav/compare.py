"""CrowdNav's `CrowdSim.step` against the empowernav Gymnasium envs, both measured here, alternately.

    compare.py --crowdnav DIR --rvo2 LABEL=LIBDIR [--rvo2 ...] [--commits TEXT] [--seconds S] [--rounds R] [--cpu C]

run.sh builds what this needs and calls it. Each measurement runs in a fresh process (an RVO2 build
is chosen by PYTHONPATH); the rounds alternate the sides, so a change in the machine's load touches
both. Printed: the median steps/s of each case over the rounds and its ratio to each CrowdNav build.

CrowdNav's side is its env as its own test script sets it up (crowd_nav/configs/env.config: 5 ORCA
humans, circle crossing, the robot invisible), stepped with a constant action (ActionXY(0, 1): the
robot walks to its goal) and reset when an episode ends. empowernav's side is python/bench.py's
cases (a random action; resets included).
"""

import argparse
import datetime
import json
import os
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def crowdnav_rate(crowdnav_dir, seconds):
    """Steps/s of CrowdNav's env (this process imports the RVO2 build on its PYTHONPATH)."""
    import configparser
    import logging
    import warnings

    warnings.simplefilter("ignore")
    logging.disable(logging.WARNING)
    sys.path.insert(0, crowdnav_dir)
    from crowd_sim.envs.crowd_sim import CrowdSim
    from crowd_sim.envs.policy.linear import Linear
    from crowd_sim.envs.utils.action import ActionXY
    from crowd_sim.envs.utils.robot import Robot

    config = configparser.RawConfigParser()
    config.read(os.path.join(crowdnav_dir, "env.config"))
    env = CrowdSim()
    env.configure(config)
    robot = Robot(config, "robot")
    robot.set_policy(Linear())
    env.set_robot(robot)
    env.reset("test", test_case=0)
    action = ActionXY(0.0, 1.0)

    def run():
        for _ in range(100):
            _, _, done, _ = env.step(action)
            if done:
                env.reset("test")
        return 100

    sys.path.insert(0, os.path.join(ROOT, "python"))
    import bench  # python/bench.py's timing loop, so both sides are timed alike

    return bench.timed(run, seconds)


def empowernav_rate(case, seconds):
    """Steps/s of one of python/bench.py's cases."""
    sys.path.insert(0, os.path.join(ROOT, "python"))
    import bench

    kind, empowerment = case
    if kind == "single":
        return bench.single(empowerment, seconds)
    return bench.vector(16, empowerment, seconds)


EMPOWERNAV_CASES = {
    "empowernav single env, empowerment off": ("single", False),
    "empowernav single env, empowerment on": ("single", True),
    "empowernav VectorEnv(16), empowerment off": ("vector", False),
    "empowernav VectorEnv(16), empowerment on": ("vector", True),
}


def child(args):
    """One measurement, in this process; prints {"rate": steps/s}."""
    if args.child_crowdnav:
        rate = crowdnav_rate(args.crowdnav, args.seconds)
    else:
        rate = empowernav_rate(EMPOWERNAV_CASES[args.child_case], args.seconds)
    print(json.dumps({"rate": rate}))


def measure(extra, pythonpath, seconds, crowdnav, cpu):
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath + os.pathsep + env.get("PYTHONPATH", "")
    cmd = [sys.executable, os.path.abspath(__file__), "--crowdnav", crowdnav, "--seconds", str(seconds), *extra]
    # On one core, each side: a virtual machine's cores need not be equally fast (seen here: one
    # 1.85x slower than the other, for either side), and numpy's BLAS threads then start one.
    pin = None if cpu is None else (lambda: os.sched_setaffinity(0, {cpu}))
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True, preexec_fn=pin)
    return json.loads(out.stdout.strip().splitlines()[-1])["rate"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--crowdnav", required=True, help="a folder holding crowd_sim/ and env.config")
    parser.add_argument("--rvo2", action="append", default=[], help="LABEL=LIBDIR of a built rvo2 module")
    parser.add_argument("--commits", default="", help="the commits measured, printed with the table")
    parser.add_argument("--seconds", type=float, default=3.0, help="time per measurement (default 3)")
    parser.add_argument("--rounds", type=int, default=3, help="rounds over every case (default 3)")
    parser.add_argument("--cpu", type=int, default=0,
                        help="the core every measurement runs on (default 0; -1: wherever the OS puts it)")
    parser.add_argument("--child-crowdnav", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--child-case", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if not 0.1 <= args.seconds <= 600:
        parser.error(f"--seconds {args.seconds} is out of range: allowed 0.1..=600")
    if not 1 <= args.rounds <= 100:
        parser.error(f"--rounds {args.rounds} is out of range: allowed 1..=100")
    cores = sorted(os.sched_getaffinity(0))
    if args.cpu != -1 and args.cpu not in cores:
        parser.error(f"--cpu {args.cpu} is out of range: allowed -1 or one of this process's cores {cores}")
    if args.child_crowdnav or args.child_case:
        return child(args)
    if not os.path.isfile(os.path.join(args.crowdnav, "crowd_sim", "envs", "crowd_sim.py")):
        parser.error(f"--crowdnav {args.crowdnav}: no crowd_sim/envs/crowd_sim.py there")
    builds = []
    for spec in args.rvo2:
        label, sep, lib = spec.partition("=")
        if not sep or not os.path.isdir(lib):
            parser.error(f"--rvo2 {spec!r}: want LABEL=LIBDIR, a folder holding the built rvo2 module")
        builds.append((label, lib))
    if not builds:
        parser.error("--rvo2: name at least one RVO2 build")

    cases = [(f"CrowdNav, {label}", ["--child-crowdnav"], lib) for label, lib in builds]
    cases += [(name, ["--child-case", name], "") for name in EMPOWERNAV_CASES]
    rates = {name: [] for name, _, _ in cases}
    for r in range(args.rounds):
        # Every other round in reverse, so neither side always runs first.
        for name, extra, lib in cases if r % 2 == 0 else cases[::-1]:
            rates[name].append(measure(extra, lib, args.seconds, args.crowdnav, None if args.cpu == -1 else args.cpu))
            print(f"round {r + 1}/{args.rounds}: {name}: {rates[name][-1]:,.0f} steps/s", file=sys.stderr)

    median = {name: statistics.median(v) for name, v in rates.items()}
    where = "wherever the OS put them" if args.cpu == -1 else f"each on core {args.cpu}"
    print(f"{datetime.date.today().isoformat()}, {os.cpu_count()} cores, {sys.version.split()[0]}; "
          f"median of {args.rounds} rounds of {args.seconds:g} s each, sides alternating, {where}")
    if args.commits:
        print(f"commits: {args.commits}")
    heads = [f"x {label}" for label, _ in builds]
    print(f"| case | steps/s | {' | '.join(heads)} |")
    print(f"|---|---:|{'---:|' * len(heads)}")
    for name, _, _ in cases:
        ratios = [median[name] / median[f"CrowdNav, {label}"] for label, _ in builds]
        print(f"| {name} | {median[name]:,.0f} | {' | '.join(f'{x:.1f}' for x in ratios)} |")


if __name__ == "__main__":
    main()
