"""SAGG-RIAC on its own: one goal per ask, parameter validation, exact resume from state()."""

from __future__ import annotations

import numpy as np
import pytest

from sgim.config import ConfigError
from sgim.envs.base import Outcomes
from sgim.learners import LearnerContext, SaggRiac, make_learner
from sgim.spaces import Box, FloatArray
from sgim.types import GOAL_RANDOM, SAGG_RIAC

MOTOR = Box([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0])
TASK = Box([-2.0, -2.0], [2.0, 2.0])
REST = np.zeros(2)


def _learner(seed: int = 0, name: str = SAGG_RIAC, **params: object) -> SaggRiac:
    ctx = LearnerContext(MOTOR, TASK, REST, np.random.default_rng(seed))
    learner = make_learner(name, ctx, dict(params))
    assert isinstance(learner, SaggRiac)
    return learner


def _outcomes(actions: FloatArray) -> Outcomes:
    return Outcomes(actions[:, :2] + 0.5 * actions[:, 2:], np.zeros(len(actions), np.int8))


def _drive(learner: SaggRiac, movements: int) -> list[FloatArray]:
    gammas = []
    for _ in range(movements):
        p = learner.ask(50)
        gammas.append(learner.tell(p, _outcomes(p.actions)))
    return gammas


def test_one_goal_in_the_task_space_per_ask() -> None:
    learner = _learner()
    gammas = _drive(learner, 30)
    p = learner.ask(50)
    assert len(p) == 1 and np.all(p.goals >= TASK.low) and np.all(p.goals <= TASK.high)
    assert np.all(p.actions >= MOTOR.low) and np.all(p.actions <= MOTOR.high)
    g = np.concatenate(gammas)
    assert g.shape == (30,) and np.all((g <= 0.0) & (g >= -1.0))
    assert len(learner.memory) == 30


@pytest.mark.parametrize(
    ("name", "params"),
    [(SAGG_RIAC, {}), (GOAL_RANDOM, {}), (SAGG_RIAC, {"inverse": {"kind": "gp"}})],
)
def test_state_round_trip_resumes_exactly(name: str, params: dict[str, object]) -> None:
    a = _learner(seed=5, name=name, **params)
    _drive(a, 40)
    b = _learner(seed=123, name=name, **params)
    b.load_state(a.state())
    for _ in range(20):
        pa, pb = a.ask(), b.ask()
        np.testing.assert_array_equal(pa.actions, pb.actions)
        np.testing.assert_array_equal(pa.goals, pb.goals)
        np.testing.assert_array_equal(
            a.tell(pa, _outcomes(pa.actions)), b.tell(pb, _outcomes(pb.actions))
        )
    np.testing.assert_array_equal(a.memory.actions, b.memory.actions)


@pytest.mark.parametrize(
    ("params", "field"),
    [
        ({"eps_sim": 0.1}, "eps_sim"),
        ({"eps_sim": -1.5}, "eps_sim"),
        ({"eps_sim": float("nan")}, "eps_sim"),
        ({"low_level": "greedy"}, "low_level"),
        ({"explore_scale": -1.0}, "explore_scale"),
        ({"explore_scal": 1.0}, "explore_scal"),
    ],
)
def test_bad_params_name_the_field(params: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        _learner(**params)


def test_good_params() -> None:
    learner = _learner(eps_sim=0.0, low_level="paper", explore_scale=0.5)
    assert (learner.params.eps_sim, learner.params.low_level) == (0.0, "paper")
    assert learner.params.explore_scale == 0.5
