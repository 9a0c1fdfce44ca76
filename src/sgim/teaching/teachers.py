"""Teachers: who gives demonstrations to the learners that take them (algorithms §4-5, paper §4).

A teacher interrupts the learner every ``period`` movements, starting at movement ``first``
(the schedule is the teacher's; the learner asks ``demonstrate(memory)`` when one is due) and
gives one ``Demonstration(a_demo, y_demo)``. How it picks one (``choice``):

- ``"unreached"`` (the paper's omniscient scripted teacher, §4.2: "a random demonstration among
  the unreached goals"): demonstration ``i`` is *reached* when some outcome in the learner's
  memory lies within ``radius_i`` of ``y_demo_i`` (default: the half-diagonal of its teaching
  cell); the teacher draws uniformly among the unreached ones, or among all when every one is
  reached. Memory includes earlier demonstrations (registered as the learner's own, algorithms
  §4), so each demonstration is given once before any is repeated.
- ``"random"``: uniformly among all.
- ``"cycle"``: in order, starting again after the last (``repeat=False``: then no more).

Teachers: ``ScriptedTeacher`` over a ``TeachingSet`` (default: the environment's shipped set,
``sgim/data/<env>/teaching.json``) and ``FileTeacher`` replaying demonstrations recorded in a
CSV or JSON file (e.g. from a human), validated row by row. ``make_teacher`` builds either from
the run configuration's ``teacher`` table (``TeacherParams``); ``make_teachers`` builds the named
teachers of the active learner ``sgim-acts`` (``teacher.<name>.<option>``).

Teachers that are not omniscient (``Knowledge``, any combination, either kind; paper §6):

- **noisy** (``noise_sd``): ``a = clip_A(a_i + N(0, noise_sd^2 I))``; ``y_demo`` stays the
  teacher's recorded outcome of ``a_i`` (it does not know its own noise);
- **specialist** (``region``: boxes ``[[low...], [high...]]`` of the outcome space): it knows only
  the demonstrations whose ``y_demo`` lies in one of them; asked about a goal elsewhere it
  demonstrates its known outcome nearest to that goal;
- **outcome-only** (``outcome_only``, "a different body"): ``action`` is None, so only emulation is
  possible (SGIM-D and demos-only refuse such a teacher);
- **cost** (``cost``, in movements) and **budget** (``budget``: at most that many
  demonstrations, then ``demonstrate`` and ``request`` return None: a refusal).

``request(goal, memory)`` (a learner asking) answers with the known demonstration whose outcome is
nearest to ``goal`` (the first among ties), then applies noise / drops the action as above.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from sgim.config import ConfigError, build_dataclass
from sgim.envs.base import Environment
from sgim.learners.base import (  # Teacher: re-exported, the protocol lives with the learners
    Demonstration,
    Teacher,
    rng_state,
    set_rng_state,
)
from sgim.memory import Memory
from sgim.sets.data import TEACHING_GRID, TeachingSet, default_teaching
from sgim.spaces import Box, FloatArray
from sgim.types import DEMOS_ONLY, SGIM_ACTS, SGIM_D

__all__ = [
    "ACTIVE_LEARNERS",
    "DEMO_PERIOD",
    "TEACHING_LEARNERS",
    "FileTeacher",
    "Knowledge",
    "ScriptedTeacher",
    "Teacher",
    "TeacherParams",
    "load_demonstrations",
    "make_teacher",
    "make_teachers",
    "reached_mask",
]

#: movements between two demonstrations by default (paper §5.1: ``P = 150``); the one source of
#: the teachers' ``period`` and ``Preset.demo_every`` defaults
DEMO_PERIOD = 150
#: learners interrupted by one teacher on its schedule (``teacher.period``)
TEACHING_LEARNERS: frozenset[str] = frozenset({SGIM_D, DEMOS_ONLY})
#: learners that ask named teachers when they choose (``make_teachers``)
ACTIVE_LEARNERS: frozenset[str] = frozenset({SGIM_ACTS})

Choice = Literal["unreached", "random", "cycle"]


def reached_mask(memory: Memory, targets: FloatArray, radius: FloatArray) -> np.ndarray:
    """Per target ``y_i``: whether ``min_{y in memory} D(y, y_i) <= radius_i``."""
    if len(memory) == 0:
        return np.zeros(len(targets), dtype=bool)
    dist, _ = memory.nearest_outcomes(np.atleast_2d(targets), 1)
    return np.asarray(dist[:, 0] <= radius)


@dataclass(frozen=True)
class Knowledge:
    """What makes a teacher less than omniscient (module docstring).

    ``noise_sd``: Gaussian noise of this standard deviation on each coordinate of a demonstrated
    action, ``a = clip_A(a_i + N(0, noise_sd^2 I))`` (``motor_space`` needed to clip);
    ``region``: the boxes of the outcome space it knows (a specialist: it keeps the
    demonstrations whose ``y_demo`` lies in one of them; None: all); ``outcome_only``: it shows
    ``y_demo`` and no action; ``cost``, ``budget``: see ``Teacher``.
    """

    noise_sd: float = 0.0
    region: tuple[Box, ...] | None = None
    outcome_only: bool = False
    cost: float = 1.0
    budget: int | None = None
    motor_space: Box | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.noise_sd) and self.noise_sd >= 0):
            raise ValueError(f"noise_sd must be a finite number >= 0, got {self.noise_sd!r}")
        if self.noise_sd > 0 and self.motor_space is None:
            raise ValueError("noise_sd > 0 needs the motor space (to clip noisy actions)")
        if not (math.isfinite(self.cost) and self.cost >= 0):
            raise ValueError(f"cost must be a finite number >= 0, got {self.cost!r}")
        if self.budget is not None and self.budget < 0:
            raise ValueError(f"budget must be >= 0, got {self.budget!r}")
        if self.region is not None and not self.region:
            raise ValueError("region must hold at least one box")

    def knows(self, outcomes: FloatArray) -> np.ndarray:
        """Whether each outcome lies in one of the region's (closed) boxes."""
        y = np.atleast_2d(outcomes)
        if self.region is None:
            return np.ones(len(y), dtype=bool)
        return np.any([box.contains(y) for box in self.region], axis=0)


