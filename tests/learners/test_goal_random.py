"""Goal-random (the ablation): uniform goals, SAGG-RIAC's low level, no interest model."""

from __future__ import annotations

import numpy as np
from scipy import stats

from sgim.competence import competence
from sgim.envs.base import Outcomes, Status
from sgim.interest import GoalMode
from sgim.learners import LearnerContext, SaggRiac, make_learner
from sgim.learners.goal_random import GoalRandom
from sgim.spaces import Box, FloatArray
from sgim.types import GOAL_RANDOM, SAGG_RIAC

MOTOR = Box([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0])
TASK = Box([-2.0, -1.0], [2.0, 3.0])
REST = np.zeros(2)


def _learner(name: str = GOAL_RANDOM, seed: int = 0) -> SaggRiac:
    ctx = LearnerContext(MOTOR, TASK, REST, np.random.default_rng(seed))
    learner = make_learner(name, ctx, {})
    assert isinstance(learner, SaggRiac)
    return learner


def _outcomes(actions: FloatArray) -> Outcomes:
    return Outcomes(actions[:, :2] + 0.5 * actions[:, 2:], np.zeros(len(actions), np.int8))


def test_goals_are_uniform_in_the_task_space_and_the_interest_model_stays_empty() -> None:
    learner = _learner(seed=3)
    assert isinstance(learner, GoalRandom)
    goals = []
    for _ in range(2000):
        p = learner.ask(50)
        assert len(p) == 1 and p.goal_mode[0] == GoalMode.RANDOM
        learner.tell(p, _outcomes(p.actions))
        goals.append(p.goals[0])
    g = np.array(goals)
    u = (g - TASK.low) / (TASK.high - TASK.low)  # uniform on [0, 1] per coordinate
    for k in range(2):  # Kolmogorov-Smirnov at 1 %: a fixed seed, so this cannot flake
        assert stats.kstest(u[:, k], "uniform").pvalue > 0.01
    assert (
        abs(float(np.corrcoef(u[:, 0], u[:, 1])[0, 1])) < 0.06
    )  # independent coordinates (4 sd at n = 2000)
    assert learner.interest.n_goals == 0 and len(learner.interest.leaves()) == 1
    assert len(learner.memory) == 2000


def test_same_low_level_as_sagg_riac_for_the_same_goal() -> None:
    """After the same history, the action for one goal is SAGG-RIAC's ``reach`` exactly."""
    a, b = _learner(GOAL_RANDOM, seed=4), _learner(SAGG_RIAC, seed=4)
    rng = np.random.default_rng(0)
    acts = MOTOR.sample(rng, 300)
    for x in (a, b):
        x.memory.add(acts, _outcomes(acts).outcomes)
    goal = np.array([0.3, 0.7])
    b.rng = np.random.default_rng(11)
    a.rng = np.random.default_rng(11)
    np.testing.assert_array_equal(a.reach(goal)[0], b.reach(goal)[0])


def test_tell_returns_the_competences_and_keeps_failed_movements_out_of_memory() -> None:
    learner = _learner(seed=5)
    p = learner.ask()
    ok = _outcomes(p.actions)
    gamma = learner.tell(p, ok)
    np.testing.assert_allclose(gamma, competence(p.goals, ok.outcomes, REST, eps_sim=-0.05))
    p = learner.ask()
    failed = Outcomes(np.zeros((1, 2)), np.array([Status.TIMEOUT], np.int8))
    learner.tell(p, failed)
    assert len(learner.memory) == 1
