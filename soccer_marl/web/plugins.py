"""The web viewer's plugins (MuJoCo Studio's ``ViewerPlugin`` and ``SimPlugin``): the overlay,
the probe of the viewer's address and state, and the browser's pause and speed for the
caller's loop. Imported only when a viewer starts (:class:`soccer_marl.web.studio.WebStream`):
it needs ``mujoco.studio``.

No ``from __future__ import annotations`` here: Studio finds each handler's message type from
its annotation, which must be the class itself."""

import dataclasses
import threading
from collections.abc import Sequence
from typing import Any

from mujoco.studio import launch_web, messages, plugin, sim, sim_history, viewer_protocol
from mujoco.studio.app import plugins as app
from mujoco.studio.dear_imgui import dear_imgui as imgui
from mujoco.studio.web import web_server

from soccer_marl.world.world import state_digest

_PANEL_FLAGS = (imgui.WindowFlags.NoDecoration, imgui.WindowFlags.AlwaysAutoResize,
                imgui.WindowFlags.NoSavedSettings, imgui.WindowFlags.NoFocusOnAppearing,
                imgui.WindowFlags.NoNav, imgui.WindowFlags.NoInputs)


@dataclasses.dataclass(frozen=True)
class OverlayLines(messages.Snapshot):
    """The overlay's text, one string per line (the latest replaces the one before)."""

    lines: tuple = ()


class Overlay(plugin.ViewerPlugin):
    """A small text panel at the bottom right of the browser in control."""

    def __init__(self) -> None:
        self.lines: tuple = ()

    @messages.handler
    def on_lines(self, snapshot: OverlayLines) -> None:
        self.lines = snapshot.lines

    @messages.handler
    def on_build_gui(self, _: messages.BuildGuiEvent) -> None:
        if not self.lines:
            return
        size = imgui.GetIO().DisplaySize
        imgui.SetNextWindowPos(imgui.Vec2(size.x - 10, size.y - 40), imgui.Cond.Always,
                               imgui.Vec2(1, 1))
        imgui.SetNextWindowBgAlpha(0.7)
        flags = 0
        for flag in _PANEL_FLAGS:  # Studio's enums do not combine with |
            flags |= int(flag)
        imgui.Begin("##soccer-marl", None, flags)
        for line in self.lines:
            imgui.TextUnformatted(str(line))
        imgui.End()


class Probe(plugin.ViewerPlugin):
    """The viewer's address once bound, and the digest of the state it holds (what the browser
    is sent next)."""

    def __init__(self) -> None:
        self.ready = threading.Event()
        self.host = ""
        self.port = 0
        self._lock = threading.Lock()
        self._digest = None

    @messages.handler
    def on_init(self, event: viewer_protocol.ViewerInitEvent) -> None:
        self.host, self.port = event.viewer.host, event.viewer.port
        self.ready.set()

    @messages.handler
    def on_state(self, _: messages.StateSnapshot) -> None:
        digest = state_digest(self.viewer.data)
        with self._lock:
            self._digest = digest

    def digest(self) -> Any:
        """The digest of the state the viewer holds (None before the first)."""
        with self._lock:
            return self._digest


class Controls(plugin.SimPlugin):
    """The browser's pause and speed, read by the caller's loop (it steps nothing itself)."""

    def __init__(self) -> None:
        self.step_control = sim.StepControl()

    @property
    def paused(self) -> bool:
        return self.step_control.get_pause_state() != sim.PauseState.UNPAUSED

    @property
    def speed(self) -> float:
        """A factor on real time (Studio's setting is a percentage)."""
        return float(self.step_control.get_speed()) / 100.0

    @messages.handler
    def on_step_control(self, snapshot: messages.StepControlSnapshot) -> None:
        self.step_control.set_pause_state(snapshot.pause_state)
        self.step_control.set_speed(snapshot.speed)

    @messages.handler
    def on_pause(self, event: messages.RequestPauseEvent) -> bool:
        with self.handle.send_if_changes(
                lambda: messages.StepControlSnapshot.from_step_control(self.step_control)):
            self.step_control.set_pause_state(event.pause_state)
        return True


#: Where a request for a path outside the served files is sent: a name no served folder holds.
OUTSIDE = "/.outside-the-served-files"


def _inside(raw_path: str, normalize: Any = web_server._normalize_request_path) -> str:
    """Studio's request path, or :data:`OUTSIDE` when it has a ``..`` segment (Studio answers
    those 403; every other path it cannot serve gets 404, so now these do too)."""
    path = normalize(raw_path)
    return OUTSIDE if ".." in path.split("?", 1)[0].split("/") else path


def guard_paths() -> None:
    """Answer every path outside the served files with 404, as the project's own pages do:
    Studio's server takes its request paths from ``web_server._normalize_request_path``, which
    this wraps once (idempotent)."""
    if getattr(web_server._normalize_request_path, "__wrapped_by_soccer_marl__", False):
        return
    original = web_server._normalize_request_path

    def normalize(raw_path: str) -> str:
        return _inside(raw_path, original)

    normalize.__wrapped_by_soccer_marl__ = True
    web_server._normalize_request_path = normalize


def launch(title: str, port: int, private: bool, spectators: int,
           extra: Sequence[Any]) -> Any:
    """Studio's web viewer (its menus, options and timeline) with ``extra`` plugins and the
    history that records every state shown; its handle, the viewer starting in a thread.
    Paths outside its files get 404 (:func:`guard_paths`)."""
    guard_paths()
    config = viewer_protocol.ViewerConfig(title=title, http_port=port, private=private,
                                          max_spectators=spectators)
    plugins = [app.App(app.Config(show_options=True, show_inspector=False)), *extra,
               sim_history.SimHistory()]
    return launch_web.launch(config, plugins=plugins)
