"""Per-run view of a `dlcs test` folder (docs/DECISIONS.md W12): each run's mean over the worlds of
each group (own, each --layout, the generated layouts), the runs that learnt their own world
(own global >= MIN) averaged alone, and per held-out layout the mean over runs of the ratio to
the planner oracle's deliveries.
    python scripts/frozen_runs.py RUN_DIR/test [MIN]     # MIN: default 0.8
"""

import sys

import polars as pl


def main() -> None:
    folder = sys.argv[1]
    least = float(sys.argv[2]) if len(sys.argv) > 2 else 0.8
    tests = pl.read_parquet(f"{folder}/frozen_tests.parquet").with_columns(
        pl.when(pl.col("world").str.starts_with("generated-"))
        .then(pl.lit("generated"))
        .otherwise(pl.col("world"))
        .alias("group")
    )
    measures = ["global", "deliveries", "relative_deliveries", "loop_share"]
    per_run = tests.group_by(["seed", "group"]).agg(pl.col(measures).mean())
    with pl.Config(tbl_rows=100):
        print(per_run.pivot(on="group", index="seed", values="global").sort("seed"))
        learnt = per_run.filter((pl.col("group") == "own") & (pl.col("global") >= least))["seed"]
        print(f"runs with own global >= {least}: {len(learnt)} of {per_run['seed'].n_unique()}")
        print(
            per_run.filter(pl.col("seed").is_in(learnt.to_list()))
            .group_by("group")
            .agg(pl.col(measures).mean())
            .sort("group")
        )
        layouts = (
            tests.filter(pl.col("group") == "generated")
            .group_by("world")
            .agg(pl.col("relative_deliveries").mean())
        )
        print("per generated layout, vs oracle over runs:")
        print(layouts["relative_deliveries"].describe())


if __name__ == "__main__":
    main()
