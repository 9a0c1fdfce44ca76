"""Teachers: who gives demonstrations to the learners that take them (SPEC §4-5, paper §4).

A teacher interrupts the learner every ``period`` movements, starting at movement ``first``
(the schedule is the teacher's; the learner asks ``demonstrate(memory)`` when one is due) and
gives one ``Demonstration(a_demo, y_demo)``. How it picks one (``choice``):

- ``"unreached"`` (the paper's omniscient scripted teacher, §4.2: "a random demonstration among
  the unreached goals"): demonstration ``i`` is *reached* when some outcome in the learner's
  memory lies within ``radius_i`` of ``y_demo_i`` (default: the half-diagonal of its teaching
  cell); the teacher draws uniformly among the unreached ones, or among all when every one is
  reached. Memory includes earlier demonstrations (registered as the learner's own, SPEC §4), so
  each demonstration is given once before any is repeated.
- ``"random"``: uniformly among all.
- ``"cycle"``: in order, starting again after the last (``repeat=False``: then no more).

Teachers: ``ScriptedTeacher`` over a ``TeachingSet`` (default: the environment's shipped set,
``sgim/data/<env>/teaching.json``) and ``FileTeacher`` replaying demonstrations recorded in a
CSV or JSON file (e.g. from a human), validated row by row. ``make_teacher`` builds either from
the run configuration's ``teacher`` table (``TeacherParams``).
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from sgim.config import ConfigError, build_dataclass
from sgim.envs.base import Environment
from sgim.learners.base import Demonstration, rng_state, set_rng_state
from sgim.memory import Memory
from sgim.sets import TEACHING_GRID, TeachingSet, default_teaching
from sgim.spaces import Box, FloatArray

__all__ = [
    "TEACHING_LEARNERS",
    "FileTeacher",
    "ScriptedTeacher",
    "Teacher",
    "TeacherParams",
    "load_demonstrations",
    "make_teacher",
    "reached_mask",
]

#: learners that take demonstrations
TEACHING_LEARNERS: frozenset[str] = frozenset({"sgim-d", "demos-only"})

Choice = Literal["unreached", "random", "cycle"]


@runtime_checkable
class Teacher(Protocol):
    """Gives a demonstration when the learner's schedule says one is due."""

    #: movements between two demonstrations (paper: 150)
    period: int
    #: the movement count at which the first demonstration is given
    first: int

    def demonstrate(self, memory: Memory) -> Demonstration | None:
        """The next demonstration, seeing the learner's memory; None when it has none to give."""
        ...

    def state(self) -> dict[str, Any]: ...

    def load_state(self, state: dict[str, Any]) -> None: ...


def reached_mask(memory: Memory, targets: FloatArray, radius: FloatArray) -> np.ndarray:
    """Per target ``y_i``: whether ``min_{y in memory} D(y, y_i) <= radius_i``."""
    if len(memory) == 0:
        return np.zeros(len(targets), dtype=bool)
    dist, _ = memory.nearest_outcomes(np.atleast_2d(targets), 1)
    return np.asarray(dist[:, 0] <= radius)


