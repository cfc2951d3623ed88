"""Sweeps over configurations and seeds, on this machine or a Dask cluster.

    >>> summary = dlcs.sweep({"S0": cfg, "big": big}, seeds=range(1000, 1015), out="sweeps/a")
    >>> summary = dlcs.sweep(configs, seeds, backend="dask", address="tcp://scheduler:8786")

or from the command line, ``dlcs sweep sweep.toml``, with a file such as::

    out = "sweeps/population"          # where runs go (one parquet per run) and the summary
    seeds = { start = 1000, count = 15 }   # or a list: seeds = [1, 2, 3]
    backend = "local"                  # or "dask", with address = "tcp://host:8786"

    [base]                             # an ExperimentConfig (partial) shared by every config
    schedule = { phase_length = 2000 }

    [configs.small]                    # each config: overrides laid over base
    lcs.l1.population = 50
    [configs.large]
    lcs.l1.population = 200

Runs go to the run cache (:mod:`dlcs.cache`): ``<out>/runs/<name>-<digest>/seed-<seed>.*.parquet``,
keyed by the name and a hash of the normalised config, so a sweep re-run with the same ``out``
reuses exactly the runs whose config is unchanged and recomputes a config that changed under the
same name. The combined summary (``config, seed, phase, metric, cumulative, ...``) goes to
``<out>/summary.parquet`` and is returned. Files are written atomically, so a killed sweep leaves
no half-written run. A config of the file is its ``configs.<name>`` table merged over ``base`` by
the Rust core's rule (a changed ``kind`` replaces the section).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Iterable, Mapping, Sequence

import polars as pl

from . import _core
from .cache import RunCache, check_name
from .config import ExperimentConfig
from .io import read_toml, write_parquet
from .runners import RunResult, Task, execute


def merge(base: ExperimentConfig, over: Mapping[str, Any]) -> ExperimentConfig:
    """``over`` (a partial config dict) merged over ``base`` by the Rust core's rule."""
    return ExperimentConfig.from_json(_core.merge_config_json(base.to_json(), json.dumps(dict(over))))


def _labelled(name: str, result: RunResult) -> pl.DataFrame:
    return result.summary.with_columns(
        pl.lit(name).alias("config"),
        pl.lit(result.seed, dtype=pl.UInt64).alias("seed"),
        pl.lit(result.finished).alias("finished"),
    ).select("config", "seed", pl.all().exclude("config", "seed"))


def sweep(
    configs: Mapping[str, ExperimentConfig] | Sequence[ExperimentConfig],
    seeds: Iterable[int],
    *,
    backend: str = "local",
    address: Any = None,
    jobs: int | None = None,
    out: str | Path | None = None,
    time_budget_s: float | None = None,
    progress: bool = True,
) -> pl.DataFrame:
    """Run every config for every seed; return the combined per-run summary.

    ``configs`` maps names to configs (a list is named ``c0, c1, ...``). With ``out``, each run's
    curves and summary are written there as they finish and existing runs are reused.
    ``time_budget_s`` bounds each run's wall time (runs stopped by it are marked
    ``finished = False`` in the summary); use it on Dask, where Ctrl-C cannot reach worker threads.

    From a script, call it under ``if __name__ == "__main__":``: its worker processes import the
    script again, and an unguarded call raises a RuntimeError saying so before any run starts.

    ``dlcs sweep FILE.toml`` runs the same from a file (:func:`load_sweep_file`)::

        out = "sweeps/population"              # runs (one parquet per run) and the summary
        seeds = { start = 1000, count = 15 }   # or a list: seeds = [1, 2, 3]
        backend = "local"                      # or "dask", with address = "tcp://host:8786"
        jobs = 2                               # worker processes (default: all cores)
        time_budget_s = 600                    # bound on each run's wall time (optional)

        [base]                                 # an ExperimentConfig (partial) shared by all
        preset = "default"
        schedule = { phase_length = 2000 }

        [configs.small]                        # each config: overrides laid over base
        lcs.l1.population = 50
        [configs.large]
        lcs.l1.population = 200
    """
    named = dict(configs) if isinstance(configs, Mapping) else {f"c{i}": c for i, c in enumerate(configs)}
    for name in named:
        check_name(name)
    seeds = list(seeds)
    outdir = Path(out) if out is not None else None
    cache = RunCache(outdir) if outdir is not None else None
    frames: list[pl.DataFrame] = []
    tasks: list[Task] = []
    for name, cfg in named.items():
        text = cfg.to_json()
        for seed in seeds:
            if cache is not None and cache.has(name, cfg, seed):
                frames.append(_labelled(name, cache.load(name, cfg, seed)))
            else:
                tasks.append(Task(name, text, seed, time_budget_s))
    for task, result in execute(tasks, backend=backend, address=address, jobs=jobs, progress=progress, desc="sweep",
                                caller="dlcs.sweep"):
        if cache is not None and result.finished:  # a run stopped by its budget is not cached
            cache.store(task.name, named[task.name], result)
        frames.append(_labelled(task.name, result))
    combined = pl.concat(frames, how="diagonal_relaxed") if frames else pl.DataFrame()
    if combined.height:
        combined = combined.sort(["config", "seed", "phase", "metric"])
    if outdir is not None and combined.height:
        write_parquet(combined, outdir / "summary.parquet")
    return combined


def load_sweep_file(path: str | Path) -> dict[str, Any]:
    """Read a sweep TOML file into ``sweep()`` keyword arguments (configs validated in Rust)."""
    path = Path(path)
    data = read_toml(path, "sweep file")
    known = {"out", "seeds", "backend", "address", "jobs", "time_budget_s", "base", "configs"}
    unknown = sorted(set(data) - known)
    if unknown:
        raise ValueError(f"{path}: unknown key '{unknown[0]}': expected one of {', '.join(sorted(known))}")
    try:
        base = ExperimentConfig.from_dict(data.get("base", {}))
    except ValueError as e:
        raise type(e)(f"{path}: base: {e}") from None
    configs_raw = data.get("configs") or {"base": {}}
    if not isinstance(configs_raw, dict) or not all(isinstance(v, dict) for v in configs_raw.values()):
        raise ValueError(f"{path}: 'configs' must be a table of named configs")
    configs: dict[str, ExperimentConfig] = {}
    for name, over in configs_raw.items():
        try:
            configs[check_name(name)] = merge(base, over)
        except ValueError as e:
            raise type(e)(f"{path}: configs.{name}: {e}") from None
    seeds_raw = data.get("seeds", {"start": 1000, "count": 15})
    if isinstance(seeds_raw, list) and all(isinstance(s, int) for s in seeds_raw):
        seeds = seeds_raw
    elif isinstance(seeds_raw, dict) and set(seeds_raw) <= {"start", "count"}:
        start = int(seeds_raw.get("start", 1000))
        seeds = list(range(start, start + int(seeds_raw.get("count", 15))))
    else:
        raise ValueError(f"{path}: seeds: expected a list of ints or {{ start = N, count = K }}")
    return {
        "configs": configs,
        "seeds": seeds,
        "backend": data.get("backend", "local"),
        "address": data.get("address"),
        "jobs": data.get("jobs"),
        "out": data.get("out", str(path.with_suffix(""))),
        "time_budget_s": data.get("time_budget_s"),
    }


__all__ = ["load_sweep_file", "merge", "sweep"]
