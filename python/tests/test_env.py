"""The Gymnasium environments against CrowdNav's own episodes and `empowernav eval`, and their checks.

Data: ../../tests/data/crowdnav/ (CrowdNav's recorded episodes, see its README) and
data/linear-test-0-99.csv (`empowernav eval --policy linear --episodes 100 --no-empowerment`, its
case, outcome, steps, time and total_reward columns; tests/onnx.rs checks it is what eval gives).
"""

import csv
import json
import pathlib

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import empowernav

HERE = pathlib.Path(__file__).parent
CROWDNAV = HERE.parent.parent / "tests" / "data" / "crowdnav"


def make(**kwargs):
    return gymnasium.make("empowernav/CrowdNav-v0", **kwargs)


def test_the_registered_env_passes_gymnasiums_checker():
    check_env(make(humans=5).unwrapped, skip_render_check=True)
    check_env(make(humans=0, empowerment=False).unwrapped, skip_render_check=True)


@pytest.mark.parametrize("case", range(5))
def test_straight_up_gives_crowdnavs_own_linear_episodes(case):
    recorded = json.loads((CROWDNAV / f"case{case}_linear_invisible.json").read_text())
    env = make(humans=5, empowerment=False)
    obs, info = env.reset(options={"case": case})
    assert info == {"case": case, "phase": "test"}
    steps = recorded["steps"]
    for k, want in enumerate(steps[1:], start=1):
        obs, reward, terminated, truncated, info = env.step(np.array([0.0, 1.0], dtype=np.float32))
        assert reward == pytest.approx(want["reward"], abs=1e-6), f"step {k}"
        # The observation's first number is the robot's distance to its goal.
        d = np.hypot(want["robot"]["gx"] - want["robot"]["px"], want["robot"]["gy"] - want["robot"]["py"])
        assert obs[0] == pytest.approx(d, abs=1e-4), f"step {k}"
        ended = want["info"] in ("Collision", "Reaching goal", "Timeout")
        assert terminated == (want["info"] in ("Collision", "Reaching goal")), f"step {k}"
        assert truncated == (want["info"] == "Timeout"), f"step {k}"
        if ended:
            assert k == len(steps) - 1
            expected = {"Collision": "collision", "Reaching goal": "success", "Timeout": "timeout"}[want["info"]]
            assert info["outcome"] == expected
            assert info["episode"]["outcome"] == expected and info["episode"]["steps"] == k
    assert terminated or truncated


def test_a_constant_policy_reproduces_evals_linear_robot_on_cases_0_to_99():
    with open(HERE / "data" / "linear-test-0-99.csv") as f:
        expected = list(csv.DictReader(f))
    summary, rows = empowernav.evaluate(lambda obs: [0.0, 1.0], episodes=100, empowerment=False)
    assert len(rows) == len(expected) == 100
    for got, want in zip(rows, expected):
        assert got["case"] == int(want["case"])
        assert got["outcome"] == want["outcome"], f"case {want['case']}"
        assert got["steps"] == int(want["steps"]), f"case {want['case']}"
        assert got["time"] == float(want["time"])
        assert got["total_reward"] == pytest.approx(float(want["total_reward"]), abs=1e-12)
    outcomes = [w["outcome"] for w in expected]
    assert summary["episodes"] == 100
    assert summary["collision_rate"] == pytest.approx(outcomes.count("collision") / 100)
    assert summary["mean_empowerment"] is None


def test_the_shipped_example_onnx_file_evaluates_as_the_constant_policy():
    example = HERE.parent.parent / "assets" / "models" / "onnx" / "straight-up.onnx"
    a, rows_a = empowernav.evaluate(str(example), episodes=20, empowerment=False)
    b, rows_b = empowernav.evaluate(lambda obs: [0.0, 1.0], episodes=20, empowerment=False)
    assert [r["outcome"] for r in rows_a] == [r["outcome"] for r in rows_b]
    assert a["collision_rate"] == b["collision_rate"]


