"""The thesis's experiments as tables, figures and one HTML report.

:func:`run_experiment` makes one experiment's tables (CSV + parquet, and a text rendering) and
figures (PNG) from the runs of a :class:`dlcs.study.Study` (local processes or Dask);
:func:`build_report` makes all of them and writes ``<out>/report.html`` from the template
``templates/report.html.j2``: first a summary of which enhancements helped (Welch tests on final
values, effect sizes, p-values raw and Holm-adjusted across the enhancements compared, verdicts
from the adjusted ones), then every table and figure under its thesis number. Table and figure
kinds are dispatched through :data:`dlcs.report_tables.TABLE_KINDS` and
:data:`dlcs.figures.FIGURE_KINDS`. The HTML has no external resources besides the PNGs and, beside each trajectory
figure, its animated replay (:mod:`dlcs.replay`, inline under the caption).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import jinja2
import polars as pl

from . import __version__
from .analysis import Comparison, compare, final_values, holm, mean_sd
from .configurations import CONFIGS, Selection, Stage
from .experiments import EXPERIMENTS, TRACED_FIGURES, ExperimentDef, Figure, Table, item_slug
from .figures import FigureInputs, FigureOut, draw_figure, replay_path, slim
from .io import write_parquet, write_text
from .measures import ALL_CURVES, GLOBAL, TABLE_CURVES
from .report_tables import TABLE_KINDS, TableInputs, TableOut, _diff_ci, _num, _p, _pm
from .runners import parallel_map
from .study import RunSet, Study, experiment_requests

BASELINE = "RANDOM"  # the registry's random-controller configuration, shown for scale
ALPHA = 0.05


@dataclass
class ExperimentOut:
    spec: ExperimentDef
    tables: list[TableOut] = field(default_factory=list)
    figures: list[FigureOut] = field(default_factory=list)


class Renderer:
    """Makes tables and figures of experiments from a study's runs."""

    def __init__(self, study: Study, out: str | Path) -> None:
        self.study = study
        self.out = Path(out)
        self._sets: dict[tuple[str, tuple[int, ...]], RunSet] = {}
        self._layout: dict[str, Any] | None = None

    def runs(self, name: str, seeds: Sequence[int] | None = None) -> RunSet:
        key = (name, tuple(self.study.seeds if seeds is None else seeds))
        if key not in self._sets:
            self._sets[key] = slim(self.study.runs(name, key[1]), keep_trajectory=True)
        return self._sets[key]

    def layout(self) -> dict[str, Any]:
        if self._layout is None:
            from .experiment import Experiment

            self._layout = Experiment(self.study.base, seed=0).layout()
        return self._layout

    def table(self, spec: Table) -> TableOut:
        if spec.kind not in TABLE_KINDS:
            raise ValueError(f"{spec.id}: unknown table kind {spec.kind!r}: expected one of {', '.join(TABLE_KINDS)}")
        traces = ({c: self.study.steady_state_records(c, self.study.seeds) for c in spec.configs}
                  if spec.kind == "ga" else {})
        out = TABLE_KINDS[spec.kind](TableInputs(spec, {c: self.runs(c) for c in spec.configs}, traces))
        slug = item_slug(spec.id)
        write_parquet(out.data, self.out / "tables" / f"{slug}.parquet")
        write_text(out.data.write_csv(), self.out / "tables" / f"{slug}.csv")
        return out

    def figure_inputs(self, spec: Figure) -> FigureInputs:
        seeds = [spec.seed] if spec.kind == "trajectory" and spec.seed is not None else None
        names = list(spec.configs) + (["S0"] if spec.kind == "criterion" else [])
        sets = {n: slim(self.runs(n, seeds), keep_trajectory=spec.kind == "trajectory") for n in names}
        record = None
        if spec.kind in TRACED_FIGURES and spec.seed is not None:
            record = self.study.steady_state_records(spec.configs[0], [spec.seed])[0]
        return FigureInputs(spec, sets, self.study.phase_length,
                            self.layout() if spec.kind == "trajectory" else None,
                            self.out / "figures" / f"{item_slug(spec.id)}.png", record)

    def figures(self, specs: Sequence[Figure]) -> list[FigureOut]:
        """Draw figures (in local worker processes), skipping those whose PNG was drawn from the
        same runs by the same code."""
        outs: dict[str, FigureOut] = {}
        todo = []
        for inp in (self.figure_inputs(f) for f in specs):
            key_file = inp.path.with_suffix(".key")
            if inp.path.exists() and key_file.exists() and key_file.read_text() == inp.key():
                outs[inp.spec.id] = FigureOut(inp.spec, inp.path)
            else:
                todo.append(inp)
        for inp, fig in zip(todo, parallel_map(draw_figure, todo, self.study.jobs, caller="dlcs.report")):
            write_text(inp.key(), inp.path.with_suffix(".key"))
            outs[inp.spec.id] = fig
        return [outs[f.id] for f in specs]

    def experiment(self, exp: ExperimentDef, figures: bool = True) -> ExperimentOut:
        """Tables and (unless ``figures=False``: the caller draws them in one batch) figures."""
        self.study.prefetch(experiment_requests(exp, self.study))
        out = ExperimentOut(exp, [self.table(t) for t in exp.tables])
        if figures:
            out.figures = self.figures(exp.figures)
        return out


