"""The ``dlcs`` command line.

    dlcs run [--config FILE.toml] [--runs 15] [--seed 1000] [--out out] [--jobs N]
    dlcs diagnose [--config FILE.toml] [--sensors thesis|feasible] [--runs 15] [--out diagnose]
    dlcs experiment NAME [--runs 15] [--phase-length N] [--out out]   (or --list)
    dlcs report [--runs 15] [--phase-length N] [--out out]
    dlcs rules RUN_DIR [--lcs l1|...|all] [--seed S] [--out DIR]
    dlcs replay RUN_DIR [--seed S] [--out FILE.html] [--gif FILE.gif]
    dlcs test RUN_DIR [--layout FILE.toml ...] [--generated N] [--iterations N] [--out DIR]
    dlcs config explain FIELD [--preset NAME | --config FILE.toml]
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Callable, NoReturn, Sequence

from . import __version__
from ._core import CheckpointError, ConfigError, DlcsError
from .commands import (
    MAX_SEED,
    cmd_diagnose,
    cmd_experiment,
    cmd_replay,
    cmd_report,
    cmd_rules,
    cmd_run,
    cmd_sweep,
    cmd_test,
)
from .explain import cmd_config, cmd_config_show
from .references import REFERENCES
from .trials import ENVIRONMENTS

# `dlcs --help` is read in a terminal: plain text, no reST markup (issue 22, item 9).
DESCRIPTION = ("dlcs: learning classifier systems (strength-based and XCS) that learn to control a "
               "simulated robot,\nand the field's benchmark environments (multiplexers, mazes).")
EPILOG = """first steps:
  dlcs run --out out              train the default system (15 runs), print the table, write plots
  dlcs rules out                  the trained rules of the first run
  dlcs replay out                 an animated HTML replay of its test phase
  dlcs test out --generated 50    its frozen test on 50 layouts it never saw
  dlcs config explain FIELD       what a config field means, its default and range
  dlcs COMMAND --help             every option of one command"""


def _common_options(
    p: argparse.ArgumentParser,
    config_help: str = "base experiment config (TOML) the enhancements are applied to",
    runs_help: str = "runs per configuration (default 15)",
    out_help: str = "output folder; runs are cached in OUT/runs",
) -> None:
    """The options `run`, `experiment` and `report` share (read by `_load_config`)."""
    p.add_argument("--config", type=Path, help=config_help)
    p.add_argument("--preset", metavar="NAME",
                   help="the base the config file is merged over: default (the best measured classifier "
                   "systems, docs/DECISIONS.md T3), thesis (the thesis's protocol), strength, ...")
    p.add_argument("--runs", type=_int_in(1, 100_000), default=15, help=runs_help)
    p.add_argument("--seed", type=_int_in(0, MAX_SEED), default=1000,
                   help="seed of the first run; run r uses seed+r (default 1000)")
    p.add_argument("--out", type=Path, default=Path("out"), help=out_help)
    p.add_argument("--jobs", type=_int_in(0, 4096), default=0, help="worker processes (default 0: all cores)")
    p.add_argument("--profile", choices=["standard", "thesis"], help="phase lengths: standard 5,000 or thesis 1,500")
    p.add_argument("--phase-length", type=_int_in(1, None), help="iterations per phase (overrides the profile)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")


def _references(text: str) -> list[str]:
    """An argparse type: a comma-separated list of reference controllers."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    bad = [n for n in names if n not in REFERENCES]
    if bad:
        raise argparse.ArgumentTypeError(f"{bad[0]!r}: expected references among {', '.join(REFERENCES)}")
    return names


def _int_in(lo: int, hi: int | None) -> Callable[[str], int]:
    """An argparse type: an integer in [lo, hi] (no upper bound if hi is None)."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: expected an integer") from None
        if value < lo or (hi is not None and value > hi):
            bound = f"in [{lo}, {hi}]" if hi is not None else f">= {lo}"
            raise argparse.ArgumentTypeError(f"{value}: expected an integer {bound}")
        return value

    return parse


class _Parser(argparse.ArgumentParser):
    """Usage errors as one line on stderr (exit 2), like every other error of the CLI."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _backend_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--backend", choices=["local", "dask"], default="local",
                   help="where runs execute: local processes (default) or Dask")
    p.add_argument("--address", help="Dask scheduler address, e.g. tcp://host:8786 (default: a local cluster)")


