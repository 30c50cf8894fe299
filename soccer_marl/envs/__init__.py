"""The environments: PettingZoo parallel and AEC forms, the Gymnasium single-agent view.

Submodules load on first use (``soccer_marl.envs.registration`` is imported by ``import
soccer_marl`` and must stay light).
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY = {"SoccerEnv": "parallel_env", "env": "parallel_env",
         "raw_env": "parallel_env", "SingleAgentEnv": "single_agent", "IDS": "registration",
         "register_envs": "registration", "OUTCOMES": "infos", "outcome_code": "infos",
         "outcome_name": "infos", "reward_terms": "infos"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f"soccer_marl.envs.{_LAZY[name]}"), name)
    raise AttributeError(f"module 'soccer_marl.envs' has no attribute {name!r}")


__all__ = sorted(_LAZY)