def run_experiment(name: str, study: Study, out: str | Path | None = None) -> ExperimentOut:
    """Run (or read) one experiment's configurations and write its tables and figures."""
    if name not in EXPERIMENTS:
        raise KeyError(f"unknown experiment {name!r}: expected one of {', '.join(EXPERIMENTS)}")
    return Renderer(study, out if out is not None else study.out).experiment(EXPERIMENTS[name])


def format_text(result: ExperimentOut) -> str:
    """The experiment's tables as plain text (for the terminal)."""
    lines = [f"{result.spec.name}: {result.spec.title}"]
    for t in result.tables:
        lines += ["", f"{t.spec.id}: {t.spec.title}"]
        with pl.Config(tbl_rows=200, tbl_cols=40, tbl_width_chars=250, fmt_str_lengths=60,
                       tbl_hide_dataframe_shape=True, tbl_hide_column_data_types=True):
            lines.append(str(t.display))
        if t.note:
            lines.append(t.note)
    if result.figures:
        lines += ["", "figures: " + ", ".join(str(f.path) for f in result.figures)]
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------
# Summary of the enhancements
# ---------------------------------------------------------------------------------------------


def enhancement_pairs(registry: dict[str, Any] = CONFIGS) -> list[tuple[str, str, str]]:
    """``(before, after, what was added)`` for every single-enhancement step, then S0 -> FULL."""
    pairs = [(s.parent, n, s.enhancement) for n, s in registry.items()
             if isinstance(s, Stage) and s.parent is not None and s.enhancement]
    return pairs + [("S0", "FULL", "all enhancements")]


@dataclass
class Effect:
    before: str
    after: str
    what: str
    comparisons: dict[str, Comparison]
    p_holm: float = float("nan")  # P_global's p, Holm-adjusted across the enhancements compared

    @property
    def global_(self) -> Comparison:
        return self.comparisons["global"]

    @property
    def verdict(self) -> str:
        """From the Holm-adjusted p: ``helped`` / ``hurt`` or ``no significant effect``."""
        if not (self.p_holm < ALPHA):
            return "no significant effect"
        return "helped" if self.global_.diff > 0 else "hurt"


def enhancement_effects(renderer: Renderer, within: set[str] | None = None) -> list[Effect]:
    """Every enhancement step's effect (``within``: only the steps whose two configurations are
    among these, so that ``dlcs report --only`` runs nothing the chosen experiments do not read)."""
    effects = []
    for before, after, what in enhancement_pairs(renderer.study.registry):
        if within is not None and not {before, after} <= within:
            continue
        b, a = renderer.runs(before), renderer.runs(after)
        comps = {c.key: compare(final_values(b.summary, c), final_values(a.summary, c)) for c in ALL_CURVES}
        effects.append(Effect(b.label, a.label, what, comps))
    for e, p in zip(effects, holm([e.global_.p for e in effects])):
        e.p_holm = p
    return effects


def best_configuration(effects: Sequence[Effect]) -> tuple[str, float, float]:
    """(name, mean, SD) of the highest mean final P_global among S0 and every enhanced config."""
    first = effects[0]
    candidates = [(first.before, first.global_.mean_before, first.global_.sd_before)]
    candidates += [(e.after, e.global_.mean_after, e.global_.sd_after) for e in effects]
    return max(candidates, key=lambda c: c[1])


def summary_rows(effects: Sequence[Effect]) -> list[dict[str, str]]:
    rows = []
    for e in effects:
        g = e.global_
        others = [f"{c.key} {'↑' if e.comparisons[c.key].diff > 0 else '↓'} (p {_p(e.comparisons[c.key].p)})"
                  for c in ALL_CURVES if c.key != "global" and e.comparisons[c.key].p < ALPHA]
        rows.append({
            "step": f"{e.before} → {e.after}", "enhancement": e.what,
            "P_global before": _pm(g.mean_before, g.sd_before), "P_global after": _pm(g.mean_after, g.sd_after),
            "Δ [95% CI]": _diff_ci(g), "Cohen's d": _num(g.d, 2), "p (Welch)": _p(g.p),
            "p (Holm)": _p(e.p_holm), "verdict": e.verdict,
            "other measures changed (raw p < 0.05)": "; ".join(others) or "none",
        })
    return rows


