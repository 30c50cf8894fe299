"""Files written safely: atomic writes (a temporary file beside the target, renamed onto it,
so that a run killed at any moment leaves the old file or the new one, never half of one) and
output paths checked before any work is done."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write to; moved onto ``path`` when the block ends
    without an error, removed otherwise."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o644)  # mkstemp's 0600 would make the file private
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)


def write_text_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_json_atomic(path: str | Path, data: dict[str, Any]) -> None:
    """Write ``data`` as indented JSON to ``path`` atomically."""
    write_text_atomic(path, json.dumps(data, indent=2, sort_keys=False) + "\n")


def _check_creatable_dir(directory: Path, what: Path) -> None:
    """``directory`` is a writable folder or can be made: its nearest existing ancestor is a
    writable folder. ValueError naming ``what`` otherwise."""
    existing = directory
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise ValueError(f"cannot write {what}: {existing} is a file, not a directory")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise ValueError(f"cannot write {what}: {existing} is not writable")
    try:  # permissions can pass where files cannot be made (/proc, read-only mounts)
        with tempfile.NamedTemporaryFile(dir=existing, prefix=".soccer-marl-probe-"):
            pass
    except OSError as exc:
        raise ValueError(f"cannot write {what}: {existing} takes no new files "
                         f"({exc.strerror or exc})") from None


def check_output_file(path: str | os.PathLike, suffixes: Sequence[str] = ()) -> Path:
    """``path`` as a Path where a file can be written (before any work is done): it must end in
    one of ``suffixes`` when given, must not be a directory, and its folder must exist or be
    creatable. ValueError naming the problem otherwise."""
    path = Path(path)
    if suffixes and path.suffix.lower() not in suffixes:
        raise ValueError(f"{str(path)!r} must end in {' or '.join(suffixes)}")
    if path.is_dir():
        raise ValueError(f"{path} is a directory, not a file")
    _check_creatable_dir(path.parent, path)
    return path


def check_output_dir(path: str | os.PathLike) -> Path:
    """``path`` as a Path of a folder that exists or can be made, and can be written to."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{path} is a file, not a directory")
    _check_creatable_dir(path, path)
    return path
