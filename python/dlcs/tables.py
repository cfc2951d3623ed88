"""Performance tables: mean ± SD over runs of the final values in each phase."""

from __future__ import annotations

from typing import Sequence

import polars as pl

# The rows of the thesis's tables "for over 15 runs" (SPEC B21), as (label, phase, metric).
PERFORMANCE_ROWS: list[tuple[str, str, str]] = [
    ("chasing & approaching (A1, LCS-1)", "A1", "chase_approach"),
    ("avoiding (A2, LCS-2)", "A2", "avoid"),
    ("escaping (A3, LCS-3)", "A3", "escape"),
    ("basic behaviours pooled (A1-A3)", "A", "basic"),
    ("coordinators (B1+B2, LCSC1+LCSC2)", "B", "coord"),
    ("test: chasing", "C", "chase"),
    ("test: approaching", "C", "approach"),
    ("test: avoiding", "C", "avoid"),
    ("test: escaping", "C", "escape"),
    ("test: coordinators", "C", "coord"),
    ("test: global", "C", "global"),
]


def performance_table(
    summary: pl.DataFrame,
    rows: Sequence[tuple[str, str, str]] = PERFORMANCE_ROWS,
    value: str = "cumulative",
) -> pl.DataFrame:
    """``measure, phase, metric, mean, sd, runs`` for each row present in ``summary``.

    ``summary`` is the stacked per-run summary (a ``seed`` column and the columns of
    :meth:`dlcs.Experiment.summary`).
    """
    spec = pl.DataFrame(
        {
            "measure": [r[0] for r in rows],
            "phase": [r[1] for r in rows],
            "metric": [r[2] for r in rows],
            "order": list(range(len(rows))),
        }
    )
    stats = summary.group_by(["phase", "metric"]).agg(
        pl.col(value).mean().alias("mean"),
        pl.col(value).std(ddof=1).alias("sd"),
        pl.col(value).count().alias("runs"),
    )
    return spec.join(stats, on=["phase", "metric"], how="inner").sort("order").drop("order")


def format_table(table: pl.DataFrame, columns: Sequence[str] = ("mean",), title: str | None = None) -> str:
    """A plain-text table: one line per measure, ``mean ± SD (n runs)`` per value column group."""
    lines: list[str] = []
    if title:
        lines.append(title)
    width = max((len(m) for m in table["measure"].to_list()), default=10)
    for row in table.iter_rows(named=True):
        sd = row["sd"] if row["sd"] is not None else 0.0
        lines.append(f"  {row['measure']:<{width}}  {row['mean']:.3f} ± {sd:.3f}  (n={row['runs']})")
    return "\n".join(lines)


def compare_table(tables: dict[str, pl.DataFrame]) -> str:
    """Side-by-side ``mean ± SD`` of several configurations over the same measures."""
    names = list(tables)
    first = tables[names[0]]
    measures = first["measure"].to_list()
    width = max(len(m) for m in measures)
    header = f"  {'measure':<{width}}" + "".join(f"  {n:>15}" for n in names)
    lines = [header, "  " + "-" * (len(header) - 2)]
    for measure in measures:
        cells = []
        for n in names:
            row = tables[n].filter(pl.col("measure") == measure)
            if row.height == 0:
                cells.append(f"  {'-':>15}")
                continue
            mean = row["mean"][0]
            sd = row["sd"][0] if row["sd"][0] is not None else 0.0
            cells.append(f"  {f'{mean:.3f} ± {sd:.3f}':>15}")
        lines.append(f"  {measure:<{width}}" + "".join(cells))
    return "\n".join(lines)
