"""Policies that command a Nao's walking engine: the interface, built-in and learned policies.

``make_policy(spec)`` turns a name ("frozen", "scripted", "straight" or its alias "go-straight",
"random"), a name with a speed (``"go-straight=0.7"``: GoStraight at 0.7 m/s), a policy file
(an rsl-rl checkpoint, TorchScript or ONNX export: :func:`load_policy`) or an import path
``"package.module:factory"`` (a callable returning a policy) into a policy object.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path
from typing import Any

from policies.base import Frozen, GoStraight, Policy, RandomActions, is_policy
from policies.scripted import ScriptedConfig, ScriptedDribbler, load_scripted_config

BUILT_IN = ("frozen", "scripted", "straight", "go-straight", "random")
#: File names that make a spec a path even when the file is missing (so the error says so).
POLICY_SUFFIXES = (".pt", ".pth", ".jit", ".onnx")


def load_policy(path: str | os.PathLike, **kwargs: Any) -> Any:
    """A learned policy from a file (see :func:`policies.loading.load_policy`; torch is
    imported only when a policy is loaded)."""
    from policies.loading import load_policy as load

    return load(path, **kwargs)


def is_policy_path(spec: Any) -> bool:
    """Whether ``spec`` names a policy file rather than a built-in or ``module:factory``."""
    if isinstance(spec, os.PathLike):
        return True
    if not isinstance(spec, str) or spec in BUILT_IN:
        return False
    return ("/" in spec or os.sep in spec or Path(spec).suffix.lower() in POLICY_SUFFIXES
            or Path(spec).is_file())


def _go_straight(spec: str) -> GoStraight:
    name, _, speed = spec.partition("=")
    try:
        return GoStraight(float(speed)) if speed else GoStraight()
    except ValueError as exc:
        raise ValueError(f"{spec!r}: the speed after '{name}=' must be a number (m/s)") from exc


def make_policy(spec: Any, seed: int | None = None, task: str | None = None) -> Any:
    """A policy from a built-in name, a policy file (checked against ``task`` when given), a
    ``"module:factory"`` path, or a policy object (returned as it is). Unknown names raise
    ValueError; a missing policy file FileNotFoundError."""
    if is_policy_path(spec):
        return load_policy(spec, task=task, seed=seed)
    if not isinstance(spec, str):
        if not is_policy(spec):
            raise ValueError(f"{spec!r} is not a policy: it needs callable reset() and act()")
        return spec
    if spec == "frozen":
        return Frozen()
    if spec == "scripted":
        return ScriptedDribbler()
    if spec.partition("=")[0] in ("straight", "go-straight"):
        return _go_straight(spec)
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
    raise ValueError(f"unknown policy {spec!r}; use one of {list(BUILT_IN)}, a policy file "
                     f"(checkpoint, TorchScript or ONNX) or 'package.module:factory'")


__all__ = ["BUILT_IN", "Frozen", "GoStraight", "Policy", "RandomActions", "ScriptedConfig",
           "ScriptedDribbler", "is_policy", "is_policy_path", "load_policy",
           "load_scripted_config", "make_policy"]
