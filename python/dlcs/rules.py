"""The rule inspector: one slot's population after a run, grouped by the messages it met.

    >>> listing = dlcs.rules("out", "c1")          # a `dlcs run` folder, a .dlcs file or an Experiment
    >>> print(listing.format())                    # per message: the rules that match it
    >>> listing.by_message                         # the same as a DataFrame
    >>> listing.pairs                              # default / exception pairs
    >>> dlcs.rules("out", "l1", compact=True)      # an XCS slot's compacted rules (DECISIONS G5)

The messages are those the slot visited in the test phase C (the information-ceiling counts:
L2 in blocked states, L3 in danger, the others always), most visited first. For each, every
classifier whose condition matches it, with what decides the frozen auction there: bid B and
noise-free effective bid EB (strength-based) or PA of the rule's action (XCS), and the share of
frozen auctions it wins on that message (``share``, estimated over 200 draws when the frozen
selection is a draw). ``correct`` is the fraction of the message's visits on which the rule's
action was a correct output. Rules that match none of the visited messages are listed at the
end under no message.

Default / exception pairs (docs/DECISIONS.md V1): in one population, classifier ``e`` is an
exception to the default ``g`` when cond(e) is a strict subset of cond(g) (e matches only
messages g matches, and fewer of them), their actions differ, and both are in use: e is the
frozen auction's most frequent winner on at least one visited message, and g on at least one
visited message that e does not match. (The subset and the different action alone hold for
thousands of pairs of a random population; the use makes it the default hierarchy of Holland,
Holyoak, Nisbett & Thagard 1986: g answers generally, e overrides it where g would be wrong.)

``compact=True`` lists an XCS slot's population compacted over the messages the phase met
(docs/DECISIONS.md G5): the rules that answer every one of them as the whole population does
(greedy, ties to the lowest action), keeping their p, ε, F and num; ``compaction`` holds the
rules before and after and the agreement (1.0 by construction); ``index`` is each kept rule's row
in the whole population, as in the listing without ``compact``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import polars as pl

from . import _core

if TYPE_CHECKING:
    from .experiment import Experiment

SLOTS = ("l1", "l2", "l3", "c1", "c2")
# The one learner of a run on a benchmark environment (a maze, a multiplexer: dlcs.trials).
TRIAL_SLOT = "learner"
DRAWS = 200


class NotAClassifierSystem(ValueError):
    """The slot's learner is a table, the oracle or the random controller."""


class NotCompactable(ValueError):
    """``compact=True`` on a slot that is not XCS (or whose phase recorded no messages)."""


