"""dlcs.envs (issue 15): the Gymnasium environments of the robot's tasks and the mazes."""

from __future__ import annotations

import subprocess
import sys
from typing import Any

import numpy as np
import pytest

pytest.importorskip("gymnasium")
import gymnasium as gym  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

import dlcs  # noqa: E402
import dlcs.envs as envs  # noqa: E402
from dlcs.references import reference_config  # noqa: E402

ALL_IDS = [*envs.ROBOT_IDS, *envs.MAZE_IDS]


def test_import_dlcs_does_not_import_gymnasium() -> None:
    code = "import sys, dlcs; assert 'gymnasium' not in sys.modules and 'dlcs.envs' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)
    # Without the extra, importing the envs says what to install.
    code = ("import sys; sys.modules['gymnasium'] = None\n"
            "try:\n    import dlcs.envs\nexcept ImportError as e:\n    assert 'dlcs[gym]' in str(e), e\n"
            "else:\n    raise SystemExit('imported')")
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_check_env_passes_for_every_registered_env(env_id: str) -> None:
    env = gym.make(env_id)
    assert isinstance(env.action_space, gym.spaces.Discrete) and env.action_space.n == 8
    check_env(env.unwrapped, skip_render_check=True)


# The slots' message widths (L1, L2, L3) under each profile; `robot` observes all three.
WIDTHS = {"thesis": (4, 4, 4), "feasible": (4, 12, 12), "feasible+l1_mask": (12, 12, 12)}


@pytest.mark.parametrize("observation", ["message", "thesis", "feasible", "raw"])
@pytest.mark.parametrize("task", envs.TASKS)
def test_check_env_passes_for_every_observation(task: str, observation: envs.Observation) -> None:
    env = envs.RobotTaskEnv(task, observation=observation)
    check_env(env, skip_render_check=True)
    if observation == "raw":
        width = len(envs.PERCEPT_NAMES)
    else:
        # "message" is the config's task.sensors: the default preset's feasible (R4).
        w = WIDTHS["feasible" if observation == "message" else observation]
        width = {"chase": w[0], "avoid": w[1], "escape": w[2], "robot": sum(w)}[task]
    assert env.observation_space.shape == (width,)


@pytest.mark.parametrize("profile", list(WIDTHS))
def test_the_observation_honours_task_sensors(profile: str) -> None:
    sensors, _, mask = profile.partition("+")
    cfg = dlcs.ExperimentConfig.from_dict({"task": {"sensors": sensors, "l1_mask": bool(mask)}})
    for task, width in zip(envs.TASKS, (*WIDTHS[profile], sum(WIDTHS[profile]))):
        env = envs.RobotTaskEnv(task, config=cfg)
        assert env.observation_space.shape == (width,), (profile, task)
        obs, _ = env.reset(seed=3)
        assert obs.shape == (width,)


def rollout(env: gym.Env[Any, Any], seed: int, steps: int, actions: int = 99) -> list[Any]:
    """Observations, rewards, flags, infos of `steps` moves drawn from `actions`'s stream."""
    rng = np.random.default_rng(actions)
    obs, _ = env.reset(seed=seed)
    out: list[Any] = [obs.tolist()]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(int(rng.integers(8)))
        out.append((obs.tolist(), r, term, trunc, sorted(info.items())))
        if term or trunc:
            obs, _ = env.reset()
            out.append(obs.tolist())
    return out


@pytest.mark.parametrize("env_id", ALL_IDS)
def test_the_same_seed_gives_the_same_trajectory(env_id: str) -> None:
    kwargs: dict[str, Any] = {"max_steps": 150} if env_id in envs.ROBOT_IDS else {}
    a = rollout(gym.make(env_id, **kwargs), seed=5, steps=400)
    b = rollout(gym.make(env_id, **kwargs), seed=5, steps=400)
    assert a == b
    c = rollout(gym.make(env_id, **kwargs), seed=6, steps=400)
    assert a != c, "another seed, another world"


def test_a_seeded_reset_restarts_the_streams_and_an_unseeded_one_goes_on() -> None:
    env = envs.RobotTaskEnv("chase", max_steps=100)
    first = rollout(env, seed=11, steps=250)
    assert rollout(env, seed=11, steps=250) == first
    env.reset(seed=11)
    start = env.state()
    env.reset()
    assert env.state() != start, "a new episode places the prey anew"


