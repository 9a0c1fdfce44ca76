"""Recorded demonstrations (e.g. from a human) read from a CSV or JSON file and validated row by
row (paper §4.2 future work; ``FileTeacher`` replays them)."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from sgim.config import ConfigError
from sgim.spaces import Box, FloatArray


def load_demonstrations(
    path: str | Path,
    motor_space: Box,
    outcome_space: Box,
    outcome_tolerance: float = 0.0,
) -> tuple[FloatArray, FloatArray]:
    """Read and validate demonstrations ``(a, y)`` from a CSV or JSON file.

    - CSV (``.csv``): a header naming the columns ``a0 .. a{n_a-1}`` and ``y0 .. y{n_y-1}``
      (other columns are ignored), one demonstration per row.
    - JSON: a list of ``{"action": [...], "outcome": [...]}`` objects, or an object holding such
      a list under ``"demonstrations"`` (so a ``teaching.json`` is a valid file).

    Every row must have ``n_a`` action and ``n_y`` outcome values, all finite, the action inside
    ``motor_space`` and the outcome inside ``outcome_space`` widened by ``outcome_tolerance``.
    A bad row raises ``ConfigError`` naming the file, the row (1-based) and the field.
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"teacher.file: file not found: {p}")
    n_a, n_y = motor_space.dim, outcome_space.dim
    is_csv = p.suffix.lower() == ".csv"
    try:
        rows = _read_csv(p, n_a, n_y) if is_csv else _read_json(p)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ConfigError(f"teacher.file: cannot read {p} ({exc})") from None
    if not rows:
        raise ConfigError(f"teacher.file: {p}: no demonstrations")
    lo_y = outcome_space.low - outcome_tolerance
    hi_y = outcome_space.high + outcome_tolerance
    actions, outcomes = [], []
    for r, (where, act, out) in enumerate(rows, start=1):
        a = _check_vector(
            p, r, where, "action", act, n_a, motor_space.low, motor_space.high, is_csv
        )
        y = _check_vector(p, r, where, "outcome", out, n_y, lo_y, hi_y, is_csv)
        actions.append(a)
        outcomes.append(y)
    return np.array(actions), np.array(outcomes)


def _fail(path: Path, row: int, where: str, field: str, what: str) -> ConfigError:
    loc = f"row {row}" + (f" ({where})" if where else "")
    return ConfigError(f"teacher.file: {path}: {loc}: field {field}: {what}")


def _check_vector(
    path: Path,
    row: int,
    where: str,
    field: str,
    values: Any,
    n: int,
    low: FloatArray,
    high: FloatArray,
    text: bool = False,
) -> FloatArray:
    """``values`` as ``n`` finite numbers in ``[low, high]``; strings (ASCII) only if ``text``."""
    if not isinstance(values, list | tuple):
        raise _fail(path, row, where, field, f"expected a list of {n} numbers, got {values!r}")
    if len(values) != n:
        raise _fail(path, row, where, field, f"expected {n} values, got {len(values)}")
    out = np.empty(n)
    for j, v in enumerate(values):
        name = f"{field}[{j}]"
        if isinstance(v, bool) or not isinstance(v, int | float | str):
            raise _fail(path, row, where, name, f"not a number: {v!r}")
        if isinstance(v, str) and not (text and v.isascii()):
            raise _fail(path, row, where, name, f"not a number: {v!r}")
        try:
            x = float(v)
        except ValueError:
            raise _fail(path, row, where, name, f"not a number: {v!r}") from None
        if not math.isfinite(x):
            raise _fail(path, row, where, name, f"not finite: {v!r}")
        if not low[j] - 1e-9 <= x <= high[j] + 1e-9:
            raise _fail(path, row, where, name, f"{x} outside [{low[j]:g}, {high[j]:g}]")
        out[j] = x
    return np.clip(out, low, high)


def _read_csv(path: Path, n_a: int, n_y: int) -> list[tuple[str, Any, Any]]:
    with path.open(newline="", encoding="utf-8-sig") as fh:  # a BOM is not part of "a0"
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise ConfigError(f"teacher.file: {path}: empty file (expected a header)") from None
        want = [f"a{j}" for j in range(n_a)] + [f"y{j}" for j in range(n_y)]
        missing = [w for w in want if w not in header]
        if missing:
            raise ConfigError(
                f"teacher.file: {path}: header: missing column(s) {', '.join(missing)} "
                f"(expected a0..a{n_a - 1}, y0..y{n_y - 1})"
            )
        twice = sorted({h for h in header if h in want and header.count(h) > 1})
        if twice:
            raise ConfigError(f"teacher.file: {path}: header: column(s) {', '.join(twice)} twice")
        col = {h: i for i, h in enumerate(header)}
        rows: list[tuple[str, Any, Any]] = []
        for values in reader:
            if not values or all(not v.strip() for v in values):
                continue
            line = reader.line_num
            row = len(rows) + 1
            if len(values) != len(header):
                raise _fail(
                    path,
                    row,
                    f"line {line}",
                    "columns",
                    f"expected {len(header)} values, got {len(values)}",
                )
            act = [values[col[f"a{j}"]].strip() for j in range(n_a)]
            out = [values[col[f"y{j}"]].strip() for j in range(n_y)]
            rows.append((f"line {line}", act, out))
    return rows


def _read_json(path: Path) -> list[tuple[str, Any, Any]]:
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"teacher.file: {path}: malformed JSON ({exc})") from None
    key = ""
    if isinstance(data, dict):
        if "demonstrations" not in data:
            raise ConfigError(f"teacher.file: {path}: expected a list or a 'demonstrations' key")
        data, key = data["demonstrations"], "demonstrations"
    if not isinstance(data, list):
        raise ConfigError(f"teacher.file: {path}: expected a list of demonstrations")
    rows: list[tuple[str, Any, Any]] = []
    for i, item in enumerate(data):
        where = f"{key}[{i}]" if key else f"[{i}]"
        if not isinstance(item, dict):
            raise _fail(path, i + 1, where, "demonstration", f"expected an object, got {item!r}")
        for field in ("action", "outcome"):
            if field not in item:
                raise _fail(path, i + 1, where, field, "missing")
        rows.append((where, item["action"], item["outcome"]))
    return rows


__all__ = ["load_demonstrations"]
