"""Rules per low-level XCS slot of finished runs before and after compaction (docs/DECISIONS.md
G5, G9): as `cargo run --release --example compaction_counts -- RUN_DIR...` (the same
`Experiment::compacted`), without a build, and a run whose phase C never ran a slot (a collapsed
run: no messages to compact over) is counted apart instead of stopping the listing. Per `dlcs run`
folder and slot: macro-classifiers before -> after compaction over the messages phase C met, mean
(max) over the runs, the agreement's minimum. Table slots are refused by `compacted` and skipped.
    python scripts/compaction_counts.py RUN_DIR...
"""

import glob
import sys

import dlcs

for folder in sys.argv[1:]:
    files = sorted(glob.glob(f"{folder}/final/seed-*.dlcs"))
    parts = []
    for slot in ("l1", "l2", "l3"):
        rows, skipped = [], []
        for path in files:
            try:
                _, found = dlcs.Experiment.load(path).compacted(slot)
            except dlcs.ConfigError as error:
                skipped.append(str(error))
                continue
            rows.append((found[0]["before"], found[0]["after"], found[0]["agreement"]))
        if not rows:
            parts.append(f"{slot}: none ({skipped[0]})")
            continue
        before = sum(r[0] for r in rows) / len(rows)
        after = sum(r[1] for r in rows) / len(rows)
        parts.append(f"{slot} {before:.1f} -> {after:.1f} (max {max(r[1] for r in rows)}, "
                     f"agreement >= {min(r[2] for r in rows):.4f}, {len(rows)} runs"
                     + (f", {len(skipped)} not run in C" if skipped else "") + ")")
    print(f"{folder} ({len(files)} runs): " + "; ".join(parts))
