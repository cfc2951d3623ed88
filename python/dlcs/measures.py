"""Names of phases and measures: one place, from Rust, used by summary, curves, tables, plots, report.

The Rust core names every phase (``A1 A2 A3 B1 B2 C H``, plus ``A`` for the pooled P_basic and
``B`` for P_coord) and every metric (``chase approach chase_approach avoid escape global flag basic
coord``); :data:`PHASES` and :data:`METRICS` are read from it (``dlcs._core.curve_labels``), and the
titles here are keyed by those names. A test checks that every Rust name has its title and that
every phase name round-trips through summary, curves and plots, so a phase cannot be named twice
or silently dropped again (the holistic phase once had three names and lost its curve panel).

A :class:`Curve` is one of the thesis's measures: a (phase, metric) curve with its key and label.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import _core

_LABELS = _core.curve_labels()
# In schedule order (the curve codes' order).
PHASES: tuple[str, ...] = tuple(name for _, name in sorted(_LABELS["phase"].items()))
METRICS: tuple[str, ...] = tuple(name for _, name in sorted(_LABELS["metric"].items()))

PHASE_TITLES: dict[str, str] = {
    "A1": "A1: LCS-1 learns chasing & approaching",
    "A2": "A2: LCS-2 learns avoiding",
    "A3": "A3: LCS-3 learns escaping",
    "B1": "B1: LCSC1 learns",
    "B2": "B2: LCSC2 learns",
    "C": "C: test of the fixed system",
    "H": "holistic: all five learn at once",
    "A": "basic behaviours pooled (A1-A3)",
    "B": "coordinators (B1 + B2, LCSC1 + LCSC2)",
    "T": "benchmark environment: explore / exploit trials",
}
METRIC_LABELS: dict[str, str] = {
    "chase": "chasing",
    "approach": "approaching",
    "chase_approach": "chasing & approaching (LCS-1)",
    "avoid": "avoiding (LCS-2)",
    "escape": "escaping (LCS-3)",
    "global": "global",
    "flag": "LCS-3 flag in calm",
    "basic": "basic behaviours (pooled)",
    "coord": "coordinators (LCSC1+LCSC2)",
    "steps": "steps per exploit trial",
    "finished": "exploit trials finished before the step limit",
    "correct": "correct actions in exploit trials",
}


@dataclass(frozen=True)
class Curve:
    """One of the thesis's measures: the curve (phase, metric) it is read from."""

    key: str
    label: str
    phase: str
    metric: str


# The measures of the thesis's tables, in their column order, then the pooled one.
ESCAPE = Curve("escape", "P_escape (A3)", "A3", "escape")
AVOID = Curve("avoid", "P_avoid (A2)", "A2", "avoid")
CHASE_APPROACH = Curve("chase_approach", "P_chase&approach (A1)", "A1", "chase_approach")
COORD = Curve("coord", "P_coord (B1+B2)", "B", "coord")
GLOBAL = Curve("global", "P_global (C)", "C", "global")
BASIC = Curve("basic", "P_basic (A1-A3)", "A", "basic")

TABLE_CURVES: tuple[Curve, ...] = (ESCAPE, AVOID, CHASE_APPROACH, COORD, GLOBAL)
ALL_CURVES: tuple[Curve, ...] = (ESCAPE, AVOID, CHASE_APPROACH, BASIC, COORD, GLOBAL)
# The behaviours stacked in the iterations-to-criterion bars (Figs 5.18, 6.11, 7.55).
CRITERION_CURVES: tuple[Curve, ...] = (ESCAPE, AVOID, CHASE_APPROACH, COORD)
CURVES: dict[str, Curve] = {c.key: c for c in ALL_CURVES}

# The rows of the `dlcs run` table (final values "for over 15 runs"), as (label, phase, metric).
PERFORMANCE_ROWS: tuple[tuple[str, str, str], ...] = (
    ("chasing & approaching (A1, LCS-1)", "A1", "chase_approach"),
    ("avoiding (A2, LCS-2)", "A2", "avoid"),
    ("escaping (A3, LCS-3)", "A3", "escape"),
    ("basic behaviours pooled (A1-A3)", "A", "basic"),
    ("coordinators (B1+B2, LCSC1+LCSC2)", "B", "coord"),
    ("holistic: global", "H", "global"),
    *((f"test: {METRIC_LABELS[m].split(' (')[0]}", "C", m)
      for m in ("chase", "approach", "avoid", "escape", "coord", "global")),
)
# The panels of the default curves figure: one per phase present, the measures it holds.
PANELS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("A1", ("chase_approach",)),
    ("A2", ("avoid",)),
    ("A3", ("escape",)),
    ("A", ("basic",)),
    ("B", ("coord",)),
    ("C", ("chase", "approach", "avoid", "escape", "coord", "global")),
    ("H", ("chase", "approach", "avoid", "escape", "coord", "global")),
)
