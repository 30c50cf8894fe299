"""``soccer-marl league serve``: the league page (:mod:`league.report`) over HTTP, and each
tournament match's replay in the browser viewer.

The page is written into a temporary folder and read into memory: the server answers only the
names in that whitelist (``/``, ``/index.html``, the figures), compared with the request's path
exactly as it came, undecoded, so that no path from a request reaches the disk (``/../``,
``%2e%2e``, backslashes and any other spelling get 404). ``GET /replay/<episode id>`` (with an
episode database) starts ``soccer-marl replay --db DB --episode ID --web`` on the viewer's port,
one at a time (a new request stops the previous one), and redirects the browser there once it
listens. It listens on 127.0.0.1 unless told otherwise, warning when the host opens it to the
network (plain HTTP, no authentication); stopped (Ctrl-C, SIGTERM), it closes its port and
stops the viewer it started.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Mapping
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import IO, Any
from urllib.parse import urlsplit

from soccer_marl import web

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8000
#: The port ``soccer-marl replay --web`` serves on unless told.
VIEWER_PORT = web.DEFAULT_PORT
#: Seconds a replay has to start listening.
START_TIMEOUT_S = 120.0
#: Seconds a stopped viewer has to end before it is killed.
STOP_TIMEOUT_S = 10.0
REPLAY_PATH = re.compile(r"/replay/([1-9][0-9]{0,17})")
CONTENT_TYPES = {".html": "text/html; charset=utf-8", ".png": "image/png"}
#: The page's own files and inline style only; no scripts, frames or forms.
SECURITY_HEADERS = {"Content-Security-Policy": "default-src 'none'; img-src 'self'; "
                                               "style-src 'unsafe-inline'",
                    "X-Content-Type-Options": "nosniff", "Referrer-Policy": "no-referrer",
                    "Cache-Control": "no-store"}


class ReplayError(RuntimeError):
    """A replay viewer that did not start (its error, or no port after the time allowed)."""


def network_warning(host: str) -> str | None:
    """The one-line warning for a host that opens the page to the network; None for loopback."""
    return web.network_warning("the league page (and its replays)", host)


def url(host: str, port: int) -> str:
    """``http://HOST:PORT/``, an IPv6 address in brackets."""
    return f"http://[{host}]:{port}/" if ":" in host else f"http://{host}:{port}/"


def served_files(report: Any) -> dict[str, bytes]:
    """The whitelist: each file of a written page (``league.report.Report``) by its path,
    ``/`` standing for the page."""
    from league.report import INDEX

    files = {f"/{name}": (report.out / name).read_bytes() for name in report.files}
    files["/"] = files[f"/{INDEX}"]
    return files


def replay_command(db: Path, episode: int, host: str, port: int) -> list[str]:
    """The command that serves an episode's replay in the browser viewer until stopped."""
    return [sys.executable, "-m", "soccer_marl.cli", "replay", "--db", str(db), "--episode",
            str(episode), "--web", "--port", str(port), "--host", host]


def _accepts(host: str, port: int) -> bool:
    """Whether a TCP connection to ``host:port`` is accepted now (a wildcard host: loopback)."""
    target = {"0.0.0.0": "127.0.0.1", "::": "::1", "": "127.0.0.1"}.get(host, host)
    try:
        with socket.create_connection((target, port), timeout=0.5):
            return True
    except OSError:
        return False


def _stop(process: subprocess.Popen) -> None:
    """End ``process`` and its process group (SIGTERM, then SIGKILL), and reap it."""
    for sig, wait in ((signal.SIGTERM, STOP_TIMEOUT_S), (signal.SIGKILL, None)):
        if process.poll() is not None:  # ended and reaped: its id may be another's now
            return
        with contextlib.suppress(ProcessLookupError):
            os.killpg(process.pid, sig)
        try:
            process.wait(wait)
            return
        except subprocess.TimeoutExpired:
            continue


def _last_line(output: IO[bytes]) -> str:
    """The last line a process wrote to ``output``."""
    output.seek(0)
    lines = output.read().decode(errors="replace").strip().splitlines()
    return lines[-1] if lines else "no output"


