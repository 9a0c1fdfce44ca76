"""SAGG-RIAC on its own: one goal per ask (or a batch of them), parameter validation, exact
resume from state()."""

from __future__ import annotations

import numpy as np
import pytest

from sgim.config import ConfigError
from sgim.envs.base import Outcomes
from sgim.learners import LearnerContext, SaggRiac, make_learner
from sgim.learners.sagg_riac import SaggRiacParams
from sgim.spaces import Box, FloatArray
from sgim.types import GOAL_RANDOM, SAGG_RIAC, SGIM_ACTS, SGIM_D, Strategy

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


@pytest.mark.parametrize("name", [SAGG_RIAC, GOAL_RANDOM])
@pytest.mark.parametrize("low_level", ["local", "paper"])
def test_a_batch_of_goals_per_ask(name: str, low_level: str) -> None:
    """``goals_per_ask = B``: up to ``min(B, n_max)`` goals per ask, each in the task space with
    an action in the motor box, made by the low level's rule; the tree sees every goal."""
    learner = _learner(seed=2, name=name, goals_per_ask=20, low_level=low_level)
    sizes = []
    for n_max in [50] * 40 + [7, 1]:
        p = learner.ask(n_max)
        sizes.append(len(p))
        assert np.all(TASK.contains(p.goals)) and np.all(MOTOR.contains(p.actions))
        learner.tell(p, _outcomes(p.actions))
    assert sizes[:40] == [20] * 40 and sizes[40:] == [7, 1]
    assert len(learner.memory) == 808
    if name == SAGG_RIAC:
        assert learner.interest.n_goals == 808 and len(learner.interest.leaves()) > 5
    p = learner.ask(50)
    made = set(p.strategy.tolist())
    aimed = Strategy.LOCAL if low_level == "local" else Strategy.EXPLOIT
    assert made <= {Strategy.EXPLORE, aimed} and aimed in made
    if low_level == "local":  # p_random = 0.1 of uniform actions: 2 of 20 expected
        assert 0 < int(np.sum(p.strategy == Strategy.EXPLORE)) < 10


def test_a_batch_of_goals_learns_like_one_goal_per_ask() -> None:
    """On this linear map, 2000 movements with 50 goals per ask end within 20 % of one goal per
    ask (mean distance to 200 fixed goals, 3 seeds each)."""
    goals = np.random.default_rng(9).uniform(-1.2, 1.2, (200, 2))

    def error(batch: int, seed: int) -> float:
        learner = _learner(seed=seed, goals_per_ask=batch)
        for _ in range(2000 // batch):
            p = learner.ask(50)
            learner.tell(p, _outcomes(p.actions))
        reached = _outcomes(learner.infer(goals)).outcomes
        return float(np.mean(np.linalg.norm(reached - goals, axis=1)))

    one = np.mean([error(1, s) for s in range(3)])
    fifty = np.mean([error(50, s) for s in range(3)])
    assert fifty < 1.2 * one and one < 0.05


@pytest.mark.parametrize(
    ("name", "params"),
    [
        (SAGG_RIAC, {}),
        (GOAL_RANDOM, {}),
        (SAGG_RIAC, {"inverse": {"kind": "gp"}}),
        (SAGG_RIAC, {"goals_per_ask": 16}),
        (GOAL_RANDOM, {"goals_per_ask": 16}),
    ],
)
def test_state_round_trip_resumes_exactly(name: str, params: dict[str, object]) -> None:
    a = _learner(seed=5, name=name, **params)
    _drive(a, 40)
    b = _learner(seed=123, name=name, **params)
    b.load_state(a.state())
    for _ in range(20):
        pa, pb = a.ask(50), b.ask(50)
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
        ({"goals_per_ask": 0}, "goals_per_ask"),
        ({"goals_per_ask": 2.5}, "goals_per_ask"),
        ({"goals_per_ask": True}, "goals_per_ask"),
    ],
)
def test_bad_params_name_the_field(params: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        _learner(**params)


@pytest.mark.parametrize("name", [SGIM_D, SGIM_ACTS])
def test_learners_built_a_goal_at_a_time_refuse_a_batch_of_goals(name: str) -> None:
    ctx = LearnerContext(MOTOR, TASK, REST, np.random.default_rng(0))
    with pytest.raises(ConfigError, match=f"goals_per_ask must be 1 for {name}"):
        make_learner(name, ctx, {"goals_per_ask": 4})


def test_good_params() -> None:
    learner = _learner(eps_sim=0.0, low_level="paper", explore_scale=0.5)
    assert (learner.params.eps_sim, learner.params.low_level) == (0.0, "paper")
    assert learner.params.explore_scale == 0.5


def test_goals_per_ask_must_be_an_integer_in_python_too() -> None:
    for bad in (2.5, "abc", True, 0):
        with pytest.raises(ValueError, match="goals_per_ask must be an integer >= 1"):
            SaggRiacParams(goals_per_ask=bad)  # type: ignore[arg-type]
