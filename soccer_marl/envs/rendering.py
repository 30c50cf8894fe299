"""Rendering: offscreen RGB frames and the interactive MuJoCo viewer, with a follow camera.

``rgb_array`` renders through :class:`mujoco.Renderer`; on a machine without a screen set
``MUJOCO_GL=egl`` (or ``osmesa``) before MuJoCo is imported (``import soccer_marl`` picks one
when the variable is unset and no display exists). ``human`` opens
``mujoco.viewer.launch_passive`` and needs a display. The camera looks at the task's focus (the
centroid of the robots and the ball) from a fixed distance, elevation and azimuth.
"""

from __future__ import annotations

import os
import sys
import time

import mujoco
import numpy as np

from soccer_marl.tasks.base import RenderConfig

RENDER_MODES = ("human", "rgb_array")
#: Height (m) of the point the camera looks at: about a Nao's hip.
FOCUS_HEIGHT = 0.25


def display_available() -> bool:
    """Whether an interactive window can be opened here."""
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def available_render_modes() -> list[str]:
    """The render modes that can work on this machine ("human" only with a display)."""
    return [m for m in RENDER_MODES if m != "human" or display_available()]


def follow_camera(config: RenderConfig) -> mujoco.MjvCamera:
    """A free camera at the configured distance, elevation and azimuth."""
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance = config.distance
    cam.elevation = config.elevation
    cam.azimuth = config.azimuth
    return cam


class OffscreenRenderer:
    """uint8 (height, width, 3) frames of the scene, the camera following ``focus``."""

    def __init__(self, model: mujoco.MjModel, config: RenderConfig) -> None:
        try:
            self._renderer = mujoco.Renderer(model, config.height, config.width)
        except Exception as exc:  # the GL backend's own errors vary by platform
            raise RuntimeError(
                f"offscreen rendering failed ({exc}); on a machine without a screen set "
                f"MUJOCO_GL=egl or MUJOCO_GL=osmesa before MuJoCo is imported") from exc
        self.camera = follow_camera(config)

    def render(self, data: mujoco.MjData, focus: tuple[float, float]) -> np.ndarray:
        self.camera.lookat[:] = (focus[0], focus[1], FOCUS_HEIGHT)
        self._renderer.update_scene(data, camera=self.camera)
        return self._renderer.render()

    def close(self) -> None:
        self._renderer.close()


class HumanViewer:
    """The passive MuJoCo viewer, synced once per render call and paced to ``fps``."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, config: RenderConfig,
                 fps: float) -> None:
        if not display_available():
            raise RuntimeError("render_mode='human' needs a display (none found: DISPLAY and "
                               "WAYLAND_DISPLAY are unset); use render_mode='rgb_array'")
        import mujoco.viewer

        self._viewer = mujoco.viewer.launch_passive(model, data, show_left_ui=False,
                                                    show_right_ui=False)
        cam = self._viewer.cam
        cam.distance, cam.elevation, cam.azimuth = (config.distance, config.elevation,
                                                    config.azimuth)
        self._period = 1.0 / fps
        self._next = time.perf_counter()

    def render(self, data: mujoco.MjData, focus: tuple[float, float]) -> None:
        if not self._viewer.is_running():
            return
        with self._viewer.lock():
            self._viewer.cam.lookat[:] = (focus[0], focus[1], FOCUS_HEIGHT)
        self._viewer.sync()
        self._next += self._period
        delay = self._next - time.perf_counter()
        if delay > 0:
            time.sleep(delay)
        else:
            self._next = time.perf_counter()

    def close(self) -> None:
        self._viewer.close()
