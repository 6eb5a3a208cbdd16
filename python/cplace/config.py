"""Typed configuration: dataclasses, loaded from YAML or dictionaries with checked keys and types.

Every component's settings are a frozen dataclass with documented defaults, or one of the core's
parameter structs (``cplace.ObjectModelParams``, ``cplace.PlannerParams``, ...), whose defaults are
the C++ defaults and which validate themselves. ``from_dict`` builds one from plain data (for
example a parsed YAML file), rejecting unknown keys and values of the wrong type with a
``ValueError`` that names the offending key path.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import yaml

T = TypeVar("T")


def is_core_params(cls: Any) -> bool:
    """True for the core's parameter structs (`cplace.ObjectModelParams`, `cplace.PlannerParams`,
    ...): bound classes that list their fields in `_fields` and validate themselves."""
    return isinstance(cls, type) and cls.__module__ == "cplace._core" and hasattr(cls, "_fields")


def _core_params(cls: type, value: Any, path: str, base: Any = None) -> Any:
    """The core's parameter struct `cls` from a mapping of its fields (nested structs as nested
    mappings); the struct's own constructor checks types and ranges. Fields the mapping leaves
    out keep `base`'s values (the field's own default, which may differ from the struct's: the
    pipeline caches roadmaps where the core caches none), else the struct's defaults."""
    if isinstance(value, cls):
        return value
    if not isinstance(value, dict):
        raise ValueError(f"{path}: expected a mapping for {cls.__name__}, got {value!r}")
    unknown = sorted(set(value) - set(cls._fields))
    if unknown:
        where = f"{path}: " if path else ""
        raise ValueError(
            f"{where}unknown keys {unknown} for {cls.__name__}; known: {sorted(cls._fields)}"
        )
    if base is not None:
        merged = {name: getattr(base, name) for name in cls._fields}
        for key, item in value.items():
            inner = merged[key]
            if isinstance(item, dict) and is_core_params(type(inner)):
                item = _core_params(type(inner), item, f"{path}.{key}", base=inner)
            merged[key] = item
        value = merged
    try:
        return cls(**value)
    except (TypeError, ValueError) as error:
        raise ValueError(f"{path}: {error}") from None


def _convert(value: Any, annotation: Any, path: str) -> Any:
    if is_core_params(annotation):
        return _core_params(annotation, value, path)
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if annotation is Any:
        return value
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for option in (a for a in args if a is not type(None)):
            try:
                return _convert(value, option, path)
            except ValueError as error:
                errors.append(str(error))
        raise ValueError("; ".join(errors))
    if origin is typing.Literal:
        if value not in args:
            raise ValueError(f"{path}: expected one of {list(args)}, got {value!r}")
        return value
    if dataclasses.is_dataclass(annotation):
        if isinstance(value, annotation):
            return value
        if not isinstance(value, dict):
            raise ValueError(f"{path}: expected a mapping for {annotation.__name__}, got {value!r}")
        return _from_dict(annotation, value, path)
    if origin in (tuple, list):
        if not isinstance(value, list | tuple):
            raise ValueError(f"{path}: expected a sequence, got {value!r}")
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise ValueError(f"{path}: expected {len(args)} items, got {len(value)}")
            pairs = enumerate(zip(value, args, strict=True))
            items = [_convert(v, a, f"{path}[{i}]") for i, (v, a) in pairs]
        else:
            item_type = args[0] if args else Any
            items = [_convert(v, item_type, f"{path}[{i}]") for i, v in enumerate(value)]
        return origin(items)
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{path}: expected a number, got {value!r}")
        return float(value)
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{path}: expected an integer, got {value!r}")
        return value
    if annotation in (bool, str):
        if not isinstance(value, annotation):
            raise ValueError(f"{path}: expected {annotation.__name__}, got {value!r}")
        return value
    if annotation is Path:
        if not isinstance(value, str | Path):
            raise ValueError(f"{path}: expected a path, got {value!r}")
        return Path(value)
    raise TypeError(f"{path}: unsupported configuration type {annotation!r}")


def _from_dict(cls: type[T], data: dict[str, Any], path: str) -> T:
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(data) - names)
    if unknown:
        where = f"{path}: " if path else ""
        raise ValueError(
            f"{where}unknown keys {unknown} for {cls.__name__}; known: {sorted(names)}"
        )
    fields = {f.name: f for f in dataclasses.fields(cls)}
    kwargs = {}
    for key, value in data.items():
        where = f"{path}.{key}" if path else key
        factory = fields[key].default_factory
        if is_core_params(hints[key]) and factory is not dataclasses.MISSING:
            kwargs[key] = _core_params(hints[key], value, where, base=factory())
        else:
            kwargs[key] = _convert(value, hints[key], where)
    return cls(**kwargs)


def from_dict(cls: type[T], data: dict[str, Any] | None) -> T:
    """Builds the dataclass ``cls`` from a mapping; missing keys take their defaults."""
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"cls: expected a dataclass type, got {cls!r}")
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ValueError(f"expected a mapping for {cls.__name__}, got {type(data).__name__}")
    return _from_dict(cls, data, "")


def load_yaml(cls: type[T], path: str | Path) -> T:
    """Reads a YAML file into the dataclass ``cls`` (see ``from_dict``)."""
    with open(path, encoding="utf-8") as stream:
        data = yaml.safe_load(stream)
    try:
        return from_dict(cls, data)
    except ValueError as error:
        raise ValueError(f"{path}: {error}") from None


def to_dict(config: Any) -> dict[str, Any]:
    """The plain-data form of a configuration dataclass (round-trips through ``from_dict``)."""

    def plain(value: Any) -> Any:
        if dataclasses.is_dataclass(value):
            return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
        if is_core_params(type(value)):
            return {name: plain(getattr(value, name)) for name in type(value)._fields}
        if isinstance(value, np.ndarray):
            return value.tolist()
        if isinstance(value, tuple | list):
            return [plain(v) for v in value]
        if isinstance(value, Path):
            return str(value)
        return value

    return plain(config)
