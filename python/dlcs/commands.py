"""What each ``dlcs`` subcommand does, given its parsed options (the parser is in
:mod:`dlcs.cli`): the main job (`run`: the DLCS beside its references, the table, data and
plots), `diagnose`, `rules`, `replay`, `sweep`, `experiment`, `report`."""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any, Iterator

import polars as pl

from . import __version__
from ._config_base import from_dict as config_from_dict
from ._core import ConfigError
from .config import ExperimentConfig
from .io import claim_output, read_toml, require_fresh, write_parquet, write_text
from .references import REFERENCES
from .runners import combine, default_jobs, run_many

if TYPE_CHECKING:
    from .study import Study

def _load_config(args: argparse.Namespace, preset: str = "default") -> ExperimentConfig:
    """The config of `--config FILE` merged over `--preset` (else the file's own `preset`, else
    ``preset``: `default` for `run` and `diagnose`, `thesis` for the thesis's experiments)."""
    preset = args.preset or preset
    if args.config:
        data = read_toml(args.config, "config file", invalid=ConfigError)
        named = data.get("preset")
        if args.preset and named is not None and named != args.preset:
            raise ConfigError(f"--preset {args.preset}: {args.config} names preset '{named}'; give one")
        data.setdefault("preset", preset)
        cfg = config_from_dict(ExperimentConfig, data, source=str(args.config))
    else:
        cfg = ExperimentConfig.preset(preset)
    if getattr(args, "sensors", None):
        cfg.task.sensors = args.sensors
    if getattr(args, "environment", None):
        from .trials import set_environment

        set_environment(cfg, args.environment)
    if getattr(args, "trials", None) is not None:
        if cfg.environment.kind == "robot":
            raise ConfigError(f"--trials {args.trials}: the robot runs phases, not trials: give --environment "
                              "(a maze or a multiplexer), or --phase-length for the robot")
        cfg.environment.trials = args.trials
    if cfg.environment.kind != "robot" and (args.profile or args.phase_length is not None):
        option = "--profile" if args.profile else "--phase-length"
        raise ConfigError(f"{option}: a {cfg.environment.kind} run has trials, not phases: give --trials")
    if args.profile:
        cfg.schedule.profile = args.profile
    if args.phase_length is not None:
        cfg.schedule.phase_length = args.phase_length
    cfg.validate()
    return cfg


MAX_SEED = (1 << 64) - 1


def _seeds(args: argparse.Namespace) -> list[int]:
    last = args.seed + args.runs - 1
    if last > MAX_SEED:
        raise ValueError(f"--seed {args.seed} with --runs {args.runs}: the last seed {last} exceeds 2^64 - 1")
    return list(range(args.seed, last + 1))


def _resume_plan(args: argparse.Namespace) -> tuple[Path, list[int]]:
    """The folder and seeds of an earlier `dlcs run` that `--resume DIR` continues."""
    out = Path(args.resume)
    if not out.is_dir():
        raise NotADirectoryError(f"--resume {out}: not a directory (expected the --out of an earlier dlcs run)")
    if not (out / "config.toml").is_file():
        raise FileNotFoundError(f"--resume {out}: no config.toml there (not a dlcs run folder)")
    if args.config is None:
        args.config = out / "config.toml"
    meta: Any = {}
    if (out / "run.json").is_file():
        try:
            meta = json.loads((out / "run.json").read_text(encoding="utf-8"))
        except (ValueError, UnicodeDecodeError) as e:
            raise ValueError(f"--resume {out}: run.json is not valid JSON ({e})") from None
    seeds = meta.get("seeds") if isinstance(meta, dict) else None
    if seeds is not None and not (isinstance(seeds, list) and seeds
                                  and all(isinstance(x, int) and 0 <= x <= MAX_SEED for x in seeds)):
        raise ValueError(f"--resume {out}: run.json 'seeds' = {str(seeds)[:60]}: expected a list of seeds in [0, 2^64)")
    every = meta.get("checkpoint_every") if isinstance(meta, dict) else None
    if every is not None and not (isinstance(every, int) and every >= 1):
        raise ValueError(f"--resume {out}: run.json 'checkpoint_every' = {every!r}: expected a positive integer")
    args.checkpoint_every = args.checkpoint_every or every
    # The resumed run's references are the interrupted run's (a `--no-baseline` run stays without).
    baselines = meta.get("baselines") if isinstance(meta, dict) else None
    if baselines is not None and args.baselines is None:
        if not (isinstance(baselines, list) and all(b in REFERENCES for b in baselines)):
            raise ValueError(f"--resume {out}: run.json 'baselines' = {str(baselines)[:60]}: expected a list "
                             f"among {', '.join(REFERENCES)}")
        args.baselines = baselines
    return out, seeds or _seeds(args)


