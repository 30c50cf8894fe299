"""Policies that command a Nao's walking engine: the interface, built-in and learned policies,
and the one registry that turns a name into a policy.

``make_policy(spec)`` serves the environment's opponents, the command line and the tournament.
A spec is

* a registered name (:func:`policy_names`): the built-ins "frozen", "scripted", "blocker",
  "pursuer", "guard", "straight" (alias "go-straight"), "random", and any name added with
  :func:`register_policy`;
  ``"name=value"`` passes ``value`` to the factory (``"go-straight=0.7"``: GoStraight at 0.7 m/s);
* a policy file (an rsl-rl checkpoint, TorchScript or ONNX export: :func:`load_policy`), its
  mean action; ``"sampled=FILE"`` samples from the file's Gaussian instead (seeded by ``seed``);
* an import path ``"package.module:factory"`` (a callable returning a policy);
* a policy object, returned as it is.

A factory is called with those of ``seed``, ``task`` and ``arg`` (the text after ``=``) that its
signature accepts. Registrations live in the process that makes them: for a tournament with
worker processes, register at the top level of a module the workers import (a script's own
top level is re-run by spawned workers) or use the import path.
"""

from __future__ import annotations

import difflib
import hashlib
import importlib
import inspect
import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from policies.base import Frozen, GoStraight, Policy, RandomActions, is_policy
from policies.blocker import Blocker, BlockerConfig
from policies.game_player import PlayerConfig, ScriptedPlayer, striker
from policies.guard import GoalLineGuard
from policies.keeper import Keeper, KeeperConfig
from policies.pursuer import Pursuer
from policies.residual import Residual
from policies.scripted import ScriptedConfig, ScriptedDribbler, load_scripted_config
from policies.shipped import SHIPPED, shipped_file
from soccer_marl.tasks import TASK_NAMES

#: The tasks a policy can play: those whose observation it reads.
TASKS = TASK_NAMES
#: The registered name of a policy file played by sampling (``"sampled=FILE"``).
SAMPLED = "sampled"
#: File names that make a spec a path even when the file is missing (so the error says so).
POLICY_SUFFIXES = (".pt", ".pth", ".jit", ".onnx", ".zip")


@dataclass(frozen=True)
class PolicyEntry:
    """A registered policy name: its factory and what it is for."""

    name: str
    factory: Callable[..., Any]
    tasks: tuple[str, ...]  # the tasks it plays
    description: str
    built_in: bool


_REGISTRY: dict[str, PolicyEntry] = {}


def _check_name(name: Any) -> None:
    if not isinstance(name, str) or not name or name != name.strip():
        raise ValueError(f"a policy name must be a non-empty string without surrounding "
                         f"spaces, got {name!r}")
    bad = [ch for ch in ":=/\\" if ch in name]
    if bad or os.sep in name or Path(name).suffix.lower() in POLICY_SUFFIXES:
        raise ValueError(f"policy name {name!r} would read as a path, an import path or a "
                         f"'name=value' spec; leave out ':', '=', '/', '\\' and file suffixes")


def _register(name: str, factory: Callable[..., Any], tasks: tuple[str, ...],
              description: str, built_in: bool, replace: bool) -> None:
    _check_name(name)
    if not callable(factory):
        raise ValueError(f"the factory of policy {name!r} is not callable: {factory!r}")
    unknown = [t for t in tasks if t not in TASKS]
    if unknown or not tasks:
        raise ValueError(f"policy {name!r}: tasks must be some of {list(TASKS)}, got "
                         f"{list(tasks)}")
    old = _REGISTRY.get(name)
    if old is not None and old.built_in:
        raise ValueError(f"policy {name!r} is a built-in and cannot be replaced; choose another "
                         f"name")
    if old is not None and not replace:
        raise ValueError(f"policy {name!r} is already registered; pass replace=True to "
                         f"replace it")
    _REGISTRY[name] = PolicyEntry(name, factory, tuple(tasks), description, built_in)


def register_policy(name: str, factory: Callable[..., Any], *,
                    tasks: tuple[str, ...] = TASKS, description: str = "",
                    replace: bool = False) -> None:
    """Make ``make_policy(name)`` return ``factory(...)`` (called with those of ``seed``,
    ``task`` and ``arg`` its signature takes). ``tasks``: the tasks whose observation it reads.
    A built-in name, or a taken one without ``replace=True``, raises ValueError."""
    _register(name, factory, tuple(tasks), description, False, replace)


