"""A scene in the browser: MuJoCo Studio's web viewer (``mujoco.studio``, MuJoCo >= 4.2) fed
by the project's own loop.

:class:`WebStream` starts the viewer on a host and port, and :meth:`WebStream.show` sends it
the simulation's state (time, joint positions and velocities) with a few overlay lines (score,
clock, the walk requests). The viewer gets a copy of the model and a mirror of the state: what
the browser does (pause, scrub the timeline, reset, drag a body) changes the mirror only, never
the game, which goes on from where it was. Its history records every state shown, so the
timeline scrubs back over the episode; while the browser holds it paused, :attr:`paused` says
so and the caller stops the clock.

The browser renders the scene itself from a WebAssembly client (``mujoco-studio-wasm``);
Python serves it over plain HTTP without authentication. So the default host is 127.0.0.1,
this machine only; ``host="0.0.0.0"`` (or ``"::"``) opens it to the network, with a warning.
A port already in use is refused before anything starts.
"""

from __future__ import annotations

import contextlib
import copy
import socket
import sys
import time
from collections.abc import Sequence
from typing import Any

import mujoco

from soccer_marl.web import DEFAULT_PORT, is_loopback, network_warning, viewer_binds
from soccer_marl.world.world import state_digest

#: Browsers that may watch beside the one in control.
SPECTATORS = 4
#: Seconds the viewer has to come up.
START_TIMEOUT_S = 30.0


class WebError(OSError):
    """The viewer cannot start (a port in use, a host it cannot bind, a missing package): an
    OSError, so that the command line reports it as one line, as it does a file it cannot
    write."""


def check_host(host: str) -> bool:
    """Whether ``host`` keeps the viewer on this machine (True: it binds 127.0.0.1) or opens it
    to the network (False); WebError for any other address (the viewer binds loopback or every
    interface)."""
    if viewer_binds(host):
        return is_loopback(host)
    raise WebError(f"host {host!r}: the viewer listens on 127.0.0.1 (this machine, the "
                   f"default) or on every interface (0.0.0.0 or ::), not on one address")


def check_port_free(port: int, host: str = "127.0.0.1") -> None:
    """WebError when ``port`` cannot be bound on ``host`` now (another server holds it)."""
    if not 0 < port < 65536:
        raise WebError(f"port must be in 1..65535, got {port}")
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the viewer binds
        try:
            s.bind((host, port))
        except OSError as exc:
            raise WebError(f"port {port} is in use on {host} ({exc.strerror}): choose "
                           f"another with --port") from None


#: The view the viewer opens on: a point this far (m) behind the field's centre on x (the
#: options panel covers the view's left), seen from 1.5 times the extent (m) at this elevation
#: and azimuth (degrees; 90: +x to the right).
VIEW = (-1.5, 8.0, -65.0, 90.0)


def frame_field(model: mujoco.MjModel) -> None:
    """Point ``model``'s free camera (the viewer's first view and its Align) at the field:
    its statistics and global view settings, which the physics never reads."""
    x, extent, elevation, azimuth = VIEW
    model.stat.center[:] = (x, 0.0, 0.0)
    model.stat.extent = extent
    model.vis.global_.elevation = elevation
    model.vis.global_.azimuth = azimuth


def _studio() -> Any:
    """The viewer's plugins (:mod:`soccer_marl.web.plugins`, which import ``mujoco.studio``),
    or WebError saying what to install."""
    try:
        from soccer_marl.web import plugins
    except ImportError as exc:
        raise WebError(f"watching in a browser needs MuJoCo Studio (mujoco >= 4.2 with "
                       f"mujoco-studio-wasm): pip install 'soccer-marl[web]' ({exc})") from None
    return plugins


class WebStream:
    """The web viewer of ``model`` on ``host``:``port``, fed by :meth:`show`; a context
    manager that closes it."""

    def __init__(self, model: mujoco.MjModel, *, host: str = "127.0.0.1",
                 port: int = DEFAULT_PORT, title: str = "soccer-marl") -> None:
        private = check_host(host)
        check_port_free(port, "127.0.0.1" if private else host)
        warning = network_warning("the viewer (anyone who reaches the port can take control)",
                                  host)
        if warning:
            print(warning, file=sys.stderr)
        plugins = _studio()
        self._lines = plugins.OverlayLines
        self.model = copy.deepcopy(model)  # the browser's edits never reach the game's
        frame_field(self.model)
        self.data = mujoco.MjData(self.model)
        self._probe, self._controls = plugins.Probe(), plugins.Controls()
        self._handle = plugins.launch(title, port, private, SPECTATORS,
                                      [plugins.Overlay(), self._probe, self._controls])
        try:
            self._wait_started()
            self._handle.set_model(self.model, data=self.data)
        except BaseException:
            self.close()
            raise
        self.host = "127.0.0.1" if private else host
        self.port = self._probe.port

    def _wait_started(self) -> None:
        deadline = time.monotonic() + START_TIMEOUT_S
        while not self._probe.ready.wait(0.05):
            try:
                running = self._handle.is_running()  # raises the viewer thread's error
            except RuntimeError as exc:
                raise WebError(f"the viewer did not start: {' '.join(str(exc).split())}") \
                    from None
            if not running:
                raise WebError("the viewer stopped while starting")
            if time.monotonic() > deadline:
                raise WebError(f"the viewer did not start in {START_TIMEOUT_S:g} s")

    @property
    def url(self) -> str:
        """Where a browser opens it."""
        return f"http://{self.host}:{self.port}/"

    @property
    def paused(self) -> bool:
        """Whether the browser in control holds the timeline paused."""
        return self._controls.paused

    @property
    def speed(self) -> float:
        """The browser's speed setting, a factor on real time (1: real time)."""
        return self._controls.speed

    @property
    def running(self) -> bool:
        """Whether the viewer still serves."""
        try:
            return bool(self._handle.is_running())
        except RuntimeError:
            return False

    def show(self, data: mujoco.MjData | None = None, lines: Sequence[str] = ()) -> None:
        """Send the viewer ``data``'s state (None: keep the one shown, e.g. while paused) and
        the overlay's ``lines``, and take in what the browser did."""
        if data is not None:
            mirror = self.data
            mirror.time = data.time
            mirror.qpos[:] = data.qpos
            mirror.qvel[:] = data.qvel
        self._handle.send_to_viewer(self._lines(lines=tuple(lines)))
        model, shown = self._handle.sync(self.model, self.data)
        if model is not self.model:  # a model dropped on the page: the game's stays
            self._handle.set_model(self.model, data=self.data)
        elif shown is not self.data:
            self.data = shown

    def streamed_digest(self, timeout: float = 5.0) -> str | None:
        """The state digest (:func:`soccer_marl.world.world.state_digest`) of the state the
        viewer holds, once it holds the one shown last (None if it does not within
        ``timeout`` seconds)."""
        want = state_digest(self.data)
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            got = self._probe.digest()
            if got == want:
                return got
            self._handle.sync(self.model, self.data)
            time.sleep(0.02)
        return self._probe.digest()

    def hold(self, lines: Sequence[str] = (), seconds: float | None = None) -> None:
        """Keep serving the state shown last (the browser may scrub back) for ``seconds``
        (None: until the viewer stops or the process is interrupted)."""
        end = None if seconds is None else time.monotonic() + seconds
        while self.running and (end is None or time.monotonic() < end):
            self.show(None, lines)
            time.sleep(1 / 30)

    def close(self) -> None:
        """Stop the viewer and free its port."""
        with contextlib.suppress(RuntimeError):  # it had failed: its error was reported
            self._handle.close()

    def __enter__(self) -> WebStream:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
