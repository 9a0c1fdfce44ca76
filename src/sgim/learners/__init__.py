"""Learners with ask/tell: random babbling, SAGG-RIAC (and SGIM-D, demonstrations only, SGIM-ACTS).

``make_learner(name, context, params)`` builds one by name from a dict of hyperparameters.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from sgim.config import ConfigError, build_dataclass
from sgim.learners.base import Demonstration, Learner, Proposal, Strategy
from sgim.learners.goal_random import GoalRandom
from sgim.learners.random import RandomBabbling, RandomParams
from sgim.learners.sagg_riac import SaggRiac, SaggRiacParams
from sgim.spaces import Box, FloatArray

__all__ = [
    "LEARNERS",
    "Demonstration",
    "GoalRandom",
    "Learner",
    "LearnerContext",
    "Proposal",
    "RandomBabbling",
    "SaggRiac",
    "Strategy",
    "make_learner",
]


@dataclass(frozen=True)
class LearnerContext:
    """What a learner may know of its setting (never the environment itself)."""

    motor_space: Box
    task_space: Box
    rest_outcome: FloatArray
    rng: np.random.Generator
    #: the teacher for learners that take demonstrations (``sgim.teachers``), else None
    teacher: Any = None


def _random(ctx: LearnerContext, params: dict[str, Any]) -> Learner:
    p = build_dataclass(RandomParams, params, "learner_params")
    return RandomBabbling(
        motor_space=ctx.motor_space, n_outcomes=ctx.task_space.dim, rng=ctx.rng, params=p
    )


def _sagg_riac(ctx: LearnerContext, params: dict[str, Any]) -> Learner:
    p = build_dataclass(SaggRiacParams, params, "learner_params")
    return SaggRiac(
        motor_space=ctx.motor_space,
        task_space=ctx.task_space,
        rest_outcome=ctx.rest_outcome,
        rng=ctx.rng,
        params=p,
    )


def _goal_random(ctx: LearnerContext, params: dict[str, Any]) -> Learner:
    p = build_dataclass(SaggRiacParams, params, "learner_params")
    return GoalRandom(
        motor_space=ctx.motor_space,
        task_space=ctx.task_space,
        rest_outcome=ctx.rest_outcome,
        rng=ctx.rng,
        params=p,
    )


LearnerFactory = Callable[[LearnerContext, dict[str, Any]], Learner]

#: learner name -> factory
LEARNERS: dict[str, LearnerFactory] = {
    "random": _random,
    "goal-random": _goal_random,
    "sagg-riac": _sagg_riac,
}


def make_learner(
    name: str, context: LearnerContext, params: dict[str, Any] | None = None
) -> Learner:
    """Build learner ``name``; unknown names and bad parameters raise ``ConfigError``."""
    _register_teaching_learners()
    if name not in LEARNERS:
        raise ConfigError(f"learner: unknown learner {name!r}; choose one of {', '.join(LEARNERS)}")
    return LEARNERS[name](context, params or {})


def _register_teaching_learners() -> None:
    """SGIM-D, demos-only (``sgim.learners.sgim_d``) and SGIM-ACTS (``sgim.learners.sgim_acts``)
    import this module, so they are registered on first use."""
    from sgim.learners import sgim_acts, sgim_d

    LEARNERS.update(sgim_d.FACTORIES)
    LEARNERS.update(sgim_acts.FACTORIES)