def policy_names() -> tuple[str, ...]:
    """Every registered name, built-ins first, in the order they were registered."""
    return tuple(_REGISTRY)


def policy_entry(name: str) -> PolicyEntry:
    """The registration of ``name`` (``"name=value"`` specs: of ``name``); an unknown name
    raises ValueError listing the known ones, with the closest as a suggestion."""
    entry = _REGISTRY.get(name.partition("=")[0])
    if entry is None:
        raise ValueError(_unknown(name))
    return entry


def _unknown(spec: str) -> str:
    close = difflib.get_close_matches(spec.partition("=")[0], _REGISTRY, n=1, cutoff=0.6)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return (f"unknown policy {spec!r}{hint}; use a registered name ({', '.join(_REGISTRY)}), "
            f"a policy file (checkpoint, TorchScript or ONNX) or 'package.module:factory'")


def load_policy(path: str | os.PathLike, **kwargs: Any) -> Any:
    """A learned policy from a file (see :func:`policies.loading.load_policy`; torch is
    imported only when a policy is loaded); a residual learner's network (its metadata names
    an ``action_base``) as a :class:`~policies.residual.Residual` on that base."""
    from policies.loading import PolicyFileError
    from policies.loading import load_policy as load

    network = load(path, **kwargs)
    spec = network.metadata.get("action_base")
    if spec is None:
        return network
    task = kwargs.get("task") or network.metadata.get("task")
    try:
        base = make_policy(spec, seed=kwargs.get("seed"), task=task)
    except ValueError as exc:
        raise PolicyFileError(f"{path}: its action_base {spec!r} is not a policy here: "
                              f"{exc}") from None
    if task == "game":  # the game's actions: a walk and a kick, both corrections
        from soccer_marl.skills.kick import KickSkill

        return Residual(base, network, skill=KickSkill())
    return Residual(base, network)


def is_policy_path(spec: Any) -> bool:
    """Whether ``spec`` names a policy file rather than a registered name or
    ``module:factory``."""
    if isinstance(spec, os.PathLike):
        return True
    if (not isinstance(spec, str) or spec.partition("=")[0] in _REGISTRY
            or spec.startswith(SAMPLED + "=")):
        return False
    return ("/" in spec or os.sep in spec or Path(spec).suffix.lower() in POLICY_SUFFIXES
            or Path(spec).is_file())


def spec_file(spec: Any) -> str | None:
    """The policy file ``spec`` loads (a path, or the file of ``"sampled=FILE"``), else None."""
    if isinstance(spec, str) and spec.startswith(SAMPLED + "="):
        return spec[len(SAMPLED) + 1:]
    return os.fspath(spec) if is_policy_path(spec) else None


