#!/usr/bin/env python3
"""Steps per second of the dlcs Gymnasium envs, driven from Python (issue 15: >= 200,000).

    python scripts/bench_env.py [--steps 200000] [--repeats 3] [--ids dlcs/Chase-v0 ...]

Three figures per env, each the best of ``--repeats`` timed loops of ``--steps`` steps over a
pre-drawn array of random actions (episodes reset as they end):

- ``core``: ``env.unwrapped._core.step(a)``, the Rust call alone;
- ``env``: ``env.unwrapped.step(a)``, the ``gymnasium.Env`` an agent holds;
- ``make``: the env as ``gymnasium.make`` returns it (its order-enforcing and passive-checker
  wrappers add Python frames per step);

and ``env cpu``: the ``env`` loop's steps per second of this process's CPU time, the figure that
other processes on a shared machine move least (wall-clock rates drop with the machine's load).
A timing, not a test.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np

import dlcs.envs as envs


def timed(step: Callable[[int], Any], reset: Callable[[], Any], actions: list[int]) -> tuple[float, float]:
    """Steps per second of wall-clock and of CPU time."""
    reset()
    w0, c0 = time.perf_counter(), time.process_time()
    for a in actions:
        r = step(a)
        if r[2] or r[3]:
            reset()
    w, c = time.perf_counter() - w0, time.process_time() - c0
    return len(actions) / w, len(actions) / c


def bench(env_id: str, observation: str | None, steps: int, repeats: int) -> dict[str, float]:
    kwargs: dict[str, Any] = {} if observation is None else {"observation": observation}
    made = gym.make(env_id, **kwargs)
    env = made.unwrapped
    assert isinstance(env, envs.RobotTaskEnv | envs.MazeEnv)
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(8, size=steps).tolist()
    core = env._core
    ways: dict[str, tuple[Callable[[int], Any], Callable[[], Any]]] = {
        "core": (core.step, lambda: core.reset(None)),
        "env": (env.step, env.reset),
        "make": (made.step, made.reset),
    }
    out: dict[str, float] = {}
    for name, (s, r) in ways.items():
        runs = [timed(s, r, actions) for _ in range(repeats)]
        out[name] = max(w for w, _ in runs)
        if name == "env":
            out["env cpu"] = max(c for _, c in runs)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=200_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--ids", nargs="*", default=None)
    args = ap.parse_args()
    cases: list[tuple[str, str | None]] = []
    for env_id in args.ids or [*envs.ROBOT_IDS, *envs.MAZE_IDS]:
        cases.append((env_id, None))
        if env_id in envs.ROBOT_IDS and args.ids is None:
            cases += [(env_id, "thesis"), (env_id, "raw")]
    print(f"{'env':<22} {'observation':<11} {'core':>10} {'env':>10} {'make':>10} {'env cpu':>10}   steps/s")
    for env_id, obs in cases:
        r = bench(env_id, obs, args.steps, args.repeats)
        label = obs or ("message" if env_id in envs.ROBOT_IDS else "cells")
        print(f"{env_id:<22} {label:<11} {r['core']:>10,.0f} {r['env']:>10,.0f} {r['make']:>10,.0f} {r['env cpu']:>10,.0f}")


if __name__ == "__main__":
    main()