def cmd_run(args: argparse.Namespace) -> int:
    out, seeds = _resume_plan(args) if args.resume else (Path(args.out), _seeds(args))
    cfg = _load_config(args)
    _choose_baselines(args, cfg)
    with claim_output(out, "--resume" if args.resume else "--out"):
        if not args.resume:
            require_fresh(out, getattr(args, "overwrite", False))
        if cfg.environment.kind != "robot":
            return _train_trials(args, cfg, out, seeds)
        return _train(args, cfg, out, seeds)


def _choose_baselines(args: argparse.Namespace, cfg: ExperimentConfig) -> None:
    """`--baselines` as given (each one valid where it runs), else every reference of the run's
    environment; a benchmark run's own learner is not its reference."""
    from .trials import TRIAL_REFERENCES

    robot = cfg.environment.kind == "robot"
    if args.baselines is None:
        args.baselines = list(REFERENCES) if robot else [r for r in TRIAL_REFERENCES if r != cfg.environment.learner]
    elif not robot:
        bad = [r for r in args.baselines if r not in TRIAL_REFERENCES]
        if bad:
            raise ValueError(f"--baselines {bad[0]}: a {cfg.environment.kind} run has the references "
                             f"{', '.join(TRIAL_REFERENCES)} (the oracle is the robot's)")


def _train_trials(args: argparse.Namespace, cfg: ExperimentConfig, out: Path, seeds: list[int]) -> int:
    """`dlcs run` on a benchmark environment: the learner beside the table and random learners in
    the same environment (same seeds); the field's measures over the last exploit trials."""
    from .tables import compare_table
    from .trials import TRIAL_REFERENCES, environment_name, plot_trials, trial_reference_config, trials_table

    jobs = args.jobs or default_jobs()
    runs, name = len(seeds), environment_name(cfg)
    learner = cfg.environment.learner
    label = cfg.environment.lcs.algorithm.kind if learner == "lcs" else learner
    print(f"dlcs {__version__}: {label} on {name}, {cfg.environment.trials} explore / exploit trial pairs, "
          f"{runs} runs (seeds {seeds[0]}..{seeds[-1]}) on {jobs} processes")
    cfg.to_toml(out / "config.toml")
    meta = {"version": __version__, "seeds": seeds, "checkpoint_every": args.checkpoint_every,
            "baselines": list(args.baselines), "finished": False}
    write_text(json.dumps(meta, indent=2), out / "run.json")
    ckpt_root = out / "checkpoints" if (args.checkpoint_every or args.resume) else None
    t0 = time.perf_counter()
    results = run_many(cfg, seeds, jobs=jobs, progress=not args.quiet, desc=f"{label} runs",
                       checkpoint_root=ckpt_root, checkpoint_every=args.checkpoint_every,
                       final_root=out / "final", claim=out)
    elapsed = time.perf_counter() - t0
    curves, summary = combine(results, "curves"), combine(results, "summary")
    tables = {str(label): trials_table(summary)}
    sets = {str(label): curves}
    refs = [r for r in args.baselines if r != learner]
    for ref_name in refs:
        ref = run_many(trial_reference_config(cfg, ref_name), seeds, jobs=jobs, progress=not args.quiet,
                       desc=f"{ref_name} reference")
        ref_summary = combine(ref, "summary")
        tables[ref_name] = trials_table(ref_summary)
        sets[ref_name] = combine(ref, "curves")
        write_parquet(ref_summary, out / f"{ref_name}_summary.parquet")
    print()
    print(f"{name}: the last {cfg.recording.window} exploit trials of {cfg.environment.trials}, "
          f"mean ± SD over {runs} runs ({elapsed:.1f} s for {label}):")
    print(compare_table(tables))
    print()
    write_parquet(curves, out / "curves.parquet")
    write_parquet(summary, out / "summary.parquet")
    write_parquet(combine(results, "events"), out / "events.parquet")
    write_parquet(_performance(tables), out / "performance.parquet")
    plot_trials(sets, out / "curves.png", config=cfg,
                title=f"{name}: exploit trials (moving window of {cfg.recording.window}), mean ± SD over {runs} runs")
    meta.update(finished=True, seconds=elapsed, baselines=refs)
    write_text(json.dumps(meta, indent=2), out / "run.json")
    print(f"wrote {out}/: curves.parquet summary.parquet events.parquet performance.parquet config.toml "
          "curves.png, final/seed-*.dlcs")
    return 0


