"""Random motor babbling: uniform actions in the motor box from the learner's own generator."""

from __future__ import annotations

import numpy as np
import pytest

from sgim.config import ConfigError
from sgim.envs.base import Outcomes, Status
from sgim.learners import LearnerContext, RandomBabbling, Strategy, make_learner
from sgim.learners.random import RandomParams
from sgim.spaces import Box, FloatArray
from sgim.types import RANDOM

MOTOR = Box([-1.0, 0.0, -3.0], [2.0, 5.0, -1.0])
TASK = Box([-10.0, -10.0], [10.0, 10.0])


def _learner(seed: int = 0, **params: object) -> RandomBabbling:
    ctx = LearnerContext(MOTOR, TASK, np.zeros(2), np.random.default_rng(seed))
    learner = make_learner(RANDOM, ctx, dict(params))
    assert isinstance(learner, RandomBabbling)
    return learner


def _outcomes(actions: FloatArray, status: list[int] | None = None) -> Outcomes:
    ys = actions[:, :2] + actions[:, 2:]  # any smooth map A -> Y
    codes = np.zeros(len(actions), np.int8) if status is None else np.array(status, np.int8)
    return Outcomes(ys, codes)


def _babble(learner: RandomBabbling, batches: list[int]) -> None:
    for n in batches:
        p = learner.ask(n)
        learner.tell(p, _outcomes(p.actions))


def test_actions_are_uniform_in_the_motor_box_from_the_learners_generator() -> None:
    learner = _learner(seed=7)
    p = learner.ask(4000)
    expected = MOTOR.sample(np.random.default_rng(7), 4000)
    np.testing.assert_array_equal(p.actions, expected)
    assert np.all(p.actions >= MOTOR.low) and np.all(p.actions <= MOTOR.high)
    # uniform: each coordinate's mean and spread are those of U(low, high)
    np.testing.assert_allclose(p.actions.mean(axis=0), MOTOR.low + MOTOR.size / 2, atol=0.1)
    np.testing.assert_allclose(p.actions.std(axis=0), MOTOR.size / np.sqrt(12), rtol=0.05)


def test_proposal_has_no_goals_and_the_random_strategy() -> None:
    p = _learner().ask(5)
    assert len(p) == 5 and p.goals.shape == (5, 2) and np.isnan(p.goals).all()
    assert p.strategy.tolist() == [int(Strategy.RANDOM)] * 5
    assert p.goal_mode.tolist() == [0] * 5 and p.demonstrations == ()
    assert len(_learner().ask(0)) == 1  # at least one movement per ask


def test_same_seed_same_actions_other_seed_other_actions() -> None:
    a, b, c = _learner(3).ask(20), _learner(3).ask(20), _learner(4).ask(20)
    np.testing.assert_array_equal(a.actions, b.actions)
    assert not np.array_equal(a.actions, c.actions)


def test_tell_remembers_ok_movements_and_reports_no_competence() -> None:
    learner = _learner()
    p = learner.ask(3)
    ok, timeout = int(Status.OK), int(Status.TIMEOUT)
    gamma = learner.tell(p, _outcomes(p.actions, [ok, timeout, ok]))
    assert gamma.shape == (3,) and np.isnan(gamma).all()
    assert len(learner.memory) == 2
    np.testing.assert_array_equal(learner.memory.actions, p.actions[[0, 2]])


def test_state_round_trip_resumes_exactly() -> None:
    a = _learner(seed=11)
    _babble(a, [7, 1, 30])
    b = _learner(seed=99)
    b.load_state(a.state())
    np.testing.assert_array_equal(b.memory.actions, a.memory.actions)
    np.testing.assert_array_equal(b.memory.outcomes, a.memory.outcomes)
    goals = TASK.sample(np.random.default_rng(0), 5)
    np.testing.assert_array_equal(b.infer(goals), a.infer(goals))
    np.testing.assert_array_equal(b.ask(6).actions, a.ask(6).actions)


def test_infer_gives_actions_in_the_motor_box() -> None:
    learner = _learner()
    _babble(learner, [200])
    actions = learner.infer(TASK.sample(np.random.default_rng(1), 9))
    assert actions.shape == (9, 3)
    assert np.all(actions >= MOTOR.low) and np.all(actions <= MOTOR.high)


def test_params() -> None:
    assert _learner().params == RandomParams()
    learner = _learner(inverse={"kind": "nearest"})
    assert learner.params.inverse.kind == "nearest"
    with pytest.raises(ConfigError, match="learner_params.explore_scale"):
        _learner(explore_scale=2.0)
