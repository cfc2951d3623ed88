"""One run of the five-LCS robot controller through its training schedule.

    >>> exp = dlcs.Experiment(dlcs.ExperimentConfig(), seed=1000)
    >>> exp.run()                       # the whole schedule, with a progress bar
    >>> exp.summary()                   # final performance per phase and metric

Tables (polars DataFrames):

- ``curves()``: tidy long curves ``phase, t, metric, cumulative, window`` (plus the counts behind
  them), one row per metric every ``recording.curve_stride`` iterations. Phases are ``A1 A2 A3 B1
  B2 C`` (or ``H``, holistic, then ``C``): the names of :mod:`dlcs.measures`; phase ``A`` holds P_basic (A1-A3 pooled by t) and ``B`` P_coord.
- ``summary()``: ``phase, metric, cumulative, window, correct, total`` at the end of each phase,
  plus ``phase="A", metric="basic"`` and ``phase="B", metric="coord"``.
- ``events()``: per phase: its iterations, catches, deliveries, captures, collisions, danger
  onsets, the iterations from catches to deliveries (summed), the iterations stuck (position and
  messages as in the previous one), and per LCS GA calls, covering events and fallbacks.
- ``trajectory()``: the recorded phase-C iterations: robot and object positions, the active
  behaviour and slot, the events of each iteration, and per slot the rule its classifier
  system acted on (``rule_l1`` .. ``rule_c2`` as ``cond:action``, null when no classifier
  acted; ``row_l1`` .. its row in the population then).
- ``ceilings()``: per phase and slot that ran: ``visits``, ``states`` (distinct messages),
  ``achieved`` (the slot's own fraction correct) and ``ceiling`` (the score of the best fixed map
  message -> output on the visited states; L2 counted in blocked states, L3 in danger).
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Iterable
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl
from tqdm.auto import tqdm

from . import _core
from .config import ExperimentConfig

# The first seed of `dlcs run` and the default of every Python entry point (DECISIONS N3).
DEFAULT_SEED = 1000

LCS_NAMES = ("l1", "l2", "l3", "c1", "c2")
BEHAVIOURS = ("chase", "approach", "avoid", "escape")
# Bits of the trajectory's `events` column (sim2d Events::bits and the COLLISION flag).
EVENT_BITS = {
    "caught": 1,
    "delivered": 2,
    "respawned": 4,
    "danger_started": 8,
    "hidden": 16,
    "timeout": 32,
    "captured": 64,
    "collided": 1 << 15,
}


# The first seed of the generated layouts `Experiment.evaluate(generated=N)` tests in: far from
# every training seed and world stream, and no schedule trains in generated layouts yet.
HELD_OUT_SEED = 1_000_000

# The measures of a frozen test (dlcs::evaluate::TestOutcome), in table order.
FROZEN_TEST_MEASURES = ("global", "deliveries", "oracle_deliveries", "relative_deliveries", "loop_share",
                        "captures", "collisions", "stuck")

# `row_<slot>` of a slot whose decision did not come from a classifier (dlcs::acted::NO_RULE).
NO_RULE = (1 << 32) - 1

STEADY_STATE_COLUMNS = {"lcs": pl.String, "phase": pl.String, "t": pl.Int64, "delta_s": pl.Float64,
                        "delta_b": pl.Float64, "steady": pl.Boolean, "ga_called": pl.Boolean}


def check_seed(seed: object) -> int:
    """``seed`` if it is an integer in [0, 2^64) (the Rust core's u64), else a ConfigError."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 1 << 64:
        raise _core.ConfigError(f"seed = {seed!r}: expected an integer in [0, 2^64)")
    return seed


def check_count(name: str, value: object, lo: int = 0, hi: int = (1 << 64) - 1) -> int:
    """``value`` if it is an integer in [lo, hi], else a ConfigError naming ``name`` (counts
    that cross into Rust as u64 / u32, where a negative or fractional one is a bare
    OverflowError / TypeError)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lo <= int(value) <= hi:
        bound = f"in [{lo}, {hi}]" if hi < (1 << 64) - 1 else f">= {lo}"
        raise _core.ConfigError(f"{name} = {value!r}: expected an integer {bound}")
    return int(value)


def check_budget(value: object, name: str = "time_budget_s") -> float | None:
    """``None`` or a finite number of seconds >= 0, else a ConfigError naming ``name``."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)) \
            or not math.isfinite(float(value)) or float(value) < 0:
        raise _core.ConfigError(f"{name} = {value!r}: expected None or a finite number of seconds >= 0")
    return float(value)


@cache
def _labels() -> tuple[dict[int, str], dict[int, str]]:
    labels = _core.curve_labels()
    return dict(labels["phase"]), dict(labels["metric"])


def _code_column(codes: Any, mapping: dict[int, str], name: str) -> pl.Series:
    keys = pl.Series(name, codes)
    return keys.replace_strict(mapping, return_dtype=pl.String)


class Experiment:
    """A DLCS run. The loop runs in Rust; Python is called once per chunk, never per iteration."""

    def __init__(self, config: ExperimentConfig | None = None, seed: int = DEFAULT_SEED) -> None:
        """A run of ``config`` (default: the ``default`` preset) from ``seed`` (positional or
        keyword; default 1000, the first seed of ``dlcs run``). Same config and seed, same
        results, bit for bit."""
        given = config if config is not None else ExperimentConfig()
        self._exp = _core.Experiment(given.to_json(), seed=check_seed(seed))
        # The config as the Rust core runs it (normalised: e.g. the slots' widths set by the task).
        self.config = ExperimentConfig.from_json(self._exp.config_json())

    @classmethod
    def _wrap(cls, core: _core.Experiment) -> Experiment:
        exp = cls.__new__(cls)
        exp._exp = core
        exp.config = ExperimentConfig.from_json(core.config_json())
        return exp

    def save(self, path: str | Path) -> Path:
        """Save the whole run to ``path`` (versioned binary envelope), atomically.

        A crash during the save leaves any earlier file at ``path`` intact.
        """
        self._exp.save(Path(path))
        return Path(path)

    @classmethod
    def load(cls, path: str | Path) -> Experiment:
        """Load a run saved with :meth:`save`; it resumes exactly where it stopped.

        A truncated, corrupted or newer-version file raises :class:`dlcs.CheckpointError` and is
        left untouched.
        """
        return cls._wrap(_core.Experiment.load(Path(path)))

    def save_rotating(self, directory: str | Path, keep: int = 3) -> Path:
        """Save as ``<directory>/ckpt-<iterations>.dlcs`` and delete all but the newest ``keep``."""
        return Path(self._exp.save_rotating(Path(directory), keep))

    @classmethod
    def resume(cls, directory: str | Path) -> Experiment | None:
        """The newest rotated checkpoint in ``directory``, loaded (None if the folder holds
        none; a missing folder is a FileNotFoundError naming it)."""
        if not Path(directory).exists():
            raise FileNotFoundError(f"checkpoint folder {directory}: not found")
        if not Path(directory).is_dir():
            raise NotADirectoryError(f"checkpoint folder {directory}: not a directory")
        latest = _core.latest_checkpoint(Path(directory))
        return None if latest is None else cls.load(latest)

    def to_bytes(self) -> bytes:
        return self._exp.to_bytes()

    @classmethod
    def from_bytes(cls, data: bytes) -> Experiment:
        return cls._wrap(_core.Experiment.from_bytes(data))

    def __reduce__(self) -> tuple[Any, tuple[bytes]]:
        return (Experiment.from_bytes, (self.to_bytes(),))

    @property
    def seed(self) -> int:
        return self._exp.seed

    @property
    def environment(self) -> str:
        """What the run drives: ``"robot"``, ``"maze"`` or ``"multiplexer"``
        (``config.environment.kind``; see :mod:`dlcs.trials`)."""
        return str(self.config.environment.kind)

    @property
    def finished(self) -> bool:
        return self._exp.finished

    @property
    def phase(self) -> str | None:
        """The running phase (``None`` once the schedule has finished)."""
        return self._exp.phase

    @property
    def iterations(self) -> int:
        return self._exp.iterations

    @property
    def total_iterations(self) -> int:
        return self._exp.total_iterations

    def run(
        self,
        iterations: int | None = None,
        *,
        progress: bool = True,
        chunk: int = 20_000,
        time_budget_s: float | None = None,
    ) -> int:
        """Run ``iterations`` more iterations (default: to the end of the schedule).

        The GIL is released while Rust runs. Ctrl-C raises ``KeyboardInterrupt`` within one chunk
        and leaves the experiment usable (call ``run`` again to go on); ``request_stop()`` from
        another thread and ``time_budget_s`` stop it the same way without an exception.
        """
        if iterations is not None and (isinstance(iterations, bool) or not isinstance(iterations, int)
                                       or iterations < 0):
            raise _core.ConfigError(f"iterations = {iterations!r}: expected a non-negative integer or None")
        if isinstance(chunk, bool) or not isinstance(chunk, int) or chunk < 1:
            raise _core.ConfigError(f"chunk = {chunk!r}: expected a positive integer")
        time_budget_s = check_budget(time_budget_s)
        left = self.total_iterations - self.iterations if iterations is None else iterations
        deadline = None if time_budget_s is None else time.monotonic() + time_budget_s
        done = 0
        with tqdm(total=left, unit="it", unit_scale=True, disable=not progress, desc=f"seed {self.seed}") as bar:
            while done < left and not self.finished:
                budget = None if deadline is None else max(0.0, deadline - time.monotonic())
                ran = self._exp.run(min(chunk, left - done), time_budget_s=budget)
                done += ran
                bar.update(ran)
                if ran == 0 or self._exp.stopped or (deadline is not None and time.monotonic() >= deadline):
                    break
                if self.phase:
                    bar.set_postfix_str(f"phase {self.phase}", refresh=False)
        return done

    def run_traced(self) -> pl.DataFrame:
        """Run to the end and return the Appendix B trace: per iteration of every phase in
        which one LCS learns, ``lcs, phase, t, delta_s, delta_b, steady, ga_called`` (B14's
        indicators of that LCS; NaN and False when its GA trigger is not a steady-state one).
        Stepped in Rust; the run is the same as :meth:`run`'s."""
        raw = self._exp.run_traced()
        return pl.DataFrame({k: raw[k] for k in STEADY_STATE_COLUMNS}, schema=STEADY_STATE_COLUMNS)

    def request_stop(self) -> None:
        """Make a running ``run`` return after its current chunk (callable from any thread)."""
        self._exp.request_stop()

    def curves(self) -> pl.DataFrame:
        """The learning curves so far, one row per metric every ``recording.curve_stride``
        iterations: ``phase`` (A1 A2 A3 B1 B2 C, or H then C; ``A`` / ``B`` pool the basic /
        coordination metrics), ``t`` (iteration within the phase), ``metric`` (``chase``,
        ``approach``, ``avoid``, ``escape``, ``global``, ...: :mod:`dlcs.measures`),
        ``cumulative`` (fraction of correct moves since the phase began), ``window`` (over the
        last ``recording.window`` iterations) and the counts behind them (``cum_correct``,
        ``cum_total``). Benchmark runs: ``steps``, ``finished``, ``correct`` per exploit trial.

        >>> exp.curves().filter(pl.col("metric") == "global").tail(1)
        """
        phases, metrics = _labels()
        raw = self._exp.curves()
        return pl.DataFrame(
            [
                _code_column(raw["phase"], phases, "phase"),
                pl.Series("t", raw["t"]),
                _code_column(raw["metric"], metrics, "metric"),
                pl.Series("cumulative", raw["cumulative"]),
                pl.Series("window", raw["window"]),
                pl.Series("cum_correct", raw["cum_correct"]),
                pl.Series("cum_total", raw["cum_total"]),
            ]
        )

    def _summary_raw(self) -> dict[str, Any]:
        data: dict[str, Any] = json.loads(self._exp.summary_json())
        return data

    def summary(self) -> pl.DataFrame:
        """Final performance per phase and metric: ``phase, metric, cumulative, window,
        correct, total, complete`` (``complete`` is False for a phase cut short), plus the
        pooled rows ``phase="A", metric="basic"`` (P_basic) and ``phase="B", metric="coord"``
        (P_coord). The frozen test phase's global score is the row ``phase="C",
        metric="global"``; :func:`dlcs.tables.performance_table` turns a stack of summaries
        into the table `dlcs run` prints.
        """
        raw = self._summary_raw()
        rows: list[dict[str, Any]] = []
        for ph in raw["phases"]:
            for m in ph["metrics"]:
                rows.append(
                    {
                        "phase": ph["phase"],
                        "metric": m["metric"],
                        "cumulative": m["cumulative"],
                        "window": m.get("window"),
                        "correct": m.get("correct"),
                        "total": m.get("total"),
                        "complete": ph["complete"],
                    }
                )
        for phase, metric, key in (("A", "basic", "p_basic"), ("B", "coord", "p_coord")):
            if raw.get(key) is not None:
                rows.append({"phase": phase, "metric": metric, "cumulative": raw[key], "complete": True})
        schema = {
            "phase": pl.String,
            "metric": pl.String,
            "cumulative": pl.Float64,
            "window": pl.Float64,
            "correct": pl.Int64,
            "total": pl.Int64,
            "complete": pl.Boolean,
        }
        return pl.DataFrame(rows, schema=schema)

    def evaluate(
        self,
        layouts: Iterable[str | Path] = (),
        *,
        generated: int | Iterable[int] = 0,
        own: bool = True,
        iterations: int | None = None,
        oracle: bool = True,
        generator: dict[str, Any] | None = None,
    ) -> pl.DataFrame:
        """Frozen tests of this run on other worlds: its learners as they stood when phase C
        began (or, before that, as they stand now), tested in the layout it trained in
        (``trained``; this is its own phase C bit for bit), in each layout TOML file of
        ``layouts``, and in generated layouts: ``generated = N`` takes the held-out seeds
        ``HELD_OUT_SEED + 0 .. N-1`` (no training run draws them), or give the seeds.

        One row per world: ``world, iterations, global, deliveries`` (per 1,000 iterations),
        ``oracle_deliveries`` (the planner oracle's in the same world: every slot the oracle,
        judged along the path around obstacles), ``relative_deliveries`` (their ratio),
        ``loop_share`` (share of judged iterations in a stretch of 50 or more without progress
        along the path), ``captures, collisions, stuck``. ``iterations`` defaults to phase C's
        length; ``generator`` overrides the layout generator's ranges (``sim2d``'s
        ``GeneratorConfig``); ``oracle=False`` skips the oracle runs.
        """
        worlds = ["own"] if own else []
        worlds += [str(Path(p)) for p in layouts]
        seeds = (range(HELD_OUT_SEED, HELD_OUT_SEED + check_count("generated", generated, hi=1 << 20))
                 if isinstance(generated, int) else [check_count("generated seed", g) for g in generated])
        worlds += [f"generated:{s}" for s in seeds]
        if iterations is not None:
            iterations = check_count("iterations", iterations, lo=1)
        rows = json.loads(self._exp.frozen_tests_json(
            worlds, generator_json=json.dumps(generator or {}), iterations=iterations, oracle=oracle))
        schema: dict[str, Any] = {"world": pl.String, "iterations": pl.Int64}
        schema |= {k: pl.Float64 for k in FROZEN_TEST_MEASURES}
        return pl.DataFrame(rows, schema=schema).select(list(schema))

    def events(self) -> pl.DataFrame:
        """What happened per phase: ``iterations``, catches, deliveries, captures, collisions,
        danger onsets, iterations stuck, and per slot (``_l1`` .. ``_c2``) GA calls, covering
        events and fallbacks (see the module docs)."""
        rows: list[dict[str, Any]] = []
        for ph in self._summary_raw()["phases"]:
            ev = ph["events"]
            row: dict[str, Any] = {"phase": ph["phase"], "iterations": ph["iterations"]}
            for key, value in ev.items():
                if isinstance(value, list):
                    for name, v in zip(LCS_NAMES, value):
                        row[f"{key}_{name}"] = v
                else:
                    row[key] = value
            rows.append(row)
        return pl.DataFrame(rows)

    def trajectory(self) -> pl.DataFrame:
        """The recorded test-phase iterations (``recording.trajectory`` of them): robot and
        object positions, active behaviour and slot, events, and the rule each slot acted on
        (see the module docs)."""
        raw = self._exp.trajectory()
        behaviour = pl.Series("behaviour", raw["behaviour"]).replace_strict(
            dict(enumerate(BEHAVIOURS)), default=None, return_dtype=pl.String
        )
        events = pl.Series("events", raw["events"])
        cols: list[pl.Series] = [
            pl.Series("iteration", raw["iteration"]),
            pl.Series("robot_x", raw["robot_x"]),
            pl.Series("robot_y", raw["robot_y"]),
            pl.Series("object_x", raw["object_x"]),
            pl.Series("object_y", raw["object_y"]),
            pl.Series("predator", raw["mode"] == 1),
            pl.Series("carrying", raw["carrying"]),
            behaviour,
        ]
        cols.append(pl.Series("active_lcs", raw["active_lcs"]).replace_strict(
            dict(enumerate(LCS_NAMES)), default=None, return_dtype=pl.String))
        cols += [((events & bit) != 0).alias(name) for name, bit in EVENT_BITS.items()]
        for name in LCS_NAMES:
            rows = pl.Series(f"row_{name}", raw[f"rule_index_{name}"], dtype=pl.UInt32)
            acted = rows != NO_RULE
            cols.append(pl.Series(f"rule_{name}", raw[f"rule_{name}"], dtype=pl.String).zip_with(
                acted, pl.Series([None], dtype=pl.String)))
            cols.append(rows.zip_with(acted, pl.Series([None], dtype=pl.UInt32)))
        return pl.DataFrame(cols)

    def replay(self, path: str | Path, *, start: int = 0, frames: int | None = None,
               title: str | None = None) -> Path:
        """Write the recorded phase-C stretch as one self-contained HTML animation (see
        :mod:`dlcs.replay`)."""
        from .replay import write_replay

        return write_replay(self, path, start=start, frames=frames, title=title)

    def inspect_rules(self, lcs: str, phase: str = "C", *, compact: bool = False) -> Any:
        """The rule inspector's listing of slot ``lcs`` (:class:`dlcs.rules.RuleListing`);
        ``compact=True``: of its XCS population compacted over the messages ``phase`` met
        (docs/DECISIONS.md G5), with the counts before and after and the agreement."""
        from .rules import listing

        return listing(self, lcs, phase, compact=compact)

    def compacted(self, slots: str | list[str], phase: str = "C") -> tuple[Experiment, list[dict[str, Any]]]:
        """A copy of this run with the XCS of ``slots`` compacted over the messages ``phase``
        met (docs/DECISIONS.md G5): the rules that answer every one of those messages as the
        whole population does (greedy, ties to the lowest action), in the copy's start of
        phase C too (so :meth:`evaluate` tests the compacted rules). Per slot a dict: ``slot,
        phase, before, after`` (macro-classifiers), ``messages, visits, agreement`` (1.0 by
        construction), ``greedy_agreement, repairs, origin`` (each kept rule's row before).
        A slot that is not XCS raises :class:`dlcs.ConfigError` naming its field."""
        names = [slots] if isinstance(slots, str) else list(slots)
        core, found = self._exp.compacted(names, phase)
        return Experiment._wrap(core), found

    def ceilings(self) -> pl.DataFrame:
        """What each slot achieved beside what its message allowed (see the module docs)."""
        rows: list[dict[str, Any]] = json.loads(self._exp.ceilings_json())
        schema = {"phase": pl.String, "slot": pl.String, "visits": pl.UInt64, "states": pl.UInt64,
                  "achieved": pl.Float64, "ceiling": pl.Float64}
        return pl.DataFrame(rows, schema=schema, orient="row") if rows else pl.DataFrame(schema=schema)

    def layout(self) -> dict[str, Any]:
        """The world layout (arena, start, goal, lair, obstacles) as a dict."""
        data: dict[str, Any] = json.loads(self._exp.layout_json())
        return data

    def rules(self, lcs: str) -> pl.DataFrame:
        """The population of one LCS: ``"l1"``, ``"l2"``, ``"l3"``, ``"c1"`` or ``"c2"``; of a
        benchmark run's one learner: ``"learner"``."""
        return pl.DataFrame(self._exp.rules(lcs))

    def __repr__(self) -> str:
        return (
            f"Experiment(seed={self.seed}, phase={self.phase!r}, "
            f"iterations={self.iterations}/{self.total_iterations})"
        )
