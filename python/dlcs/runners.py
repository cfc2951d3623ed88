"""Run many experiments: in worker processes on this machine (the default) or on a Dask cluster.

The unit of work is a :class:`Task`: a config (JSON text, the schema the Rust core reads), a seed
and a name. :func:`run_task` is a pure top-level function, so it pickles to a process pool or a
Dask worker, and returns a :class:`RunResult` of small polars DataFrames. Results do not depend on
the backend: a run is a function of its config and seed only.

Backends:

- ``"local"``: a ``ProcessPoolExecutor`` of ``jobs`` spawned processes (``jobs=1`` runs in this
  process).
- ``"dask"``: ``dask.distributed`` (``pip install 'dlcs[dask]'``), one task per run. ``address``
  is a scheduler address (``"tcp://host:8786"``), a ``distributed.Client``, or a cluster object
  (``LocalCluster``, ``dask_jobqueue.SLURMCluster``); ``None`` starts a ``LocalCluster`` on
  127.0.0.1 with ``jobs`` single-threaded worker processes. Dask runs tasks in worker threads,
  where Ctrl-C does not reach: give ``time_budget_s`` to bound each run.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Iterator, Sequence, TypeVar

import polars as pl
from tqdm.auto import tqdm

from ._spawn import check_main_guard
from .config import ExperimentConfig
from .io import check_claim

A = TypeVar("A")
B = TypeVar("B")

BACKENDS = ("local", "dask")
# The tables of every run, and the Appendix B trace of the runs that ask for it.
TABLES = ("curves", "summary", "events", "trajectory", "ceilings")
TRACE = "steady_state"


@dataclass(frozen=True)
class Task:
    """One run: which config, which seed, under which name its results are filed."""

    name: str
    config_json: str
    seed: int
    time_budget_s: float | None = None
    # With a checkpoint directory the run resumes from its newest checkpoint there, if any, and
    # saves one every `checkpoint_every` iterations (and at the end).
    checkpoint_dir: str | None = None
    checkpoint_every: int | None = None
    # Record the Appendix B steady-state trace (:meth:`dlcs.Experiment.run_traced`).
    trace: bool = False
    # Save the final state here (a checkpoint, atomically) for the rule inspector and the replay.
    final_path: str | None = None
    # The output folder the checkpoints and the final state go to, and the pid of the process
    # holding its lock: every write there is checked against it first (docs/DECISIONS.md F1).
    claim: str | None = None
    owner_pid: int | None = None


@dataclass
class RunResult:
    """The tables one run produces (see :mod:`dlcs.experiment` for their columns)."""

    seed: int
    curves: pl.DataFrame
    summary: pl.DataFrame
    events: pl.DataFrame
    trajectory: pl.DataFrame
    ceilings: pl.DataFrame
    name: str = ""
    iterations: int = 0
    finished: bool = True
    steady_state: pl.DataFrame | None = None  # the Appendix B trace, if the task asked for it


def run_task(task: Task) -> RunResult:
    """Train and test one DLCS from start to end of its schedule (in this process)."""
    from .experiment import Experiment

    config = ExperimentConfig.from_json(task.config_json)
    ckpt = task.checkpoint_dir
    exp = Experiment.resume(ckpt) if ckpt is not None and os.path.isdir(ckpt) else None

    def owned(target: str) -> str:
        check_claim(task.claim, task.owner_pid, target)
        return target
    if exp is not None and (exp.config != config or exp.seed != task.seed):
        raise ValueError(
            f"checkpoints in {task.checkpoint_dir} belong to another config or seed than this run's "
            f"(seed {exp.seed} vs {task.seed}): resume with the config they were made with"
        )
    if exp is None:
        exp = Experiment(config, seed=task.seed)
    trace = None
    if task.trace:
        if task.checkpoint_dir:
            raise ValueError("a traced run does not checkpoint: give trace or checkpoint_dir, not both")
        trace = exp.run_traced()
    elif task.checkpoint_dir and task.checkpoint_every:
        import time

        deadline = None if task.time_budget_s is None else time.monotonic() + task.time_budget_s
        while not exp.finished:
            budget = None if deadline is None else max(0.0, deadline - time.monotonic())
            exp.run(task.checkpoint_every, progress=False, time_budget_s=budget)
            exp.save_rotating(owned(task.checkpoint_dir))
            if deadline is not None and time.monotonic() >= deadline:
                break
    else:
        exp.run(progress=False, time_budget_s=task.time_budget_s)
        if task.checkpoint_dir:
            exp.save_rotating(owned(task.checkpoint_dir))
    events = exp.events()
    if exp.environment == "robot" and exp.finished and "C" in events["phase"].to_list():
        # The measures a livelock cannot fool (DECISIONS W4), metered on a replay of phase C.
        own = exp.evaluate(oracle=True).row(0, named=True)
        events = events.with_columns(
            *[pl.when(pl.col("phase") == "C").then(pl.lit(own[k], pl.Float64)).otherwise(None).alias(k)
              for k in ("loop_share", "oracle_deliveries")])
    if task.final_path and exp.finished:
        os.makedirs(os.path.dirname(owned(task.final_path)) or ".", exist_ok=True)
        exp.save(owned(task.final_path))
    return RunResult(
        seed=task.seed,
        curves=exp.curves(),
        summary=exp.summary(),
        events=events,
        trajectory=exp.trajectory() if exp.environment == "robot" else pl.DataFrame(),
        ceilings=exp.ceilings(),
        name=task.name,
        iterations=exp.iterations,
        finished=exp.finished,
        steady_state=trace,
    )


def run_one(config_json: str, seed: int, time_budget_s: float | None = None, trace: bool = False) -> RunResult:
    """One run of a config given as JSON text."""
    return run_task(Task("run", config_json, seed, time_budget_s, trace=trace))


def default_jobs() -> int:
    if hasattr(os, "sched_getaffinity"):
        return max(1, len(os.sched_getaffinity(0)))
    return max(1, os.cpu_count() or 1)


def die_with_parent(parent_pid: int) -> None:
    """Make this (worker) process end when ``parent_pid`` does, however it ends (``kill -9``
    included; docs/DECISIONS.md F1): on Linux the kernel sends SIGKILL on the parent's death
    (``prctl(PR_SET_PDEATHSIG)``); elsewhere, and as a second line, a daemon thread polls the
    parent once a second. A worker whose parent is already gone exits at once."""
    import signal
    import threading
    import time

    if sys.platform.startswith("linux"):
        import ctypes

        try:
            libc = ctypes.CDLL(None, use_errno=True)
            PR_SET_PDEATHSIG = 1
            libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no libc prctl: the thread remains
            pass
    if os.getppid() != parent_pid:
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, name="dlcs-parent-watch", daemon=True).start()


def _local(tasks: Sequence[Task], jobs: int) -> Iterator[tuple[Task, RunResult]]:
    if jobs == 1:
        for task in tasks:
            yield task, run_task(task)
        return
    # spawn, not fork: polars' thread pool does not survive a fork (workers would deadlock).
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=die_with_parent,
                             initargs=(os.getpid(),)) as pool:
        futures = {pool.submit(run_task, task): task for task in tasks}
        for fut in as_completed(futures):
            yield futures[fut], fut.result()


def parallel_map(fn: Callable[[A], B], items: Sequence[A], jobs: int | None = None,
                 caller: str = "dlcs.runners.parallel_map") -> list[B]:
    """``[fn(x) for x in items]`` in spawned local processes (post-processing such as drawing
    figures; runs go through :func:`execute`)."""
    jobs = max(1, min(jobs or default_jobs(), len(items)))
    if jobs == 1:
        return [fn(x) for x in items]
    check_main_guard(caller)
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=die_with_parent,
                             initargs=(os.getpid(),)) as pool:
        return list(pool.map(fn, items, chunksize=max(1, len(items) // (4 * jobs))))


def _die_with_parent_plugin(distributed: Any, parent_pid: int) -> Any:
    """A Dask worker plugin that calls :func:`die_with_parent` in every worker, also in workers
    the nannies restart."""
    base: Any = distributed.WorkerPlugin

    class DieWithParent(base):  # type: ignore[misc]
        def setup(self, worker: Any) -> None:
            die_with_parent(parent_pid)

    return DieWithParent()


def _dask(tasks: Sequence[Task], jobs: int, address: Any) -> Iterator[tuple[Task, RunResult]]:
    try:
        import distributed
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("the dask backend needs dask.distributed: pip install 'dlcs[dask]'") from e
    # dask.distributed ships no annotations: its entry points are used as untyped callables.
    Client: Any = distributed.Client
    LocalCluster: Any = distributed.LocalCluster
    dask_completed: Any = distributed.as_completed
    own_cluster = None
    if address is None:
        own_cluster = LocalCluster(
            n_workers=jobs, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
        )
        client = Client(own_cluster)
        # The local cluster's workers are this process's children: they end with it (F1).
        client.register_plugin(_die_with_parent_plugin(distributed, os.getpid()), name="dlcs-die-with-parent")
    elif isinstance(address, distributed.Client):
        client = address
    else:
        client = Client(address)  # a scheduler address or a cluster object
    try:
        keys = [f"dlcs-{t.name}-{t.seed}-{i}" for i, t in enumerate(tasks)]
        by_key = dict(zip(keys, tasks))
        futures = client.map(run_task, list(tasks), key=keys, pure=False, retries=2)
        for fut, result in dask_completed(futures, with_results=True):
            yield by_key[fut.key], result
    finally:
        if client is not address:
            client.close()
        if own_cluster is not None:
            own_cluster.close()


def spawns(backend: str, address: Any, jobs: int | None, tasks: int) -> bool:
    """Whether running ``tasks`` starts worker processes here (local with more than one job, or a
    Dask cluster of our own)."""
    if backend == "dask":
        return address is None
    return min(jobs or default_jobs(), tasks) > 1


def execute(
    tasks: Sequence[Task],
    *,
    backend: str = "local",
    address: Any = None,
    jobs: int | None = None,
    progress: bool = True,
    desc: str = "runs",
    caller: str = "dlcs.runners.execute",
) -> Iterator[tuple[Task, RunResult]]:
    """Run every task on ``backend``; yields ``(task, result)`` as runs finish. ``caller`` names
    the public call in the error raised when worker processes would be started from a script's
    unguarded top level (DECISIONS N4)."""
    if backend not in BACKENDS:
        raise ValueError(f"backend '{backend}': expected one of {', '.join(BACKENDS)}")
    if not tasks:
        return
    if spawns(backend, address, jobs, len(tasks)):
        check_main_guard(caller)
    jobs = max(1, min(jobs or default_jobs(), len(tasks)))
    source = _local(tasks, jobs) if backend == "local" else _dask(tasks, jobs, address)
    with tqdm(total=len(tasks), desc=desc, unit="run", disable=not progress) as bar:
        for item in source:
            bar.update()
            yield item


def run_many(
    config: ExperimentConfig,
    seeds: Iterable[int],
    jobs: int | None = None,
    progress: bool = True,
    desc: str = "runs",
    backend: str = "local",
    address: Any = None,
    checkpoint_root: str | os.PathLike[str] | None = None,
    checkpoint_every: int | None = None,
    final_root: str | os.PathLike[str] | None = None,
    claim: str | os.PathLike[str] | None = None,
) -> list[RunResult]:
    """Run every seed of one configuration in parallel; results in seed order.

    With ``checkpoint_root``, run ``s`` checkpoints into ``<checkpoint_root>/seed-<s>/`` every
    ``checkpoint_every`` iterations and resumes from there when it is run again. With
    ``final_root``, a finished run ``s`` saves its final state as ``<final_root>/seed-<s>.dlcs``.
    With ``claim`` (the output folder this process holds, :func:`dlcs.io.claim_output`) the runs
    write there only while this process holds it.
    """
    seeds = list(seeds)
    text = config.to_json()
    tasks = [
        Task("run", text, s,
             checkpoint_dir=None if checkpoint_root is None else os.path.join(checkpoint_root, f"seed-{s}"),
             checkpoint_every=checkpoint_every,
             final_path=None if final_root is None else os.path.join(final_root, f"seed-{s}.dlcs"),
             claim=None if claim is None else os.fspath(claim), owner_pid=None if claim is None else os.getpid())
        for s in seeds
    ]
    results = {t.seed: r for t, r in execute(tasks, backend=backend, address=address, jobs=jobs,
                                            progress=progress, desc=desc, caller="dlcs.run_many")}
    return [results[s] for s in seeds]


def combine(results: Sequence[RunResult], table: str) -> pl.DataFrame:
    """Stack one table of several runs, with a ``seed`` column first."""
    frames = [
        getattr(r, table).with_columns(pl.lit(r.seed, dtype=pl.UInt64).alias("seed")).select(
            "seed", pl.all().exclude("seed")
        )
        for r in results
    ]
    # Diagonal: a run without phase C (or cached before W4) has no loop_share column.
    return pl.concat(frames, how="diagonal_relaxed") if frames else pl.DataFrame()
