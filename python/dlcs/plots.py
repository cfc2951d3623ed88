"""Figures: cumulative-performance curves (mean with SD band) and robot trajectories.

Every function takes polars DataFrames in the tidy layouts documented in :mod:`dlcs.results`
and writes a PNG; none of them runs a simulation. matplotlib is used with the non-interactive
Agg backend so that figures can be made on headless machines and cluster nodes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import polars as pl  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402

from .io import atomic_write  # noqa: E402

# One colour per behaviour, used by every figure so that a reader learns them once.
BEHAVIOUR_COLOURS: dict[str, str] = {
    "chase": "#1f77b4",
    "approach": "#2ca02c",
    "avoid": "#ff7f0e",
    "escape": "#d62728",
}
METRIC_COLOURS: dict[str, str] = {
    **BEHAVIOUR_COLOURS,
    "chase_approach": "#17becf",
    "coord": "#9467bd",
    "basic": "#8c564b",
    "flag": "#7f7f7f",
    "global": "#000000",
}
# The default figure: one panel per thesis measure (SPEC B21), as (title, phase, metrics).
MEASURE_PANELS: list[tuple[str, str, list[str]]] = [
    ("Chasing & approaching (A1, LCS-1)", "A1", ["chase_approach"]),
    ("Avoiding (A2, LCS-2)", "A2", ["avoid"]),
    ("Escaping (A3, LCS-3)", "A3", ["escape"]),
    ("Basic behaviours pooled (A1-A3)", "A", ["basic"]),
    ("Coordinators (B1 + B2, LCSC1 + LCSC2)", "B", ["coord"]),
    ("Test phase C: the fixed system", "C", ["chase", "approach", "avoid", "escape", "coord", "global"]),
]
METRIC_LABELS: dict[str, str] = {
    "chase_approach": "chasing & approaching (LCS-1)",
    "chase": "chasing",
    "approach": "approaching",
    "avoid": "avoiding (LCS-2)",
    "escape": "escaping (LCS-3)",
    "escape_flag": "LCS-3 flag in calm",
    "coord": "coordinators (LCSC1+LCSC2)",
    "c1": "LCSC1",
    "c2": "LCSC2",
    "basic": "basic behaviours (pooled)",
    "global": "global",
}


def mean_sd(curves: pl.DataFrame, value: str = "cumulative") -> pl.DataFrame:
    """Mean and SD over runs of one curve column, per (phase, metric, t)."""
    return (
        curves.group_by(["phase", "metric", "t"])
        .agg(
            pl.col(value).mean().alias("mean"),
            pl.col(value).std(ddof=1).fill_null(0.0).alias("sd"),
            pl.len().alias("runs"),
        )
        .sort(["phase", "metric", "t"])
    )


def save_figure(fig: Any, path: str | Path, dpi: int = 130) -> Path:
    """Write ``fig`` as an image (format from the suffix) atomically, then close it."""
    out = Path(path)
    fmt = out.suffix.lstrip(".") or "png"
    try:
        return atomic_write(out, lambda tmp: fig.savefig(tmp, dpi=dpi, format=fmt))
    finally:
        plt.close(fig)


def _band(ax: Axes, df: pl.DataFrame, label: str, colour: str | None = None, alpha: float = 0.18) -> None:
    t = df["t"].to_numpy()
    m = df["mean"].to_numpy()
    s = df["sd"].to_numpy()
    (line,) = ax.plot(t, m, label=label, color=colour, lw=1.6)
    ax.fill_between(t, m - s, m + s, color=line.get_color(), alpha=alpha, lw=0)


def plot_curves(
    curves: pl.DataFrame,
    path: str | Path,
    panels: Sequence[tuple[str, str, Sequence[str]]] | None = None,
    value: str = "cumulative",
    title: str | None = None,
    baseline: pl.DataFrame | None = None,
    baseline_label: str = "random controller",
) -> Path:
    """Performance curves, mean ± 1 SD over runs, one panel per (phase, metrics).

    ``panels`` is a list of ``(panel title, phase, metrics)``; by default the thesis's measures
    (:data:`MEASURE_PANELS`) that the data holds, else one panel per phase. ``baseline`` (curves of
    another controller, e.g. the random one) is drawn as thin dashed lines of the same colours.
    """
    stats = mean_sd(curves, value)
    base = mean_sd(baseline, value) if baseline is not None else None
    if panels is None:
        present = set(zip(stats["phase"].to_list(), stats["metric"].to_list()))
        panels = [(t, ph, [m for m in ms if (ph, m) in present]) for t, ph, ms in MEASURE_PANELS]
        panels = [p for p in panels if p[2]] or default_panels(stats)
    n = len(panels)
    cols = min(3, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.4 * rows), squeeze=False)
    for ax, (panel_title, phase, metrics) in zip(axes.flat, panels):
        for metric in metrics:
            sub = stats.filter((pl.col("phase") == phase) & (pl.col("metric") == metric))
            if sub.height == 0:
                continue
            colour = METRIC_COLOURS.get(metric)
            # Many bands on one panel would hide each other: fade them.
            _band(ax, sub, METRIC_LABELS.get(metric, metric), colour, 0.18 if len(metrics) <= 2 else 0.06)
            if base is not None:
                b = base.filter((pl.col("phase") == phase) & (pl.col("metric") == metric))
                if b.height:
                    ax.plot(b["t"].to_numpy(), b["mean"].to_numpy(), color=colour, lw=0.9, ls="--", alpha=0.8)
        if base is not None:
            ax.plot([], [], color="grey", lw=0.9, ls="--", label=baseline_label)
        ax.set_title(panel_title, fontsize=10)
        ax.set_xlabel("iteration in phase")
        ax.set_ylabel("performance" if value == "cumulative" else "performance (moving window)")
        ax.set_ylim(0.0, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best", framealpha=0.85)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    runs = int(stats["runs"].max() or 0)  # type: ignore[arg-type]
    fig.suptitle(title or f"Cumulative performance, mean ± SD over {runs} runs", fontsize=11)
    fig.tight_layout()
    return save_figure(fig, path)


PHASE_TITLES: dict[str, str] = {
    "A1": "A1: LCS-1 learns chasing & approaching",
    "A2": "A2: LCS-2 learns avoiding",
    "A3": "A3: LCS-3 learns escaping",
    "B1": "B1: LCSC1 learns",
    "B2": "B2: LCSC2 learns",
    "C": "C: test of the fixed system",
    "holistic": "holistic: all five learn",
}


def default_panels(stats: pl.DataFrame) -> list[tuple[str, str, list[str]]]:
    """One panel per phase present, in schedule order, with the metrics found for it."""
    order = ["A1", "A2", "A3", "B1", "B2", "C", "holistic"]
    phases = [p for p in order if p in set(stats["phase"].unique().to_list())]
    panels: list[tuple[str, str, list[str]]] = []
    for phase in phases:
        metrics = stats.filter(pl.col("phase") == phase)["metric"].unique().sort().to_list()
        # Draw the global curve last so that it sits on top.
        metrics = sorted(metrics, key=lambda m: (m == "global", m))
        panels.append((PHASE_TITLES.get(phase, phase), phase, metrics))
    return panels


def draw_layout(ax: Axes, layout: dict[str, Any]) -> None:
    """Arena, obstacles, goal and lair from a layout dict (the TOML/JSON schema of sim2d's Layout)."""
    w, h = layout["arena"]
    ax.add_patch(Rectangle((0, 0), w, h, fill=False, lw=2, color="black"))
    style: dict[str, Any] = {"color": "#555555", "alpha": 0.85}
    for obstacle in layout.get("obstacles", []):
        if "rect" in obstacle:
            (x0, y0), (x1, y1) = obstacle["rect"]["min"], obstacle["rect"]["max"]
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, **style))
        elif "disc" in obstacle:
            ax.add_patch(Circle(tuple(obstacle["disc"]["centre"]), obstacle["disc"]["radius"], **style))
        elif "polygon" in obstacle:
            ax.add_patch(Polygon(obstacle["polygon"], closed=True, **style))
    (lx0, ly0), (lx1, ly1) = layout["lair"]["min"], layout["lair"]["max"]
    ax.add_patch(
        Rectangle((lx0, ly0), lx1 - lx0, ly1 - ly0, color="#8c564b", alpha=0.35, hatch="//")
    )
    ax.annotate("lair", ((lx0 + lx1) / 2, ly1 + 0.4), ha="center", fontsize=8)
    gx, gy = layout["goal"]
    ax.plot([gx], [gy], marker="*", ms=16, color="gold", mec="black", zorder=5)
    ax.annotate("goal", (gx, gy - 1.6), ha="center", fontsize=8)
    sx, sy = layout["start"]
    ax.plot([sx], [sy], marker="s", ms=6, color="black", zorder=5)
    ax.set_xlim(-0.5, w + 0.5)
    ax.set_ylim(-0.5, h + 0.5)
    ax.set_aspect("equal")


