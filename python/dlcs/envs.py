"""Gymnasium environments of the robot's tasks and of lcs-core's grid mazes.

Needs the ``gym`` extra (``pip install 'dlcs[gym]'``). ``import dlcs`` does not import this module
or Gymnasium; ``import dlcs.envs`` registers the ids::

    import gymnasium as gym
    import dlcs.envs

    env = gym.make("dlcs/Chase-v0")                    # or gym.make("dlcs.envs:dlcs/Chase-v0")
    obs, info = env.reset(seed=1000)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    info["correct"], info["correct_moves"]             # was the move right; the right moves

Ids (:data:`ROBOT_IDS`, :data:`MAZE_IDS`):

- ``dlcs/Chase-v0``, ``dlcs/Avoid-v0``, ``dlcs/Escape-v0``: the worlds of phases A1 (L1 chases,
  catches, delivers; no obstacles, no danger), A2 (one-step trials in blocked situations; nothing
  moves) and A3 (danger episodes of ``schedule.a3_episode`` moves; the predator pursues), each as
  its phase sets it up; ``dlcs/Robot-v0``: phase C's full world (obstacles, random danger), each
  move judged by the slot of the appropriate behaviour (DESIGN B3, B7).
- ``dlcs/Woods1-v0``, ``dlcs/Woods2-v0``, ``dlcs/Maze4-v0``, ``dlcs/Maze5-v0``,
  ``dlcs/Maze6-v0``, ``dlcs/Woods14-v0``: lcs-core's mazes; a problem starts on a random empty
  cell and ends at food (terminated, reward 1) or after ``max_steps`` moves (truncated).

Actions: ``Discrete(8)``, the moves 0 N, 1 NE, ... 7 NW. The behaviour flag a robot slot also
answers is the coordinators' plumbing: the env states the true one, so a move is judged and
rewarded alone, by the slot's reinforcement programme (``reward`` of the config: constant R+ / R-,
or enhanced).

Observations (robot tasks, ``observation=``): ``"message"`` (the default): the slot's message as
the controller reads it, from the task's one encoder under the config's ``task.sensors`` (the
product's ``path`` by default, of ``feasible``'s widths: L2's and L3's 12 bits, the 4 of the
thesis followed by the 8 infeasible moves, N first; L1's 4, or 12 with ``task.l1_mask``;
``Robot``: L1's, L2's and L3's messages side by side), ``MultiBinary``; ``"thesis"`` / ``"feasible"`` / ``"path"``: the same with
``task.sensors`` set to that profile; ``"raw"``: the percepts of
:data:`PERCEPT_NAMES` as a float32 ``Box`` (bearings in radians clockwise from north, distances in
world units, flags 0/1). Mazes: the 8 neighbouring cells' codes (2 or 3 bits each, N first).

``info`` of a step: ``correct_moves`` (int, bit d = move d) is the set of moves judged correct in
the state the move was chosen in, ``correct`` whether the move was in it, ``events`` (robot tasks)
sim2d's event bits of the move (:data:`dlcs.experiment.EVENT_BITS`). The fraction of correct
moves of any agent is the mean of ``info["correct"]``; ``env.unwrapped.correct_moves()`` gives
the set of the current state, before a move.

Seeds: ``reset(seed=s)`` builds the world from the streams an :class:`dlcs.Experiment` of seed
``s`` uses, so the first ``Chase`` episode is phase A1's world of that run; ``reset()`` goes on
with the streams (a new episode, reproducible after a seeded reset). An episode of a robot task
lasts ``max_steps`` moves (default: the config's phase length) and is truncated, never
terminated.

Each step is one call into Rust, which builds the whole step tuple (``scripts/bench_env.py``).
"""

from __future__ import annotations

from typing import Any, Literal, SupportsFloat

import numpy as np
import numpy.typing as npt

try:
    import gymnasium as gym
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover - the extra is missing
    raise ImportError("dlcs.envs needs Gymnasium: pip install 'dlcs[gym]'") from e

from . import _core
from .config import ExperimentConfig
from .experiment import check_count, check_seed

Observation = Literal["message", "thesis", "feasible", "path", "raw"]
ObsType = npt.NDArray[Any]
ActType = int | np.integer[Any]
StepResult = tuple[ObsType, SupportsFloat, bool, bool, dict[str, Any]]

TASKS: tuple[str, ...] = ("chase", "avoid", "escape", "robot")
MAZES: tuple[str, ...] = ("Woods1", "Woods2", "Maze4", "Maze5", "Maze6", "Woods14")
ROBOT_IDS: dict[str, str] = {f"dlcs/{t.capitalize()}-v0": t for t in TASKS}
MAZE_IDS: dict[str, str] = {f"dlcs/{m}-v0": m for m in MAZES}
PERCEPT_NAMES: tuple[str, ...] = tuple(_core.RobotEnv.percept_names())
MOVES: tuple[str, ...] = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")


#: Moves of one episode at most (``max_steps``): the bound of a run (docs/DECISIONS.md F3).
MAX_STEPS = 10_000_000_000


class ResetNeeded(gym.error.ResetNeeded, AssertionError):
    """``step`` before the first ``reset`` (Gymnasium's ``ResetNeeded``; also an AssertionError,
    the convention of envs that check their calls)."""


def check_action(action: object) -> int:
    """``action`` as a move 0..7, else a ValueError saying what was expected (Gymnasium: a clear
    error, not a TypeError or OverflowError from the binding)."""
    value: object = action
    if isinstance(action, np.ndarray) and action.ndim == 0:
        value = action.item()
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or not 0 <= int(value) < 8:
        raise ValueError(f"action {action!r}: expected an integer move in 0..7 (Discrete(8): 0 N, 1 NE, ... 7 NW)")
    return int(value)


