"""Frozen tests of trained runs on worlds they did not train in (``dlcs test``).

    >>> df = dlcs.frozen_tests.test_runs("out", generated=50, layouts=["layouts/u_trap.toml"])
    >>> dlcs.frozen_tests.summarise(df)      # mean ± SD per world group, over runs

Each run of a `dlcs run` folder is tested from the start of its phase C, learners frozen
(:meth:`dlcs.Experiment.evaluate`): in the world of its own phase C (``own``: bit for bit),
in each given layout, and in generated layouts of held-out seeds, each beside the planner
oracle in the same world. The Rust calls release the GIL, so runs are tested on threads.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import polars as pl
from tqdm.auto import tqdm

from .experiment import FROZEN_TEST_MEASURES, Experiment

__all__ = ["final_states", "summarise", "test_runs"]


def final_states(run_dir: str | Path) -> list[Path]:
    """The final state of every run of a `dlcs run` folder (``final/seed-*.dlcs``, in the order
    of ``run.json``'s seeds), or ``[run_dir]`` for a ``.dlcs`` file."""
    path = Path(run_dir)
    if path.is_file():
        return [path]
    if not path.is_dir():
        raise FileNotFoundError(f"{path}: no such run folder or checkpoint file")
    try:
        seeds = [int(s) for s in json.loads((path / "run.json").read_text(encoding="utf-8"))["seeds"]]
    except (OSError, ValueError, KeyError, TypeError):
        found = sorted((path / "final").glob("seed-*.dlcs"))
    else:
        found = [path / "final" / f"seed-{s}.dlcs" for s in seeds]
        for f in found:
            if not f.is_file():
                raise FileNotFoundError(f"{f}: not found (the run did not finish: resume it first)")
    if not found:
        raise FileNotFoundError(f"{path}: no final/seed-*.dlcs (not a folder of `dlcs run`?)")
    return found


def test_runs(
    run_dir: str | Path,
    layouts: Iterable[str | Path] = (),
    *,
    generated: int | Sequence[int] = 0,
    own: bool = True,
    iterations: int | None = None,
    oracle: bool = True,
    jobs: int = 0,
    progress: bool = True,
) -> pl.DataFrame:
    """Frozen tests of every run of ``run_dir`` (see :meth:`dlcs.Experiment.evaluate` for the
    worlds and the measures): one row per run and world, with the run's ``seed`` first."""
    states = final_states(run_dir)
    layouts = [Path(p) for p in layouts]
    for p in layouts:
        if not p.is_file():
            raise FileNotFoundError(f"--layout {p}: no such layout file")
    gen: int | list[int] = generated if isinstance(generated, int) else list(generated)

    def one(state: Path) -> pl.DataFrame:
        exp = Experiment.load(state)
        df = exp.evaluate(layouts, generated=gen, own=own, iterations=iterations, oracle=oracle)
        return df.select(pl.lit(exp.seed, pl.UInt64).alias("seed"), pl.all())  # seeds are u64

    workers = jobs or os.cpu_count() or 1
    with ThreadPoolExecutor(max_workers=min(workers, len(states))) as pool:
        frames = list(tqdm(pool.map(one, states), total=len(states), desc="frozen tests", unit="run",
                           disable=not progress))
    table: pl.DataFrame = pl.concat(frames)
    return table


def world_group(world: pl.Expr) -> pl.Expr:
    """``generated`` for every generated world, else the world's name."""
    return pl.when(world.str.starts_with("generated-")).then(pl.lit("generated")).otherwise(world)


def summarise(df: pl.DataFrame) -> pl.DataFrame:
    """Mean and SD over runs of each measure per world group (``own``, each layout, all
    ``generated`` worlds pooled per run first), with ``runs`` and ``worlds`` counted."""
    per_run = (df.with_columns(world_group(pl.col("world")).alias("group"))
               .group_by("group", "seed", maintain_order=True)
               .agg(pl.len().alias("worlds"), *[pl.col(m).mean() for m in FROZEN_TEST_MEASURES]))
    return (per_run.group_by("group", maintain_order=True)
            .agg(pl.len().alias("runs"), pl.col("worlds").first(),
                 *[pl.col(m).mean().alias(m) for m in FROZEN_TEST_MEASURES],
                 *[pl.col(m).std().alias(f"{m}_sd") for m in FROZEN_TEST_MEASURES])
            .rename({"group": "world"}))


def format_summary(summary: pl.DataFrame) -> str:
    """The summary as the plain table `dlcs test` prints."""
    head = (f"{'world':<22}{'runs':>5}{'worlds':>7}{'global':>15}{'deliveries/1k':>17}"
            f"{'vs oracle':>11}{'loop share':>12}{'captures/1k':>13}")
    lines = [head, "-" * len(head)]
    for r in summary.iter_rows(named=True):
        def pm(m: str, digits: int) -> str:
            v, sd = r[m], r[f"{m}_sd"]
            if v is None:
                return "-"
            return f"{v:.{digits}f} ± {sd:.{digits}f}" if sd is not None else f"{v:.{digits}f}"
        rel = "-" if r["relative_deliveries"] is None else f"{r['relative_deliveries']:.2f}"
        lines.append(f"{r['world']:<22}{r['runs']:>5}{r['worlds']:>7}{pm('global', 3):>15}"
                     f"{pm('deliveries', 1):>17}{rel:>11}{r['loop_share']:>12.3f}{r['captures']:>13.2f}")
    return "\n".join(lines)
