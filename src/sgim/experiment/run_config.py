"""A run's configuration (validated where it enters) and the objects it resolves to
(algorithms §6, §8).

``RunConfig`` checks its fields and names when built; ``build(config)`` makes the environment,
the task space, the benchmark set, the teacher(s) and the learner, raising ``ConfigError``
naming the bad field. Randomness: ``SeedSequence(seed).spawn(4)`` gives the learner's, the
environment's, the evaluation's and the teacher's generators, so evaluating never changes the run.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from sgim.config import ConfigError, build_dataclass, check_finite, dataclass_to_dict, reading
from sgim.envs import Environment, check_env_name, make_env
from sgim.learners import LearnerContext, make_learner
from sgim.learners.base import Learner, Teacher
from sgim.learners.registry import check_learner_name
from sgim.sets.data import BenchmarkSet, default_benchmark
from sgim.spaces import Box
from sgim.types import GOAL_LEARNERS, SAGG_RIAC

#: largest coordinate of a task space or benchmark goal: squared distances between such points
#: stay far from float overflow (1e308), so nearest-neighbour search and errors stay finite
MAX_COORDINATE = 1e100

#: side multiplier of the large task space around the outcome box (algorithms §8); the one
#: source of the paper's 20x factor (``Preset.large_scale`` defaults to it)
LARGE_TASK_SPACE_SCALE = 20.0
#: default side multipliers of the task space around the outcome box (algorithms §8)
TASK_SPACE_SCALES = {"small": 1.0, "large": LARGE_TASK_SPACE_SCALE}


@dataclass(frozen=True)
class RunConfig:
    """Everything that determines a run."""

    env: str = "arm"
    env_params: dict[str, Any] = field(default_factory=dict)
    learner: str = SAGG_RIAC
    learner_params: dict[str, Any] = field(default_factory=dict)
    #: teacher options for learners that take demonstrations (see ``sgim.teaching.teachers``)
    teacher: dict[str, Any] = field(default_factory=dict)
    movements: int = 5000
    eval_every: int = 250
    seed: int = 0
    #: ``small``: the environment's outcome box; ``large``: each side x20 (algorithms §8)
    task_space: Literal["small", "large"] = "small"
    #: side multiplier overriding the one implied by ``task_space``
    task_space_scale: float | None = None
    #: a benchmark-set JSON file; None uses the environment's default set
    benchmark: str | None = None
    #: most movements executed together when a learner can batch them (random babbling)
    batch: int = 50

    def __post_init__(self) -> None:
        if self.movements < 0:
            raise ConfigError(f"movements: must be >= 0, got {self.movements}")
        if self.eval_every < 1:
            raise ConfigError(f"eval_every: must be >= 1, got {self.eval_every}")
        if self.seed < 0:
            raise ConfigError(f"seed: must be >= 0, got {self.seed}")
        if self.batch < 1:
            raise ConfigError(f"batch: must be >= 1, got {self.batch}")
        if self.task_space_scale is not None and not 0 < self.task_space_scale < np.inf:
            raise ConfigError(
                f"task_space_scale: must be a finite number > 0, got {self.task_space_scale}"
            )
        for name in ("env_params", "learner_params", "teacher"):
            check_finite(getattr(self, name), name)
        # names are checked here, where a configuration enters; parameter values when the run
        # is built (``build``: they need the environment's spaces)
        check_learner_name(self.learner)
        check_env_name(self.env)

    @property
    def scale(self) -> float:
        if self.task_space_scale is not None:
            return self.task_space_scale
        return TASK_SPACE_SCALES[self.task_space]

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> RunConfig:
        return build_dataclass(cls, d)

    def to_dict(self) -> dict[str, Any]:
        return dict(dataclass_to_dict(self))


@dataclass
class Setup:
    """The objects a configuration resolves to."""

    config: RunConfig
    env: Environment
    task_space: Box
    benchmark: BenchmarkSet
    learner: Learner
    env_rng: np.random.Generator
    eval_rng: np.random.Generator


def build(config: RunConfig, env: Environment | None = None) -> Setup:
    """Resolve a configuration into objects; every invalid field raises ``ConfigError``.

    ``env``: an environment already made from ``config.env`` and ``config.env_params`` (a sweep
    checking many runs of one environment makes it once)."""
    if env is None:
        try:
            env = make_env(config.env, **config.env_params)
        except ValueError as exc:
            raise ConfigError(str(exc)) from None
    task_space = env.outcome_space.scaled(config.scale)
    _check_coordinates(
        "task_space_scale",
        task_space.low,
        task_space.high,
        what=f"{config.scale:g} gives a task space that",
    )
    if config.benchmark is not None:
        benchmark = _load_benchmark(config.benchmark)
        if benchmark.goals.shape[1] != env.outcome_space.dim:
            raise ConfigError(
                f"benchmark: goals have {benchmark.goals.shape[1]} dimensions, "
                f"the environment's outcomes {env.outcome_space.dim}"
            )
        _check_coordinates(
            "benchmark",
            benchmark.goals,
            benchmark.grid.box.low,
            benchmark.grid.box.high,
            what=str(config.benchmark),
        )
    else:
        benchmark = default_benchmark(env)
    learner_ss, env_ss, eval_ss, teacher_ss = np.random.SeedSequence(config.seed).spawn(4)
    teacher = _make_teacher(config, env, np.random.default_rng(teacher_ss))
    context = LearnerContext(
        motor_space=env.motor_space,
        task_space=task_space,
        rest_outcome=env.rest_outcome,
        rng=np.random.default_rng(learner_ss),
        teacher=teacher,
    )
    learner = make_learner(
        config.learner, context, learner_params_for(env, config.learner, config.learner_params)
    )
    per_ask = getattr(getattr(learner, "params", None), "goals_per_ask", 1)
    if per_ask > config.batch:  # one ask proposes at most `batch` movements (the run's loop)
        raise ConfigError(
            f"learner_params.goals_per_ask: {per_ask} exceeds the run's batch ({config.batch}), "
            "the most movements one ask may propose; lower it or raise batch "
            f"(--set batch={per_ask})"
        )
    return Setup(
        config=config,
        env=env,
        task_space=task_space,
        benchmark=benchmark,
        learner=learner,
        env_rng=np.random.default_rng(env_ss),
        eval_rng=np.random.default_rng(eval_ss),
    )


def learner_params_for(env: Environment, learner: str, params: dict[str, Any]) -> dict[str, Any]:
    """``params`` of a goal learner (``GOAL_LEARNERS``) with ``inverse`` started from the
    environment's ``inverse_defaults`` (an optional attribute of the ``Environment`` protocol,
    e.g. the fishing rod's ``gp``) unless the run names an ``inverse.kind``: the environment's
    model replaces the library's default one, and its other keys the run gives override it one
    by one; naming a kind asks for the library's model of that kind with its own defaults (so
    ``kind = "local-linear"`` is exactly the library's default, and a run recorded before an
    environment named its model resumes with it). Random babbling and demonstrations-only keep
    the library's default: their memories (clustered round the natural outcome, or round the
    demonstrations) are read better by it (docs/inverse_model.md, "The fishing rod's default")."""
    # ``evaluation_inverse`` is a model of its own: without a kind, fields such as ``noise``
    # would silently configure a local-linear model that ignores them
    evaluation = params.get("evaluation_inverse")
    if learner in GOAL_LEARNERS and isinstance(evaluation, Mapping) and "kind" not in evaluation:
        raise ConfigError(
            "learner_params.evaluation_inverse: name its kind (e.g. evaluation_inverse.kind=gp); "
            f"its other fields start from that kind's library defaults, got {dict(evaluation)!r}"
        )
    defaults = getattr(env, "inverse_defaults", None)
    inverse = params.get("inverse", {})
    # a bad ``inverse`` value is left to the learner, which names it
    if (
        learner not in GOAL_LEARNERS
        or not defaults
        or not isinstance(inverse, Mapping)
        or "kind" in inverse
    ):
        return params
    return {**params, "inverse": {**defaults, **inverse}}


def _load_benchmark(path: str) -> BenchmarkSet:
    try:
        with reading("benchmark", path, "benchmark-set", "JSON"):
            return BenchmarkSet.load(path)
    except ConfigError:  # from reading(): already names the field
        raise
    except (ValueError, RecursionError) as exc:  # JSONDecodeError is a ValueError
        raise ConfigError(f"benchmark: {path}: {exc}") from None


def _check_coordinates(name: str, *arrays: Any, what: str = "") -> None:
    """Refuse coordinates beyond ``MAX_COORDINATE`` (their squared distances would overflow)."""
    worst = max(float(np.max(np.abs(a))) if np.size(a) else 0.0 for a in arrays)
    if not worst <= MAX_COORDINATE:
        raise ConfigError(
            f"{name}: {what} has coordinates up to {worst:.3g}; at most {MAX_COORDINATE:g} is "
            "supported (squared distances would overflow)"
        )


def _make_teacher(
    config: RunConfig, env: Environment, rng: np.random.Generator
) -> Teacher | Mapping[str, Teacher] | None:
    """The teacher of learners that take demonstrations (``sgim.teaching``), the named
    teachers of an active learner, else None."""
    from sgim.teaching.factory import ACTIVE_LEARNERS, make_teacher, make_teachers

    if config.learner in ACTIVE_LEARNERS:
        return make_teachers(config.teacher, env, rng)
    return make_teacher(config.learner, config.teacher, env, rng)