class _Chooser:
    """Demonstrations ``(actions, outcomes)``, the ``choice`` rule (module docstring) and the
    teacher's limits (``Knowledge``)."""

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
        knowledge: Knowledge | None = None,
    ) -> None:
        if int(period) != period or period < 1:
            raise ValueError(f"period must be an integer >= 1, got {period!r}")
        if int(first) != first or first < 0:
            raise ValueError(f"first must be an integer >= 0, got {first!r}")
        if choice not in ("unreached", "random", "cycle"):
            raise ValueError(f"choice must be unreached, random or cycle, got {choice!r}")
        if len(actions) == 0 or len(actions) != len(outcomes) or len(radius) != len(actions):
            raise ValueError("a teacher needs a non-empty, consistent set of demonstrations")
        self.knowledge = knowledge or Knowledge()
        known = self.knowledge.knows(np.asarray(outcomes, dtype=float))
        if not np.any(known):
            raise ValueError("region: none of the teacher's demonstrations lies in its region")
        #: index in the full set of each known demonstration
        self.sources = np.flatnonzero(known)
        self.actions = np.array(actions, dtype=float)[known]
        self.outcomes = np.array(outcomes, dtype=float)[known]
        self.radius = np.array(radius, dtype=float)[known]
        self.rng = rng
        self.period = int(period)
        self.first = int(first)
        self.choice: Choice = choice
        self.repeat = bool(repeat)
        self.cost = float(self.knowledge.cost)
        self.budget = self.knowledge.budget
        self.gives_actions = not self.knowledge.outcome_only
        self.cursor = 0  #: demonstrations chosen by ``demonstrate`` so far
        self.given = 0  #: demonstrations given (``demonstrate`` and ``request``)
        for arr in (self.actions, self.outcomes, self.radius, self.sources):
            arr.setflags(write=False)

    def __len__(self) -> int:
        return int(self.actions.shape[0])

    @property
    def available(self) -> bool:
        """Whether it still has budget."""
        return self.budget is None or self.given < self.budget

    def demonstrate(self, memory: Memory) -> Demonstration | None:
        if not self.available:
            return None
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
        return self._give(i)

    def request(self, goal: FloatArray, memory: Memory) -> Demonstration | None:
        if not self.available:
            return None
        g = np.asarray(goal, dtype=float).reshape(-1)
        i = int(np.argmin(np.sum((self.outcomes - g) ** 2, axis=1)))  # first among ties
        return self._give(i, request=g.copy())

    def _give(self, i: int, request: FloatArray | None = None) -> Demonstration:
        self.given += 1
        k = self.knowledge
        action: FloatArray | None = None
        if not k.outcome_only:
            action = self.actions[i].copy()
            if k.noise_sd > 0:
                assert k.motor_space is not None
                noisy = action + self.rng.normal(0.0, k.noise_sd, size=action.shape)
                action = k.motor_space.clip(noisy)
        source = int(self.sources[i])
        return Demonstration(action, self.outcomes[i].copy(), source=source, request=request)

    def state(self) -> dict[str, Any]:
        return {"rng": rng_state(self.rng), "cursor": self.cursor, "given": self.given}

    def load_state(self, state: dict[str, Any]) -> None:
        set_rng_state(self.rng, state["rng"])
        self.cursor = int(state["cursor"])
        self.given = int(state.get("given", self.cursor))