def test_empowerment_is_in_info_each_step_and_its_mean_in_the_summary():
    with pytest.raises(RuntimeError, match="record_episodes=True"):
        make(humans=5).unwrapped.summary()
    env = make(humans=5, record_episodes=True)
    env.reset(options={"case": 3})
    per_step = []
    while True:
        _, _, terminated, truncated, info = env.step([0.0, 1.0])
        assert info["empowerment"].shape == (5,) and np.all(np.isfinite(info["empowerment"]))
        assert info["discomfort"].dtype == bool and info["gaps"].shape == (5,)
        assert info["min_gap"] == pytest.approx(info["gaps"].min())
        per_step.append(info["empowerment"])
        if terminated or truncated:
            break
    row = info["episode"]
    assert row["mean_empowerment"] == pytest.approx(float(np.mean(per_step)), abs=1e-5)
    assert env.unwrapped.summary()["mean_empowerment"] == pytest.approx(row["mean_empowerment"])


def test_reset_with_a_seed_is_deterministic():
    def run(seed):
        env = make(humans=7, scenario="square", empowerment=False)
        obs, _ = env.reset(seed=seed)
        out = [obs]
        for _ in range(15):
            obs, reward, terminated, truncated, _ = env.step([0.3, 0.8])
            out.append(np.append(obs, reward))
            if terminated or truncated:
                break
        return np.concatenate(out)

    assert np.array_equal(run(42), run(42))
    assert not np.array_equal(run(42), run(43))
    # No seed: the environment's own generator, seeded by a first reset with a seed.
    a, b = make(empowerment=False), make(empowerment=False)
    a.reset(seed=5), b.reset(seed=5)
    assert np.array_equal(a.reset()[0], b.reset()[0])


def test_the_vector_env_equals_single_envs_seed_for_seed_through_autoresets():
    n, seed, steps = 4, 100, 120
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, size=(steps, n, 2)).astype(np.float32)
    vec = empowernav.VectorEnv(n, humans=5, empowerment=True)
    obs, _ = vec.reset(seed=seed)
    got = [(obs.copy(), None, None)]
    for k in range(steps):
        obs, rewards, terminated, truncated, info = vec.step(actions[k])
        got.append((obs.copy(), rewards.copy(), terminated | truncated, info["_reset"].copy(), info["empowerment"].copy()))
    resets = 0
    for i in range(n):
        env = make(humans=5, empowerment=True)
        next_seed = seed + i
        obs, _ = env.reset(seed=next_seed)
        assert np.array_equal(obs, got[0][0][i])
        done = False
        for k in range(steps):
            o, r, ended, was_reset, emp = (got[k + 1][j][i] for j in range(5))
            if done:
                # The step after an end resets the world on its next seed.
                next_seed += n
                want, _ = env.reset(seed=next_seed)
                assert was_reset and r == 0.0 and not ended and np.array_equal(o, want), f"world {i} step {k}"
                resets += 1
                done = False
                continue
            want, reward, t1, t2, info = env.step(actions[k][i])
            assert not was_reset and np.array_equal(o, want) and r == reward and ended == (t1 or t2), f"world {i} step {k}"
            assert np.array_equal(emp, info["empowerment"]), f"world {i} step {k}"
            done = t1 or t2
    assert resets > 0, "the run crosses episode ends"


@pytest.mark.parametrize("kwargs, says", [
    ({"humans": 51}, "humans = 51 is out of range: allowed an integer in 0..=50"),
    ({"humans": -1}, "humans = -1 is out of range"),
    ({"humans": 2.5}, "humans = 2.5 is out of range"),
    ({"scenario": "hexagon"}, 'scenario = "hexagon" is out of range: allowed circle, square, frontal_approach'),
    ({"scenario": 3}, "scenario = 3 is out of range"),
    ({"visible": "yes"}, "visible = 'yes' is out of range"),
    ({"humans_observed": 0}, "humans_observed = 0 is out of range"),
    ({"config": "/nonexistent/env.toml"}, "config: cannot read /nonexistent/env.toml"),
])
def test_bad_arguments_raise_value_error_naming_them(kwargs, says):
    with pytest.raises(ValueError, match=None) as e:
        make(**kwargs)
    assert says in str(e.value)


