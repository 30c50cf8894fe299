"""Typed configuration: dataclasses with defaults beside the code, YAML files only override.

A misspelled key, a wrong type or a missing file is an error that names the offender.
"""

from __future__ import annotations

import dataclasses
import difflib
import importlib.resources
import types
import typing
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import yaml

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

T = TypeVar("T")

#: The package the shipped YAML configs are installed as: the repository's top-level
#: ``configs/``, mapped to it in ``pyproject.toml`` (package-dir and package-data).
CONFIG_PACKAGE = "soccer_marl.configs"
#: ``configs/`` of a source checkout, used where :data:`CONFIG_PACKAGE` cannot be imported: an
#: editable install (setuptools' editable finder serves no data-only sub-package) or a checkout
#: on ``PYTHONPATH``.
CHECKOUT_CONFIG_DIR = Path(__file__).resolve().parent.parent / "configs"


def shipped_config_dir() -> Traversable:
    """The folder of shipped YAML configs: the installed package :data:`CONFIG_PACKAGE` (read
    through importlib.resources), else the source checkout's ``configs/``."""
    try:
        root = importlib.resources.files(CONFIG_PACKAGE)
    except ModuleNotFoundError:
        return CHECKOUT_CONFIG_DIR
    return root if root.joinpath("physics.yaml").is_file() else CHECKOUT_CONFIG_DIR


#: The folder of shipped YAML configs, found once at import (:func:`shipped_config_dir`).
CONFIG_DIR: Traversable = shipped_config_dir()


class ConfigError(ValueError):
    """A configuration could not be read or does not match its schema."""


def _coerce(value: Any, hint: Any, where: str) -> Any:
    origin = typing.get_origin(hint)
    if dataclasses.is_dataclass(hint) and isinstance(hint, type):
        if isinstance(value, hint):
            return value
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: expected a mapping for {hint.__name__}, got {value!r}")
        return from_dict(hint, value, where)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(hint)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(value, arg, where)
            except ConfigError as exc:
                errors.append(str(exc))
        raise ConfigError(f"{where}: {value!r} matches none of {hint}")
    if origin is typing.Literal:
        if value not in typing.get_args(hint):
            raise ConfigError(f"{where}: {value!r} is not one of {typing.get_args(hint)}")
        return value
    if origin in (tuple, list):
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a sequence, got {value!r}")
        args = typing.get_args(hint)
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(args) != len(value):
                raise ConfigError(f"{where}: expected {len(args)} items, got {len(value)}")
            return tuple(_coerce(v, a, f"{where}[{i}]")
                         for i, (v, a) in enumerate(zip(value, args, strict=True)))
        item = args[0] if args else Any
        out = [_coerce(v, item, f"{where}[{i}]") for i, v in enumerate(value)]
        return tuple(out) if origin is tuple else out
    if origin is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{where}: expected a mapping, got {value!r}")
        return dict(value)
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {value!r}")
        return value
    return value


def check_keys(cls: type, data: Any, where: str, prefix: str = "") -> None:
    """ConfigError for the first key of ``data`` (nested mappings of dataclass fields too)
    that dataclass ``cls`` does not have, naming the closest known key, or all of them."""
    if not isinstance(data, dict):
        return
    fields = [f.name for f in dataclasses.fields(cls)]
    hints = typing.get_type_hints(cls)
    for key, value in data.items():
        if key not in fields:
            close = difflib.get_close_matches(str(key), fields, n=1, cutoff=0.6)
            hint = (f"; did you mean {prefix + close[0]!r}?" if close
                    else f"; known keys are {sorted(fields)}")
            raise ConfigError(f"{where}: unknown key {prefix + str(key)!r}{hint}")
        if dataclasses.is_dataclass(hints[key]):
            check_keys(hints[key], value, where, f"{prefix}{key}.")


def from_dict(cls: type[T], data: dict[str, Any], where: str | None = None) -> T:
    """Build dataclass ``cls`` from ``data``; unknown keys and wrong types raise ConfigError."""
    where = where or cls.__name__
    check_keys(cls, data, where)
    hints = typing.get_type_hints(cls)
    kwargs = {k: _coerce(v, hints[k], f"{where}.{k}") for k, v in data.items()}
    try:
        obj = cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{where}: {exc}") from exc
    validate = getattr(obj, "validate", None)
    if callable(validate):
        try:
            validate()
        except ValueError as exc:
            raise ConfigError(f"{where}: {exc}") from exc
    return obj


def merge(cls: type[T], base: T, overrides: dict[str, Any] | None) -> T:
    """``base`` with the keys of ``overrides`` replaced (nested dataclasses merge recursively)."""
    if not overrides:
        return base
    data = {f.name: getattr(base, f.name) for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    hints = typing.get_type_hints(cls)
    for key, value in overrides.items():
        hint = hints.get(key)
        if (hint is not None and dataclasses.is_dataclass(hint) and isinstance(value, dict)
                and key in data):
            data[key] = merge(hint, data[key], value)
        else:
            data[key] = value
    check_keys(cls, overrides, cls.__name__)
    return from_dict(cls, {k: (dataclasses.asdict(v) if dataclasses.is_dataclass(v) else v)
                           for k, v in data.items()})


def find_config(path: str | Path) -> Path | Traversable:
    """``path`` itself if it exists (or is absolute), else the shipped config of that relative
    name (``"env/racing.yaml"``: see :data:`CONFIG_DIR`) if there is one, else ``path``."""
    path = Path(path)
    if path.is_absolute() or path.exists():
        return path
    shipped = CONFIG_DIR
    for part in path.parts:
        shipped = shipped.joinpath(part)
    return shipped if shipped.is_file() else path


def read_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping (a relative name not found from the working directory is looked up
    among the shipped configs); a missing file or a non-mapping document raises ConfigError."""
    path = find_config(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"cannot read config {path}: {exc}") from exc
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"config {path} is not valid YAML: {exc}") from exc
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ConfigError(f"config {path} must be a mapping at the top level")
    return data


def load(cls: type[T], path: str | Path | None = None, **overrides: Any) -> T:
    """Defaults of ``cls``, overridden by the YAML file at ``path``, then by ``overrides``."""
    obj = cls()
    if path is not None:
        obj = merge(cls, obj, read_yaml(path))
    return merge(cls, obj, overrides)


def to_dict(obj: Any) -> dict[str, Any]:
    """A plain, YAML- and JSON-ready dict of a config dataclass."""
    return dataclasses.asdict(obj)
