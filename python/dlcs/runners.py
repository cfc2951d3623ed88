"""Run many experiments: in worker processes on this machine (the default) or on a Dask cluster.

The unit of work is one run: a config (JSON text, the same schema the Rust core reads) and a seed.
:func:`run_one` is a pure top-level function, so it pickles to a process pool or a Dask worker; it
returns a :class:`RunResult` of small polars DataFrames.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Iterable, Sequence

import polars as pl
from tqdm.auto import tqdm

from .config import ExperimentConfig


@dataclass
class RunResult:
    """The tables one run produces (see :mod:`dlcs.experiment` for their columns)."""

    seed: int
    curves: pl.DataFrame
    summary: pl.DataFrame
    events: pl.DataFrame
    trajectory: pl.DataFrame


def run_one(config_json: str, seed: int, time_budget_s: float | None = None) -> RunResult:
    """Train and test one DLCS from start to end of its schedule (in this process)."""
    from .experiment import Experiment

    exp = Experiment(ExperimentConfig.from_json(config_json), seed=seed)
    exp.run(progress=False, time_budget_s=time_budget_s)
    return RunResult(
        seed=seed,
        curves=exp.curves(),
        summary=exp.summary(),
        events=exp.events(),
        trajectory=exp.trajectory(),
    )


def default_jobs() -> int:
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def run_many(
    config: ExperimentConfig,
    seeds: Sequence[int] | Iterable[int],
    jobs: int | None = None,
    progress: bool = True,
    desc: str = "runs",
) -> list[RunResult]:
    """Run every seed of one configuration, in parallel worker processes, in seed order."""
    seeds = list(seeds)
    text = config.to_json()
    jobs = min(jobs or default_jobs(), len(seeds)) or 1
    results: dict[int, RunResult] = {}
    bar = tqdm(total=len(seeds), desc=desc, unit="run", disable=not progress)
    if jobs == 1:
        for seed in seeds:
            results[seed] = run_one(text, seed)
            bar.update()
    else:
        # spawn, not fork: polars' thread pool does not survive a fork (workers would deadlock).
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
            futures = {pool.submit(run_one, text, seed): seed for seed in seeds}
            for fut in as_completed(futures):
                results[futures[fut]] = fut.result()
                bar.update()
    bar.close()
    return [results[s] for s in seeds]


def combine(results: Sequence[RunResult], table: str) -> pl.DataFrame:
    """Stack one table of several runs, with a ``seed`` column first."""
    frames = [
        getattr(r, table).with_columns(pl.lit(r.seed, dtype=pl.Int64).alias("seed")).select(
            "seed", pl.all().exclude("seed")
        )
        for r in results
    ]
    return pl.concat(frames, how="vertical") if frames else pl.DataFrame()
