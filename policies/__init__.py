"""Policies that command a Nao's walking engine: the interface, built-in and learned policies.

``make_policy(spec)`` turns a name ("frozen", "scripted", "straight", "random") or an import
path ``"package.module:factory"`` (a callable returning a policy) into a policy object.
"""

from __future__ import annotations

import importlib
from typing import Any

from policies.base import Frozen, GoStraight, Policy, RandomActions, is_policy
from policies.scripted import ScriptedConfig, ScriptedDribbler, load_scripted_config

BUILT_IN = ("frozen", "scripted", "straight", "random")


def make_policy(spec: Any, seed: int | None = None) -> Any:
    """A policy from a built-in name, a ``"module:factory"`` path, or a policy object (returned
    as it is). Unknown names raise ValueError."""
    if not isinstance(spec, str):
        if not is_policy(spec):
            raise ValueError(f"{spec!r} is not a policy: it needs callable reset() and act()")
        return spec
    if spec == "frozen":
        return Frozen()
    if spec == "scripted":
        return ScriptedDribbler()
    if spec == "straight":
        return GoStraight()
    if spec == "random":
        return RandomActions(seed)
    if ":" in spec:
        module, _, attr = spec.partition(":")
        try:
            factory = getattr(importlib.import_module(module), attr)
        except (ImportError, AttributeError) as exc:
            raise ValueError(f"cannot load policy {spec!r}: {exc}") from exc
        policy = factory()
        if not is_policy(policy):
            raise ValueError(f"{spec!r} did not return a policy (reset() and act())")
        return policy
    raise ValueError(f"unknown policy {spec!r}; use one of {list(BUILT_IN)} or "
                     f"'package.module:factory'")


__all__ = ["BUILT_IN", "Frozen", "GoStraight", "Policy", "RandomActions", "ScriptedConfig",
           "ScriptedDribbler", "is_policy", "load_scripted_config", "make_policy"]
