"""Frozen test in its own world of each final state of `dlcs run` folders, with every slot's XCS
compacted (Experiment.compacted, docs/DECISIONS.md G7) beside the whole population; no oracle.

    python scripts/compacted_tests.py RUN_DIR...
"""
import glob
import sys

import polars as pl
import dlcs
for d in sys.argv[1:]:
    rows = []
    for f in sorted(glob.glob(f"{d}/final/seed-*.dlcs")):
        exp = dlcs.Experiment.load(f)
        small, _ = exp.compacted(["l1", "l2", "l3", "c1", "c2"])
        a = exp.evaluate(oracle=False).row(0, named=True)
        b = small.evaluate(oracle=False).row(0, named=True)
        rows.append({"global": a["global"], "deliveries": a["deliveries"],
                     "compacted_global": b["global"], "compacted_deliveries": b["deliveries"]})
    df = pl.DataFrame(rows)
    print(d, {c: f"{df[c].mean():.3f} ± {df[c].std():.3f}" for c in df.columns})
