"""A study: the registry's configurations resolved against a base config, run for a set of seeds
on :func:`dlcs.runners.execute`'s backends (local processes or Dask), cached in one
:class:`dlcs.cache.RunCache`.

    with Study("out", runs=3, phase_length=500) as study:          # or backend="dask", address=...
        study.runs("SS").summary        # runs (or reads) seeds 1000..1002 of SS
        study.resolve("CV*")            # -> "CA" .. "CD", running them if needed
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Sequence

import polars as pl

from ._core import ConfigError
from .analysis import select_best
from .cache import RunCache
from .config import ExperimentConfig
from .configurations import CONFIGS, Config, Selection, selection_depth
from .experiments import TRACED_FIGURES, TRACED_TABLES, ExperimentDef
from .runners import BACKENDS, TABLES, TRACE, RunResult, Task, combine, default_jobs, execute

DEFAULT_RUNS = 15
FIRST_SEED = 1000

# (configuration, seed, with the Appendix B trace)
Request = tuple[str, int, bool]


@dataclass
class RunSet:
    """The stacked tables of the runs of one configuration (``seed`` column first)."""

    name: str  # as asked, e.g. "CV*"
    resolved: str  # the concrete stage, e.g. "CB"
    config: ExperimentConfig
    folder: Path
    seeds: list[int]
    curves: pl.DataFrame
    summary: pl.DataFrame
    events: pl.DataFrame
    trajectory: pl.DataFrame = field(repr=False)
    ceilings: pl.DataFrame = field(repr=False, default_factory=pl.DataFrame)

    @property
    def label(self) -> str:
        return self.name if self.name == self.resolved else f"{self.name} (= {self.resolved})"


class Study:
    """Configurations resolved against a base config, run for a set of seeds, cached on disk.

    The base defaults to the thesis preset: the registry's configurations are the thesis's
    comparisons, made on its protocol (pass ``ExperimentConfig()`` to make them on the default)."""

    def __init__(
        self,
        out: str | Path,
        base: ExperimentConfig | None = None,
        runs: int = DEFAULT_RUNS,
        first_seed: int = FIRST_SEED,
        phase_length: int | None = None,
        jobs: int | None = None,
        progress: bool = True,
        configs: dict[str, Config] | None = None,
        backend: str = "local",
        address: Any = None,
    ) -> None:
        if backend not in BACKENDS:
            raise ValueError(f"backend '{backend}': expected one of {', '.join(BACKENDS)}")
        self.out = Path(out)
        self.cache = RunCache(self.out)
        self.registry = CONFIGS if configs is None else configs
        self.base = copy.deepcopy(base) if base is not None else ExperimentConfig.preset("thesis")
        if phase_length is not None:
            self.base.schedule.phase_length = phase_length
        self.base.validate()
        self.seeds = list(range(first_seed, first_seed + runs))
        self.jobs = jobs or default_jobs()
        self.progress = progress
        self.backend = backend
        self.address = address
        self._cluster: Any = None  # a LocalCluster this study started (dask, no address)
        self.executed = 0  # runs computed (not read from the cache) by this Study
        self._configs: dict[str, tuple[str, ExperimentConfig]] = {}

    # -- context management: a Dask cluster of its own lives as long as the study ----------
    def __enter__(self) -> Study:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def _address(self) -> Any:
        if self.backend != "dask" or self.address is not None:
            return self.address
        if self._cluster is None:
            import distributed

            cluster: Any = distributed.LocalCluster  # untyped upstream
            self._cluster = cluster(n_workers=self.jobs, threads_per_worker=1, processes=True,
                                         host="127.0.0.1", dashboard_address=None)
        return self._cluster

    @property
    def phase_length(self) -> int:
        if self.base.schedule.phase_length:
            return self.base.schedule.phase_length
        return 1500 if self.base.schedule.profile == "thesis" else 5000

    # -- configurations ---------------------------------------------------------------------
    def resolve(self, name: str) -> str:
        """The concrete stage a name stands for (a selection runs its candidates to decide)."""
        return self.config(name)[0]

    def config(self, name: str) -> tuple[str, ExperimentConfig]:
        """``(concrete name, config)`` of a registry configuration."""
        if name in self._configs:
            return self._configs[name]
        if name not in self.registry:
            raise KeyError(f"unknown configuration {name!r}: expected one of {', '.join(self.registry)}")
        spec = self.registry[name]
        if isinstance(spec, Selection):
            if len(spec.candidates) == 1:
                result = self.config(spec.candidates[0])
            else:
                self.prefetch([(c, s, False) for c in spec.candidates for s in self.seeds])
                summaries = {c: self.runs(c).summary for c in spec.candidates}
                result = self.config(select_best(summaries))
        else:
            cfg = copy.deepcopy(self.base if spec.parent is None else self.config(spec.parent)[1])
            try:
                for edit in spec.edits:
                    edit(cfg)
                cfg.validate()
            except ConfigError as e:
                raise ConfigError(f"configuration {name}: {e}") from None
            result = (name, cfg)
        self._configs[name] = result
        return result

    def folder(self, name: str) -> Path:
        """``<out>/runs/<concrete name>-<config digest>``."""
        return self.cache.folder(*self.config(name))

    # -- runs -------------------------------------------------------------------------------
    def cached(self, name: str, seed: int, trace: bool = False) -> bool:
        resolved, cfg = self.config(name)
        return self.cache.has(resolved, cfg, seed, TABLES + ((TRACE,) if trace else ()))

    def prefetch(self, requests: Iterable[Request]) -> None:
        """Run every request not in the cache, all of one selection depth at once (CA-CD all
        run before CV* is decided, then OS, then DA-DE, ...)."""
        by_depth: dict[int, list[Request]] = {}
        for name, seed, trace in requests:
            by_depth.setdefault(selection_depth(name, self.registry), []).append((name, seed, trace))
        for depth in sorted(by_depth):
            todo: dict[tuple[str, int], tuple[ExperimentConfig, bool]] = {}
            for name, seed, trace in by_depth[depth]:
                resolved, cfg = self.config(name)
                if not self.cached(name, seed, trace):
                    trace = trace or todo.get((resolved, seed), (cfg, False))[1]
                    todo[(resolved, seed)] = (cfg, trace)
            self._execute(todo)

    def _execute(self, todo: dict[tuple[str, int], tuple[ExperimentConfig, bool]]) -> None:
        tasks = [Task(name, cfg.to_json(), seed, trace=trace) for (name, seed), (cfg, trace) in todo.items()]
        if not tasks:
            return
        for task, result in execute(tasks, backend=self.backend, address=self._address(), jobs=self.jobs,
                                    progress=self.progress, desc="runs", caller="dlcs.experiment / dlcs.report"):
            self.cache.store(task.name, todo[(task.name, task.seed)][0], result)
            self.executed += 1

    def results(self, name: str, seeds: Sequence[int], trace: bool = False) -> list[RunResult]:
        self.prefetch((name, s, trace) for s in seeds)
        resolved, cfg = self.config(name)
        tables = TABLES + ((TRACE,) if trace else ())
        return [self.cache.load(resolved, cfg, s, tables) for s in seeds]

    def runs(self, name: str, seeds: Sequence[int] | None = None) -> RunSet:
        """The runs of one configuration (default: the study's seeds), run if not cached."""
        seeds = list(self.seeds if seeds is None else seeds)
        results = self.results(name, seeds)
        resolved, cfg = self.config(name)
        tables = {t: combine(results, t) for t in TABLES}
        return RunSet(name=name, resolved=resolved, config=cfg, folder=self.folder(name), seeds=seeds, **tables)

    def steady_state_records(self, name: str, seeds: Sequence[int]) -> list[pl.DataFrame]:
        """The Appendix B traces of runs of one configuration (run traced if not cached)."""
        records = [r.steady_state for r in self.results(name, seeds, trace=True)]
        return [r for r in records if r is not None]


def experiment_requests(exp: ExperimentDef, study: Study) -> list[Request]:
    """Every (config, seed, traced) run an experiment reads."""
    traced = {c for t in exp.tables if t.kind in TRACED_TABLES for c in t.configs}
    reqs = [(c, s, c in traced) for c in exp.configs() for s in study.seeds]
    return reqs + [(c, s, kind in TRACED_FIGURES) for c, s, kind in exp.seeded_runs()]