def _performance(tables: dict[str, pl.DataFrame]) -> pl.DataFrame:
    """The printed table as data: every column (the learner and its references), one
    ``controller`` column first."""
    return pl.concat([t.select(pl.lit(name).alias("controller"), pl.all()) for name, t in tables.items()])


def _train(args: argparse.Namespace, cfg: ExperimentConfig, out: Path, seeds: list[int]) -> int:
    from .outcomes import outcome_table, outcomes
    from .plots import plot_curves, plot_outcomes, plot_trajectory
    from .references import reference_config
    from .tables import compare_table, performance_table

    jobs = args.jobs or default_jobs()
    runs = len(seeds)
    held_out = getattr(args, "held_out", 0)  # layouts of the frozen test after training (0: none)
    print(f"dlcs {__version__}: training the DLCS, {runs} runs (seeds {seeds[0]}..{seeds[-1]}) on {jobs} processes")
    # Config and seeds go to disk first, so that an interrupted run can be resumed from them.
    cfg.to_toml(out / "config.toml")
    meta = {"version": __version__, "seeds": seeds, "checkpoint_every": args.checkpoint_every,
            "baselines": list(args.baselines), "held_out": held_out, "finished": False}
    write_text(json.dumps(meta, indent=2), out / "run.json")
    ckpt_root = out / "checkpoints" if (args.checkpoint_every or args.resume) else None
    t0 = time.perf_counter()
    results = run_many(cfg, seeds, jobs=jobs, progress=not args.quiet, desc="DLCS runs",
                       checkpoint_root=ckpt_root, checkpoint_every=args.checkpoint_every,
                       final_root=out / "final", claim=out)
    elapsed = time.perf_counter() - t0

    curves = combine(results, "curves")
    summary = combine(results, "summary")
    events = combine(results, "events")
    per_run = {"dlcs": outcomes(events)}
    tables = {"dlcs": pl.concat([performance_table(summary), outcome_table(per_run["dlcs"])])}
    base_curves = None
    # The references beside the DLCS, in the same worlds: the table learner in every slot, the
    # oracle and the random controller (`--baselines`).
    for name in args.baselines:
        ref = run_many(reference_config(cfg, name), seeds, jobs=jobs, progress=not args.quiet,
                       desc=f"{name} reference")
        ref_summary, ref_events = combine(ref, "summary"), combine(ref, "events")
        per_run[name] = outcomes(ref_events)
        tables[name] = pl.concat([performance_table(ref_summary), outcome_table(per_run[name])])
        write_parquet(ref_summary, out / f"{name}_summary.parquet")
        if name == "random":
            base_curves = combine(ref, "curves")

    print()
    print(f"Final cumulative performance, mean ± SD over {runs} runs ({elapsed:.1f} s for the DLCS):")
    print(compare_table(tables))
    print()
    if held_out:
        # Worlds the runs never trained in, beside their own (docs/DECISIONS.md W4, W13).
        from .frozen_tests import format_summary, summarise, test_runs

        t1 = time.perf_counter()
        tests = test_runs(out, [], generated=held_out, own=True, jobs=jobs, progress=not args.quiet)
        write_parquet(tests, out / "held_out_tests.parquet")
        print(f"Frozen test phase C (learners as at its start) in each run's own world and on {held_out} "
              f"generated layouts of held-out seeds, beside the planner oracle ({time.perf_counter() - t1:.1f} s; "
              f"`dlcs test {out} --generated N --layout FILE` for others):")
        print(format_summary(summarise(tests)))
        print()

    write_parquet(curves, out / "curves.parquet")
    write_parquet(summary, out / "summary.parquet")
    write_parquet(events, out / "events.parquet")
    write_parquet(combine(results, "ceilings"), out / "ceilings.parquet")
    write_parquet(_performance(tables), out / "performance.parquet")
    outcome_rows = pl.concat([df.with_columns(pl.lit(n).alias("controller")) for n, df in per_run.items()])
    write_parquet(outcome_rows, out / "outcomes.parquet")
    plot_curves(curves, out / "curves.png", baseline=base_curves)
    plot_curves(curves, out / "curves_window.png", value="window", baseline=base_curves,
                title=f"Moving-window performance (last {cfg.recording.window} iterations), mean ± SD")
    plot_outcomes(per_run, out / "outcomes.png",
                  title=f"Test phase C: what the robot got done (mean ± SD over {runs} runs)")
    first = results[0]
    if first.trajectory.height:
        from .experiment import Experiment

        layout = Experiment(cfg, seed=first.seed).layout()
        write_parquet(first.trajectory, out / "trajectory.parquet")
        n = first.trajectory.height
        plot_trajectory(first.trajectory, layout, out / "trajectory.png",
                        title=f"Test phase C, first {n} iterations (seed {first.seed})")
    meta.update(finished=True, seconds=elapsed, baselines=list(args.baselines))
    write_text(json.dumps(meta, indent=2), out / "run.json")
    print(f"wrote {out}/: curves.parquet summary.parquet events.parquet ceilings.parquet outcomes.parquet "
          f"performance.parquet {'held_out_tests.parquet ' if held_out else ''}config.toml curves.png "
          "curves_window.png outcomes.png trajectory.png, final/seed-*.dlcs (final states: dlcs rules, dlcs replay)")
    return 0


