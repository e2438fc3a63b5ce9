"""python/examples/invisible_hallway_bound.py's search: it finds a way where one exists and none
where the humans block the hallway, and the humans' paths it reads back are the scenario's."""

import importlib.util
import pathlib

import numpy as np

EXAMPLE = pathlib.Path(__file__).parent.parent / "examples" / "invisible_hallway_bound.py"
spec = importlib.util.spec_from_file_location("invisible_hallway_bound", EXAMPLE)
bound = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bound)


def test_the_paths_read_back_are_in_the_hallway_and_walk_towards_the_robot():
    steps = bound.human_paths(bound.hallway_env(), 0)
    first, last = steps[0][0], steps[-1][0]
    # The scenario's starts: x in [-0.5, 0.5] (ORCA may spread them a little), y in [2, 8].
    assert np.all(np.abs(first[:, 0]) < 0.75) and np.all((first[:, 1] > 1.5) & (first[:, 1] < 8.5))
    assert np.all(last[:, 1] < first[:, 1] - 5.0)
    # Each step's velocity carries some human's position before the step to its position after
    # (the observation lists humans nearest first, so the order may change between steps).
    for (before, _, _), (after, velocity, _) in zip(steps, steps[1:]):
        back = after - velocity * 0.25
        assert np.abs(back[:, None, :] - before[None, :, :]).max(axis=2).min(axis=1).max() < 1e-3


def test_the_search_finds_a_way_in_case_0_and_none_in_case_2():
    # Case 2: two walkers come side by side and leave no 0.6 m gap across the 2 m hallway.
    env, grid = bound.hallway_env(), bound.hallway_grid()
    assert bound.has_path(env, grid, 0)
    assert not bound.has_path(env, grid, 2)
