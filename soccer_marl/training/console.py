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
    """One line: iteration, steps, steps/s, ETA, mean return and length, success rate (and the
    racing speed), curriculum level."""
    parts = [f"it {row['iteration'] + 1}/{iterations}",
             f"steps {row['steps']:,}/{total_steps:,}",
             f"{row['steps_per_second']:,.0f} steps/s",
             f"ETA {duration(eta_s)}",
             f"return {_figure(row['mean_return'], '.2f')}",
             f"length {_figure(row['mean_length'], '.0f')}",
             f"success {_figure(row['success_rate'], '.0%')}"]
    if row.get("speed") is not None:
        parts.append(f"speed {row['speed']:.2f} m/s")
    if row.get("curriculum"):
        parts.append(curriculum_label(row["curriculum"]))
    return "  ".join(parts)


def curriculum_label(state: dict[str, Any]) -> str:
    """``c=0.6 f=0.85 scripted`` (``c=1 f=1 league match`` in a match) from
    :meth:`Curriculum.state`."""
    return (f"c={state['spawn_scale']:g} f={state['opponent_spawn_scale']:g} "
            f"{state['opponent_stage']}" + (" match" if state.get("match") else ""))