def plot_trajectory(
    trajectory: pl.DataFrame,
    layout: dict[str, Any],
    path: str | Path,
    title: str = "Robot behaviour in the test phase",
) -> Path:
    """Arena with the robot's path coloured by active behaviour, the object's path and events."""
    fig, ax = plt.subplots(figsize=(7.2, 7.2))
    draw_layout(ax, layout)
    if trajectory.height:
        ox = trajectory["object_x"].to_numpy()
        oy = trajectory["object_y"].to_numpy()
        ax.plot(ox, oy, color="#9467bd", lw=0.9, ls="--", alpha=0.8, label="object")
        rx = trajectory["robot_x"].to_numpy()
        ry = trajectory["robot_y"].to_numpy()
        beh = trajectory["behaviour"].to_list()
        for i in range(1, len(rx)):
            ax.plot(rx[i - 1 : i + 1], ry[i - 1 : i + 1], color=BEHAVIOUR_COLOURS.get(beh[i], "k"), lw=1.8)
        for name, colour in BEHAVIOUR_COLOURS.items():
            if name in beh:
                ax.plot([], [], color=colour, lw=2.5, label=f"robot: {name}")
        markers = {
            "caught": ("o", "#1f77b4", "catch"),
            "delivered": ("*", "#2ca02c", "delivery"),
            "danger_started": ("^", "#d62728", "danger onset"),
            "captured": ("X", "black", "captured"),
            "collided": ("x", "#ff7f0e", "collision"),
        }
        for col, (marker, colour, label) in markers.items():
            if col not in trajectory.columns:
                continue
            hit = trajectory.filter(pl.col(col))
            if hit.height:
                edge: dict[str, Any] = {} if marker == "x" else {"edgecolors": "black", "linewidths": 0.5}
                ax.scatter(hit["robot_x"], hit["robot_y"], marker=marker, s=70, color=colour,
                           zorder=6, label=label, **edge)
        ax.plot(rx[:1], ry[:1], marker="o", ms=8, mfc="white", mec="black", zorder=7, label="robot start")
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.06), ncol=4)
    ax.set_title(title, fontsize=11)
    fig.tight_layout()
    return save_figure(fig, path)
