"""The trainer's compact progress line, one per iteration (rsl-rl's own block is silenced
unless the config's ``rsl_rl_console`` asks for it)."""

from __future__ import annotations

import datetime
from typing import Any


def duration(seconds: float) -> str:
    """``h:mm:ss``."""
    return str(datetime.timedelta(seconds=int(max(seconds, 0))))


def _figure(value: float | None, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def progress_line(row: dict[str, Any], iterations: int, total_steps: int, eta_s: float) -> str:
    """One line: iteration, steps, steps/s, ETA, mean return and length, success rate (with how
    many of its episodes are the current curriculum stage's, while they are not all), the
    racing speed, curriculum level."""
    parts = [f"it {row['iteration'] + 1}/{iterations}",
             f"steps {row['steps']:,}/{total_steps:,}",
             f"{row['steps_per_second']:,.0f} steps/s",
             f"ETA {duration(eta_s)}",
             f"return {_figure(row['mean_return'], '.2f')}",
             f"length {_figure(row['mean_length'], '.0f')}",
             f"success {_figure(row['success_rate'], '.0%')}{_stage_share(row)}"]
    if row.get("speed") is not None:
        parts.append(f"speed {row['speed']:.2f} m/s")
    if row.get("curriculum"):
        parts.append(curriculum_label(row["curriculum"]))
    return "  ".join(parts)


def _stage_share(row: dict[str, Any]) -> str:
    """`` (12 this stage)`` while the row's episode window still holds episodes from before
    the curriculum's last change (its figures mix the two stages), else nothing."""
    stage, episodes = row.get("stage_episodes"), row.get("episodes")
    if not row.get("curriculum") or stage is None or episodes is None or stage >= episodes:
        return ""
    return f" ({stage} this stage)"


def curriculum_label(state: dict[str, Any]) -> str:
    """``c=0.6 f=0.85 scripted`` (``c=1 f=1 league match`` in a match) from
    :meth:`Curriculum.state`."""
    return (f"c={state['spawn_scale']:g} f={state['opponent_spawn_scale']:g} "
            f"{state['opponent_stage']}" + (" match" if state.get("match") else ""))
