"""Teachers from a run configuration's ``teacher`` table (``TeacherParams``): ``make_teacher``
builds the one teacher of SGIM-D and demos-only, ``make_teachers`` the named teachers of the
active learner ``sgim-acts`` (``teacher.<name>.<option>``); which learner takes which."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from sgim.config import ConfigError, build_dataclass, reading
from sgim.envs.base import Environment
from sgim.learners.base import (  # Teacher: re-exported, the protocol lives with the learners
    Teacher,
)
from sgim.sets.data import TEACHING_GRID, TeachingSet, default_teaching
from sgim.spaces import Box
from sgim.teaching.files import load_demonstrations
from sgim.teaching.teachers import (
    DEMO_PERIOD,
    Choice,
    FileTeacher,
    Knowledge,
    ScriptedTeacher,
    check_knowledge,
)
from sgim.types import DEMOS_ONLY, SGIM_ACTS, SGIM_D

#: learners interrupted by one teacher on its schedule (``teacher.period``)
TEACHING_LEARNERS: frozenset[str] = frozenset({SGIM_D, DEMOS_ONLY})
#: learners that ask named teachers when they choose (``make_teachers``)
ACTIVE_LEARNERS: frozenset[str] = frozenset({SGIM_ACTS})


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
        check_knowledge(self.noise_sd, self.cost, self.budget, self.region)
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
    table (``teacher.A.region = ...``), in name order whatever the order given (teacher ``i``,
    the trace's ``demo_teacher = i``, is the ``i``-th name: ``config.json`` writes the table
    sorted, and a resumed run must find its teachers where they were); teacher ``i`` draws from
    the ``i``-th child of ``rng`` (``Generator.spawn``)."""
    if not isinstance(params, dict) or not params:
        raise ConfigError(
            "teacher: sgim-acts needs a table of named teachers, e.g. teacher.A.kind = 'scripted'"
        )
    out: dict[str, Teacher] = {}
    named = sorted(params.items(), key=lambda item: str(item[0]))
    for (name, table), child in zip(named, rng.spawn(len(params)), strict=True):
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
            with reading("teacher.teaching_set", p.teaching_set, "teaching-set", "JSON"):
                teaching = TeachingSet.load(p.teaching_set)
        except ConfigError:  # from reading(): already names the field
            raise
        except (ValueError, RecursionError) as exc:  # JSONDecodeError is a ValueError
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


__all__ = ["ACTIVE_LEARNERS", "TEACHING_LEARNERS", "TeacherParams", "make_teacher", "make_teachers"]