def test_a_config_file_is_checked_as_the_toml_config_is(tmp_path):
    bad = tmp_path / "env.toml"
    bad.write_text("[env]\ntime_step = -1\n")
    with pytest.raises(ValueError) as e:
        make(config=str(bad))
    assert "env.time_step = -1 is out of range" in str(e.value)
    good = tmp_path / "good.toml"
    good.write_text("[env]\ntime_limit = 5\n")
    env = make(config=str(good), empowerment=False)
    env.reset(options={"case": 0})
    assert env.unwrapped._worlds.time_limit == 5


@pytest.mark.parametrize("action, says", [
    ([0.0, 1.0, 2.0], "action has shape (3,): allowed (2,)"),
    ([[0.0, 1.0], [0.0, 1.0]], "action has shape (2, 2)"),
    ([np.nan, 1.0], "allowed finite numbers"),
    ([np.inf, 0.0], "allowed finite numbers"),
    ("up", "action = 'up' is out of range"),
])
def test_bad_actions_raise_and_leave_the_episode_as_it_was(action, says):
    env = make(empowerment=False)
    env.reset(options={"case": 1})
    with pytest.raises(ValueError) as e:
        env.step(action)
    assert says in str(e.value)
    env.step([0.0, 1.0])


def test_bad_reset_options_and_stepping_an_ended_episode_raise():
    env = make(empowerment=False).unwrapped
    for options, says in [({"case": 1000}, "case = 1000 is out of range: allowed an integer in 0..=999"),
                          ({"case": -1}, "case = -1 is out of range"),
                          ({"phase": "exam"}, "phase = 'exam' is out of range"),
                          ({"level": 3}, "unknown keys ['level']"),
                          ({"case": "x"}, "case = 'x' is out of range: allowed an integer in 0..=999")]:
        with pytest.raises(ValueError) as e:
            env.reset(options=options)
        assert says in str(e.value)
    with pytest.raises(ValueError, match="seed = -1 is out of range"):
        env.reset(seed=-1)
    with pytest.raises(RuntimeError, match="call reset"):
        env.step([0.0, 1.0])
    env.reset(options={"case": 0})
    while True:
        *_, terminated, truncated, _ = env.step([0.0, 1.0])
        if terminated or truncated:
            break
    with pytest.raises(RuntimeError, match="call reset"):
        env.step([0.0, 1.0])
    with pytest.raises(ValueError, match="num_envs = 0 is out of range"):
        empowernav.VectorEnv(0)
    with pytest.raises(ValueError, match="allowed a callable"):
        empowernav.evaluate(42, episodes=1)
    with pytest.raises(ValueError, match="episodes = 0 is out of range"):
        empowernav.evaluate(lambda o: [0, 1], episodes=0)
    with pytest.raises(ValueError, match="cannot read"):
        empowernav.evaluate("/nonexistent/mine.onnx", episodes=1)


def test_the_readme_example_runs_and_prints_what_the_readme_shows():
    import subprocess
    import sys
    out = subprocess.run([sys.executable, str(HERE.parent / "examples" / "quickstart.py")], capture_output=True,
                         text=True, timeout=300, check=True).stdout.splitlines()
    assert out[0].startswith("success 7.75 s; empowerment per human: [")
    assert out[1].startswith("success 0.99, collision 0.01, Mean Empowerment ")