class ReplayLauncher:
    """The replay viewer, one episode at a time, on ``host:port``: :meth:`start` stops the one
    running and starts the next; :meth:`close` stops it for good."""

    def __init__(self, db: Path, host: str, port: int,
                 timeout: float = START_TIMEOUT_S) -> None:
        self.db, self.host, self.port, self.timeout = Path(db).resolve(), host, port, timeout
        self._lock = threading.Lock()
        self._process: subprocess.Popen | None = None
        self._output: IO[bytes] | None = None
        self._closed = False

    def start(self, episode: int) -> None:
        """Serve ``episode``'s replay; returns once the viewer listens. ReplayError when it
        ends first (with its last output), takes too long, or the port is someone else's."""
        with self._lock:
            if self._closed:
                raise ReplayError("the server is stopping")
            self._stop_current()
            if _accepts(self.host, self.port):
                raise ReplayError(f"port {self.port} (--viewer-port) is in use by another "
                                  f"server; choose another")
            output = tempfile.TemporaryFile()  # noqa: SIM115 - closed with the viewer
            process = subprocess.Popen(replay_command(self.db, episode, self.host, self.port),
                                       stdin=subprocess.DEVNULL, stdout=output,
                                       stderr=subprocess.STDOUT, start_new_session=True)
            self._process, self._output = process, output
        self._wait(process, output, episode)

    def _wait(self, process: subprocess.Popen, output: IO[bytes], episode: int) -> None:
        deadline = time.monotonic() + self.timeout
        while True:
            with self._lock:  # a newer request may have stopped it meanwhile
                if process is not self._process:
                    raise ReplayError(f"the replay of episode {episode} was stopped for "
                                      f"another one")
                if process.poll() is not None:
                    raise ReplayError(f"the replay of episode {episode} ended (exit "
                                      f"{process.returncode}): {_last_line(output)}")
                if time.monotonic() > deadline:
                    self._stop_current()
                    raise ReplayError(f"the replay of episode {episode} did not listen on "
                                      f"port {self.port} within {self.timeout:g} s")
            if _accepts(self.host, self.port):
                return
            time.sleep(0.1)

    def _stop_current(self) -> None:
        if self._process is not None:
            _stop(self._process)
        if self._output is not None:
            self._output.close()
        self._process = self._output = None

    def stop(self) -> None:
        """Stop the viewer running, if any."""
        with self._lock:
            self._stop_current()

    def close(self) -> None:
        """Stop the viewer and start no other."""
        with self._lock:
            self._closed = True
            self._stop_current()

    @property
    def process(self) -> subprocess.Popen | None:
        """The viewer's process, None when none runs."""
        return self._process


class PageHandler(BaseHTTPRequestHandler):
    """GET and HEAD of the whitelisted files and of ``/replay/<episode id>``."""

    server: LeagueServer
    server_version = "soccer-marl"
    sys_version = ""

    def do_GET(self) -> None:
        self._answer_request(body=True)

    def do_HEAD(self) -> None:
        self._answer_request(body=False)

    def _answer_request(self, body: bool) -> None:
        path = self.path.split("?", 1)[0]  # as it came: never decoded, never a file name
        content = self.server.files.get(path)
        if content is not None:
            kind = CONTENT_TYPES.get(Path(path).suffix, CONTENT_TYPES[".html"])
            self._answer(200, content, kind, body)
            return
        replay = REPLAY_PATH.fullmatch(path)
        if replay and self.server.launcher is not None \
                and int(replay.group(1)) in self.server.episodes:
            if body:  # GET starts the viewer; HEAD does not
                self._replay(int(replay.group(1)))
            else:
                self._answer(405, b"", "text/plain; charset=utf-8", body)
            return
        self._answer(404, b"not found\n", "text/plain; charset=utf-8", body)

    def _replay(self, episode: int) -> None:
        launcher = self.server.launcher
        assert launcher is not None
        try:
            launcher.start(episode)
        except ReplayError as exc:
            self._answer(500, f"{exc}\n".encode(), "text/plain; charset=utf-8", True)
            return
        self.send_response(303)
        self.send_header("Location", url(self._viewer_host(launcher.host), launcher.port))
        self.send_header("Content-Length", "0")
        self.end_headers()

    def _viewer_host(self, host: str) -> str:
        """The viewer's host for the browser: ``host``, or for a wildcard the host the browser
        reached this server by."""
        if host not in web.EVERYWHERE:
            return host
        try:
            return urlsplit("//" + self.headers.get("Host", "")).hostname or DEFAULT_HOST
        except ValueError:
            return DEFAULT_HOST

    def _answer(self, code: int, content: bytes, kind: str, body: bool) -> None:
        self.send_response(code)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(content)))
        for name, value in SECURITY_HEADERS.items():
            self.send_header(name, value)
        self.end_headers()
        if body:
            self.wfile.write(content)

    def log_message(self, format: str, *args: Any) -> None:
        """Quiet: no line per request."""


