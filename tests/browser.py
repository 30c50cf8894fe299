"""A real browser for the tests of what is watched in one: Debian's Chromium, headless, driven
by Playwright (its Python package; no browser of its own downloaded), in a fresh profile whose
files stay in the test's folder.

Without Chromium or Playwright the tests that need them fail in CI (``.ci/run`` installs both
and sets ``SOCCER_MARL_BROWSER=required``: a skip there would hide a viewer that no longer
renders); elsewhere they skip, naming what to install."""

from __future__ import annotations

import io
import os
import shutil
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
#: The flags a closed network and a root user need (no sandbox, no background connections);
#: WebGL through SwiftShader, the software renderer.
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
VIEWPORT = {"width": 800, "height": 500}


def require_browser() -> None:
    """Fail in CI, skip elsewhere, naming what is missing."""
    missing = []
    if not Path(CHROMIUM).is_file():
        missing.append("Chromium (apt-get install chromium)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        missing.append("Playwright (pip install -e '.[test]')")
    if missing:
        message = f"the browser tests need {' and '.join(missing)}"
        if os.environ.get("SOCCER_MARL_BROWSER") == "required":
            raise AssertionError(message)
        import pytest

        pytest.skip(message)


def free_port() -> int:
    """A loopback port free now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def bound_addresses(port: int) -> set[str]:
    """The local addresses that listen on ``port`` (Linux's /proc/net/tcp and tcp6): e.g.
    ``{"127.0.0.1"}``, ``{"0.0.0.0"}`` or ``{"::"}``; empty when nothing listens."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            rows = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for row in rows:
            cols = row.split()
            address, _, hex_port = cols[1].rpartition(":")
            if cols[3] == "0A" and int(hex_port, 16) == port:
                raw = bytes.fromhex(address)
                if len(raw) == 4:
                    found.add(socket.inet_ntop(socket.AF_INET, raw[::-1]))
                else:  # four little-endian 32-bit words
                    words = b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4))
                    found.add(socket.inet_ntop(socket.AF_INET6, words))
    return found


def listening(port: int) -> bool:
    """Whether any socket listens on ``port``."""
    return bool(bound_addresses(port))


def wait_for_port(port: int, process: subprocess.Popen | None = None,
                  timeout: float = 120.0) -> None:
    """Wait until something listens on ``port`` (AssertionError with the process's output
    when it ends first or the time runs out)."""
    deadline = time.monotonic() + timeout
    while not listening(port):
        if process is not None and process.poll() is not None:
            out = process.stdout.read() if process.stdout else ""
            raise AssertionError(f"the server ended (exit {process.returncode}): {out}")
        if time.monotonic() > deadline:
            raise AssertionError(f"nothing listens on port {port} after {timeout:g} s")
        time.sleep(0.1)


def http_get(port: int, path: str) -> tuple[int, dict[str, str], bytes]:
    """GET ``path`` sent exactly as given (no client normalising it): status, headers, body."""
    with socket.create_connection(("127.0.0.1", port), timeout=30) as s:
        s.sendall(f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n"
                  .encode("latin-1"))
        data = b""
        while chunk := s.recv(65536):
            data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    headers = dict(line.split(": ", 1) for line in lines[1:])
    return int(lines[0].split()[1]), {k.lower(): v for k, v in headers.items()}, body


def start(argv: list[str], home: Path) -> subprocess.Popen:
    """``soccer-marl ARGV`` in a process group of its own, its settings files under ``home``."""
    env = {**os.environ, "HOME": str(home), "XDG_CONFIG_HOME": str(home / ".config"),
           "XDG_CACHE_HOME": str(home / ".cache"), "PYTHONUNBUFFERED": "1"}
    return subprocess.Popen([sys.executable, "-m", "soccer_marl.cli", *argv], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            start_new_session=True)


@contextmanager
def browser_page(home: Path) -> Iterator[Any]:
    """A Playwright page of headless Chromium in a fresh profile under ``home``; its console
    lines collect in ``page.console_lines``."""
    require_browser()
    from playwright.sync_api import sync_playwright

    env = {**os.environ, "HOME": str(home), "XDG_CONFIG_HOME": str(home / ".config"),
           "XDG_CACHE_HOME": str(home / ".cache")}
    profile = home / "chromium-profile"
    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(profile), executable_path=CHROMIUM, headless=True, args=ARGS, env=env,
            viewport=VIEWPORT)
        try:
            page = context.pages[0] if context.pages else context.new_page()
            page.console_lines = []
            page.on("console", lambda m: page.console_lines.append(m.text))
            yield page
        finally:
            context.close()


def image(png: bytes) -> np.ndarray:
    """A screenshot as an RGB array (int)."""
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def colour_shares(rgb: np.ndarray) -> dict[str, float]:
    """The shares of the pixels that are clearly green, red and blue."""
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return {"green": float(((g > 80) & (g > r + 30) & (g > b + 30)).mean()),
            "red": float(((r > 90) & (r > g + 60) & (r > b + 60)).mean()),
            "blue": float(((b > 90) & (b > r + 50) & (b > g + 30)).mean())}


def rendered(page: Any, timeout: float = 180.0) -> np.ndarray:
    """Wait until the MuJoCo viewer's client has loaded its model and painted the field
    (a tenth of the page green); the screenshot then."""
    deadline = time.monotonic() + timeout
    while not any("[model] downloaded" in line for line in page.console_lines):
        if time.monotonic() > deadline:
            raise AssertionError(f"the viewer's client never loaded its model; console: "
                                 f"{page.console_lines[-10:]}")
        page.wait_for_timeout(200)
    while True:
        shot = image(page.screenshot())
        if colour_shares(shot)["green"] > 0.1:
            return shot
        if time.monotonic() > deadline:
            raise AssertionError(f"the viewer never painted the field: {colour_shares(shot)}")
        page.wait_for_timeout(300)
