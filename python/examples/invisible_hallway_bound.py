"""How often ANY robot could succeed in the narrow hallway with the robot invisible: an upper bound
on success for every policy, learned or not.

    python python/examples/invisible_hallway_bound.py [CASES]     (default 100; CrowdNav's test cases)

With the robot invisible the humans never react to it, so their paths are the same whatever it
does. This records them once per case (the robot held still, collisions not ending the episode),
then searches every robot path at once: the space-time set of grid cells (5 cm) a holonomic
robot at speed <= v_pref (1 m/s) can be in, five times per 0.25 s step, without touching a human
or a wall, until the goal is in it or time runs out (24 s: CrowdNav ends an episode at
time_limit - 1). Each approximation is on the robot's side, so a case with no path here has none
for any policy: a cell counts as free if its centre is clear by the contact distance less half a
cell's diagonal (any real position is that close to some centre), the robot may move one cell in
both axes per sample (up to 1.41 v_pref), and contacts between samples are not checked.

The hallway's geometry is the scenario's (src/scenario/walled.rs: walls at x = +-1 for |y| <= 9,
the robot from (0, -4) to (0, 4)); its way is straight, so the observation's frame (toward the
waypoint) is fixed and the humans' world positions can be read back from it.
"""

import os
import sys
import tempfile

import numpy as np

import empowernav

CELL, SUB = 0.05, 5
SLACK = CELL * 2 ** 0.5 / 2  # the farthest a point lies from its cell's centre
X0, X1, Y0, Y1 = -3.0, 3.0, -12.0, 12.0
START, GOAL, ROBOT_RADIUS = np.array([0.0, -4.0]), np.array([0.0, 4.0]), 0.3
WALLS = [((-1.0, 9.0), (-1.0, -9.0)), ((1.0, -9.0), (1.0, 9.0))]
CONTINUE = "[env]\ncollision = \"continue\"\n"


def segment_distance(px, py, a, b):
    a, b = np.asarray(a), np.asarray(b)
    d = b - a
    t = np.clip(((px - a[0]) * d[0] + (py - a[1]) * d[1]) / (d @ d), 0.0, 1.0)
    return np.hypot(px - (a[0] + t * d[0]), py - (a[1] + t * d[1]))


def human_paths(env, case):
    """Per step: the humans' positions after it, their velocities over it, their radii, in the
    observation's order (nearest the robot first: it may change between steps, but within a step
    each row is one human, which is all the search needs)."""
    obs, _ = env.reset(options={"case": case, "phase": "test"})
    steps, done = [], False
    while not done:
        obs, _, terminated, truncated, _ = env.step(np.zeros(2, np.float32))
        done = terminated or truncated
        h = obs[5:5 + 7 * 5].reshape(5, 7)
        # The frame toward the waypoint (0, 4) from (0, -4) maps v to (v.y, -v.x); undo it.
        steps.append((np.stack([-h[:, 1], h[:, 0]], 1) + START, np.stack([-h[:, 3], h[:, 2]], 1), h[:, 4]))
    return steps


def reachable(steps, gx, gy, free_of_walls, at_goal, start_cell):
    reach = np.zeros_like(gx, bool)
    reach[start_cell] = True
    # The last step starts at time_limit - 1, which is a timeout whatever the robot does.
    for positions, velocities, radii in steps[:-1]:
        for j in range(1, SUB + 1):
            humans = positions - velocities * 0.25 * (1 - j / SUB)
            # Any of the 8 neighbours each sub-step (0.05 s): a move of up to one cell per axis.
            grown = reach.copy()
            for dx in (-1, 0, 1):
                for dy in (-1, 0, 1):
                    grown[max(dx, 0):grown.shape[0] + min(dx, 0), max(dy, 0):grown.shape[1] + min(dy, 0)] |= \
                        reach[max(-dx, 0):reach.shape[0] + min(-dx, 0), max(-dy, 0):reach.shape[1] + min(-dy, 0)]
            free = free_of_walls.copy()
            for p, r in zip(humans, radii):
                free &= np.hypot(gx - p[0], gy - p[1]) > ROBOT_RADIUS + r - SLACK
            reach = grown & free
        if (reach & at_goal).any():
            return True
        if not reach.any():
            return False
    return False


def has_path(env, grid, case):
    """Whether any robot path passes test case `case` (`grid`: from `hallway_grid`)."""
    return reachable(human_paths(env, case), *grid)


def hallway_env():
    """The invisible hallway, a collision not ending the episode."""
    # The config is read when the env is made; the file is not needed after.
    with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as config:
        config.write(CONTINUE)
    try:
        env = empowernav.CrowdNavEnv(humans=5, scenario="hallway", visible=False, empowerment=False,
                                     config=config.name, obs_type="sac-walls", humans_observed=5)
    finally:
        os.unlink(config.name)
    return env


def hallway_grid():
    """The grid's coordinates, the cells clear of the walls, the goal's cells and the start's."""
    xs = np.arange(X0, X1, CELL) + CELL / 2
    ys = np.arange(Y0, Y1, CELL) + CELL / 2
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    free_of_walls = np.ones_like(gx, bool)
    for a, b in WALLS:
        free_of_walls &= segment_distance(gx, gy, a, b) > ROBOT_RADIUS - SLACK
    at_goal = np.hypot(gx - GOAL[0], gy - GOAL[1]) < ROBOT_RADIUS + SLACK
    start_cell = (int((START[0] - X0) / CELL), int((START[1] - Y0) / CELL))
    return gx, gy, free_of_walls, at_goal, start_cell


def main():
    arg = sys.argv[1] if len(sys.argv) > 1 else "100"
    cases = int(arg) if arg.isdigit() else 0
    if not 1 <= cases <= 500:
        raise SystemExit(f"CASES = {arg} is out of range: allowed 1..=500 (CrowdNav's test cases)")
    env, grid = hallway_env(), hallway_grid()
    found = 0
    for case in range(cases):
        ok = has_path(env, grid, case)
        found += ok
        print(f"case {case}: {'a path' if ok else 'no path'}", file=sys.stderr)
    print(f"narrow hallway, 5 humans, robot invisible: {found} of {cases} test cases have a collision-free "
          f"way to the goal for a robot that knows the humans' paths (at most {found / cases:.2f} success)")


if __name__ == "__main__":
    main()
