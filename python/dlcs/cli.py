"""The ``dlcs`` command line.

    dlcs run [--config FILE.toml] [--runs 15] [--seed 1000] [--out out] [--jobs N]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path
from typing import Sequence

import polars as pl

from . import __version__
from ._core import ConfigError
from .config import ExperimentConfig
from .io import write_parquet, write_text
from .plots import plot_curves, plot_trajectory
from .runners import combine, default_jobs, run_many
from .tables import compare_table, performance_table


def _load_config(args: argparse.Namespace) -> ExperimentConfig:
    cfg = ExperimentConfig.from_toml(args.config) if args.config else ExperimentConfig()
    if args.profile:
        cfg.schedule["profile"] = args.profile
    if args.phase_length:
        cfg.schedule["phase_length"] = args.phase_length
    cfg.validate()
    return cfg


def cmd_run(args: argparse.Namespace) -> int:
    cfg = _load_config(args)
    out = Path(args.out)
    seeds = list(range(args.seed, args.seed + args.runs))
    jobs = args.jobs or default_jobs()
    print(f"dlcs {__version__}: training the DLCS, {args.runs} runs (seeds {seeds[0]}..{seeds[-1]}) on {jobs} processes")
    t0 = time.perf_counter()
    results = run_many(cfg, seeds, jobs=jobs, progress=not args.quiet, desc="DLCS runs")
    elapsed = time.perf_counter() - t0

    curves = combine(results, "curves")
    summary = combine(results, "summary")
    events = combine(results, "events")
    tables = {"dlcs": performance_table(summary)}
    base_curves = None
    if args.baseline:
        random_cfg = dataclasses.replace(cfg, controller="random")
        baseline = run_many(random_cfg, seeds, jobs=jobs, progress=not args.quiet, desc="random baseline")
        base_summary = combine(baseline, "summary")
        base_curves = combine(baseline, "curves")
        tables["random"] = performance_table(base_summary)
        write_parquet(base_summary, out / "baseline_summary.parquet")

    print()
    print(f"Final cumulative performance, mean ± SD over {args.runs} runs ({elapsed:.1f} s):")
    print(compare_table(tables))
    print()

    write_parquet(curves, out / "curves.parquet")
    write_parquet(summary, out / "summary.parquet")
    write_parquet(events, out / "events.parquet")
    write_parquet(tables["dlcs"], out / "performance.parquet")
    cfg.to_toml(out / "config.toml")
    write_text(
        json.dumps({"version": __version__, "seeds": seeds, "seconds": elapsed}, indent=2), out / "run.json"
    )
    plot_curves(curves, out / "curves.png", baseline=base_curves)
    plot_curves(curves, out / "curves_window.png", value="window", baseline=base_curves,
                title=f"Moving-window performance (last {cfg.recording.window} iterations), mean ± SD")
    first = results[0]
    if first.trajectory.height:
        from .experiment import Experiment

        layout = Experiment(cfg, seed=first.seed).layout()
        write_parquet(first.trajectory, out / "trajectory.parquet")
        n = first.trajectory.height
        plot_trajectory(first.trajectory, layout, out / "trajectory.png",
                        title=f"Test phase C, first {n} iterations (seed {first.seed})")
    print(f"wrote {out}/: curves.parquet summary.parquet events.parquet performance.parquet "
          "config.toml curves.png curves_window.png trajectory.png")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="dlcs", description=__doc__.split("\n\n")[0] if __doc__ else None)
    parser.add_argument("--version", action="version", version=f"dlcs {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser(
        "run",
        help="train the DLCS for several runs, print the performance table, write data and plots",
        description="Train the five-LCS DLCS through its staged schedule (A1 A2 A3 B1 B2, then the "
        "test phase C) for several seeds in parallel; print final performance per behaviour and "
        "globally (mean ± SD over runs) next to a random controller; write curves, summary and "
        "events as parquet, the config as TOML, curve plots and a test-phase trajectory plot.",
    )
    run.add_argument("--config", type=Path, help="experiment config (TOML); fields not given keep their defaults")
    run.add_argument("--runs", type=int, default=15, help="number of runs (default 15)")
    run.add_argument("--seed", type=int, default=1000, help="seed of the first run; run r uses seed+r (default 1000)")
    run.add_argument("--out", type=Path, default=Path("out"), help="output folder (default out/)")
    run.add_argument("--jobs", type=int, default=0, help="worker processes (default: all cores)")
    run.add_argument("--profile", choices=["standard", "thesis"], help="phase lengths: standard 5,000 or thesis 1,500")
    run.add_argument("--phase-length", type=int, help="iterations per phase (overrides the profile)")
    run.add_argument("--no-baseline", dest="baseline", action="store_false",
                     help="skip the random-controller baseline column")
    run.add_argument("--quiet", action="store_true", help="no progress bars")
    run.set_defaults(func=cmd_run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "runs", 1) < 1:
        parser.error("--runs: expected at least 1")
    try:
        rc: int = args.func(args)
        return rc
    except (ConfigError, FileNotFoundError) as e:
        print(f"dlcs: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("dlcs: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
