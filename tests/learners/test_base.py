"""The learner context hands each learner the teacher(s) of the kind it takes."""

from __future__ import annotations

import numpy as np
import pytest

from sgim.config import ConfigError
from sgim.envs import make_env
from sgim.learners import LearnerContext, make_learner
from sgim.learners.base import Teacher
from sgim.sets.data import default_teaching
from sgim.teaching import Teacher as TeachingTeacher
from sgim.teaching.teachers import ScriptedTeacher
from sgim.types import SGIM_ACTS, SGIM_D


def _context(teacher: object) -> LearnerContext:
    env = make_env("rare")
    return LearnerContext(
        env.motor_space,
        env.outcome_space,
        env.rest_outcome,
        np.random.default_rng(0),
        teacher,  # type: ignore[arg-type]
    )


def _teacher() -> ScriptedTeacher:
    return ScriptedTeacher(default_teaching(make_env("rare")), np.random.default_rng(1))


def test_teacher_protocol_is_reexported_by_teaching() -> None:
    assert TeachingTeacher is Teacher
    assert isinstance(_teacher(), Teacher)


def test_one_teacher_and_named_teachers() -> None:
    t = _teacher()
    assert _context(t).one_teacher() is t
    assert _context(None).one_teacher() is None
    assert _context({"A": t}).named_teachers() == {"A": t}
    assert _context(None).named_teachers() is None


def test_wrong_kind_of_teacher_is_a_config_error() -> None:
    t = _teacher()
    with pytest.raises(ConfigError, match=r"teacher: .*one teacher.*\['A'\]"):
        make_learner(SGIM_D, _context({"A": t}))
    with pytest.raises(ConfigError, match="teacher: .*named teachers"):
        make_learner(SGIM_ACTS, _context(t))
