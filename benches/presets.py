#!/usr/bin/env python3
"""Iterations per second of every preset's staged schedule from Python, in one process.

    python3 benches/presets.py [--phase-length 200000] [--repeat 3] [--presets thesis,default,...]

Each preset runs its staged schedule (A1, A2, A3, B1, B2, C) with phases of ``--phase-length``
iterations (the issue-24 target is 6 x 200,000), the trajectory not recorded, seed 1000, through
``dlcs.Experiment.run`` one phase at a time; the figure is the best of ``--repeat`` runs, for the
whole schedule and for each phase (a phase's rate is measured on the state its predecessors
trained, as in a real run). The thesis preset is the reference beside the others, in the same
process, so a loaded machine slows every row alike. The Rust-side per-phase figures are
``cargo bench --bench presets`` (criterion).
"""

from __future__ import annotations

import argparse
import time

import dlcs

PHASES = ("A1", "A2", "A3", "B1", "B2", "C")


def one_run(preset: str, phase_length: int) -> tuple[float, dict[str, float]]:
    """(whole-schedule it/s, it/s per phase) of one run."""
    cfg = dlcs.ExperimentConfig.preset(preset)
    cfg.schedule.phase_length = phase_length
    cfg.recording.trajectory = False
    exp = dlcs.Experiment(cfg, 1000)
    per_phase: dict[str, float] = {}
    total = 0.0
    for phase in PHASES:
        t0 = time.perf_counter()
        done = exp.run(phase_length, progress=False)
        seconds = time.perf_counter() - t0
        per_phase[phase] = done / seconds
        total += seconds
    return len(PHASES) * phase_length / total, per_phase


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--phase-length", type=int, default=200_000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--presets", default="thesis,default,xcs,strength")
    args = ap.parse_args()
    print(f"staged schedule, 6 x {args.phase_length:,} iterations, best of {args.repeat}, M it/s")
    print(f"{'preset':<10} {'schedule':>9} " + " ".join(f"{p:>6}" for p in PHASES))
    for preset in args.presets.split(","):
        runs = [one_run(preset, args.phase_length) for _ in range(args.repeat)]
        whole = max(r[0] for r in runs)
        best = {p: max(r[1][p] for r in runs) for p in PHASES}
        print(f"{preset:<10} {whole / 1e6:>9.3f} " + " ".join(f"{best[p] / 1e6:>6.3f}" for p in PHASES))


if __name__ == "__main__":
    main()
