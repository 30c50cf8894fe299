"""The console: progress bars on stderr and counts with their nouns."""

from __future__ import annotations

import sys
from typing import Any


def counted(n: int, noun: str, plural: str | None = None) -> str:
    """``n`` and ``noun``, plural unless ``n`` is 1: ``counted(1, "run")`` is "1 run",
    ``counted(3, "copy", "copies")`` "3 copies"."""
    return f"{n} {noun if n == 1 else plural or noun + 's'}"


def progress_bar(total: int | None, description: str, unit: str = "it",
                 enabled: bool = True) -> Any:
    """A tqdm bar on stderr; shown only when ``enabled`` and stderr is a terminal."""
    from tqdm import tqdm

    return tqdm(total=total, desc=description, unit=unit, file=sys.stderr,
                disable=None if enabled else True, dynamic_ncols=True)
