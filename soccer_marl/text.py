"""Words for the console: counts with their nouns."""

from __future__ import annotations


def counted(n: int, noun: str, plural: str | None = None) -> str:
    """``n`` and ``noun``, plural unless ``n`` is 1: ``counted(1, "run")`` is "1 run",
    ``counted(3, "copy", "copies")`` "3 copies"."""
    return f"{n} {noun if n == 1 else plural or noun + 's'}"
