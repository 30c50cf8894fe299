"""The racing trajectories figure (the paper's Fig. 9): every run's torso path seen from above.

x runs along the 18 m track from the start line, y across it (left positive); the track's
borders (y = +-2 m), start and finish lines are drawn, one colour per policy, and each run's
end is marked by how it ended. Drawn with matplotlib's Agg canvas (no display, no pyplot state)
and written atomically.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from soccer_marl.console import counted
from soccer_marl.files import atomic_path
from soccer_marl.world.field import RACING_TRACK

TRACK_LENGTH_M = RACING_TRACK.x_max - RACING_TRACK.x_min
TRACK_LEFT_M, TRACK_RIGHT_M = RACING_TRACK.y_max, RACING_TRACK.y_min
#: How each run's end is marked (outcome -> matplotlib marker, legend text).
END_MARKERS = {"finished": ("o", "finished"), "fell": ("X", "fell"),
               "left_track": ("s", "left the track"), "time_limit": ("|", "time limit")}
FIGURE_WIDTH_IN = 13.0
DPI = 110


class RaceGroup(NamedTuple):
    """One policy's runs in the figure: a legend label, its runs' (xs, ys, outcome), a colour,
    a line style and width (a wide line drawn first stays visible under an identical path)."""

    label: str
    paths: Sequence[tuple[np.ndarray, np.ndarray, str]]
    colour: str
    linestyle: str = "-"
    linewidth: float = 1.1


def _draw_track(ax: Any, y_extent: float) -> None:
    from matplotlib.patches import Rectangle

    ax.add_patch(Rectangle((0.0, TRACK_RIGHT_M), TRACK_LENGTH_M, TRACK_LEFT_M - TRACK_RIGHT_M,
                           color="#e8f3e8", zorder=0))
    for y in (TRACK_RIGHT_M, TRACK_LEFT_M):
        ax.plot([0.0, TRACK_LENGTH_M], [y, y], color="black", lw=1.4, zorder=1)
    for x, name in ((0.0, "start"), (TRACK_LENGTH_M, "finish")):
        ax.plot([x, x], [TRACK_RIGHT_M, TRACK_LEFT_M], color="black", lw=2.2, zorder=1)
        ax.text(x, TRACK_LEFT_M + 0.12, name, ha="center", va="bottom", fontsize=9)
    ax.axhline(0.0, color="grey", lw=0.6, ls=":", zorder=1)
    ax.set_xlim(-0.8, TRACK_LENGTH_M + 0.8)
    ax.set_ylim(-y_extent, y_extent)
    ax.set_aspect("equal")
    ax.set_xlabel("x along the track (m)")
    ax.set_ylabel("y across the track (m)")


def plot_races(path: str | Path, groups: Sequence[RaceGroup], title: str) -> Path:
    """Draw ``groups`` over the track and write the PNG to ``path``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    ys_all = [np.max(np.abs(ys)) for g in groups for _, ys, _ in g.paths if len(ys)]
    y_extent = max([TRACK_LEFT_M + 0.7, *[min(y + 0.4, 6.0) for y in ys_all]])
    height = 1.8 + 0.75 * FIGURE_WIDTH_IN * 2 * y_extent / (TRACK_LENGTH_M + 1.6)
    fig = Figure(figsize=(FIGURE_WIDTH_IN, height))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    _draw_track(ax, y_extent)
    handles = []
    for z, group in enumerate(groups):
        for xs, ys, outcome in group.paths:
            ax.plot(xs, ys, color=group.colour, ls=group.linestyle, lw=group.linewidth,
                    alpha=0.8, zorder=2 + z)
            marker = END_MARKERS.get(outcome, ("*", outcome))[0]
            ax.plot(xs[-1:], ys[-1:], marker=marker, color=group.colour, ms=9 - 3 * z,
                    ls="none", zorder=4 + z)
        handles.append(Line2D([], [], color=group.colour, ls=group.linestyle,
                              lw=group.linewidth + 0.5,
                              label=f"{group.label} ({counted(len(group.paths), 'run')})"))
    seen = {outcome for g in groups for _, _, outcome in g.paths}
    handles += [Line2D([], [], marker=m, color="black", ls="none", label=text)
                for outcome, (m, text) in END_MARKERS.items() if outcome in seen]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=9,
              frameon=False)
    ax.set_title(title, fontsize=11)
    fig.tight_layout()
    return _save_png_atomic(fig, Path(path))


def _save_png_atomic(fig: Any, path: Path) -> Path:
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        fig.savefig(f, format="png", dpi=DPI, bbox_inches="tight", pad_inches=0.15)
    return path