def _sweep_file_format() -> str:
    """The sweep file's format, as dlcs.sweep's docstring gives it (one text for both)."""
    import inspect

    from .sweep import sweep

    doc = inspect.getdoc(sweep) or ""
    return "sweep file format:\n" + doc.split("::", 1)[1].rstrip() if "::" in doc else ""


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="dlcs", description=DESCRIPTION, epilog=EPILOG,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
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
    _common_options(run, config_help="experiment config (TOML); fields not given keep their defaults",
                    runs_help="number of runs (default 15)", out_help="output folder (default out/)")
    run.add_argument("--baselines", type=_references, metavar="table,oracle,random",
                     help="reference controllers run beside the DLCS in the same worlds (default: all three; "
                     "a benchmark environment: table,random)")
    run.add_argument("--no-baseline", dest="baselines", action="store_const", const=[],
                     help="no reference columns")
    run.add_argument("--environment", choices=ENVIRONMENTS, metavar="NAME",
                     help="what the run drives: robot (default), a maze (woods1 woods2 maze4 maze5 maze6 "
                     "woods14) or a multiplexer (mux6 mux11 mux20 mux37), with its learner from "
                     "[environment] (default XCS) beside the table and random references")
    run.add_argument("--trials", type=_int_in(1, None), metavar="N",
                     help="explore / exploit trial pairs of a benchmark environment (environment.trials; default: "
                     "the environment's standard, e.g. 60,000 for mux11, 4,000 for the mazes)")
    run.add_argument("--checkpoint-every", type=_int_in(1, None), metavar="K",
                     help="save each run every K iterations under OUT/checkpoints/seed-N/ (newest 3 kept)")
    run.add_argument("--resume", type=Path, metavar="DIR",
                     help="resume the runs of an earlier `dlcs run --out DIR` from their newest checkpoints")
    run.add_argument("--overwrite", action="store_true",
                     help="replace an earlier run's files in --out (without it, a folder holding them is refused)")
    run.add_argument("--held-out", type=_int_in(0, 1000), default=10, metavar="N",
                     help="after training, test every run frozen in its own world and on N generated layouts "
                     "of held-out seeds beside the planner oracle, as `dlcs test OUT --generated N` does "
                     "(default 10; 0: none); robot runs only")
    run.set_defaults(func=cmd_run)

    diag = sub.add_parser(
        "diagnose",
        help="where the test phase loses: ceilings of every slot and the loss breakdown by oracles",
        description="Train the config for several seeds; print each slot's ceiling (the best fixed "
        "map message -> output on the states it visited) beside what it achieved, and replay the "
        "test phase under every set of oracles to split its loss among the slots (Shapley values) "
        "and between the levels; print collisions per iteration and the share of stuck iterations; "
        "write the tables as parquet and a bar chart.",
    )
    _common_options(diag, config_help="experiment config (TOML); fields not given keep their defaults",
                    runs_help="number of runs (default 15)", out_help="output folder (default diagnose/)")
    diag.set_defaults(func=cmd_diagnose, out=Path("diagnose"))
    diag.add_argument("--sensors", choices=["thesis", "feasible", "path"], help="override task.sensors")

    sw = sub.add_parser(
        "sweep",
        help="run a sweep file: several configs x seeds, locally or on a Dask cluster",
        description="Run every config of a sweep TOML file for every seed (see dlcs.sweep for the "
        "file format), write one parquet per run under OUT/runs/ and the combined summary, and "
        "print the performance table per config. Runs already in OUT are reused.",
        epilog=_sweep_file_format(), formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sw.add_argument("file", type=Path, help="sweep file (TOML)")
    sw.add_argument("--out", type=Path, help="output folder (default: the file's 'out', else its name)")
    sw.add_argument("--backend", choices=["local", "dask"], help="where runs execute (default: the file's, else local)")
    sw.add_argument("--address", help="Dask scheduler address, e.g. tcp://host:8786 (default: a local cluster)")
    sw.add_argument("--jobs", type=_int_in(0, 4096), default=0, help="worker processes (default 0: all cores)")
    sw.add_argument("--quiet", action="store_true", help="no progress bar")
    sw.set_defaults(func=cmd_sweep)

    exp = sub.add_parser(
        "experiment",
        help="run one experiment of the thesis (E5.1 .. E7.10, EA, EB, EC): tables and figures",
        description="Run the configurations one experiment needs (reusing cached runs), print its "
        "tables and write them (CSV, parquet) and its figures (PNG) under OUT.",
    )
    exp.add_argument("name", nargs="?", help="experiment name, e.g. E5.1 (see --list)")
    exp.add_argument("--list", action="store_true", help="list every experiment with its title, tables and figures")
    _common_options(exp, out_help="output folder (default study/, beside dlcs run's out/); runs are cached in OUT/runs")
    _backend_options(exp)
    exp.set_defaults(func=cmd_experiment, out=Path("study"))

    rep = sub.add_parser(
        "report",
        help="run every experiment and write the HTML report OUT/report.html",
        description="Run (or read from the cache) every experiment of the registry and write a "
        "self-contained HTML report with a summary of the enhancements' effects, every table and "
        "every figure (PNGs in OUT/figures).",
    )
    _common_options(rep, out_help="output folder (default study/, beside dlcs run's out/); runs are cached in OUT/runs")
    _backend_options(rep)
    rep.add_argument("--only", metavar="E5.1,EB", help="only these experiments (comma-separated names)")
    rep.set_defaults(func=cmd_report, out=Path("study"))

    rules = sub.add_parser(
        "rules",
        help="the rule inspector: a finished run's population per message, default/exception pairs",
        description="List the population of one slot (or all) of a finished run, grouped by the "
        "messages the slot visited in the test phase (most visited first): per message every "
        "matching classifier with strength, bid, effective bid, its share of the frozen "
        "auctions there, wins, specificity, whether its action was correct; XCS slots with "
        "prediction, error, fitness and numerosity. Default / exception pairs are marked "
        "(docs/DECISIONS.md V1). Writes parquet tables and a heat map of strength per rule and "
        "message.",
    )
    rules.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="a `dlcs run` output folder, or a .dlcs checkpoint")
    rules.add_argument("--lcs", choices=["l1", "l2", "l3", "c1", "c2", "learner", "all"], default="all",
                       help="which slot (default: all); a benchmark run (--environment) has one, 'learner'")
    rules.add_argument("--seed", type=_int_in(0, MAX_SEED), help="which run of the folder (default: its first seed)")
    rules.add_argument("--phase", default="C", choices=["A1", "A2", "A3", "B1", "B2", "C", "H"],
                       help="the phase whose visited messages group the rules (default C)")
    rules.add_argument("--top", type=_int_in(1, None), default=20, help="messages printed per slot (default 20)")
    rules.add_argument("--compact", action="store_true",
                       help="list each XCS slot's rules compacted over the messages the phase met: those that "
                       "answer every one as the whole population does (docs/DECISIONS.md G5); prints the rules "
                       "before and after and the agreement; writes rules-<slot>-compact*")
    rules.add_argument("--out", type=Path, help="output folder (default RUN_DIR/rules)")
    rules.set_defaults(func=cmd_rules)

    tst = sub.add_parser(
        "test",
        help="frozen tests of a finished run on worlds it did not train in, beside the planner oracle",
        description="Test every run of a `dlcs run` folder frozen, from the start of its phase C: in "
        "the world of its own phase C (`own`: world.layout, its phase C bit for bit), in each --layout, and in "
        "--generated layouts of held-out seeds. Prints per world group global, deliveries per "
        "1,000 iterations, the ratio to the planner oracle's deliveries in the same world (every "
        "slot the oracle, judged along the path around obstacles), and the loop share (judged "
        "iterations in a stretch of 50 or more without progress along the path); writes "
        "OUT/frozen_tests.parquet and OUT/summary.parquet.",
    )
    tst.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="a `dlcs run` output folder, or a .dlcs checkpoint")
    tst.add_argument("--layout", type=Path, action="append", default=[], metavar="FILE.toml",
                     help="a layout TOML file to test in (repeat for more; e.g. layouts/u_trap.toml)")
    tst.add_argument("--generated", type=_int_in(0, 1 << 20), default=0, metavar="N",
                     help="also test in N generated layouts of held-out seeds 1,000,000.. (default 0)")
    tst.add_argument("--no-own", action="store_true", help="skip the world of each run's own phase C (world.layout)")
    tst.add_argument("--iterations", type=_int_in(1, None), help="iterations per test (default: phase C's length)")
    tst.add_argument("--no-oracle", action="store_true", help="skip the planner oracle's runs")
    tst.add_argument("--jobs", type=_int_in(0, 4096), default=0, help="threads (default 0: all cores)")
    tst.add_argument("--out", type=Path, help="output folder (default RUN_DIR/test)")
    tst.add_argument("--quiet", action="store_true", help="no progress bar")
    tst.set_defaults(func=cmd_test)

    rp = sub.add_parser(
        "replay",
        help="an animated, self-contained HTML replay of a run's recorded test phase",
        description="Write one HTML file (data, script and style inline; no network) that animates "
        "the recorded stretch of phase C of one run: arena, robot, object or predator, the "
        "active behaviour, each slot's acted-on rule, catches, deliveries, captures and "
        "collisions, with play/pause, step and speed controls. Optionally a GIF too.",
    )
    rp.add_argument("run_dir", type=Path, metavar="RUN_DIR", help="a `dlcs run` output folder, or a .dlcs checkpoint")
    rp.add_argument("--seed", type=_int_in(0, MAX_SEED), help="which run of the folder (default: its first seed)")
    rp.add_argument("--out", type=Path, help="HTML file (default RUN_DIR/replay-seed-<seed>.html)")
    rp.add_argument("--start", type=_int_in(0, None), default=0, help="first recorded frame (default 0)")
    rp.add_argument("--frames", type=_int_in(1, None), help="frames (default: all recorded)")
    rp.add_argument("--gif", type=Path, help="also write an animated GIF (matplotlib, pillow)")
    rp.set_defaults(func=cmd_replay)

    conf = sub.add_parser(
        "config",
        help="explain a config field (dlcs config explain FIELD) or show a preset whole (dlcs config show)",
        description="What a config field means (the Rust doc comment), its default (the preset's "
        "value) and the range the validation accepts, e.g. `dlcs config explain "
        "lcs.l1.algorithm.beta`; a section lists its fields and kinds.",
    )
    conf_sub = conf.add_subparsers(dest="action", required=True)
    ex = conf_sub.add_parser("explain", help="meaning, default and range of one field (dotted path)",
                             description="Print one config field's meaning, default and range; a "
                             "section's fields and kinds. No FIELD: the top-level sections.")
    ex.add_argument("field", nargs="?", default="", metavar="FIELD", help="dotted path, e.g. lcs.l1.algorithm.beta")
    ex.add_argument("--preset", metavar="NAME", help="whose defaults (default: default; thesis, strength, xcs, worlds)")
    ex.add_argument("--config", dest="config_file", type=Path, metavar="FILE.toml",
                    help="explain the values of this config file instead of a preset's")
    ex.set_defaults(func=cmd_config)
    sh = conf_sub.add_parser("show", help="print a preset's complete config (every field) as TOML",
                             description="Print the complete config a preset (presets/<name>.toml "
                             "merged over the thesis's defaults) or a config file resolves to, every "
                             "field, as TOML (or JSON).")
    sh.add_argument("--preset", metavar="NAME", help="which preset (default: default; thesis, strength, xcs, worlds)")
    sh.add_argument("--config", dest="config_file", type=Path, metavar="FILE.toml",
                    help="show what this config file resolves to instead")
    sh.add_argument("--json", action="store_true", help="JSON instead of TOML")
    sh.set_defaults(func=cmd_config_show)
    return parser


def _one_line(e: BaseException) -> str:
    text = str(e.args[0]) if isinstance(e, KeyError) and e.args else str(e)
    return " ".join(text.split()) or type(e).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Every error ends as one line on stderr and a non-zero exit: 2 for a bad input (config,
    file, option, checkpoint), 3 for anything else (a bug: DLCS_DEBUG=1 shows its traceback)."""
    args = build_parser().parse_args(argv)
    try:
        rc: int = args.func(args)
        return rc
    except KeyboardInterrupt:
        print("dlcs: interrupted", file=sys.stderr)
        return 130
    except (DlcsError, CheckpointError, ConfigError, ValueError, OSError, KeyError, OverflowError) as e:
        print(f"dlcs: error: {_one_line(e)}", file=sys.stderr)
        return 2
    except Exception as e:
        if os.environ.get("DLCS_DEBUG"):
            raise
        print(f"dlcs: internal error: {type(e).__name__}: {_one_line(e)} (DLCS_DEBUG=1 shows the traceback)",
              file=sys.stderr)
        return 3


if __name__ == "__main__":
    raise SystemExit(main())
