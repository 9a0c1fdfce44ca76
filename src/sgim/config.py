"""Run configuration: defaults, ``--set key=value`` overrides, TOML files, validation.

Every error is a ``ConfigError`` whose message names the bad field and value; the CLI prints it
on one line and exits with code 2.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
import types
import typing
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar, get_type_hints

T = TypeVar("T")

#: integers must fit in int64 (numpy's default integer; seeds, counts and indices)
INT_LIMIT = 2**63 - 1


class ConfigError(ValueError):
    """Invalid configuration; the message names the field and the value."""


def parse_value(text: str) -> Any:
    """A ``--set`` value: JSON if it parses (numbers, true/false, lists), else the raw string."""
    try:
        return json.loads(text)
    except ValueError:  # JSONDecodeError, or an integer of more than 4300 digits
        return text


def parse_assignments(items: list[str]) -> dict[str, Any]:
    """``["a.b=1", "c=x"]`` -> ``{"a": {"b": 1}, "c": "x"}``."""
    out: dict[str, Any] = {}
    for item in items:
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise ConfigError(f"--set: expected key=value, got {item!r}")
        set_dotted(out, key, parse_value(value.strip()))
    return out


def set_dotted(d: dict[str, Any], dotted: str, value: Any) -> None:
    parts = dotted.split(".")
    node = d
    for p in parts[:-1]:
        child = node.setdefault(p, {})
        if not isinstance(child, dict):
            raise ConfigError(f"{dotted}: {p!r} is a value, not a section")
        node = child
    node[parts[-1]] = value


def merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """Recursive dict merge; ``override`` wins."""
    out = dict(base)
    for k, v in override.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = merge(out[k], v)
        else:
            out[k] = v
    return out


@contextmanager
def reading(name: str, path: str | Path, kind: str, fmt: str) -> Iterator[None]:
    """Turn the errors of reading file ``path`` (a ``kind`` file in format ``fmt``) into a
    ``ConfigError`` naming the field ``name``: missing, a directory, unreadable, not UTF-8 text.
    Malformed content is the caller's to report (its messages differ by format)."""
    if not str(path):  # it would read as the current directory
        raise ConfigError(f"{name}: the path is empty")
    try:
        yield
    except FileNotFoundError:
        raise ConfigError(f"{name}: file not found: {path}") from None
    except IsADirectoryError:
        raise ConfigError(f"{name}: {path} is a directory, not a {kind} file") from None
    except OSError as exc:
        raise ConfigError(f"{name}: cannot read {path} ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{name}: {path} is not a text (UTF-8 {fmt}) file") from None


def load_toml(path: str | Path) -> dict[str, Any]:
    p = Path(path)
    try:
        with reading("config", p, "TOML", "TOML"), p.open("rb") as fh:
            return tomllib.load(fh)
    except ConfigError:  # from reading(): already names the field
        raise
    except (tomllib.TOMLDecodeError, ValueError) as exc:
        raise ConfigError(f"config: malformed TOML in {p}: {exc}") from None


def check_finite(value: Any, name: str) -> None:
    """Raise ``ConfigError`` naming the first NaN/inf number or out-of-range integer in a
    (nested) value of dicts and lists."""
    if isinstance(value, dict):
        for k, v in value.items():
            check_finite(v, f"{name}.{k}")
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            check_finite(v, f"{name}[{i}]")
    elif isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"{name}: must be a finite number, got {value!r}")
    elif isinstance(value, int) and not isinstance(value, bool) and abs(value) > INT_LIMIT:
        raise ConfigError(f"{name}: integer out of range (|x| <= 2**63 - 1), got {_short(value)}")


def build_dataclass(cls: type[T], params: dict[str, Any], prefix: str = "") -> T:
    """Instantiate dataclass ``cls`` from a (nested) dict, checking names and types.

    Unknown keys, wrong types and values the dataclass rejects raise ``ConfigError`` naming
    ``prefix.field`` and the value.
    """
    if not isinstance(params, dict):
        raise ConfigError(f"{prefix or 'config'}: expected a table of parameters, got {params!r}")
    hints = get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}  # type: ignore[arg-type]
    kwargs: dict[str, Any] = {}
    for key, value in params.items():
        name = f"{prefix}.{key}" if prefix else key
        if key not in fields:
            known = ", ".join(sorted(fields))
            raise ConfigError(f"{name}: unknown parameter (known: {known})")
        kwargs[key] = _coerce(hints[key], value, name)
    try:
        return cls(**kwargs)
    except ConfigError:
        raise
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{prefix or cls.__name__}: {exc}") from None


def coerce_fields(obj: Any, prefix: str = "") -> None:
    """Check and convert, in place, every init field of the dataclass instance ``obj`` by its
    annotation, with the rules of ``build_dataclass`` (an integer given for a ``float`` becomes
    that float, a list for a tuple a tuple).

    For a ``__post_init__``, so that an object built directly gets the checks that
    ``build_dataclass`` applies to a dict; on values already checked it changes nothing. Raises
    ``ConfigError`` naming ``prefix.field`` and the value.
    """
    hints = get_type_hints(type(obj))
    for f in dataclasses.fields(obj):
        if f.init:
            name = f"{prefix}.{f.name}" if prefix else f.name
            object.__setattr__(obj, f.name, _coerce(hints[f.name], getattr(obj, f.name), name))


def _coerce(tp: Any, value: Any, name: str) -> Any:
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        return build_dataclass(tp, value, name)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(arg, value, name)
            except ConfigError as exc:
                errors.append(str(exc))
        raise ConfigError(errors[0] if errors else f"{name}: invalid value {_short(value)}")
    if origin is typing.Literal:
        if value not in typing.get_args(tp):
            choices = ", ".join(repr(a) for a in typing.get_args(tp))
            raise ConfigError(f"{name}: invalid value {_short(value)} (choose one of {choices})")
        return value
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{name}: expected a list, got {_short(value)}")
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(args[0], v, name) for v in value)
        if len(args) != len(value):
            raise ConfigError(f"{name}: expected {len(args)} values, got {_short(value)}")
        return tuple(_coerce(a, v, name) for a, v in zip(args, value, strict=True))
    if origin is list:
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{name}: expected a list, got {_short(value)}")
        (arg,) = typing.get_args(tp)
        return [_coerce(arg, v, name) for v in value]
    if origin is dict or tp is dict:
        if not isinstance(value, dict):
            raise ConfigError(f"{name}: expected a table, got {_short(value)}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{name}: expected true or false, got {_short(value)}")
        return value
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{name}: expected an integer, got {_short(value)}")
        check_finite(value, name)
        return value
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{name}: expected a number, got {_short(value)}")
        try:
            number = float(value)
        except OverflowError:
            raise ConfigError(f"{name}: number out of range, got {_short(value)}") from None
        check_finite(number, name)
        return number
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{name}: expected a string, got {_short(value)}")
        return value
    return value


def _short(value: Any, limit: int = 80) -> str:
    """``repr(value)``, cut to ``limit`` characters (a 400-digit integer stays readable)."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[: limit - 3]}..."


def dataclass_to_dict(obj: Any) -> Any:
    """JSON-able dict of a (nested) dataclass."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {
            f.name: dataclass_to_dict(getattr(obj, f.name))
            for f in dataclasses.fields(obj)
            if f.init
        }
    if isinstance(obj, tuple | list):
        return [dataclass_to_dict(v) for v in obj]
    return obj