def cmd_rules(args: argparse.Namespace) -> int:
    from .rules import NotAClassifierSystem, NotCompactable, final_state_path, listing, load_run, slots_of

    source = final_state_path(args.run_dir, args.seed)
    exp = load_run(source)
    out = Path(args.out) if args.out else (Path(args.run_dir) if Path(args.run_dir).is_dir() else source.parent) / "rules"
    slots = list(slots_of(exp)) if args.lcs == "all" else [args.lcs]
    print(f"rules of {source} (seed {exp.seed}, {exp.iterations} iterations{'' if exp.finished else ', unfinished'})")
    found = []
    for lcs in slots:
        try:
            found.append(listing(exp, lcs, args.phase, compact=args.compact))
        except (NotAClassifierSystem, NotCompactable) as e:
            print(f"\n{e}")
    if not found:
        return 2
    # One colour scale per algorithm across the heat maps (issue 22, item 6).
    ranges: dict[str, tuple[float, float]] = {}
    for f in found:
        r = f.value_range()
        if r is not None:
            lo, hi = ranges.get(f.algorithm, r)
            ranges[f.algorithm] = (min(lo, r[0]), max(hi, r[1]))
    written = []
    for f in found:
        print()
        print(f.format(top=args.top))
        written += f.write(out, vrange=ranges.get(f.algorithm))
    print(f"\nwrote {out}/: {' '.join(p.name for p in written)}")
    return 0


def cmd_test(args: argparse.Namespace) -> int:
    from .frozen_tests import format_summary, summarise, test_runs

    run_dir = Path(args.run_dir)
    out = Path(args.out) if args.out else (run_dir if run_dir.is_dir() else run_dir.parent) / "test"
    df = test_runs(run_dir, args.layout, generated=args.generated, own=not args.no_own,
                   iterations=args.iterations, oracle=not args.no_oracle, jobs=args.jobs,
                   progress=not args.quiet)
    summary = summarise(df)
    print(f"frozen tests of {run_dir} ({df['seed'].n_unique()} runs; learners as at the start of phase C)")
    print(format_summary(summary))
    out.mkdir(parents=True, exist_ok=True)
    write_parquet(df, out / "frozen_tests.parquet")
    write_parquet(summary, out / "summary.parquet")
    print(f"wrote {out}/: frozen_tests.parquet (one row per run and world), summary.parquet")
    return 0


def cmd_replay(args: argparse.Namespace) -> int:
    from .replay import write_gif, write_replay
    from .rules import final_state_path, load_run

    source = final_state_path(args.run_dir, args.seed)
    exp = load_run(source)
    folder = Path(args.run_dir) if Path(args.run_dir).is_dir() else source.parent
    out = Path(args.out) if args.out else folder / f"replay-seed-{exp.seed}.html"
    path = write_replay(exp, out, start=args.start, frames=args.frames)
    n = exp.trajectory().slice(args.start, args.frames).height
    print(f"wrote {path} ({n} frames, {path.stat().st_size // 1024} kB, self-contained)")
    if args.gif:
        gif = write_gif(exp, args.gif, start=args.start, frames=args.frames)
        print(f"wrote {gif}")
    return 0