def test_the_joint_observation_is_crowdnavs_joint_state():
    check_env(make(humans=5, obs_type="joint", empowerment=False).unwrapped, skip_render_check=True)
    recorded = json.loads((CROWDNAV / "case2_linear_visible.json").read_text())
    env = make(humans=5, obs_type="joint", empowerment=False, visible=True)
    obs, _ = env.reset(options={"case": 2})
    assert env.observation_space.contains(obs)
    for k, want in enumerate(recorded["steps"]):
        if k > 0:
            # The recorded Linear robot's action, as (vx, vy) / v_pref; the humans see it.
            obs, *_ = env.step(np.array(want["action"], dtype=np.float32) / want["robot"]["v_pref"])
        r = want["robot"]
        expect = [r["px"], r["py"], r["vx"], r["vy"], r["radius"], r["gx"], r["gy"], r["v_pref"]]
        assert obs["robot"][:8] == pytest.approx(expect, abs=1e-4), f"step {k}"
        humans = [[h["px"], h["py"], h["vx"], h["vy"], h["radius"]] for h in want["humans"]]
        assert obs["humans"] == pytest.approx(np.array(humans, dtype=np.float32), abs=1e-4), f"step {k}"
    vec = empowernav.VectorEnv(3, humans=4, obs_type="joint")
    obs, _ = vec.reset(seed=9)
    assert obs["robot"].shape == (3, 9) and obs["humans"].shape == (3, 4, 5)
    assert vec.observation_space.contains(obs)
    with pytest.raises(ValueError, match="obs_type = 'image' is out of range"):
        make(obs_type="image")



def test_the_exact_references_are_in_the_infos():
    import math
    env = empowernav.CrowdNavEnv(humans=1, measures="reach,map_exact")
    env.reset(seed=3)
    _, _, _, _, info = env.step(np.array([0.0, 0.0], dtype=np.float32))
    assert "empowerment" not in info, "only the measures asked for"
    assert info["reach"].shape == (1,) and info["options_free"].shape == (1,) and info["map_exact"].shape == (1,)
    assert 0.0 <= info["reach"][0] <= math.log(33) + 1e-9
    assert 1 <= info["options_free"][0] <= 33
    # All three by default with empowerment on; none with it off.
    env = empowernav.CrowdNavEnv(humans=5)
    env.reset(seed=3)
    _, _, _, _, info = env.step(np.array([0.0, 1.0], dtype=np.float32))
    assert {"empowerment", "reach", "options_free", "map_exact"} <= set(info)
    env = empowernav.CrowdNavEnv(humans=5, empowerment=False)
    env.reset(seed=3)
    _, _, _, _, info = env.step(np.array([0.0, 1.0], dtype=np.float32))
    assert not {"empowerment", "reach", "map_exact"} & set(info)
    with pytest.raises(ValueError, match="unknown measure \"options\""):
        empowernav.CrowdNavEnv(measures="reach,options")
    with pytest.raises(ValueError, match="needs empowerment=True"):
        empowernav.CrowdNavEnv(measures="paper", empowerment=False)


def test_a_scenario_with_walls_needs_the_observation_that_sees_them():
    with pytest.raises(ValueError, match='obs_type = "sac" is out of range: allowed "sac-walls" for scenario "doorway"'):
        make(scenario="doorway", empowerment=False)
    env = make(scenario="doorway", obs_type="sac-walls", empowerment=False)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (5 + 7 * 5 + 16,)
    # The robot starts 4 m below the doorway's wall: nothing within 4 m yet. Walked 1.5 m up, the
    # rays beside the goal's see the wall (2.5 m straight ahead, farther aslant); the one towards
    # the goal goes through the door and sees nothing.
    assert np.all(obs[-16:] == 4.0)
    for _ in range(6):
        obs, *_ = env.step(np.array([0.0, 1.0], np.float32))
    rays = obs[-16:]
    assert np.all((rays > 0) & (rays <= 4.0))
    assert rays[0] == 4.0, rays
    assert 2.5 < rays[2] < 4.0 and 2.5 < rays[14] < 4.0, rays
    check_env(env.unwrapped, skip_render_check=True)
    # Open floor: the rays are all 4 (nothing within range), and plain "sac" still works.
    open_floor, _ = make(scenario="circle", obs_type="sac-walls", empowerment=False).reset(seed=0)
    assert np.all(open_floor[-16:] == 4.0)
    assert make(scenario="circle", empowerment=False).reset(seed=0)[0].shape == (40,)