def moves_of(mask: int) -> list[int]:
    """The moves of a ``correct_moves`` mask, in order."""
    return [d for d in range(8) if mask >> d & 1]


class _Seeded(gym.Env[ObsType, ActType]):
    """Gymnasium's seeding over a core whose ``reset(seed)`` rebuilds its random streams."""

    metadata: dict[str, Any] = {"render_modes": []}
    _core: _core.RobotEnv | _core.MazeEnv
    _seeded: bool = False

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[ObsType, dict[str, Any]]:
        if seed is not None:
            check_seed(seed)  # before Gymnasium's own check, whose error names no field
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            # Unseeded from the start: a world from Gymnasium's entropy-seeded generator.
            seed = int(self.np_random.integers(1 << 63))
        self._seeded = True
        return self._core.reset(None if seed is None else check_seed(seed))

    def step(self, action: ActType) -> StepResult:
        if not self._seeded:
            raise ResetNeeded("step() before reset(): call env.reset() (seed=... for a reproducible world) first")
        return self._core.step(check_action(action))

    def correct_moves(self) -> int:
        """The moves judged correct in the current state (bit d = move d)."""
        return self._core.correct_moves()


class RobotTaskEnv(_Seeded):
    """One of the robot's tasks (``chase``, ``avoid``, ``escape``, ``robot``) in the world, reward
    programme and schedule of ``config`` (default: the default preset's, which the presets share).

    ``max_steps``: moves per episode (default: the phase length); ``p_blocked`` (``avoid``): the
    probability that a trial is a blocked situation (A2 draws 0.5; on an unblocked trial every
    move is correct, so the default 1 poses the trials A2's avoid measure counts)."""

    def __init__(
        self,
        task: str = "chase",
        *,
        observation: Observation = "message",
        config: ExperimentConfig | None = None,
        max_steps: int | None = None,
        p_blocked: float = 1.0,
    ) -> None:
        if isinstance(config, dict):
            config = ExperimentConfig.from_dict(config)
        # What cannot cross into Rust (types, negative counts) is named here; values, by Rust.
        if config is not None and not isinstance(config, ExperimentConfig):
            raise _core.ConfigError(f"config {type(config).__name__}: expected a dlcs.ExperimentConfig or a dict of "
                                    "its fields")
        cfg = config if config is not None else ExperimentConfig()
        if not isinstance(task, str):
            raise _core.ConfigError(f"task {task!r}: expected one of {', '.join(TASKS)}")
        if not isinstance(observation, str):
            raise _core.ConfigError(f"observation {observation!r}: expected one of message, thesis, feasible, raw")
        if max_steps is not None:
            max_steps = check_count("max_steps", max_steps, 0, MAX_STEPS)
        if isinstance(p_blocked, bool) or not isinstance(p_blocked, (int, float)):
            raise _core.ConfigError(f"p_blocked {p_blocked!r}: expected a probability in [0, 1]")
        self._core = self._robot = _core.RobotEnv(
            cfg.to_json(), task, observation=observation, max_steps=max_steps, p_blocked=float(p_blocked)
        )
        self.action_space = spaces.Discrete(8)
        self.observation_space: spaces.Space[ObsType]
        if observation == "raw":
            low, high = self._robot.percept_bounds()
            self.observation_space = spaces.Box(low, high, dtype=np.float32)
        else:
            self.observation_space = spaces.MultiBinary(self._robot.observation_len)

    @property
    def task(self) -> str:
        return self._robot.task

    @property
    def max_steps(self) -> int:
        return self._robot.max_steps

    def state(self) -> dict[str, Any]:
        """Robot and object positions, ``carrying``, ``danger``."""
        return self._robot.state()


class MazeEnv(_Seeded):
    """One of lcs-core's mazes (:data:`MAZES`); a problem ends at food or after ``max_steps``
    moves (50, the step limit of lcs-core's maze trials)."""

    def __init__(self, name: str = "Woods1", *, max_steps: int = 50) -> None:
        if not isinstance(name, str):
            raise _core.ConfigError(f"maze {name!r}: expected one of {', '.join(MAZES)}")
        self._core = self._maze = _core.MazeEnv(name, max_steps=check_count("max_steps", max_steps, 0, MAX_STEPS))
        self.action_space = spaces.Discrete(8)
        self.observation_space = spaces.MultiBinary(self._maze.observation_len)

    @property
    def position(self) -> tuple[int, int]:
        """(x, y) of the animat, y growing southwards."""
        return self._maze.position

    @property
    def optimum(self) -> float:
        """Mean fewest steps to food over the start cells (the published optimum)."""
        return self._maze.optimum


def _register() -> None:
    for env_id, task in ROBOT_IDS.items():
        gym.register(id=env_id, entry_point="dlcs.envs:RobotTaskEnv", kwargs={"task": task})
    for env_id, name in MAZE_IDS.items():
        gym.register(id=env_id, entry_point="dlcs.envs:MazeEnv", kwargs={"name": name})


_register()

__all__ = [
    "MAZES",
    "MAZE_IDS",
    "MOVES",
    "MAX_STEPS",
    "PERCEPT_NAMES",
    "ResetNeeded",
    "ROBOT_IDS",
    "TASKS",
    "MazeEnv",
    "RobotTaskEnv",
    "check_action",
    "moves_of",
]
