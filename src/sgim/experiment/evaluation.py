"""Benchmark evaluation (algorithms §6, paper §5.4).

For each benchmark goal the learner's inverse model proposes an action with exploitation only
(no exploration); the action is executed and the error is ``D(y_g, y_f)`` in normalised outcome
units. Evaluation draws its noise from its own generator and never writes to the learner's
memory, so evaluating does not change the run. With an empty memory the robot stays at rest and
the error is ``D(y_g, y_org)``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from sgim.envs.base import Environment
from sgim.learners.base import Learner
from sgim.sets.data import BenchmarkSet
from sgim.spaces import FloatArray

#: columns of ``evaluation.csv``
EVALUATION_COLUMNS = (
    "movement",
    "mean_error",
    "median_error",
    "q1_error",
    "q3_error",
    "coverage",
    "failed",
)


@dataclass(frozen=True)
class Evaluation:
    movement: int
    mean_error: float
    median_error: float
    q1_error: float
    q3_error: float
    #: fraction of occupied benchmark cells the learner's own outcomes have reached
    coverage: float
    #: evaluation movements whose status was not OK
    failed: int

    def row(self) -> dict[str, float | int]:
        return asdict(self)


def benchmark_errors(
    learner: Learner, env: Environment, goals: FloatArray, rng: np.random.Generator
) -> tuple[FloatArray, int]:
    """Errors ``D(y_g, y_f)`` for each goal, and the number of failed movements."""
    if len(learner.memory) == 0:
        rest = np.broadcast_to(env.rest_outcome, goals.shape)
        return np.linalg.norm(goals - rest, axis=1), 0
    actions = learner.infer(goals)
    res = env.execute(actions, rng)
    return np.linalg.norm(goals - res.outcomes, axis=1), int(np.sum(~res.ok))


def evaluate(
    learner: Learner,
    env: Environment,
    benchmark: BenchmarkSet,
    rng: np.random.Generator,
    movement: int,
    own_outcomes: FloatArray,
) -> Evaluation:
    """Benchmark errors of ``learner`` now; coverage of ``own_outcomes``: the outcomes of the
    learner's own successful movements (not the teacher's demonstrations, not failed movements).
    """
    errors, failed = benchmark_errors(learner, env, benchmark.goals, rng)
    q1, med, q3 = np.quantile(errors, [0.25, 0.5, 0.75])
    return Evaluation(
        movement=movement,
        mean_error=float(errors.mean()),
        median_error=float(med),
        q1_error=float(q1),
        q3_error=float(q3),
        coverage=benchmark.coverage(own_outcomes),
        failed=failed,
    )