def test_info_says_which_moves_were_correct_and_the_reward_agrees() -> None:
    for task in envs.TASKS:
        env = envs.RobotTaskEnv(task, max_steps=10_000)
        env.reset(seed=3)
        rng = np.random.default_rng(0)
        for _ in range(2_000):
            before = env.correct_moves()
            a = int(rng.integers(8))
            _, r, term, trunc, info = env.step(a)
            assert info["correct_moves"] == before
            assert info["correct"] == bool(before >> a & 1) == (r == 1.0), task
            assert not term
    maze = envs.MazeEnv("Maze4")
    maze.reset(seed=1)
    for _ in range(500):
        before = maze.correct_moves()
        a = envs.moves_of(before)[0]  # always a move on a shortest path
        _, r, term, trunc, info = maze.step(a)
        assert info["correct"] and not trunc
        if term:
            assert r == 1.0
            maze.reset()


def test_the_optimal_maze_agent_reaches_food_in_the_published_mean() -> None:
    for name in envs.MAZES:
        env = envs.MazeEnv(name)
        env.reset(seed=2)
        steps, problems = 0, 0
        while problems < 400:
            _, _, term, trunc, info = env.step(envs.moves_of(env.correct_moves())[0])
            steps += 1
            assert not trunc
            if term:
                problems += 1
                env.reset()
        # Random starts: the mean over problems approaches the mean over start cells.
        assert abs(steps / problems - env.optimum) < 0.08 * env.optimum, name


def test_bad_arguments_name_what_is_wrong() -> None:
    with pytest.raises(dlcs.ConfigError, match="task 'fly'"):
        envs.RobotTaskEnv("fly")
    with pytest.raises(dlcs.ConfigError, match="observation 'rgb'"):
        envs.RobotTaskEnv("chase", observation="rgb")  # type: ignore[arg-type]
    with pytest.raises(dlcs.ConfigError, match="env.max_steps"):
        envs.RobotTaskEnv("chase", max_steps=0)
    with pytest.raises(dlcs.ConfigError, match="env.p_blocked"):
        envs.RobotTaskEnv("avoid", p_blocked=1.5)
    with pytest.raises(dlcs.ConfigError, match="maze 'woods9'"):
        envs.MazeEnv("woods9")
    env = envs.RobotTaskEnv("chase")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="action 8"):
        env.step(8)
    env.step(np.int64(3))  # numpy integers, as Discrete.sample() returns them


# The random controller's measure of each task's phase, in the summary: (phase, metric).
BASELINES = {"chase": ("A1", "basic"), "avoid": ("A2", "basic"), "escape": ("A3", "basic"),
             "robot": ("C", "global")}


@pytest.mark.parametrize("task", envs.TASKS)
def test_a_random_agent_scores_the_random_controllers_baseline(task: str) -> None:
    n = 20_000
    phase, metric = BASELINES[task]
    # The `xcs` preset: one world, straight-line sensors, where every avoid trial is blocked (under
    # the default's `path` sensors most are not, and A2 judges only those that are).
    cfg = dlcs.ExperimentConfig.preset("xcs")
    cfg.schedule.phase_length = n
    cfg.schedule.only = [phase]  # type: ignore[list-item]
    exp = dlcs.Experiment(reference_config(cfg, "random"), seed=21)
    exp.run(progress=False)
    s = exp.summary()
    row = s.filter((s["phase"] == phase) & (s["metric"] == metric))
    baseline = float(row["cumulative"][0])

    env = gym.make(f"dlcs/{task.capitalize()}-v0", config=cfg)
    env.reset(seed=22)
    env.action_space.seed(23)
    correct = 0
    for _ in range(n):
        *_, info = env.step(env.action_space.sample())
        correct += info["correct"]
    # Over seeds, either figure's standard deviation is about 0.002-0.003 (measured: 5 seeds of
    # 20,000 steps, docs/ENVS.md); 0.015 is some 4 of the difference's. A wrong correct set is
    # far off: random moves score about 0.12 in chase and escape, 0.34 in avoid, 0.13 in robot.
    assert abs(correct / n - baseline) < 0.015, (task, correct / n, baseline)


def test_the_q_learning_example_matches_the_rust_table() -> None:
    import importlib.util
    from pathlib import Path

    path = Path(__file__).parents[2] / "examples" / "q_learning_chase.py"
    spec = importlib.util.spec_from_file_location("q_learning_chase", path)
    assert spec is not None and spec.loader is not None
    ex = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = ex  # dataclasses look their module up
    spec.loader.exec_module(ex)
    s = ex.SETTINGS[0]
    q, _ = ex.q_learning(s, 4_000, seed=1, window=500)
    table, _ = ex.rust_table(s, 4_000, seed=1)
    # Both learn (random moves score about 0.12); the table's 16 outputs cost it a little more
    # exploration early on.
    assert q > 0.8 and table > 0.8
    assert abs(q - table) < 0.04, (q, table)