def cmd_diagnose(args: argparse.Namespace) -> int:
    from .diagnose import format_report, loss_breakdown
    from .plots import plot_loss_breakdown

    cfg = _load_config(args)
    out = Path(args.out)
    seeds = _seeds(args)
    with claim_output(out):
        t0 = time.perf_counter()
        print(f"dlcs {__version__}: loss breakdown of {len(seeds)} runs (seeds {seeds[0]}..{seeds[-1]}): "
              "each trained once, its test phase replayed under all 32 sets of oracles")
        b = loss_breakdown(cfg, seeds, jobs=args.jobs or None)
        print(f"({time.perf_counter() - t0:.1f} s)\n")
        print(format_report(b))
        cfg.to_toml(out / "config.toml")
        write_parquet(b.replays, out / "replays.parquet")
        write_parquet(b.shapley, out / "shapley.parquet")
        write_parquet(b.ceilings, out / "ceilings.parquet")
        plot_loss_breakdown(b.shapley, b.ceilings, out / "loss_breakdown.png",
                            title=f"Where the test phase loses ({len(seeds)} runs)")
        print(f"\nwrote {out}/: replays.parquet shapley.parquet ceilings.parquet loss_breakdown.png config.toml")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    kwargs = _sweep_kwargs(args)
    with claim_output(kwargs["out"]):
        return _sweep(args, kwargs)


def _sweep_kwargs(args: argparse.Namespace) -> dict[str, Any]:
    from .sweep import load_sweep_file

    kwargs = load_sweep_file(args.file)
    if args.out:
        kwargs["out"] = str(args.out)
    if args.backend:
        kwargs["backend"] = args.backend
    if args.address:
        kwargs["address"] = args.address
    if args.jobs:
        kwargs["jobs"] = args.jobs
    return kwargs


def _sweep(args: argparse.Namespace, kwargs: dict[str, Any]) -> int:
    from .sweep import sweep
    from .tables import compare_table, performance_table

    configs = kwargs["configs"]
    print(f"sweep {args.file}: {len(configs)} configs x {len(kwargs['seeds'])} seeds on {kwargs['backend']}")
    summary = sweep(**kwargs, progress=not args.quiet)
    tables = {
        name: performance_table(summary.filter(pl.col("config") == name).drop("config"))
        for name in configs
    }
    print(compare_table(tables))
    print(f"wrote {kwargs['out']}/summary.parquet and {kwargs['out']}/runs/")
    return 0


def _preset_name(args: argparse.Namespace, default: str) -> str:
    """The preset `_load_config` starts from: --preset, else the config file's, else ``default``."""
    if args.preset:
        return str(args.preset)
    if args.config:
        named = read_toml(args.config, "config file", invalid=ConfigError).get("preset")
        if isinstance(named, str):
            return named
    return default


def _study(args: argparse.Namespace) -> "Study":
    from .study import Study

    # The thesis's comparisons are made on the thesis's protocol unless `--preset` says otherwise.
    base = _load_config(args, preset="thesis")
    return Study(args.out, base=base, runs=args.runs, first_seed=args.seed, jobs=args.jobs or None,
                 progress=not args.quiet, backend=args.backend, address=args.address)


@contextlib.contextmanager
def _not_a_run_folder(out: Path) -> Iterator[None]:
    """A study's runs, tables and figures do not go beside a `dlcs run`'s files (F2)."""
    if (Path(out) / "run.json").exists():
        raise FileExistsError(f"--out {out}: holds a `dlcs run` output (run.json, final/, ...): give the "
                              "study a folder of its own (default study/)")
    yield


def cmd_experiment(args: argparse.Namespace) -> int:
    from .experiments import EXPERIMENTS
    from .report import format_text, run_experiment

    if args.list or not args.name:
        width = max(len(n) for n in EXPERIMENTS)
        for name, exp in EXPERIMENTS.items():
            items = ", ".join([t.id for t in exp.tables] + [f.id for f in exp.figures])
            print(f"{name:<{width}}  {exp.title}  [{items}]")
        return 0
    if args.name not in EXPERIMENTS:
        print(f"dlcs: error: unknown experiment {args.name!r}: expected one of {', '.join(EXPERIMENTS)}",
              file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    with claim_output(args.out), _not_a_run_folder(args.out), _study(args) as study:
        result = run_experiment(args.name, study)
        print(format_text(result))
        print(f"\n{study.executed} runs computed, the rest read from {Path(args.out) / 'runs'} "
              f"({time.perf_counter() - t0:.1f} s); tables in {Path(args.out) / 'tables'}")
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from .report import build_report

    t0 = time.perf_counter()
    from .experiments import EXPERIMENTS

    names = [n.strip() for n in args.only.split(",")] if args.only else None
    unknown = [n for n in names or [] if n not in EXPERIMENTS]
    if unknown:
        raise ValueError(f"--only {unknown[0]!r}: expected experiment names among {', '.join(EXPERIMENTS)}")
    with claim_output(args.out), _not_a_run_folder(args.out), _study(args) as study:
        path = build_report(study, names=names, preset=_preset_name(args, "thesis"))
        print(f"wrote {path} ({study.executed} runs computed, {time.perf_counter() - t0:.1f} s)")
    return 0