class LeagueServer(ThreadingHTTPServer):
    """The page's server, bound at once (a port in use fails here) and listening from
    :meth:`open` on."""

    daemon_threads = True

    def __init__(self, host: str, port: int) -> None:
        self.address_family = socket.AF_INET6 if ":" in host else socket.AF_INET
        self.files: Mapping[str, bytes] = {}
        self.episodes: frozenset[int] = frozenset()
        self.launcher: ReplayLauncher | None = None
        super().__init__((host, port), PageHandler, bind_and_activate=False)
        try:
            self.server_bind()
        except OSError as exc:
            self.socket.close()
            if exc.errno == errno.EADDRINUSE:
                raise OSError(f"port {port} on {host} is in use (another server listens "
                              f"there); choose another with --port") from None
            raise OSError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None

    def open(self, files: Mapping[str, bytes], launcher: ReplayLauncher | None = None,
             episodes: frozenset[int] = frozenset()) -> None:
        """Serve ``files`` (path -> bytes) and the replays of ``episodes``; listen."""
        self.files, self.launcher, self.episodes = dict(files), launcher, episodes
        self.server_activate()

    def handle_error(self, request: Any, client_address: Any) -> None:
        """A browser that went away is no error; anything else is printed."""
        if not isinstance(sys.exc_info()[1], ConnectionError):
            super().handle_error(request, client_address)

    def server_close(self) -> None:
        """Close the port and stop the replay viewer."""
        super().server_close()
        if self.launcher is not None:
            self.launcher.close()


def serve(registry: str | Path, config: Any, db: str | Path | None = None,
          host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, viewer_port: int = VIEWER_PORT,
          limit: int | None = None) -> None:
    """Serve the league page of ``registry`` (``config``: a ``league.config.LeagueConfig``) on
    ``host:port`` until interrupted; with ``db`` its tournament matches' replays on
    ``viewer_port``. OSError or ValueError (one line) for a port that cannot be used."""
    from league.report import MATCH_LIMIT, write_report

    if db is not None and viewer_port == port:
        raise ValueError(f"--viewer-port {viewer_port} is the page's --port; choose another")
    if db is not None and not web.viewer_binds(host):
        raise ValueError(f"--host {host} with --db: the replay viewer listens on 127.0.0.1 or "
                         f"on every interface (0.0.0.0 or ::), not on one address; serve the "
                         f"page without --db, or choose one of those")
    server = LeagueServer(host, port)
    try:
        with tempfile.TemporaryDirectory(prefix="soccer-marl-league-") as tmp:
            report = write_report(registry, config, tmp, db, limit or MATCH_LIMIT)
            files = served_files(report)
        launcher = None if db is None else ReplayLauncher(Path(db), host, viewer_port)
        server.open(files, launcher, frozenset(report.episodes.values()))
        warning = network_warning(host)
        if warning:
            print(warning, file=sys.stderr, flush=True)
        print(f"serving the league page of {registry} at {url(host, port)} (Ctrl-C stops it)",
              flush=True)
        server.serve_forever()
    finally:
        server.server_close()
