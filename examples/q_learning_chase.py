#!/usr/bin/env python3
"""Tabular Q-learning on ``dlcs/Chase-v0`` from Python, against the in-Rust table learner
(``learners.l1.kind = "table"``) on phase A1 of the same worlds (docs/ENVS.md).

Both learners see L1's 4 message bits, choose ε-greedily (ties broken at random) and update
Q(s, a) ← Q(s, a) + α (r + γ max_a' Q(s', a') − Q(s, a)) (Watkins 1989; α = 1/n, the sample
average, when no step size is given; Sutton & Barto 2018, §2.4, §6.5), from the initial value 1
(optimistic for rewards ±1, §2.6). The Rust table answers 16 outputs (the behaviour flag too,
which L1 is not judged on), the env takes the 8 moves. Measure: the fraction of correct moves
over the phase (A1's ``basic``) and over its last ``recording.window`` moves.

    python examples/q_learning_chase.py [--steps 20000] [--seeds 5]
"""

from __future__ import annotations

import argparse
import statistics
from dataclasses import dataclass

import gymnasium as gym
import numpy as np

import dlcs
import dlcs.envs  # noqa: F401  (registers the ids)


@dataclass
class Setting:
    name: str
    epsilon: float = 0.1
    step_size: float | None = None
    gamma: float = 0.0
    initial_value: float = 1.0


SETTINGS = [
    Setting("table defaults (eps 0.1, 1/n, gamma 0)"),
    Setting("Q-learning (eps 0.1, alpha 0.1, gamma 0.5)", step_size=0.1, gamma=0.5),
]


def phase_config(steps: int) -> dlcs.ExperimentConfig:
    # The `xcs` preset: phase A1 in the default layout with the straight-line sensors, the world
    # the env's Chase task is (the default preset draws a new layout every 500 iterations).
    cfg = dlcs.ExperimentConfig.preset("xcs")
    cfg.schedule.phase_length = steps
    cfg.schedule.only = ["A1"]
    return cfg


def q_learning(s: Setting, steps: int, seed: int, window: int) -> tuple[float, float]:
    """Fraction of correct moves over `steps` moves and over the last `window` of them."""
    env = gym.make("dlcs/Chase-v0", config=phase_config(steps))
    rng = np.random.default_rng(seed)
    q: dict[bytes, list[float]] = {}
    n: dict[bytes, list[int]] = {}
    obs, _ = env.reset(seed=seed)
    state = obs.tobytes()
    correct = np.zeros(steps, dtype=bool)
    for t in range(steps):
        qs = q.setdefault(state, [s.initial_value] * 8)
        if rng.random() < s.epsilon:
            a = int(rng.integers(8))
        else:
            best = max(qs)
            ties = [k for k in range(8) if qs[k] == best]
            a = ties[int(rng.integers(len(ties)))]
        obs, r, terminated, truncated, info = env.step(a)
        correct[t] = info["correct"]
        nxt = obs.tobytes()
        target = float(r)
        if s.gamma > 0 and not terminated:
            target += s.gamma * max(q.get(nxt, [s.initial_value] * 8))
        visits = n.setdefault(state, [0] * 8)
        visits[a] += 1
        alpha = s.step_size if s.step_size is not None else 1.0 / visits[a]
        qs[a] += alpha * (target - qs[a])
        state = nxt
    return float(correct.mean()), float(correct[-window:].mean())


def rust_table(s: Setting, steps: int, seed: int) -> tuple[float, float]:
    cfg = phase_config(steps)
    cfg.learners.l1.kind = "table"
    t = cfg.learners.l1.table
    t.epsilon, t.step_size, t.gamma, t.initial_value = s.epsilon, s.step_size, s.gamma, s.initial_value
    exp = dlcs.Experiment(cfg, seed=seed)
    exp.run(progress=False)
    sm = exp.summary()
    row = sm.filter((sm["phase"] == "A1") & (sm["metric"] == "basic"))
    return float(row["cumulative"][0]), float(row["window"][0])


def mean_sd(xs: list[float]) -> str:
    return f"{statistics.mean(xs):.3f} ± {statistics.stdev(xs):.3f}" if len(xs) > 1 else f"{xs[0]:.3f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=20_000)
    ap.add_argument("--seeds", type=int, default=5)
    args = ap.parse_args()
    window = dlcs.ExperimentConfig().recording.window
    seeds = range(1000, 1000 + args.seeds)
    print(f"phase A1, {args.steps} moves, seeds {seeds.start}..{seeds.stop - 1} (mean ± sd over seeds)")
    print(f"{'setting':<44} {'learner':<22} {'phase':>14} {'last ' + str(window):>14}")
    for s in SETTINGS:
        runs: dict[str, list[tuple[float, float]]] = {
            "Q-learning (env)": [q_learning(s, args.steps, seed, window) for seed in seeds],
            "table (Rust, A1)": [rust_table(s, args.steps, seed) for seed in seeds],
        }
        for label, res in runs.items():
            print(f"{s.name:<44} {label:<22} {mean_sd([r[0] for r in res]):>14} "
                  f"{mean_sd([r[1] for r in res]):>14}")

if __name__ == "__main__":
    main()
