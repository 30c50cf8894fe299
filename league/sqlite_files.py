"""What the league's SQLite files (the episode database, the registry) share: the check of a
path before one is opened or made."""

from __future__ import annotations

import os
from pathlib import Path

SQLITE_HEADER = b"SQLite format 3\x00"


def check_sqlite_path(path: str | os.PathLike, must_exist: bool, what: str, make_one: str,
                      error: type[ValueError] = ValueError) -> Path:
    """``path`` as a Path that can hold ``what`` ("an episode database"): not a directory, an
    SQLite file (or empty) when it exists, in a folder that exists or can be made.
    FileNotFoundError when ``must_exist`` and it is missing (saying ``make_one``: how to make
    one), ``error`` for the rest."""
    path = Path(path)
    if path.is_dir():
        raise error(f"{path} is a directory, not {what} file")
    if not path.exists():
        if must_exist:
            raise FileNotFoundError(f"no {what.split(' ', 1)[1]} at {path}; {make_one}")
        from soccer_marl.files import check_output_file

        return check_output_file(path)
    with path.open("rb") as f:
        header = f.read(len(SQLITE_HEADER))
    if header and header != SQLITE_HEADER:
        raise error(f"{path} is not {what} (not an SQLite file)")
    return path
