"""soccer_marl: RoboCup 3D Nao soccer behaviours with deep RL on MuJoCo.

``soccer_marl.parallel_env(task="racing" | "dribble", ...)`` makes a PettingZoo parallel
environment, ``soccer_marl.env(...)`` its AEC form, ``soccer_marl.SingleAgentEnv(...)`` a
Gymnasium view of the learner. Importing the package registers ``SoccerMarl/Racing-v0`` and
``SoccerMarl/Dribble-v0`` with PettingZoo and Gymnasium; the environments themselves (and MuJoCo)
load on first use.
"""

from __future__ import annotations

import ctypes.util
import os
import sys
from importlib import metadata
from typing import Any

try:
    __version__: str = metadata.version("soccer-marl")
except metadata.PackageNotFoundError:  # run from a source tree that is not installed
    __version__ = "0+unknown"


def _default_gl() -> None:
    """On a Linux machine without a display, pick a headless OpenGL backend for MuJoCo's
    offscreen rendering unless MUJOCO_GL is already set (it must be set before MuJoCo loads)."""
    if (sys.platform.startswith("linux") and "MUJOCO_GL" not in os.environ
            and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))):
        if ctypes.util.find_library("EGL"):
            os.environ["MUJOCO_GL"] = "egl"
        elif ctypes.util.find_library("OSMesa"):
            os.environ["MUJOCO_GL"] = "osmesa"


_default_gl()


def parallel_env(task: str = "dribble", opponent: Any = None, curriculum: Any = None,
                 render_mode: str | None = None, **config: Any) -> Any:
    """A PettingZoo parallel environment of ``task`` (``soccer_marl.envs.parallel_env``)."""
    from soccer_marl.envs.parallel_env import parallel_env as make

    return make(task=task, opponent=opponent, curriculum=curriculum, render_mode=render_mode,
                **config)


def env(task: str = "dribble", opponent: Any = None, curriculum: Any = None,
        render_mode: str | None = None, **config: Any) -> Any:
    """The AEC form of :func:`parallel_env`."""
    from soccer_marl.envs.parallel_env import env as make

    return make(task=task, opponent=opponent, curriculum=curriculum, render_mode=render_mode,
                **config)


_LAZY = {"raw_env": "soccer_marl.envs.parallel_env", "SoccerEnv": "soccer_marl.envs.parallel_env",
         "SingleAgentEnv": "soccer_marl.envs.single_agent", "Curriculum": "soccer_marl.curriculum",
         "PhysicsInstabilityError": "soccer_marl.world.world",
         "OUTCOMES": "soccer_marl.envs.infos", "outcome_name": "soccer_marl.envs.infos",
         "outcome_code": "soccer_marl.envs.infos", "reward_terms": "soccer_marl.envs.infos"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'soccer_marl' has no attribute {name!r}")


def _register() -> None:
    from soccer_marl.envs.registration import register_envs

    register_envs()


_register()

__all__ = ["OUTCOMES", "Curriculum", "PhysicsInstabilityError", "SingleAgentEnv", "SoccerEnv",
           "__version__", "env", "outcome_code", "outcome_name", "parallel_env", "raw_env",
           "reward_terms"]