def _baseline(renderer: Renderer, effects: Sequence[Effect]) -> dict[str, str] | None:
    if BASELINE not in renderer.study.registry:
        return None
    rnd = renderer.runs(BASELINE)
    best = best_configuration(effects)[0]
    vs = compare(final_values(rnd.summary, GLOBAL), final_values(renderer.runs(best.split(" ")[0]).summary, GLOBAL))
    relation = ("beats" if vs.p < ALPHA and vs.diff > 0 else "falls below" if vs.p < ALPHA
                else "does not differ significantly from")
    return {"name": BASELINE, "best": best, "relation": relation, "delta": _diff_ci(vs), "p": _p(vs.p),
            "cells": ", ".join(f"{c.label} {_pm(*mean_sd(final_values(rnd.summary, c)))}" for c in TABLE_CURVES)}


def _table(df: pl.DataFrame) -> dict[str, Any]:
    return {"columns": df.columns, "rows": [[str(v) for v in r] for r in df.iter_rows()]}


TEMPLATES = jinja2.Environment(
    loader=jinja2.PackageLoader("dlcs", "templates"), autoescape=True, undefined=jinja2.StrictUndefined,
    trim_blocks=True, lstrip_blocks=True,
)


def build_report(study: Study, out: str | Path | None = None, names: Sequence[str] | None = None,
                 preset: str = "thesis") -> Path:
    """Run (or read) every experiment (``names``: only these, and only the runs they read) and
    write ``<out>/report.html``: one file with the figures and each trajectory figure's animated
    replay inline (also saved in ``figures/`` as PNGs and self-contained replay HTML files).
    ``preset`` names the base config's preset in the report."""
    out = Path(out if out is not None else study.out)
    t0 = time.perf_counter()
    renderer = Renderer(study, out)
    chosen = [EXPERIMENTS[n] for n in (names or EXPERIMENTS)]
    requests = [r for e in chosen for r in experiment_requests(e, study)]
    # `--only`: the summary compares only configurations the chosen experiments read.
    within = {name for name, _, _ in requests} if names else None
    if BASELINE in study.registry and within is None:
        requests += [(BASELINE, s, False) for s in study.seeds]
    study.prefetch(requests)  # every run at once, on the study's backend, selections in order
    results = [renderer.experiment(e, figures=False) for e in chosen]
    drawn = iter(renderer.figures([f for e in chosen for f in e.figures]))  # one batch: workers busy
    for r in results:
        r.figures = [next(drawn) for _ in r.spec.figures]
    effects = enhancement_effects(renderer, within)
    selections = {n: renderer.runs(n).resolved for n, s in study.registry.items()
                  if isinstance(s, Selection) and (within is None or n in within)}
    best = best_configuration(effects) if effects else ("", float("nan"), float("nan"))
    html = TEMPLATES.get_template("report.html.j2").render(
        version=__version__, study=study, seconds=time.perf_counter() - t0, alpha=ALPHA,
        preset=preset, only=list(names) if names else None, image=_data_uri, replay_file=replay_path,
        inline=_text,
        selections=selections, slug=item_slug, effects=effects,
        summary=_table(pl.DataFrame(summary_rows(effects))),
        summary_classes=[{"helped": "helped", "hurt": "hurt"}.get(e.verdict, "none") for e in effects],
        verdicts={v: [e for e in effects if e.verdict == v] for v in ("helped", "hurt", "no significant effect")},
        p=_p, best={"name": best[0], "value": _pm(best[1], best[2])},
        s0=_pm(effects[0].global_.mean_before, effects[0].global_.sd_before) if effects else "",
        baseline=_baseline(renderer, effects) if effects and within is None else None,
        configurations=[{"name": n, "definition": s.title, "resolved": selections.get(n, n)}
                        for n, s in study.registry.items() if within is None or n in within],
        experiments=[{"spec": r.spec, "tables": [(t, _table(t.display)) for t in r.tables],
                      "figures": [(f, _rel(f.path, out), _rel(replay_path(f.path), out)
                                   if f.spec.kind == "trajectory" and replay_path(f.path).exists() else None)
                                  for f in r.figures]} for r in results],
    )
    return write_text(html, out / "report.html")


def _data_uri(path: Path) -> str:
    """A PNG inline as a data URI: the report is one file (issue 22, item 5)."""
    import base64

    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")


def _text(path: Path) -> str:
    """A replay's HTML, inlined as an iframe's ``srcdoc`` (escaped by the template): the report
    stays one file with its replays too (issue 22, item 5)."""
    return Path(path).read_text(encoding="utf-8")


def _rel(path: Path, out: Path) -> str:
    return path.relative_to(out).as_posix() if path.is_relative_to(out) else path.as_posix()


__all__ = ["ExperimentOut", "Renderer", "build_report", "enhancement_effects", "format_text", "run_experiment"]