class _Chooser:
    """Demonstrations ``(actions, outcomes)`` and the ``choice`` rule (module docstring)."""

    def __init__(
        self,
        actions: FloatArray,
        outcomes: FloatArray,
        radius: FloatArray,
        rng: np.random.Generator,
        *,
        period: int,
        first: int,
        choice: Choice,
        repeat: bool,
    ) -> None:
        if int(period) != period or period < 1:
            raise ValueError(f"period must be an integer >= 1, got {period!r}")
        if int(first) != first or first < 0:
            raise ValueError(f"first must be an integer >= 0, got {first!r}")
        if choice not in ("unreached", "random", "cycle"):
            raise ValueError(f"choice must be unreached, random or cycle, got {choice!r}")
        if len(actions) == 0 or len(actions) != len(outcomes) or len(radius) != len(actions):
            raise ValueError("a teacher needs a non-empty, consistent set of demonstrations")
        self.actions = np.array(actions, dtype=float)
        self.outcomes = np.array(outcomes, dtype=float)
        self.radius = np.array(radius, dtype=float)
        self.rng = rng
        self.period = int(period)
        self.first = int(first)
        self.choice: Choice = choice
        self.repeat = bool(repeat)
        self.cursor = 0  #: demonstrations given so far
        for arr in (self.actions, self.outcomes, self.radius):
            arr.setflags(write=False)

    def __len__(self) -> int:
        return int(self.actions.shape[0])

    def demonstrate(self, memory: Memory) -> Demonstration | None:
        n = len(self)
        if self.choice == "cycle":
            if not self.repeat and self.cursor >= n:
                return None
            i = self.cursor % n
        elif self.choice == "random":
            i = int(self.rng.integers(n))
        else:
            unreached = np.flatnonzero(~reached_mask(memory, self.outcomes, self.radius))
            pool = unreached if len(unreached) else np.arange(n)
            i = int(pool[self.rng.integers(len(pool))])
        self.cursor += 1
        return Demonstration(self.actions[i].copy(), self.outcomes[i].copy(), source=i)

    def state(self) -> dict[str, Any]:
        return {"rng": rng_state(self.rng), "cursor": self.cursor}

    def load_state(self, state: dict[str, Any]) -> None:
        set_rng_state(self.rng, state["rng"])
        self.cursor = int(state["cursor"])


class ScriptedTeacher(_Chooser):
    """The paper's omniscient teacher over a teaching set (SPEC §4, §5; module docstring)."""

    def __init__(
        self,
        teaching: TeachingSet,
        rng: np.random.Generator,
        *,
        period: int = 150,
        first: int = 0,
        choice: Choice = "unreached",
        radius: float | None = None,
    ) -> None:
        r = teaching.radius if radius is None else np.full(len(teaching), float(radius))
        super().__init__(
            teaching.actions,
            teaching.outcomes,
            r,
            rng,
            period=period,
            first=first,
            choice=choice,
            repeat=True,
        )
        self.teaching = teaching


class FileTeacher(_Chooser):
    """Replays demonstrations loaded by ``load_demonstrations`` (default ``choice="cycle"``)."""

    def __init__(
        self,
        actions: ArrayLike,
        outcomes: ArrayLike,
        rng: np.random.Generator,
        *,
        radius: float,
        period: int = 150,
        first: int = 0,
        choice: Choice = "cycle",
        repeat: bool = True,
        path: str = "",
    ) -> None:
        a = np.asarray(actions, dtype=float)
        if not radius > 0:
            raise ValueError(f"radius must be > 0, got {radius!r}")
        super().__init__(
            a,
            np.asarray(outcomes, dtype=float),
            np.full(len(a), float(radius)),
            rng,
            period=period,
            first=first,
            choice=choice,
            repeat=repeat,
        )
        self.path = path

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        motor_space: Box,
        outcome_space: Box,
        rng: np.random.Generator,
        *,
        outcome_tolerance: float = 0.0,
        **kwargs: Any,
    ) -> FileTeacher:
        a, y = load_demonstrations(path, motor_space, outcome_space, outcome_tolerance)
        return cls(a, y, rng, path=str(path), **kwargs)


# ----------------------------------------------------------------------------- file loading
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


