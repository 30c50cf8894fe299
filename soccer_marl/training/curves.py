"""Training curves: the per-iteration log a run writes (``progress.jsonl``), the curriculum's
changes (``curriculum.jsonl``), and ``soccer-marl plot`` over one or more runs.

The plot is like the paper's Figs. 7, 8, 12 and 13: the mean episode return and the mean episode
length against policy steps; runs of one config (several seeds) are drawn as their mean with a
band of one standard deviation, and the curriculum's changes are marked. Matplotlib's Agg canvas
(no display), written atomically.
"""

from __future__ import annotations

import json
import os
import textwrap
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from soccer_marl.console import counted
from soccer_marl.files import write_text_atomic

PROGRESS = "progress.jsonl"
CURRICULUM_LOG = "curriculum.jsonl"
CONFIG = "config.yaml"
PANELS = (("mean_return", "mean episode return"), ("mean_length", "mean episode length (steps)"))


def append_row(path: str | Path, row: dict[str, Any]) -> None:
    """Add one JSON line (written and flushed in one call)."""
    with open(path, "a", encoding="utf-8") as f:
        f.write(json.dumps(row) + "\n")
        f.flush()


def read_rows(path: str | Path) -> list[dict[str, Any]]:
    """The JSON lines of ``path`` (a torn last line, from a killed run, is skipped)."""
    path = Path(path)
    if not path.is_file():
        return []
    rows = []
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return rows


def truncate_rows(path: str | Path, last_iteration: int) -> None:
    """Keep only the rows up to ``last_iteration`` (a resumed run redoes the later ones)."""
    path = Path(path)
    if path.is_file():
        rows = [r for r in read_rows(path) if r.get("iteration", -1) <= last_iteration]
        write_text_atomic(path, "".join(json.dumps(r) + "\n" for r in rows))


# -- the plot -------------------------------------------------------------------------------------
def _runs(directories: Sequence[str | Path]) -> list[tuple[Path, str, list[dict[str, Any]]]]:
    """(folder, config text, progress rows) of every run; ValueError for a folder that holds
    no training progress."""
    runs = []
    for directory in map(Path, directories):
        rows = read_rows(directory / PROGRESS)
        if not rows:
            raise ValueError(f"{directory} holds no training progress ({PROGRESS})")
        config = directory / CONFIG
        text = config.read_text(encoding="utf-8") if config.is_file() else str(directory)
        runs.append((directory, text, rows))
    return runs


def _group_key(config_text: str) -> str:
    """A run's config without its seed (runs that differ only by seed are one curve)."""
    import yaml

    try:
        data = yaml.safe_load(config_text)
    except yaml.YAMLError:
        return config_text
    if not isinstance(data, dict):
        return config_text
    data.setdefault("algo", "ppo")  # configs written before there was a choice are PPO's
    return json.dumps({k: v for k, v in data.items() if k not in ("seed", "workers")},
                      sort_keys=True)


def curve(rows: Sequence[dict[str, Any]], key: str) -> tuple[np.ndarray, np.ndarray]:
    """(steps, values) of ``key`` over the rows that have a value."""
    points = [(r["steps"], r[key]) for r in rows if r.get(key) is not None]
    if not points:
        return np.zeros(0), np.zeros(0)
    steps, values = zip(*points, strict=True)
    return np.asarray(steps, dtype=float), np.asarray(values, dtype=float)


