"""Sim and γ (algorithms §1): values, edge cases, shapes, bad input."""

from __future__ import annotations

import numpy as np
import pytest

from sgim.competence import competence, similarity

REST = np.array([1.0, 0.0])


def test_similarity_ratio_values() -> None:
    goal = np.zeros(2)  # D(y_g, y_org) = 1
    assert similarity(goal, [0.3, 0.4], REST) == pytest.approx(-0.5)  # D = 0.5
    assert similarity(goal, goal, REST) == 0.0
    assert similarity([0.0, 2.0], [0.0, 1.0], [0.0, -2.0]) == pytest.approx(-0.25)


def test_outcome_beyond_the_goal_is_clamped_to_minus_one() -> None:
    goal = np.zeros(2)
    assert similarity(goal, [3.0, 4.0], REST) == -1.0  # ratio 5 -> -min(1, 5)
    assert similarity(goal, [0.0, 1.0], REST) == -1.0  # ratio exactly 1
    assert competence(goal, [3.0, 4.0], REST) == -1.0


def test_goal_at_rest_guard() -> None:
    rest = np.array([0.2, -0.3])
    with np.errstate(all="raise"):  # no division warning either
        assert similarity(rest, rest, rest) == 0.0
        assert similarity(rest, rest + [1e-12, 0.0], rest) == -1.0
        assert competence(rest, rest, rest) == 0.0
        assert competence(rest, rest + [0.5, 0.0], rest) == -1.0


def test_competence_eps_boundary() -> None:
    goal = np.zeros(2)
    # ratio exactly 0.05 -> Sim == eps_sim -> gamma = Sim (paper: Sim <= eps_sim)
    assert similarity(goal, [0.05, 0.0], REST) == -0.05
    assert competence(goal, [0.05, 0.0], REST, eps_sim=-0.05) == -0.05
    # just inside the tolerance -> reached
    assert competence(goal, [0.0499, 0.0], REST, eps_sim=-0.05) == 0.0
    assert competence(goal, [0.0501, 0.0], REST, eps_sim=-0.05) == pytest.approx(-0.0501)
    # eps_sim = 0: no tolerance, gamma = Sim; no negative zero for a perfect reach
    assert competence(goal, [0.01, 0.0], REST, eps_sim=0.0) == pytest.approx(-0.01)
    out = competence(goal, goal, REST, eps_sim=0.0)
    assert out == 0.0 and not np.signbit(out)


def test_vectorised_shapes_and_values() -> None:
    goals = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.0, 0.0]])
    outs = np.array([[0.3, 0.4], [0.01, 0.0], [1.0, 0.0], [9.0, 0.0]])
    sim = similarity(goals, outs, REST)
    assert sim.shape == (4,)
    np.testing.assert_allclose(sim, [-0.5, -0.01, 0.0, -1.0])
    gam = competence(goals, outs, REST)
    np.testing.assert_allclose(gam, [-0.5, 0.0, 0.0, -1.0])
    one = similarity(goals[0], outs[0], REST)
    assert isinstance(one, np.ndarray) and one.shape == () and one.dtype == np.float64
    # per-row rest
    rests = np.tile(REST, (4, 1))
    np.testing.assert_array_equal(similarity(goals, outs, rests), sim)


def test_range_on_random_points() -> None:
    rng = np.random.default_rng(3)
    g, f, r = rng.normal(size=(3, 1000, 3))
    sim = similarity(g, f, r)
    assert np.all((sim >= -1.0) & (sim <= 0.0))
    gam = competence(g, f, r, eps_sim=-0.2)
    assert np.all((gam == 0.0) | (gam <= -0.2))
    np.testing.assert_array_equal(gam[sim <= -0.2], sim[sim <= -0.2])


@pytest.mark.parametrize(
    ("goals", "outcomes", "rest", "field"),
    [
        (np.zeros(2), np.zeros(3), np.zeros(2), "outcomes"),
        (np.zeros((2, 2)), np.zeros((2, 2)), np.zeros(3), "rest"),
        (np.zeros((2, 2, 2)), np.zeros((2, 2, 2)), np.zeros(2), "goals"),
        (np.array([np.nan, 0.0]), np.zeros(2), np.zeros(2), "goals"),
        (np.zeros(2), np.array([np.inf, 0.0]), np.ones(2), "outcomes"),
    ],
)
def test_bad_input_names_the_field(
    goals: np.ndarray, outcomes: np.ndarray, rest: np.ndarray, field: str
) -> None:
    with pytest.raises(ValueError, match=field):
        similarity(goals, outcomes, rest)


@pytest.mark.parametrize("eps", [0.1, -1.5, float("nan")])
def test_bad_eps_sim(eps: float) -> None:
    with pytest.raises(ValueError, match="eps_sim"):
        competence(np.zeros(2), np.zeros(2), REST, eps_sim=eps)
