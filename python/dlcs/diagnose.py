"""Where the test phase loses, and what each slot's messages allow: the loss breakdown and the
ceilings of a configuration over several runs.

Each run is trained once; its test phase C is replayed from the same trained state under all 32
sets of oracles (a slot as oracle answers correctly: true flags, moves from the correct sets,
routing by the appropriate behaviour). The loss ``1 - v(∅)`` of the test-phase global
performance is split among the slots by their Shapley values, and between the two levels
(coordinators, low levels) as a two-player game (the Rust core, ``dlcs::diagnose``). The ceilings
(:meth:`dlcs.Experiment.ceilings`) say how well the best fixed map message -> output could have
done on the states each slot visited, beside how well it did.

    >>> rows, shapley, ceilings = dlcs.diagnose.loss_breakdown(cfg, seeds=range(1000, 1015))
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Iterable

import polars as pl

from . import _core
from .config import ExperimentConfig
from .runners import parallel_map

SLOTS: tuple[str, ...] = ("l1", "l2", "l3", "c1", "c2")

# The replays the table shows: (label, slots acting as oracles).
REPLAYS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("trained", ()),
    ("oracle coordinators", ("c1", "c2")),
    ("oracle low levels", ("l1", "l2", "l3")),
    ("oracle L1", ("l1",)),
    ("oracle L2", ("l2",)),
    ("oracle L3", ("l3",)),
    ("oracle routing + L1", ("c1", "c2", "l1")),
    ("oracle routing + L2", ("c1", "c2", "l2")),
    ("oracle routing + L3", ("c1", "c2", "l3")),
    ("oracle routing + L1, L2", ("c1", "c2", "l1", "l2")),
    ("all oracle", SLOTS),
)


def mask(slots: Iterable[str]) -> int:
    """The oracle mask of a set of slots (bit k = ``SLOTS[k]``)."""
    return sum(1 << SLOTS.index(s) for s in slots)


@dataclass
class Breakdown:
    """The loss breakdown of several runs."""

    replays: pl.DataFrame   # seed, oracles (mask), global, collisions, stuck, deliveries, captures
    shapley: pl.DataFrame   # seed, l1 .. c2, coordinators, low_levels, loss
    ceilings: pl.DataFrame  # seed, phase, slot, visits, states, achieved, ceiling


def _one(job: tuple[str, int]) -> dict[str, Any]:
    text, seed = job
    data: dict[str, Any] = json.loads(_core.loss_breakdown_json(text, seed))
    return data


def loss_breakdown(config: ExperimentConfig, seeds: Iterable[int], jobs: int | None = None) -> Breakdown:
    """Train ``config`` for each seed and replay its test phase under every set of oracles
    (in parallel local processes)."""
    text = config.to_json()
    results = parallel_map(_one, [(text, s) for s in seeds], jobs=jobs, caller="dlcs.diagnose.loss_breakdown")
    replays, shapley, ceilings = [], [], []
    for b in results:
        seed = b["seed"]
        replays += [{"seed": seed, **r} for r in b["replays"]]
        v = {r["oracles"]: r["global"] for r in b["replays"]}
        coord = 0.5 * ((v[mask(("c1", "c2"))] - v[0]) + (v[31] - v[mask(("l1", "l2", "l3"))]))
        low = 0.5 * ((v[mask(("l1", "l2", "l3"))] - v[0]) + (v[31] - v[mask(("c1", "c2"))]))
        shapley.append({"seed": seed, **dict(zip(SLOTS, b["shapley"])), "coordinators": coord,
                        "low_levels": low, "loss": 1.0 - v[0]})
        ceilings += [{"seed": seed, **c} for c in b["ceilings"]]
    return Breakdown(pl.DataFrame(replays), pl.DataFrame(shapley), pl.DataFrame(ceilings))


def replay_table(b: Breakdown) -> pl.DataFrame:
    """``replay, global, global_sd, collisions, stuck, deliveries``: mean (± SD) over runs of the
    named replays."""
    rows = []
    for label, slots in REPLAYS:
        r = b.replays.filter(pl.col("oracles") == mask(slots))
        rows.append({"replay": label, "global": r["global"].mean(), "global_sd": r["global"].std(ddof=1),
                     "collisions": r["collisions"].mean(), "stuck": r["stuck"].mean(),
                     "deliveries": r["deliveries"].mean()})
    return pl.DataFrame(rows)


def split_table(b: Breakdown) -> pl.DataFrame:
    """``part, mean, sd``: the loss, its split between the levels and among the slots."""
    parts = ["loss", "coordinators", "low_levels", *SLOTS]
    return pl.DataFrame([{"part": p, "mean": b.shapley[p].mean(), "sd": b.shapley[p].std(ddof=1)} for p in parts])


def ceiling_table(ceilings: pl.DataFrame) -> pl.DataFrame:
    """``phase, slot, achieved, ceiling, states, runs``: means over runs, in schedule order."""
    order = {p: i for i, p in enumerate(("A1", "A2", "A3", "B1", "B2", "H", "C"))}
    return (
        ceilings.group_by(["phase", "slot"], maintain_order=True)
        .agg(pl.col("achieved").mean(), pl.col("achieved").std(ddof=1).alias("achieved_sd"),
             pl.col("ceiling").mean(), pl.col("ceiling").std(ddof=1).alias("ceiling_sd"),
             pl.col("states").mean(), pl.len().alias("runs"))
        .with_columns(pl.col("phase").replace_strict(order, default=99).alias("_o"),
                      pl.col("slot").replace_strict({s: i for i, s in enumerate(SLOTS)}).alias("_s"))
        .sort(["_o", "_s"]).drop("_o", "_s")
    )


def format_report(b: Breakdown) -> str:
    """The three tables as text."""
    def pm(m: float | None, sd: float | None) -> str:
        return "-" if m is None else f"{m:.3f} ± {0.0 if sd is None else sd:.3f}"

    lines = ["Ceilings (best fixed map message -> output on the visited states; L2 when blocked, L3 in danger):",
             f"  {'phase':<6}{'slot':<6}{'achieved':>16}{'ceiling':>16}{'states':>8}"]
    for r in ceiling_table(b.ceilings).iter_rows(named=True):
        lines.append(f"  {r['phase']:<6}{r['slot']:<6}{pm(r['achieved'], r['achieved_sd']):>16}"
                     f"{pm(r['ceiling'], r['ceiling_sd']):>16}{r['states']:>8.0f}")
    lines += ["", "Test phase C replayed under oracles:",
              f"  {'replay':<26}{'C global':>16}{'collisions/it':>15}{'stuck':>8}{'deliveries/1k':>15}"]
    for r in replay_table(b).iter_rows(named=True):
        lines.append(f"  {r['replay']:<26}{pm(r['global'], r['global_sd']):>16}{r['collisions']:>15.3f}"
                     f"{r['stuck']:>8.3f}{r['deliveries']:>15.1f}")
    split = {r["part"]: r for r in split_table(b).iter_rows(named=True)}
    slots = ", ".join(f"{s.upper()} {split[s]['mean']:.3f}" for s in SLOTS)
    lines += ["", f"Loss {pm(split['loss']['mean'], split['loss']['sd'])}: coordinators "
              f"{pm(split['coordinators']['mean'], split['coordinators']['sd'])}, low levels "
              f"{pm(split['low_levels']['mean'], split['low_levels']['sd'])}; per slot (Shapley) {slots}"]
    return "\n".join(lines)
