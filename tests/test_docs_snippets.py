"""Every code block of README.md and docs/*.md runs as written.

Which blocks are code:

* fenced blocks: ```` ```python ```` (or ``py``) is a Python script; ``bash``, ``sh``,
  ``shell`` and ``console`` are shell commands; any other info string (``text``, ``yaml``,
  ``sql``, ...) is shown, not run; a fence without one is told by its first line, as below;
* indented blocks (four spaces beyond the text around them, after a blank line, inside list items
  too), as README.md and the docs write commands: a shell block when its first line starts with
  a command (``soccer-marl``, ``python``, ``pip``, ``sqlite3``, optionally after ``VAR=value``
  settings), a Python script when it starts with ``import`` or ``from``; other indented text
  (formulae, sample output) is not code.

A block that cannot run here is marked by an HTML comment as the nearest non-blank line before
it, with the reason: ``<!-- not-run: it trains for an hour -->``. A block that installs packages
(``pip install``) or runs the test suite (``pytest``) must be marked: it is never run here.

How they run: the blocks of one document run in its order (as a reader follows the page) in one
temporary working directory of their own, so whatever they write lands there and not in the
checkout; this interpreter's folder comes first on ``PATH`` (``python``, ``soccer-marl``) and
``MUJOCO_GL`` defaults to ``egl``. A Python block is saved as ``snippet_<line>.py`` and run as
``python snippet_<line>.py``, as a user saves and runs it (so it needs its own imports, and an
``if __name__ == "__main__":`` guard where it starts worker processes). A shell block is saved
and run with ``bash -e -o pipefail``. Each block must finish within :data:`TIME_LIMIT_S`; on
expiry its whole process group is killed.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
DOCUMENTS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
#: Seconds one block may run.
TIME_LIMIT_S = 90

FENCE = re.compile(r"^(?P<indent> *)(?P<fence>`{3,}|~{3,})\s*(?P<info>[^`\s]*)")
LIST_ITEM = re.compile(r"^ *(?:[-*+]|\d+[.)]) +")
MARKER = re.compile(r"^\s*<!--\s*not-run\b:?\s*(?P<reason>.*?)\s*-->\s*$")
SHELL_START = re.compile(r"^(?:[A-Za-z_][A-Za-z0-9_]*=\S*\s+)*"
                         r"(?:soccer-marl|python3?|pip3?|sqlite3)(?:\s|$)")
PYTHON_START = re.compile(r"^(?:import|from)\s+\w")
LANGUAGES = {"python": "python", "py": "python", "bash": "shell", "sh": "shell",
             "shell": "shell", "console": "shell"}
NEVER_RUN = re.compile(r"\bpip3?\s+install\b|\bpytest\b")
LINK = re.compile(r"\[[^\]]*\]\((?P<target>[^)\s]+)\)")


@dataclass(frozen=True)
class Block:
    """One code block: where it is, what it is (``python``, ``shell`` or ``text``) and its
    not-run reason (None: it runs; ``""``: marked without a reason)."""

    document: Path
    line: int
    kind: str
    code: str
    not_run: str | None

    @property
    def where(self) -> str:
        return f"{self.document.relative_to(REPO).as_posix()}:{self.line}"


def _kind(first_line: str) -> str:
    if SHELL_START.match(first_line):
        return "shell"
    return "python" if PYTHON_START.match(first_line) else "text"


def _marker(lines: list[str], before: int) -> str | None:
    """The not-run reason on the nearest non-blank line before line index ``before``."""
    for line in reversed(lines[:before]):
        if line.strip():
            match = MARKER.match(line)
            return match.group("reason") if match else None
    return None


def extract_blocks(document: Path, text: str | None = None) -> list[Block]:
    """The code blocks of a Markdown ``document`` (``text`` instead of its content if given)."""
    lines = (document.read_text(encoding="utf-8") if text is None else text).splitlines()
    blocks: list[Block] = []
    content_indent, previous_blank, i = 0, True, 0
    while i < len(lines):
        line = lines[i]
        indent = len(line) - len(line.lstrip(" "))
        fence = FENCE.match(line)
        if fence:
            mark, end = fence.group("fence"), i + 1
            while end < len(lines) and not lines[end].strip().startswith(mark):
                end += 1
            body = [raw[len(fence.group("indent")):] if raw.strip() else ""
                    for raw in lines[i + 1:end]]
            info = fence.group("info").lower()
            kind = LANGUAGES.get(info, "text") if info else _kind(body[0] if body else "")
            blocks.append(Block(document, i + 2, kind, "\n".join(body) + "\n",
                                _marker(lines, i)))
            i, previous_blank = end + 1, False
            continue
        if line.strip() and previous_blank and indent >= content_indent + 4:
            end = i
            while end < len(lines) and (not lines[end].strip()
                                        or len(lines[end]) - len(lines[end].lstrip(" "))
                                        >= indent):
                end += 1
            body = [raw[indent:] for raw in lines[i:end]]
            while body and not body[-1].strip():
                body.pop()
            blocks.append(Block(document, i + 1, _kind(body[0]), "\n".join(body) + "\n",
                                _marker(lines, i)))
            i, previous_blank = end, True
            continue
        if line.strip():
            item = LIST_ITEM.match(line)
            content_indent = item.end() if item else indent
        previous_blank = not line.strip()
        i += 1
    return blocks


ALL_BLOCKS = [block for document in DOCUMENTS for block in extract_blocks(document)]
RUNNABLE = [block for block in ALL_BLOCKS if block.kind != "text" and block.not_run is None]


@pytest.fixture(scope="module")
def workdirs(tmp_path_factory: pytest.TempPathFactory) -> dict[Path, Path]:
    """One working directory per document, made on first use."""
    return {document: tmp_path_factory.mktemp(document.stem) for document in DOCUMENTS}


def _environment() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env.setdefault("MUJOCO_GL", "egl")
    env["PYTHONUNBUFFERED"] = "1"
    return env


def _run(command: list[str], cwd: Path, where: str) -> None:
    process = subprocess.Popen(command, cwd=cwd, env=_environment(), stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        output, _ = process.communicate(timeout=TIME_LIMIT_S)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        output, _ = process.communicate()
        pytest.fail(f"{where} ran longer than {TIME_LIMIT_S} s: make it smaller or mark it "
                    f"<!-- not-run: reason -->\n{output[-3000:]}")
    if process.returncode != 0:
        pytest.fail(f"{where} exited {process.returncode}:\n{output[-4000:]}")


@pytest.mark.parametrize("block", RUNNABLE, ids=[block.where for block in RUNNABLE])
def test_block_runs(block: Block, workdirs: dict[Path, Path]):
    cwd = workdirs[block.document]
    if block.kind == "shell" and NEVER_RUN.search(block.code):
        pytest.fail(f"{block.where} installs packages or runs the test suite, which this test "
                    f"never does: mark it <!-- not-run: reason -->")
    suffix = "py" if block.kind == "python" else "sh"
    script = cwd / f"snippet_{block.line}.{suffix}"
    script.write_text(block.code, encoding="utf-8")
    if block.kind == "python":
        _run([sys.executable, script.name], cwd, block.where)
    else:
        _run(["bash", "-e", "-o", "pipefail", script.name], cwd, block.where)


def test_not_run_markers_give_a_reason_and_mark_code():
    marked = [block for block in ALL_BLOCKS if block.not_run is not None]
    assert [b.where for b in marked if not b.not_run] == [], "not-run markers without a reason"
    assert [b.where for b in marked if b.kind == "text"] == [], "not-run markers on plain text"
    for document in DOCUMENTS:
        lines = document.read_text(encoding="utf-8").splitlines()
        starts = {block.line for block in ALL_BLOCKS if block.document == document}
        for number, line in enumerate(lines, 1):
            if MARKER.match(line):
                following = next(n for n in range(number + 1, len(lines) + 2)
                                 if n > len(lines) or lines[n - 1].strip())
                assert following in starts or following + 1 in starts, (
                    f"{document.name}:{number}: a not-run marker with no code block after it")


def test_relative_links_point_into_the_repository():
    missing = []
    for document in DOCUMENTS:
        for match in LINK.finditer(document.read_text(encoding="utf-8")):
            target = match.group("target").split("#", 1)[0]
            external = re.match(r"^[a-z]+:", target)
            if target and not external and not (document.parent / target).exists():
                missing.append(f"{document.relative_to(REPO)}: {target}")
    assert missing == []


def test_extraction_rules():
    text = "\n".join([
        "Intro.", "", "```python", "import os", "```", "",
        "    soccer-marl demo", "", "A formula:", "", "    (p + z^2) / n", "",
        "* a list item", "  continued", "", "      import sys", "      print(sys.argv)", "",
        "<!-- not-run: trains for hours -->", "", "    python train.py", "",
        "```text", "output", "```", "", "```", "pip install x", "```",
    ])
    blocks = extract_blocks(REPO / "README.md", text)
    assert [(b.line, b.kind, b.not_run) for b in blocks] == [
        (4, "python", None), (7, "shell", None), (11, "text", None), (16, "python", None),
        (21, "shell", "trains for hours"), (24, "text", None), (28, "shell", None)]
    assert blocks[3].code == "import sys\nprint(sys.argv)\n"
    assert NEVER_RUN.search(blocks[-1].code)
