"""An animated replay of a run's recorded test-phase stretch.

    >>> exp.replay("replay.html")                  # after exp.run(): one self-contained HTML file
    >>> dlcs.replay.replay("out")                  # the first run of a `dlcs run` folder
    >>> dlcs.replay.write_gif(exp, "replay.gif")   # the same frames through matplotlib (pillow)

The HTML file carries its data, script and style inline and loads nothing from the network. It
draws the arena, obstacles, lair and goal, the robot (coloured by the active behaviour, with its
recent path), the object or the predator, and beside it the active slot and the rule each
slot's classifier system acted on at that iteration, the running counts of catches,
deliveries, captures and collisions, and a log of events; play / pause, single steps, a speed
choice and a slider. ``window.dlcsReplay`` exposes ``length``, ``frame(i)`` (the recorded state
of frame i: iteration, robot and object positions, behaviour, active slot, rules, events),
``drawn()`` (the positions drawn now), ``current()``, ``seek(i)``, ``play()``, ``pause()``.

The frames are the rows of :meth:`dlcs.Experiment.trajectory` (``recording.trajectory_iterations``
iterations of phase C, 300 by default).
"""

from __future__ import annotations

import json
import math
import os
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import polars as pl

from .io import write_text

if TYPE_CHECKING:
    from .experiment import Experiment

SLOTS = ("l1", "l2", "l3", "c1", "c2")
EVENTS = ("caught", "delivered", "captured", "collided", "danger_started", "hidden", "respawned", "timeout")
PLACEHOLDER = "/*DLCS_DATA*/"


def _stretch(exp: Experiment, start: int, frames: int | None) -> pl.DataFrame:
    tr = exp.trajectory()
    if tr.height == 0:
        raise ValueError("the run has no recorded trajectory: run it through phase C with recording.trajectory on")
    if isinstance(start, bool) or not isinstance(start, int) or not 0 <= start < tr.height:
        raise ValueError(f"start = {start!r}: expected a frame in [0, {tr.height})")
    if frames is not None and (isinstance(frames, bool) or not isinstance(frames, int) or frames < 1):
        raise ValueError(f"frames = {frames!r}: expected a positive number of frames or None")
    return tr.slice(start, frames)


def _finite(values: list[float]) -> list[float | None]:
    return [None if v is None or not math.isfinite(v) else v for v in values]


def replay_data(exp: Experiment, *, start: int = 0, frames: int | None = None,
                title: str | None = None) -> dict[str, Any]:
    """The data the HTML replay of ``exp`` embeds (JSON-ready)."""
    tr = _stretch(exp, start, frames)
    # A classifier system of any kind ("lcs": its acted rule is drawn); else the reference's name.
    learners = {s: "lcs" if exp._exp.rule_rows(s) is not None else exp._exp.learner_kind(s) for s in SLOTS}
    return frames_data(tr, exp.layout(), exp.config.world, learners,
                       title or f"dlcs replay: seed {exp.seed}, phase C iterations "
                                f"{tr['iteration'][0]}..{tr['iteration'][-1]}")


def frames_data(tr: pl.DataFrame, layout: dict[str, Any], world: Any, learners: dict[str, str],
                title: str) -> dict[str, Any]:
    """The replay data of trajectory rows ``tr`` (:meth:`dlcs.Experiment.trajectory`'s
    columns; a trajectory recorded before the rule columns existed shows no rules) in the world
    ``layout`` / ``world`` (a WorldConfig), with ``learners`` naming what acts in each slot."""
    from .plots import BEHAVIOUR_COLOURS

    n = tr.height

    def column(name: str) -> list[Any]:
        return tr[name].to_list() if name in tr.columns else [None] * n

    return {
        "title": title,
        "layout": layout,
        "robot_radius": world.robot_radius, "object_radius": world.object_radius,
        "deliver_radius": world.deliver_radius,
        "colours": BEHAVIOUR_COLOURS,
        "learners": {s: ("no rule" if k in ("lcs", "strength", "xcs") else k) for s, k in learners.items()},
        "iteration": tr["iteration"].to_list(),
        "robot_x": tr["robot_x"].to_list(), "robot_y": tr["robot_y"].to_list(),
        "object_x": _finite(tr["object_x"].to_list()), "object_y": _finite(tr["object_y"].to_list()),
        "predator": tr["predator"].to_list(), "carrying": tr["carrying"].to_list(),
        "behaviour": tr["behaviour"].to_list(), "active": column("active_lcs"),
        "rules": {s: column(f"rule_{s}") for s in SLOTS},
        "rule_rows": {s: column(f"row_{s}") for s in SLOTS},
        "events": {e: [bool(v) for v in column(e)] for e in EVENTS},
    }