class ScriptedTeacher(_Chooser):
    """The paper's omniscient teacher over a teaching set (algorithms §4, §5; module docstring)."""

    def __init__(
        self,
        teaching: TeachingSet,
        rng: np.random.Generator,
        *,
        period: int = DEMO_PERIOD,
        first: int = 0,
        choice: Choice = "unreached",
        radius: float | None = None,
        knowledge: Knowledge | None = None,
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
            knowledge=knowledge,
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
        period: int = DEMO_PERIOD,
        first: int = 0,
        choice: Choice = "cycle",
        repeat: bool = True,
        path: str = "",
        knowledge: Knowledge | None = None,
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
            knowledge=knowledge,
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
    period: int = DEMO_PERIOD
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
    #: a noisy teacher: standard deviation of the Gaussian noise on each action coordinate
    noise_sd: float = 0.0
    #: a specialist: the outcome boxes ``[[low...], [high...]]`` it knows (None: all)
    region: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] | None = None
    #: shows the outcome only, not the action ("a different body"; only ``sgim-acts``)
    outcome_only: bool = False
    #: cost of one demonstration, in movements (``sgim-acts``)
    cost: float = 1.0
    #: most demonstrations it gives; None: no limit
    budget: int | None = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.noise_sd) and self.noise_sd >= 0):
            raise ValueError(f"noise_sd must be >= 0, got {self.noise_sd}")
        if not (math.isfinite(self.cost) and self.cost >= 0):
            raise ValueError(f"cost must be >= 0, got {self.cost}")
        if self.budget is not None and self.budget < 0:
            raise ValueError(f"budget must be >= 0, got {self.budget}")
        if self.region is not None and not self.region:
            raise ValueError("region must hold at least one box [[low...], [high...]]")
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
    if learner in ACTIVE_LEARNERS:
        raise ConfigError(f"teacher: learner {learner!r} takes named teachers (make_teachers)")
    if learner not in TEACHING_LEARNERS:
        if params:
            raise ConfigError(f"teacher: learner {learner!r} takes no teacher, got {params!r}")
        return None
    p = build_dataclass(TeacherParams, params, "teacher")
    if p.outcome_only:
        raise ConfigError(
            f"teacher.outcome_only: {learner} imitates demonstrated actions; an outcome-only "
            "teacher can only be emulated (learner sgim-acts)"
        )
    return _build_teacher(p, env, rng, "teacher")


def make_teachers(
    params: dict[str, Any], env: Environment, rng: np.random.Generator
) -> dict[str, Teacher]:
    """The named teachers of an active learner: ``params`` maps a name to a ``TeacherParams``
    table (``teacher.A.region = ...``). Teacher ``i`` (in table order) draws from the ``i``-th
    child of ``rng`` (``Generator.spawn``)."""
    if not isinstance(params, dict) or not params:
        raise ConfigError(
            "teacher: sgim-acts needs a table of named teachers, e.g. teacher.A.kind = 'scripted'"
        )
    out: dict[str, Teacher] = {}
    for (name, table), child in zip(params.items(), rng.spawn(len(params)), strict=True):
        if not isinstance(table, dict):
            raise ConfigError(f"teacher.{name}: expected a table of teacher options, got {table!r}")
        p = build_dataclass(TeacherParams, table, f"teacher.{name}")
        out[str(name)] = _build_teacher(p, env, child, f"teacher.{name}")
    return out


def _build_teacher(
    p: TeacherParams, env: Environment, rng: np.random.Generator, where: str
) -> Teacher:
    try:
        region = None
        if p.region is not None:
            region = tuple(Box(low, high) for low, high in p.region)
        knowledge = Knowledge(
            noise_sd=p.noise_sd,
            region=region,
            outcome_only=p.outcome_only,
            cost=p.cost,
            budget=p.budget,
            motor_space=env.motor_space,
        )
        if p.kind == "file":
            assert p.file is not None
            radius = p.radius
            if radius is None:
                cell = env.outcome_space.size / np.asarray(TEACHING_GRID, dtype=float)
                radius = float(np.linalg.norm(cell) / 2.0)
            a, y = load_demonstrations(
                p.file, env.motor_space, env.outcome_space, p.outcome_tolerance
            )
            return FileTeacher(
                a,
                y,
                rng,
                path=p.file,
                radius=radius,
                period=p.period,
                first=p.first,
                choice=p.choice or "cycle",
                repeat=p.repeat,
                knowledge=knowledge,
            )
        teaching = _teaching_set(p, env)
        return ScriptedTeacher(
            teaching,
            rng,
            period=p.period,
            first=p.first,
            choice=p.choice or "unreached",
            radius=p.radius,
            knowledge=knowledge,
        )
    except ConfigError:
        raise
    except ValueError as exc:
        raise ConfigError(f"{where}: {exc}") from None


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