def file_sha256(path: str | os.PathLike) -> str:
    """The sha256 of a file's bytes, in hex (what tells two versions of a policy file apart)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _call(factory: Callable[..., Any], spec: str, **keywords: Any) -> Any:
    """``factory`` called with the keywords its signature takes (``arg`` must be taken when
    given); its result checked to be a policy."""
    try:
        signature: inspect.Signature | None = inspect.signature(factory)
    except (TypeError, ValueError):  # some built-ins have no signature: pass nothing
        signature = None
    parameters = {} if signature is None else signature.parameters
    takes_all = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values())
    if keywords.get("arg") is not None and not (takes_all or "arg" in parameters):
        raise ValueError(f"policy {spec.partition('=')[0]!r} takes no '=value' "
                         f"(got {spec!r})")
    given = {k: v for k, v in keywords.items()
             if (takes_all or k in parameters) and (k != "arg" or v is not None)}
    if signature is not None:
        try:
            signature.bind(**given)
        except TypeError as exc:
            raise ValueError(f"policy {spec!r}: its factory cannot be called with "
                             f"{sorted(given) or 'no arguments'} ({exc})") from exc
    try:
        policy = factory(**given)
    except ValueError as exc:  # a bad '=value' or setting: say which spec it came from
        raise ValueError(f"policy {spec!r}: {exc}") from exc
    if not is_policy(policy):
        raise ValueError(f"{spec!r} did not make a policy (an object with reset() and act()), "
                         f"got {type(policy).__name__}")
    return policy


def _from_import_path(spec: str, seed: int | None, task: str | None) -> Any:
    module, _, attr = spec.partition(":")
    try:
        factory = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError, ValueError) as exc:
        raise ValueError(f"cannot load policy {spec!r}: {exc}") from exc
    if not callable(factory):
        raise ValueError(f"policy {spec!r} names a {type(factory).__name__}, not a factory: "
                         f"'package.module:factory' must name a callable that returns a policy")
    return _call(factory, spec, seed=seed, task=task)


def make_policy(spec: Any, seed: int | None = None, task: str | None = None) -> Any:
    """A policy from a registered name, a policy file (checked against ``task`` when given),
    a ``"module:factory"`` path, or a policy object (returned as it is). An unknown name, or
    a registered one that does not play ``task``, raises ValueError; a missing policy file
    FileNotFoundError."""
    if task is not None and task not in TASKS:
        raise ValueError(f"unknown task {task!r}; expected one of {list(TASKS)}")
    if is_policy_path(spec):
        return load_policy(spec, task=task, seed=seed)
    if isinstance(spec, str) and spec.partition("=")[0] == SAMPLED:
        file = spec.partition("=")[2]
        if not file:
            raise ValueError(f"{SAMPLED} needs a policy file after '=': {SAMPLED}=PATH")
        return load_policy(file, task=task, seed=seed, deterministic=False)
    if not isinstance(spec, str):
        if not is_policy(spec):
            raise ValueError(f"{spec!r} is not a policy: it needs callable reset() and act()")
        return spec
    name, _, arg = spec.partition("=")
    if name in _REGISTRY:
        entry = _REGISTRY[name]
        if task is not None and task not in entry.tasks:
            raise ValueError(f"policy {name!r} plays {' and '.join(entry.tasks)}, not {task}")
        return _call(entry.factory, spec, seed=seed, task=task, arg=arg if "=" in spec else None)
    if ":" in spec:
        return _from_import_path(spec, seed, task)
    raise ValueError(_unknown(spec))


def _go_straight(arg: str | None = None) -> GoStraight:
    if arg is None:
        return GoStraight()
    try:
        speed = float(arg)
    except ValueError as exc:
        raise ValueError(f"the speed after '=' must be a number (m/s), got {arg!r}") from exc
    if not math.isfinite(speed):
        raise ValueError(f"the speed after '=' must be a finite number (m/s), got {arg!r}")
    return GoStraight(speed)


for _name, _factory, _tasks, _description in (
        ("frozen", Frozen, TASKS, "stands still (the zero request)"),
        ("scripted", ScriptedDribbler, ("dribble",), "the hand-coded dribbler"),
        ("blocker", Blocker, ("dribble",),
         "a defender between the ball and the end line it defends"),
        ("pursuer", Pursuer, ("dribble",),
         "a defender that chases the ball and walks through it, bodies included"),
        ("guard", GoalLineGuard, ("dribble",),
         "a defender patrolling just in front of the end line it defends"),
        ("scripted-player", ScriptedPlayer, ("game",),
         "the hand-coded soccer player: dribbles at the goal, falls back when the opponent "
         "has the ball"),
        ("striker", striker, ("game",),
         "the scripted player aiming past a keeper at the open side of the goal's mouth"),
        ("keeper", Keeper, ("game",),
         "a goalkeeper that walks into its goal's mouth and stands there"),
        ("straight", _go_straight, TASKS, "a constant forward request (0.5 m/s; straight=0.7)"),
        ("go-straight", _go_straight, TASKS, "alias of straight"),
        ("random", RandomActions, TASKS, "uniform random requests, seeded")):
    _register(_name, _factory, _tasks, _description, built_in=True, replace=False)
del _name, _factory, _tasks, _description



def _shipped_factory(name: str) -> Callable[..., Any]:
    def load_shipped(seed: int | None = None, task: str | None = None) -> Any:
        return load_policy(shipped_file(name), task=task, seed=seed)

    return load_shipped


for _name, (_task, _description) in SHIPPED.items():
    _register(_name, _shipped_factory(_name), (_task,), _description, built_in=True,
              replace=False)
del _name, _task, _description

#: The built-in names (shipped learned policies included).
BUILT_IN = policy_names()

__all__ = ["BUILT_IN", "Blocker", "BlockerConfig", "Frozen", "GoStraight", "Policy",
           "Keeper", "KeeperConfig", "PlayerConfig", "PolicyEntry", "RandomActions",
           "ScriptedConfig", "ScriptedDribbler", "ScriptedPlayer", "TASKS",
           "file_sha256", "is_policy", "is_policy_path", "load_policy", "load_scripted_config",
           "make_policy", "policy_entry", "policy_names", "register_policy", "spec_file"]