@dataclass
class RuleListing:
    """One slot's population (see the module docs)."""

    lcs: str
    algorithm: str  # the rows' shape: "strength" (strength-based: strength, zcs) or "xcs"
    phase: str
    rules: pl.DataFrame  # one row per classifier, with its role in default / exception pairs
    by_message: pl.DataFrame  # one row per (visited message, matching classifier)
    pairs: pl.DataFrame  # one row per default / exception pair
    # compact=True: slot, phase, before, after, messages, visits, agreement, greedy_agreement,
    # repairs, origin (Experiment.compacted)
    compaction: dict[str, Any] | None = None

    @property
    def value_column(self) -> str:
        """The column that ranks rules: ``strength`` or XCS's ``prediction``."""
        return "strength" if self.algorithm == "strength" else "prediction"

    def format(self, top: int = 20, per_message: int = 12, width: int = 110) -> str:
        """A readable table: the ``top`` most visited messages with their ``per_message`` most
        winning rules, then the default / exception pairs."""
        r, bm = self.rules, self.by_message
        kind = "strength-based" if self.algorithm == "strength" else "XCS"
        if self.lcs == TRIAL_SLOT:
            return self._format_population(top, kind, width)
        visited = bm.filter(pl.col("message_bits").is_not_null())
        msgs = visited.select("message_bits", "visits").unique(maintain_order=True)
        total = int(msgs["visits"].sum()) if msgs.height else 0
        lines = [f"{self.lcs}: {kind}, {r.height} classifiers; {msgs.height} messages visited in phase "
                 f"{self.phase} ({total} visits); {self.pairs.height} default/exception pairs"]
        if self.compaction is not None:
            c = self.compaction
            lines.append(f"compacted (docs/DECISIONS.md G5): {c['before']} -> {c['after']} rules, answering the "
                         f"{c['messages']} messages met in phase {c['phase']} as the whole population did: "
                         f"agreement {c['agreement']:.4f}; # = the rule's row before compaction")
        if self.algorithm == "strength":
            head = f"{'#':>5} {'rule':<20} {'strength':>9} {'bid':>8} {'EB':>8} {'share':>6} {'wins':>7} " \
                   f"{'spec':>4} {'correct':>7}  role"
        else:
            head = f"{'#':>5} {'rule':<20} {'predict':>9} {'error':>8} {'fitness':>8} {'share':>6} " \
                   f"{'num':>7} {'spec':>4} {'correct':>7}  role"
        for m in msgs.head(top).iter_rows(named=True):
            rows = visited.filter(pl.col("message_bits") == m["message_bits"])
            lines += ["", f"message {m['message_bits']}  visits {m['visits']}", head]
            for x in rows.head(per_message).iter_rows(named=True):
                lines.append(_format_row(x, self.algorithm)[:width])
            if rows.height > per_message:
                lines.append(f"{'':>5} ... {rows.height - per_message} more matching rules")
        if msgs.height > top:
            lines.append(f"\n... {msgs.height - top} more messages (by_message / the parquet has them all)")
        unmatched = bm.filter(pl.col("message_bits").is_null())
        if unmatched.height:
            lines.append(f"\n{unmatched.height} classifiers match no visited message")
        if self.pairs.height:
            lines += ["", "default / exception pairs (wins: visited messages on which each wins the frozen "
                      "auction; the default's outside the exception's condition)",
                      f"{'default':>8} {'rule':<20} {'wins':>4}   {'exception':>9} {'rule':<20} {'wins':>4}"]
            for p in self.pairs.head(20).iter_rows(named=True):
                lines.append(f"{p['default']:>8} {p['default_rule']:<20} {p['default_wins']:>4}   "
                             f"{p['exception']:>9} {p['exception_rule']:<20} {p['exception_wins']:>4}")
            if self.pairs.height > 20:
                lines.append(f"... {self.pairs.height - 20} more pairs")
        return "\n".join(lines)

    def _format_population(self, top: int, kind: str, width: int) -> str:
        """A benchmark learner's ``top`` rules, the most used first (XCS: by numerosity ×
        fitness; strength-based: by strength)."""
        r = self.rules
        if self.algorithm == "strength":
            ranked = r.sort(["strength", "index"], descending=[True, False])
            head = f"{'#':>5} {'rule':<24} {'strength':>9} {'wins':>7} {'spec':>4}"
        else:
            ranked = r.with_columns((pl.col("numerosity") * pl.col("fitness")).alias("_use")).sort(
                ["_use", "index"], descending=[True, False])
            head = f"{'#':>5} {'rule':<24} {'predict':>9} {'error':>8} {'fitness':>8} {'num':>5} {'spec':>4}"

        def row(x: dict[str, Any]) -> str:
            if self.algorithm == "strength":
                return f"{x['index']:>5} {x['rule']:<24} {x['strength']:>9.3f} {x['wins']:>7} {x['specificity']:>4}"
            return (f"{x['index']:>5} {x['rule']:<24} {x['prediction']:>9.3f} {x['error']:>8.3f} "
                    f"{x['fitness']:>8.3f} {x['numerosity']:>5} {x['specificity']:>4}")

        lines = [f"{self.lcs}: {kind}, {r.height} classifiers (a benchmark run records no visited messages: "
                 f"its {min(top, r.height)} most used rules)", head]
        lines += [row(x)[:width] for x in ranked.head(top).iter_rows(named=True)]
        if r.height > top:
            lines.append(f"... {r.height - top} more (rules-{self.lcs}-population.parquet has them all)")
        return "\n".join(lines)

    def value_range(self) -> tuple[float, float] | None:
        """The range of :attr:`value_column` over the rules that match a visited message (what
        :meth:`plot` colours), None if there are none."""
        bm = self.by_message
        if not bm.height:
            return None
        v = bm.filter(pl.col("message_bits").is_not_null())[self.value_column]
        return (float(v.min()), float(v.max())) if v.len() else None  # type: ignore[arg-type]

    def plot(self, path: str | Path, top: int = 30, rows: int = 40,
             vrange: tuple[float, float] | None = None) -> Path:
        """Heat map of strength (XCS: prediction) per rule (up to ``rows``: the winners, then
        the strongest) and message (columns, the ``top`` most visited): a cell is drawn where
        the rule matches the message, outlined where it wins the frozen auction there most
        often. ``vrange`` fixes the colour scale (``dlcs rules --lcs all`` gives every slot
        of one algorithm the same one, so colours compare across the heat maps)."""
        from matplotlib.patches import Rectangle

        from .plots import save_figure  # sets the Agg backend first
        import matplotlib.pyplot as plt

        bm = self.by_message.filter(pl.col("message_bits").is_not_null())
        msgs = bm.select("message_bits", "visits").unique(maintain_order=True).head(top)["message_bits"].to_list()
        bm = bm.filter(pl.col("message_bits").is_in(msgs))
        value = self.value_column
        # Rows: the frozen winners of the messages shown, then the strongest other matching
        # rules, `rows` in all (a population of thousands would not be readable).
        winners = set(_top_winners(bm).values())
        strength = dict(zip(self.rules["index"].to_list(), self.rules[value].to_list()))
        others = sorted(set(bm["index"].to_list()) - winners, key=lambda i: (-strength[i], i))
        idx = sorted(winners, key=lambda i: (-strength[i], i)) + others[: max(0, rows - len(winners))]
        bm = bm.filter(pl.col("index").is_in(idx))
        grid = np.full((len(idx), len(msgs)), np.nan)
        row_of = {i: k for k, i in enumerate(idx)}
        col_of = {m: k for k, m in enumerate(msgs)}
        best: dict[str, tuple[float, int]] = {}
        for x in bm.iter_rows(named=True):
            grid[row_of[x["index"]], col_of[x["message_bits"]]] = x[value]
            if x["share"] > best.get(x["message_bits"], (0.0, -1))[0]:
                best[x["message_bits"]] = (x["share"], x["index"])
        h = max(3.0, min(14.0, 0.22 * len(idx) + 1.8))
        w = max(5.0, min(16.0, 0.32 * len(msgs) + 3.5))
        fig, ax = plt.subplots(figsize=(w, h))
        if grid.size:
            lo, hi = vrange if vrange is not None else (None, None)
            im = ax.imshow(np.ma.masked_invalid(grid), aspect="auto", cmap="viridis", interpolation="nearest",
                           vmin=lo, vmax=hi)
            fig.colorbar(im, ax=ax, label=value)
            for m, (_, i) in best.items():
                ax.add_patch(Rectangle((col_of[m] - 0.5, row_of[i] - 0.5), 1, 1, fill=False, ec="red", lw=1.6))
        labels = {x["index"]: f"#{x['index']} {x['rule']}" for x in self.rules.iter_rows(named=True)}
        ax.set_yticks(range(len(idx)), [labels[i] for i in idx], fontsize=6, family="monospace")
        ax.set_xticks(range(len(msgs)), msgs, rotation=90, fontsize=6, family="monospace")
        ax.set_xlabel(f"message (phase {self.phase}, most visited first)")
        ax.set_title(f"{self.lcs}: {value} of matching rules per message\n(red: the frozen auction's most "
                     "frequent winner)", fontsize=9)
        fig.tight_layout()
        return save_figure(fig, path)

    def write(self, out: str | Path, vrange: tuple[float, float] | None = None) -> list[Path]:
        """``rules-<lcs>.parquet`` (by message), ``rules-<lcs>-population.parquet``,
        ``rules-<lcs>-pairs.parquet`` and ``rules-<lcs>.png`` in ``out`` (a benchmark run's
        learner: the population only, having no visited messages to draw)."""
        from .io import write_parquet

        out = Path(out)
        if self.lcs == TRIAL_SLOT:
            return [write_parquet(self.rules, out / f"rules-{self.lcs}-population.parquet")]
        # The compacted listing beside the whole one, not over it.
        name = f"{self.lcs}-compact" if self.compaction is not None else self.lcs
        return [write_parquet(self.by_message, out / f"rules-{name}.parquet"),
                write_parquet(self.rules, out / f"rules-{name}-population.parquet"),
                write_parquet(self.pairs, out / f"rules-{name}-pairs.parquet"),
                self.plot(out / f"rules-{name}.png", vrange=vrange)]


