"""The league's figure: ratings against training steps, the payoff matrix as a heat map, and
the members' weights in the Nash mixture.

Left: each learned member's rating mu at its training steps, with the band mu +- z sigma; the
members of one lineage (linked by ``parent``) are joined by a line, and permanent members are
dashed horizontal lines, their bands dotted. Middle: the payoff table's x (the row member's win
probability against the column member), grey where a pair has no counted result. Right (when
given, ``league.nash.NashAveraging``): each member's weight in the maximum-entropy Nash mixture,
its Nash score beside the bar. ``plot_league`` draws them side by side; ``plot_ratings``,
``plot_payoff`` and ``plot_nash`` one each (the league page, ``league.report``).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from league.payoff import PayoffTable
from league.ratings import Rating
from league.registry import Member

#: Members up to which cells and points are labelled.
LABEL_LIMIT = 12


def lineages(members: Sequence[Member]) -> dict[str, list[Member]]:
    """The learned members grouped by their first learned ancestor, each group by steps."""
    by_name = {m.name: m for m in members}
    groups: dict[str, list[Member]] = {}
    for m in members:
        if m.kind != "learned":
            continue
        root, seen = m, {m.name}
        while (root.parent in by_name and by_name[root.parent].kind == "learned"
               and root.parent not in seen):
            root = by_name[root.parent]
            seen.add(root.name)
        groups.setdefault(root.name, []).append(m)
    return {k: sorted(v, key=lambda m: (m.steps, m.id)) for k, v in groups.items()}


def _ratings_axes(ax: Any, members: Sequence[Member], ratings: Mapping[str, Rating],
                  z: float) -> None:
    from matplotlib import rcParams

    colours = itertools.cycle(rcParams["axes.prop_cycle"].by_key()["color"])
    groups = lineages(members)
    label = len(members) <= LABEL_LIMIT
    for root, group in groups.items():
        colour = next(colours)
        steps = np.array([m.steps for m in group], dtype=np.float64)
        mu = np.array([ratings[m.name].mu for m in group])
        sigma = np.array([ratings[m.name].sigma for m in group])
        ax.plot(steps, mu, marker="o", color=colour, label=f"{root} (learned)")
        ax.fill_between(steps, mu - z * sigma, mu + z * sigma, color=colour, alpha=0.2,
                        linewidth=0)
        if len(group) == 1:  # a band needs two points: show it as an error bar
            ax.errorbar(steps, mu, yerr=z * sigma, color=colour, capsize=4)
        if label:
            for m, x, y in zip(group, steps, mu, strict=True):
                ax.annotate(m.name, (x, y), textcoords="offset points", xytext=(4, 4),
                            fontsize=7)
    for m in members:
        if m.kind == "permanent":
            colour, r = next(colours), ratings[m.name]
            ax.axhline(r.mu, color=colour, linestyle="--", linewidth=1,
                       label=f"{m.name} (permanent)")
            for bound in (r.mu - z * r.sigma, r.mu + z * r.sigma):
                ax.axhline(bound, color=colour, linestyle=":", linewidth=0.8, alpha=0.6)
    if not groups:
        ax.text(0.5, 0.05, "no learned members yet", transform=ax.transAxes, ha="center")
    ax.set_xlabel("training steps")
    ax.set_ylabel(f"rating mu (band: mu +- {z:g} sigma)")
    ax.set_title("ratings")
    if members:
        ax.legend(fontsize=7, loc="best")


def _payoff_axes(fig: Any, ax: Any, names: Sequence[str], payoff: PayoffTable) -> None:
    from matplotlib import colormaps

    x = payoff.matrix(names)
    cmap = colormaps["RdBu"].with_extremes(bad="0.85")  # grey: no counted result
    image = ax.imshow(np.ma.masked_invalid(x), cmap=cmap, vmin=0.0, vmax=1.0)
    ax.set_xticks(range(len(names)), names, rotation=45, ha="right", fontsize=8)
    ax.set_yticks(range(len(names)), names, fontsize=8)
    if len(names) <= LABEL_LIMIT:
        for r, c in zip(*np.nonzero(np.isfinite(x)), strict=True):
            ink = "white" if abs(x[r, c] - 0.5) > 0.3 else "black"  # readable on dark cells
            ax.text(c, r, f"{x[r, c]:.2f}\n({payoff.games(names[r], names[c])})", ha="center",
                    va="center", fontsize=7, color=ink)
    ax.set_xlabel("opponent")
    ax.set_title("payoff: row's win probability (games)")
    fig.colorbar(image, ax=ax, fraction=0.046, pad=0.04)


def _nash_axes(ax: Any, nash: Any) -> None:
    names = list(nash.names)
    rows = np.arange(len(names))
    ax.barh(rows, nash.weights, color="C0")
    ax.set_yticks(rows, names, fontsize=8)
    ax.invert_yaxis()  # the first member on top, as in the payoff matrix
    if len(names) <= LABEL_LIMIT:
        for row, (w, score) in enumerate(zip(nash.weights, nash.scores, strict=True)):
            ax.text(w, row, f" {score:+.2f}", va="center", fontsize=7)
    ax.set_xlim(0.0, max(1.0, float(np.max(nash.weights)) * 1.2) if len(names) else 1.0)
    ax.set_xlabel("weight in the Nash mixture (text: Nash score)")
    ax.set_title("Nash averaging")


def _figure(width: float, height: float = 5.5, width_ratios: Sequence[float] = (1,)) -> Any:
    """A figure of panels side by side (``width_ratios``) and their axes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig, fig.subplots(1, len(width_ratios), width_ratios=list(width_ratios),
                             squeeze=False)[0]


def _save(fig: Any, out: str | Path) -> Path:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    return out


def plot_league(members: Sequence[Member], ratings: Mapping[str, Rating], payoff: PayoffTable,
                out: str | Path, z: float = 3.0, nash: Any = None) -> Path:
    """Draw the panels into ``out`` (any format matplotlib writes: .png, .pdf, .svg); the Nash
    panel with ``nash`` (``league.nash.NashAveraging`` over the members)."""
    ratios = [1.25, 1, 0.55] if nash is not None else [1.25, 1]
    fig, axes = _figure(18 if nash is not None else 13, width_ratios=ratios)
    _ratings_axes(axes[0], members, ratings, z)
    _payoff_axes(fig, axes[1], [m.name for m in members], payoff)
    if nash is not None:
        _nash_axes(axes[2], nash)
    return _save(fig, out)


def plot_ratings(members: Sequence[Member], ratings: Mapping[str, Rating], out: str | Path,
                 z: float = 3.0) -> Path:
    """The ratings panel alone, into ``out``."""
    fig, (ax,) = _figure(6.5)
    _ratings_axes(ax, members, ratings, z)
    return _save(fig, out)


def plot_payoff(members: Sequence[Member], payoff: PayoffTable, out: str | Path) -> Path:
    """The payoff heat map alone, into ``out``."""
    fig, (ax,) = _figure(5.5)
    _payoff_axes(fig, ax, [m.name for m in members], payoff)
    return _save(fig, out)


def plot_nash(nash: Any, out: str | Path) -> Path:
    """The Nash panel alone (``league.nash.NashAveraging``), into ``out``."""
    fig, (ax,) = _figure(4.5)
    _nash_axes(ax, nash)
    return _save(fig, out)