# ----------------------------------------------------------------------------- configuration
@dataclass(frozen=True, kw_only=True)
class TeacherParams:
    """The run configuration's ``teacher`` table."""

    #: ``scripted``: the omniscient teacher over a teaching set; ``file``: recorded demonstrations
    kind: Literal["scripted", "file"] = "scripted"
    #: movements between demonstrations (paper §5.1: 150)
    period: int = 150
    #: movement count of the first demonstration (0: before the first movement, so that the
    #: demonstrations-only baseline has something to imitate)
    first: int = 0
    #: teaching-set JSON for ``scripted``; None: the environment's shipped (or derived) set
    teaching_set: str | None = None
    #: demonstrations file (CSV or JSON) for ``file``
    file: str | None = None
    #: how a demonstration is picked; None: ``unreached`` (scripted), ``cycle`` (file)
    choice: Choice | None = None
    #: reach tolerance around ``y_demo``; None: the teaching cell's half-diagonal (scripted), or
    #: the half-diagonal of a ``TEACHING_GRID`` cell over the outcome space (file)
    radius: float | None = None
    #: ``file``: how far outside the outcome space a recorded outcome may lie
    outcome_tolerance: float = 0.0
    #: ``cycle``: start again after the last demonstration
    repeat: bool = True

    def __post_init__(self) -> None:
        if self.period < 1:
            raise ValueError(f"period must be >= 1, got {self.period}")
        if self.first < 0:
            raise ValueError(f"first must be >= 0, got {self.first}")
        if self.radius is not None and not self.radius > 0:
            raise ValueError(f"radius must be > 0, got {self.radius}")
        if not self.outcome_tolerance >= 0:
            raise ValueError(f"outcome_tolerance must be >= 0, got {self.outcome_tolerance}")
        if self.kind == "file" and self.file is None:
            raise ValueError("file: required when kind = 'file'")
        if self.kind == "scripted" and self.file is not None:
            raise ValueError(f"file: only for kind = 'file' (got file = {self.file!r})")
        if self.kind == "file" and self.teaching_set is not None:
            raise ValueError("teaching_set: only for kind = 'scripted'")


def make_teacher(
    learner: str, params: dict[str, Any], env: Environment, rng: np.random.Generator
) -> Teacher | None:
    """The teacher a learner ``learner`` is given (None for learners without one).

    Bad parameters or files raise ``ConfigError`` naming ``teacher.<field>``.
    """
    if learner not in TEACHING_LEARNERS:
        if params:
            raise ConfigError(f"teacher: learner {learner!r} takes no teacher, got {params!r}")
        return None
    p = build_dataclass(TeacherParams, params, "teacher")
    if p.kind == "file":
        assert p.file is not None
        radius = p.radius
        if radius is None:
            cell = env.outcome_space.size / np.asarray(TEACHING_GRID, dtype=float)
            radius = float(np.linalg.norm(cell) / 2.0)
        return FileTeacher.from_file(
            p.file,
            env.motor_space,
            env.outcome_space,
            rng,
            outcome_tolerance=p.outcome_tolerance,
            radius=radius,
            period=p.period,
            first=p.first,
            choice=p.choice or "cycle",
            repeat=p.repeat,
        )
    teaching = _teaching_set(p, env)
    return ScriptedTeacher(
        teaching,
        rng,
        period=p.period,
        first=p.first,
        choice=p.choice or "unreached",
        radius=p.radius,
    )


def _teaching_set(p: TeacherParams, env: Environment) -> TeachingSet:
    if p.teaching_set is None:
        teaching = default_teaching(env)
        where = f"the default teaching set of {env.name!r}"
    else:
        where = p.teaching_set
        try:
            teaching = TeachingSet.load(p.teaching_set)
        except FileNotFoundError:
            raise ConfigError(f"teacher.teaching_set: file not found: {p.teaching_set}") from None
        except (ValueError, json.JSONDecodeError) as exc:
            raise ConfigError(f"teacher.teaching_set: {p.teaching_set}: {exc}") from None
    n_a, n_y = env.motor_space.dim, env.outcome_space.dim
    if teaching.actions.shape[1] != n_a or teaching.outcomes.shape[1] != n_y:
        raise ConfigError(
            f"teacher.teaching_set: {where} has actions of {teaching.actions.shape[1]} and "
            f"outcomes of {teaching.outcomes.shape[1]} dimensions; the environment {env.name!r} "
            f"has {n_a} and {n_y}"
        )
    inside = env.motor_space.contains(teaching.actions)
    if not np.all(inside):
        row = int(np.argmin(inside))
        raise ConfigError(
            f"teacher.teaching_set: {where}: demonstration {row}: action outside the motor space"
        )
    return teaching