def _format_row(x: dict[str, Any], algorithm: str) -> str:
    correct = "" if x["correct"] is None else f"{x['correct']:.2f}"
    if algorithm == "strength":
        return (f"{x['index']:>5} {x['rule']:<20} {x['strength']:>9.3f} {x['bid']:>8.3f} {x['effective_bid']:>8.3f} "
                f"{x['share']:>6.2f} {x['wins']:>7} {x['specificity']:>4} {correct:>7}  {x['role']}")
    return (f"{x['index']:>5} {x['rule']:<20} {x['prediction']:>9.3f} {x['error']:>8.3f} {x['fitness']:>8.3f} "
            f"{x['share']:>6.2f} {x['numerosity']:>7} {x['specificity']:>4} {correct:>7}  {x['role']}")


def _masks(conditions: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """Care and value masks of ternary conditions; position 0 of the text is the highest bit
    (the order in which messages are spelled)."""
    care = np.zeros(len(conditions), dtype=np.uint64)
    value = np.zeros(len(conditions), dtype=np.uint64)
    for k, c in enumerate(conditions):
        cm = vm = 0
        for ch in c:
            cm, vm = cm << 1, vm << 1
            if ch != "#":
                cm |= 1
                vm |= ch == "1"
        care[k], value[k] = cm, vm
    return care, value


def default_exception_pairs(conditions: list[str], actions: list[str]) -> list[tuple[int, int]]:
    """Every (g, e) of row positions such that cond(e) is a strict subset of cond(g) and the
    actions differ: e is specific wherever g is, with the same bits there, and somewhere else too."""
    n = len(conditions)
    if n == 0:
        return []
    care, value = _masks(conditions)
    cg, ce = care[:, None], care[None, :]
    vg, ve = value[:, None], value[None, :]
    subset = ((cg & ~ce) == 0) & ((ve & cg) == vg) & (cg != ce)
    act = np.array(actions, dtype=object)
    subset &= act[:, None] != act[None, :]
    g, e = np.nonzero(subset)
    return list(zip(g.tolist(), e.tolist()))


def slots_of(exp: Experiment) -> tuple[str, ...]:
    """The slots whose rules a run has: ``l1 .. c2`` on the robot, ``learner`` on a benchmark
    environment."""
    return SLOTS if exp.environment == "robot" else (TRIAL_SLOT,)


def _trial_listing(exp: Experiment, lcs: str) -> RuleListing:
    """A benchmark run's one learner: its population (the run records no visited messages, so
    there is no grouping by message and no default / exception pairs)."""
    if lcs not in (TRIAL_SLOT, "all"):
        raise _core.ConfigError(f"lcs '{lcs}': a run on a benchmark environment ({exp.environment}) has one "
                                f"learner, '{TRIAL_SLOT}' (dlcs rules RUN_DIR --lcs {TRIAL_SLOT})")
    core = exp._exp
    kind = core.rule_rows(TRIAL_SLOT)
    if kind is None:
        kind = core.learner_kind(TRIAL_SLOT)
        raise NotAClassifierSystem(
            f"the learner of this {exp.environment} run is the {kind} (environment.learner = \"{kind}\"), "
            "which has no rules to list")
    pop = pl.DataFrame(core.rules(TRIAL_SLOT)).with_row_index("index").with_columns(pl.col("index").cast(pl.Int64))
    pop = pop.with_columns((pl.col("condition") + ":" + pl.col("action")).alias("rule"),
                           pl.lit("").alias("role"))
    schema = {"default": pl.Int64, "exception": pl.Int64, "default_rule": pl.String, "exception_rule": pl.String,
              "default_wins": pl.Int64, "exception_wins": pl.Int64}
    return RuleListing(lcs=TRIAL_SLOT, algorithm=kind, phase="T", rules=pop, by_message=pl.DataFrame(),
                       pairs=pl.DataFrame(schema=schema))


def listing(exp: Experiment, lcs: str, phase: str = "C", *, compact: bool = False) -> RuleListing:
    """The :class:`RuleListing` of slot ``lcs`` of a (finished) run (``learner`` for a run on a
    benchmark environment); ``compact=True``: of its compacted XCS population (module docs)."""
    if compact:
        return _compacted_listing(exp, lcs, phase)
    if exp.environment != "robot":
        return _trial_listing(exp, lcs)
    if lcs == TRIAL_SLOT:
        raise _core.ConfigError(f"lcs '{lcs}': only a run on a benchmark environment has one learner; "
                                f"this robot run has the slots {', '.join(SLOTS)}")
    if lcs not in SLOTS:
        raise _core.ConfigError(f"lcs '{lcs}': expected one of {', '.join(SLOTS)}")
    core = exp._exp
    kind = core.rule_rows(lcs)
    if kind is None:
        kind = core.learner_kind(lcs)
        raise NotAClassifierSystem(
            f"slot {lcs} is not a classifier system: its learner is the {kind} "
            f"(learners.{lcs}.kind = \"{kind}\"), which has no rules to list")
    raw = core.rules(lcs)
    pop = pl.DataFrame(raw).with_row_index("index").with_columns(pl.col("index").cast(pl.Int64))
    pop = pop.with_columns((pl.col("condition") + ":" + pl.col("action")).alias("rule"))

    vis = core.visited(lcs, phase)
    order = np.argsort(-np.asarray(vis["visits"], dtype=np.int64), kind="stable")
    messages = [int(vis["message"][k]) for k in order]
    bits = [vis["message_bits"][k] for k in order]
    visits = [int(vis["visits"][k]) for k in order]
    correct = [vis["correct"][k] for k in order]
    probe = core.probe(lcs, messages, draws=DRAWS)
    pos_of = {m: k for k, m in enumerate(messages)}
    keep = [c for c in pop.columns if c != "condition"]
    by_rule = {x["index"]: x for x in pop.select(keep).iter_rows(named=True)}
    rows: list[dict[str, Any]] = []
    matched: set[int] = set()
    for m, i, bid, eb, share in zip(probe["message"], probe["index"], probe["bid"], probe["effective_bid"],
                                    probe["share"]):
        k = pos_of[int(m)]
        r = by_rule[int(i)]
        matched.add(int(i))
        a = int(r["action"], 2)
        ok = correct[k][a] / visits[k] if visits[k] else None
        row = {"message": int(m), "message_bits": bits[k], "visits": visits[k], **r, "role": "",
               "share": float(share), "correct": ok}
        if kind == "strength":
            row["bid"], row["effective_bid"] = float(bid), float(eb)
        else:
            row["pa"] = float(bid)
        rows.append(row)
    for i, r in by_rule.items():
        if i not in matched:
            rows.append({"message": None, "message_bits": None, "visits": 0, **r, "role": "", "share": 0.0,
                         "correct": None})
    by_message = pl.DataFrame(rows, infer_schema_length=None) if rows else pl.DataFrame()
    if by_message.height:
        by_message = by_message.with_columns(pl.col("message").cast(pl.UInt64), pl.col("correct").cast(pl.Float64))
        rank = pl.col("effective_bid") if kind == "strength" else pl.col("pa")
        by_message = (by_message.with_columns(pl.col("visits").cast(pl.Int64))
                      .sort([pl.col("visits"), pl.col("message_bits"), pl.col("share"), rank, pl.col("index")],
                            descending=[True, False, True, True, False], nulls_last=True))
        first = ["message_bits", "visits", "index", "rule", "action", "share", "correct", "role"]
        by_message = by_message.select(first + [c for c in by_message.columns if c not in first])
    pairs = _pairs(pop, by_message)
    roles = _roles(pairs, pop["index"].to_list())
    pop = pop.with_columns(pl.Series("role", roles, dtype=pl.String))
    if by_message.height:
        by_message = by_message.drop("role").join(pop.select("index", "role"), on="index", how="left",
                                                  maintain_order="left")
        by_message = by_message.select(first + [c for c in by_message.columns if c not in first])
    return RuleListing(lcs=lcs, algorithm=kind, phase=phase, rules=pop, by_message=by_message, pairs=pairs)


def _compacted_listing(exp: Experiment, lcs: str, phase: str) -> RuleListing:
    """The listing of slot ``lcs`` after compaction: the whole listing machinery on a copy of the
    run whose slot holds the kept rules, with the rows renamed to the whole population's
    (``index``) and the compaction's figures."""
    if exp.environment != "robot":
        raise NotCompactable(f"compact: a run on a benchmark environment ({exp.environment}) records no "
                             "visited messages to compact over; list it without --compact")
    if lcs not in SLOTS:
        raise _core.ConfigError(f"lcs '{lcs}': expected one of {', '.join(SLOTS)}")
    if exp._exp.rule_rows(lcs) is None:
        kind = exp._exp.learner_kind(lcs)
        raise NotAClassifierSystem(
            f"slot {lcs} is not a classifier system: its learner is the {kind} "
            f"(learners.{lcs}.kind = \"{kind}\"), which has no rules to compact")
    try:
        small, found = exp.compacted(lcs, phase)
    except _core.ConfigError as e:
        raise NotCompactable(str(e)) from None
    out = listing(small, lcs, phase)
    origin = found[0]["origin"]
    # Rows named as in the whole population, so that a compacted rule is found in the full listing.
    rename = pl.col("index").replace_strict(list(range(len(origin))), origin, return_dtype=pl.Int64)
    rules = out.rules.with_columns(rename)
    by_message = out.by_message.with_columns(rename) if out.by_message.height else out.by_message
    pairs = out.pairs
    if pairs.height:
        pairs = pairs.with_columns(
            *(pl.col(c).replace_strict(list(range(len(origin))), origin, return_dtype=pl.Int64)
              for c in ("default", "exception")))
    # The roles name rules by index: spelled again with the renamed pairs.
    roles = pl.Series("role", _roles(pairs, rules["index"].to_list()), dtype=pl.String)
    rules = rules.with_columns(roles)
    if by_message.height:
        role_of = dict(zip(rules["index"].to_list(), roles.to_list()))
        by_message = by_message.with_columns(
            pl.col("index").replace_strict(role_of, return_dtype=pl.String).alias("role"))
    return RuleListing(lcs=lcs, algorithm=out.algorithm, phase=phase, rules=rules, by_message=by_message,
                       pairs=pairs, compaction=found[0])


def _top_winners(by_message: pl.DataFrame) -> dict[str, int]:
    """Per visited message, the classifier that wins most of its frozen auctions."""
    won: dict[str, tuple[float, int]] = {}
    if not by_message.height:
        return {}
    for x in by_message.filter(pl.col("message_bits").is_not_null()).iter_rows(named=True):
        if x["share"] > won.get(x["message_bits"], (0.0, -1))[0]:
            won[x["message_bits"]] = (x["share"], x["index"])
    return {m: i for m, (_, i) in won.items()}


def _pairs(pop: pl.DataFrame, by_message: pl.DataFrame) -> pl.DataFrame:
    """The default / exception pairs (module docs, DECISIONS V1) with the visited messages on
    which each of the two wins."""
    conds, acts, text = pop["condition"].to_list(), pop["action"].to_list(), pop["rule"].to_list()
    winners = _top_winners(by_message)
    wins_of: dict[int, list[str]] = {}
    for m, i in winners.items():
        wins_of.setdefault(i, []).append(m)
    # Only classifiers that win somewhere can take part; the subset test runs on those.
    active = sorted(wins_of)
    care, value = _masks([conds[i] for i in active])
    rows: list[dict[str, Any]] = []
    for g, e in default_exception_pairs([conds[i] for i in active], [acts[i] for i in active]):
        gi, ei = active[g], active[e]
        ce, ve = int(care[e]), int(value[e])
        outside = [m for m in wins_of[gi] if (int(m, 2) & ce) != ve]
        if outside:
            rows.append({"default": gi, "exception": ei, "default_rule": text[gi], "exception_rule": text[ei],
                         "default_wins": len(outside), "exception_wins": len(wins_of[ei])})
    schema = {"default": pl.Int64, "exception": pl.Int64, "default_rule": pl.String, "exception_rule": pl.String,
              "default_wins": pl.Int64, "exception_wins": pl.Int64}
    return pl.DataFrame(rows, schema=schema, orient="row") if rows else pl.DataFrame(schema=schema)


def _roles(pairs: pl.DataFrame, indices: list[int]) -> list[str]:
    """Each rule's role in the pairs (``indices``: the rules' ``index`` in row order)."""
    defaults: dict[int, list[int]] = {}
    exceptions: dict[int, list[int]] = {}
    for g, e in zip(pairs["default"].to_list(), pairs["exception"].to_list()):
        exceptions.setdefault(g, []).append(e)
        defaults.setdefault(e, []).append(g)

    def names(ks: list[int]) -> str:
        return ",".join(map(str, ks[:4])) + (",…" if len(ks) > 4 else "")

    out = []
    for i in indices:
        parts = []
        if i in exceptions:
            parts.append(f"default for {names(exceptions[i])}")
        if i in defaults:
            parts.append(f"exception to {names(defaults[i])}")
        out.append("; ".join(parts))
    return out


def final_state_path(run_dir: str | Path, seed: int | None = None) -> Path:
    """The final state of one run of a `dlcs run` folder (``final/seed-<seed>.dlcs``; default:
    its first seed), or ``run_dir`` itself when it is a ``.dlcs`` file."""
    path = Path(run_dir)
    if path.is_file():
        return path
    if not path.is_dir():
        raise FileNotFoundError(f"{path}: no such run folder or checkpoint file")
    if seed is None:
        try:
            seeds = json.loads((path / "run.json").read_text(encoding="utf-8"))["seeds"]
            seed = int(seeds[0])
        except (OSError, ValueError, KeyError, IndexError, TypeError):
            found = sorted((path / "final").glob("seed-*.dlcs"))
            if not found:
                raise FileNotFoundError(f"{path}: no final/seed-*.dlcs (not a folder of `dlcs run`?)") from None
            return found[0]
    final = path / "final" / f"seed-{seed}.dlcs"
    if final.is_file():
        return final
    latest = _core.latest_checkpoint(path / "checkpoints" / f"seed-{seed}")
    if latest is not None:
        return Path(latest)
    raise FileNotFoundError(f"{final}: not found (runs written before `dlcs run` saved final states "
                            "have none: run it again)")


def load_run(source: str | Path | Experiment, seed: int | None = None) -> Experiment:
    """An Experiment from a run folder, a checkpoint file, or itself."""
    from .experiment import Experiment

    if isinstance(source, Experiment):
        return source
    return Experiment.load(final_state_path(source, seed))


def rules(source: str | Path | Experiment, lcs: str, *, seed: int | None = None, phase: str = "C",
          compact: bool = False) -> RuleListing:
    """The rule listing of slot ``lcs`` of a run (a `dlcs run` folder, a ``.dlcs`` checkpoint or
    an :class:`~dlcs.Experiment`). A slot that is not a classifier system raises
    :class:`NotAClassifierSystem`; ``compact=True`` lists its XCS population compacted over
    the messages ``phase`` met (module docs), and on a slot that is not XCS raises
    :class:`NotCompactable`."""
    return listing(load_run(source, seed), lcs, phase, compact=compact)
