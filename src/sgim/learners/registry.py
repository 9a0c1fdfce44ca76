"""The learner registry: one eager table of learner name -> factory, and ``make_learner``."""

from __future__ import annotations

from typing import Any

from sgim.config import ConfigError, build_dataclass
from sgim.learners import sgim_acts, sgim_d
from sgim.learners.base import Learner, LearnerContext, LearnerFactory
from sgim.learners.goal_random import GoalRandom
from sgim.learners.random import RandomBabbling, RandomParams
from sgim.learners.sagg_riac import SaggRiac, SaggRiacParams
from sgim.types import GOAL_RANDOM, RANDOM, SAGG_RIAC

__all__ = ["LEARNERS", "LearnerFactory", "check_learner_name", "make_learner"]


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


#: learner name -> factory
LEARNERS: dict[str, LearnerFactory] = {
    RANDOM: _random,
    GOAL_RANDOM: _goal_random,
    SAGG_RIAC: _sagg_riac,
    **sgim_d.FACTORIES,
    **sgim_acts.FACTORIES,
}


def check_learner_name(name: str) -> None:
    """``ConfigError`` naming ``learner`` unless ``name`` is in ``LEARNERS``."""
    if name not in LEARNERS:
        raise ConfigError(f"learner: unknown learner {name!r}; choose one of {', '.join(LEARNERS)}")


def make_learner(
    name: str, context: LearnerContext, params: dict[str, Any] | None = None
) -> Learner:
    """Build learner ``name``; unknown names and bad parameters raise ``ConfigError``."""
    check_learner_name(name)
    return LEARNERS[name](context, params or {})