def replay_html(data: dict[str, Any]) -> str:
    """The replay page for ``data`` (:func:`replay_data`)."""
    template = resources.files("dlcs").joinpath("templates/replay.html").read_text(encoding="utf-8")
    # JSON inside a <script> element: "</" would end the element, so it is escaped.
    payload = json.dumps(data, allow_nan=False, separators=(",", ":")).replace("</", "<\\/")
    return template.replace(PLACEHOLDER, payload, 1)


def write_replay(exp: Experiment, path: str | Path, *, start: int = 0, frames: int | None = None,
                 title: str | None = None) -> Path:
    """Write the HTML replay of ``exp``'s recorded stretch to ``path`` (atomically)."""
    return write_text(replay_html(replay_data(exp, start=start, frames=frames, title=title)), path)


def replay(source: str | Path | Experiment, out: str | Path | None = None, *, seed: int | None = None,
           start: int = 0, frames: int | None = None) -> Path:
    """The replay of a run (a `dlcs run` folder, a ``.dlcs`` checkpoint, an Experiment) written
    to ``out`` (default: ``<folder>/replay-seed-<seed>.html``, else ``replay.html``)."""
    from .rules import load_run

    exp = load_run(source, seed)
    if out is None:
        base = Path(source) if not hasattr(source, "trajectory") else Path(".")
        folder = base if base.is_dir() else base.parent
        out = folder / f"replay-seed-{exp.seed}.html"
    return write_replay(exp, out, start=start, frames=frames)


def write_gif(exp: Experiment, path: str | Path, *, start: int = 0, frames: int | None = None,
              fps: int = 10) -> Path:
    """The same frames as an animated GIF (matplotlib.animation with the pillow writer; an
    ``.mp4`` path uses ffmpeg if it is installed)."""
    from matplotlib import animation

    from .plots import BEHAVIOUR_COLOURS, draw_layout  # sets the Agg backend first
    import matplotlib.pyplot as plt

    tr = _stretch(exp, start, frames)
    fig, ax = plt.subplots(figsize=(5.6, 5.6))
    draw_layout(ax, exp.layout())
    (path_line,) = ax.plot([], [], color="#555", lw=1)
    # The robot is a circle coloured by its behaviour; the object a purple square, the predator
    # a black triangle: distinct shapes, named in the legend (issue 22, item 6).
    robot = ax.scatter([0], [0], s=90, zorder=6, edgecolors="black", marker="o")
    obj = ax.scatter([0], [0], s=70, zorder=5, color="#9467bd", marker="s", edgecolors="black")
    predator = ax.scatter([math.nan], [math.nan], s=110, zorder=5, color="black", marker="^")
    handles = [ax.scatter([], [], s=60, color=c, edgecolors="black", marker="o", label=f"robot: {b}")
               for b, c in BEHAVIOUR_COLOURS.items()]
    handles += [ax.scatter([], [], s=50, color="#9467bd", marker="s", edgecolors="black", label="object"),
                ax.scatter([], [], s=60, color="black", marker="^", label="predator")]
    ax.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.04), ncol=3,
              frameon=False)
    fig.subplots_adjust(bottom=0.18)
    text = ax.set_title("", fontsize=9)
    rx, ry = tr["robot_x"].to_list(), tr["robot_y"].to_list()
    ox, oy = tr["object_x"].to_list(), tr["object_y"].to_list()
    beh, it, pred = tr["behaviour"].to_list(), tr["iteration"].to_list(), tr["predator"].to_list()

    def update(i: int) -> Any:
        path_line.set_data(rx[max(0, i - 60): i + 1], ry[max(0, i - 60): i + 1])
        robot.set_offsets([[rx[i], ry[i]]])
        robot.set_color(BEHAVIOUR_COLOURS.get(beh[i] or "", "#444"))
        visible = math.isfinite(ox[i])
        here = [[ox[i], oy[i]]] if visible else [[math.nan, math.nan]]
        nowhere = [[math.nan, math.nan]]
        obj.set_offsets(nowhere if pred[i] else here)
        predator.set_offsets(here if pred[i] else nowhere)
        text.set_text(f"iteration {it[i]}: {beh[i]}")
        return path_line, robot, obj, predator, text

    anim = animation.FuncAnimation(fig, update, frames=tr.height, blit=False)
    out = Path(path)
    writer: Any = animation.PillowWriter(fps=fps) if out.suffix.lower() == ".gif" else animation.FFMpegWriter(fps=fps)
    # The writers pick the format from the file's suffix: a temporary name that keeps it, then
    # a rename into place (never a half-written image at `path`).
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.stem}.{os.getpid()}.tmp{out.suffix}")
    try:
        anim.save(str(tmp), writer=writer)
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
        plt.close(fig)
    return out