def mean_and_spread(curves: Sequence[tuple[np.ndarray, np.ndarray]], points: int = 200
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(steps, mean, std) of the curves on a common grid over the steps they all cover."""
    curves = [c for c in curves if len(c[0])]
    if not curves:
        return np.zeros(0), np.zeros(0), np.zeros(0)
    lo = max(c[0][0] for c in curves)
    hi = min(c[0][-1] for c in curves)
    grid = np.linspace(lo, hi, points) if hi > lo else np.asarray([lo])
    values = np.stack([np.interp(grid, s, v) for s, v in curves])
    return grid, values.mean(axis=0), values.std(axis=0)


@dataclass
class RunCurves:
    """One run's rows (``progress.jsonl``) and curriculum changes (``curriculum.jsonl``)."""

    name: str
    rows: list[dict[str, Any]]
    changes: list[dict[str, Any]] = field(default_factory=list)


def plot(directories: Sequence[str | Path], path: str | Path, title: str | None = None) -> Path:
    """Draw the runs in ``directories`` (grouped by config) and write the PNG to ``path``."""
    groups: dict[str, list[RunCurves]] = {}
    for directory, text, rows in _runs(directories):
        groups.setdefault(_group_key(text), []).append(
            RunCurves(directory.name, rows, read_rows(directory / CURRICULUM_LOG)))
    labelled = {_group_label(runs): runs for runs in groups.values()}
    return plot_groups(labelled, path, title)


def _group_label(runs: Sequence[RunCurves]) -> str:
    """A legend label for runs of one config: the run's name, or the names' common stem and
    the number of seeds ("ppo-dribble (2 seeds)")."""
    if len(runs) == 1:
        return runs[0].name
    names = [r.name for r in runs]
    stem = os.path.commonprefix(names).rstrip("-_")
    stem = stem[:-len("-seed")] if stem.endswith("-seed") else stem
    return f"{stem or names[0]} ({counted(len(runs), 'seed')})"


def plot_groups(groups: Mapping[str, Sequence[RunCurves]], path: str | Path,
                title: str | None = None, panels: Sequence[tuple[str, str]] = PANELS) -> Path:
    """Draw each group of runs (``label: runs``) as its mean with a band of one standard
    deviation over its runs, the first run's curriculum changes marked, one panel per
    ``(row key, axis label)``; the PNG goes to ``path``."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from soccer_marl.evaluation.plot import _save_png_atomic

    fig = Figure(figsize=(5.5 * len(panels), 4.2))
    FigureCanvasAgg(fig)
    axes = np.atleast_1d(fig.subplots(1, len(panels)))
    marks: list[str] = []  # the curriculum's changes, numbered, for the footnote
    for g, (label, runs) in enumerate(groups.items()):
        colour = f"C{g % 10}"
        for ax, (key, ylabel) in zip(axes, panels, strict=True):
            steps, mean, std = mean_and_spread([curve(run.rows, key) for run in runs])
            if not len(steps):
                continue
            ax.plot(steps, mean, color=colour, lw=1.6, label=label)
            if len(runs) > 1:
                ax.fill_between(steps, mean - std, mean + std, color=colour, alpha=0.2, lw=0)
            ax.set_xlabel("policy steps")
            ax.set_ylabel(ylabel)
        for change in runs[0].changes if runs else ():
            if change.get("steps", 0) <= 0:
                continue
            number = str(len(marks) + 1)
            for ax in axes:
                ax.axvline(change["steps"], color=colour, ls="--", lw=0.8, alpha=0.6)
                ax.annotate(number, (change["steps"], 1.0), xycoords=("data", "axes fraction"),
                            xytext=(0, 2), textcoords="offset points", fontsize=7,
                            ha="center", va="bottom", color=colour)
            marks.append(f"{number}: {change.get('label', '')} from {change['steps']:,} steps")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="best")
    fig.suptitle(title or "training curves (mean and one standard deviation over seeds)",
                 fontsize=11)
    footnote = 0.0
    if marks:
        text = "curriculum (the first run's): " + "; ".join(marks)
        lines = textwrap.wrap(text, width=90 * len(panels))
        fig.text(0.01, 0.01, "\n".join(lines), fontsize=7, va="bottom", ha="left")
        footnote = 0.035 * (len(lines) + 1)
    fig.tight_layout(rect=(0.0, footnote, 1.0, 1.0))
    return _save_png_atomic(fig, Path(path))
