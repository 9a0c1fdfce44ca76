"""Inverse model (algorithms §2): recovery on a smooth map, reliability, coefficients, checks."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sgim.envs import make_env
from sgim.envs.arm import PlanarArm
from sgim.inverse import InverseModel, gaussian_coefficients
from sgim.memory import Memory
from sgim.spaces import Box


def filled(env: PlanarArm, n: int, seed: int, **kw: object) -> Memory:
    rng = np.random.default_rng(seed)
    mem = Memory(env.motor_space.dim, 2, **kw)  # type: ignore[arg-type]
    acts = env.motor_space.sample(rng, n)
    mem.add(acts, env.execute(acts, rng).outcomes)
    return mem


def test_recovers_actions_of_a_smooth_map() -> None:
    """3-joint arm, 4000 random noisy samples (noise sd 0.005): reaching reachable goals with the
    inferred action (executed without noise) errs by about one sample spacing."""
    arm = make_env("arm3")
    assert isinstance(arm, PlanarArm)
    mem = filled(arm, 4000, seed=1)
    rng = np.random.default_rng(2)
    goals = arm.forward(arm.motor_space.sample(rng, 300))
    acts = InverseModel(kind="reliability", distinct=False).infer(mem, goals, arm.motor_space)
    err = np.linalg.norm(arm.forward(acts) - goals, axis=1)
    assert np.mean(err) < 0.015  # measured 0.011-0.012 over seeds
    assert np.quantile(err, 0.9) < 0.03  # measured 0.020-0.022
    # an order of magnitude better than the spread of the reachable outcomes
    assert np.mean(err) < 0.05 * np.mean(np.linalg.norm(goals - goals.mean(0), axis=1))


def test_reliability_prefers_the_reproducible_neighbourhood() -> None:
    """Candidate 0 sits on the goal but its action neighbourhood scatters (var 1.6); candidates
    5-9 are 0.09-0.11 away with var 8e-5: alpha = 0.5 picks the reproducible one (the nearest of
    them, point 9), alpha = 0 the nearest outcome."""
    acts = np.r_[np.arange(5) * 0.01, 0.5 + np.arange(5) * 0.01][:, None]
    outs = np.array(
        [[0, 0], [1, 1], [-1, 1], [1, -1], [-1, -1],
         [0.1, 0], [0.1, 0.01], [0.1, -0.01], [0.11, 0], [0.09, 0]]
    )  # fmt: skip
    mem = Memory(1, 2)
    mem.add(acts, outs)
    motor = Box([-1.0], [1.0])
    goal = np.zeros(2)
    res = InverseModel(kind="reliability", distinct=False).explain(mem, goal, motor)
    assert res.candidates[0, res.best[0]] == 9
    np.testing.assert_array_equal(res.neighbourhood[0], [9, 8, 7, 6, 5])
    pos0 = int(np.flatnonzero(res.candidates[0] == 0)[0])
    np.testing.assert_allclose(res.variances[0, pos0], 1.6)
    np.testing.assert_allclose(res.reliabilities[0, pos0], 0.8)
    np.testing.assert_allclose(res.reliabilities[0, res.best[0]], 0.09 + 0.5 * 8e-5, rtol=1e-9)
    np.testing.assert_allclose(res.sigma, [np.sqrt(8e-5)], rtol=1e-9)
    np.testing.assert_allclose(res.actions, [[0.54]], atol=1e-4)  # weight on y = (0.09, 0)
    near = InverseModel(kind="reliability", distinct=False, alpha=0.0).explain(mem, goal, motor)
    assert near.candidates[0, near.best[0]] == 0
    assert near.sigma[0] == 0.0  # capped by the distance 0 of the goal to outcome 0
    np.testing.assert_array_equal(near.actions, [[0.0]])


def test_gaussian_coefficients_hand_example() -> None:
    e = np.array([1.0, math.exp(-0.5), math.exp(-2.0)])
    np.testing.assert_allclose(gaussian_coefficients([0.0, 1.0, 4.0], 1.0), e / e.sum())
    np.testing.assert_allclose(e / e.sum(), [0.574097, 0.348207, 0.077696], atol=1e-6)
    # exp(-5e5) underflows to 0; subtracting the largest exponent keeps the ratio e^-0.5
    w = gaussian_coefficients([1e6, 1e6 + 1.0], 1.0)
    np.testing.assert_allclose(w, [1 / (1 + math.exp(-0.5)), 1 - 1 / (1 + math.exp(-0.5))])
    np.testing.assert_array_equal(gaussian_coefficients([2.0, 1.0, 1.0], 0.0), [0.0, 0.5, 0.5])
    rows = gaussian_coefficients([[0.0, 2.0], [0.0, 2.0]], [1.0, 0.0])  # sigma per row
    np.testing.assert_allclose(
        rows, [[1 / (1 + math.exp(-1)), 1 - 1 / (1 + math.exp(-1))], [1.0, 0.0]]
    )
    with pytest.raises(ValueError, match="sigma must be finite and >= 0"):
        gaussian_coefficients([1.0], -1.0)
    with pytest.raises(ValueError, match="sq_dist must be finite and >= 0"):
        gaussian_coefficients([np.nan], 1.0)


def test_interpolation_hand_example() -> None:
    """L = {y0}; K_0 = all three points; a fixed sigma = 0.5 gives coef ∝ exp(-2 d^2)."""
    mem = Memory(2, 2)
    mem.add([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    model = InverseModel(kind="reliability", distinct=False, l_max=1, k_max=3, sigma=0.5)
    goal = np.array([0.2, 0.1])
    d2 = np.array([0.05, 0.65, 0.85])
    c = np.exp(-d2 / (2 * 0.25))
    c /= c.sum()
    want = c[1] * np.array([1.0, 0.0]) + c[2] * np.array([0.0, 1.0])
    np.testing.assert_allclose(model.infer(mem, goal, Box.cube(2)), want, rtol=1e-12)
    res = model.explain(mem, goal, Box.cube(2))
    np.testing.assert_allclose(res.coefficients[0], c, rtol=1e-12)
    np.testing.assert_allclose(res.distances[0], [np.sqrt(0.05)])


def test_batched_equals_single_bit_for_bit() -> None:
    arm = PlanarArm(joints=7)
    mem = filled(arm, 3000, seed=4)
    goals = np.random.default_rng(5).uniform(-1, 1, (129, 2))
    for model in (
        InverseModel(kind="reliability", distinct=False),
        InverseModel(kind="reliability", distinct=False, sigma=0.05),
        InverseModel(kind="reliability", distinct=False, sigma_cap=None, sigma_scale=0.5),
        # k_max != neighbourhood_k: computed on demand
        InverseModel(kind="reliability", distinct=False, k_max=3, l_max=4),
    ):
        batch = model.infer(mem, goals, arm.motor_space)
        assert batch.shape == (129, 7)
        single = np.array([model.infer(mem, g, arm.motor_space) for g in goals])
        np.testing.assert_array_equal(batch, single)
        np.testing.assert_array_equal(batch, model.explain(mem, goals, arm.motor_space).actions)


@pytest.mark.parametrize("kind", ["local-linear", "gp", "gp-likelihood", "nearest", "reliability"])
def test_models_computed_goal_by_goal_give_the_same_bits_in_a_batch(kind: str) -> None:
    arm = PlanarArm(joints=7)
    mem = filled(arm, 3000, seed=4, neighbourhood_k=None)
    goals = np.random.default_rng(5).uniform(-1, 1, (40, 2))
    if kind == "gp-likelihood":
        model = InverseModel(kind="gp", gp_hyper="likelihood")
    else:
        model = InverseModel(kind=kind)  # type: ignore[arg-type]
    batch = model.infer(mem, goals, arm.motor_space)
    single = np.array([model.infer(mem, g, arm.motor_space) for g in goals])
    np.testing.assert_array_equal(batch, single)
    assert arm.motor_space.contains(batch).all()


@pytest.mark.parametrize("kind", ["local-linear", "nearest", "reliability"])
def test_batch_of_goals_computes_the_same_actions(kind: str) -> None:
    """``infer_batch`` (SAGG-RIAC's goals per ask): the local-linear fit stacked over goals
    equals ``infer`` up to rounding; other kinds are ``infer`` itself."""
    arm = PlanarArm(joints=7)
    mem = filled(arm, 3000, seed=4, neighbourhood_k=None)
    goals = np.random.default_rng(5).uniform(-1, 1, (40, 2))
    model = InverseModel(kind=kind)  # type: ignore[arg-type]
    batch = model.infer_batch(mem, goals, arm.motor_space)
    single = model.infer(mem, goals, arm.motor_space)
    if kind == "local-linear":
        np.testing.assert_allclose(batch, single, rtol=0, atol=1e-12)
        assert not np.array_equal(batch, mem.actions[mem.nearest_outcomes(goals, 1)[1][:, 0]])
    else:
        np.testing.assert_array_equal(batch, single)


def test_batch_of_goals_keeps_the_anchor_where_nothing_can_be_fitted() -> None:
    """One stored action (copies of it), or outcomes that do not vary: ``a_0`` itself, as in
    ``infer``; a memory of one point: that point."""
    box = Box([-1.0, -1.0], [1.0, 1.0])
    model = InverseModel(kind="local-linear")
    goals = np.array([[0.5, 0.5], [-0.2, 0.1]])
    for acts, outs in (
        (np.tile([[0.3, -0.4]], (6, 1)), np.random.default_rng(0).normal(size=(6, 2))),
        # outcomes that do not vary (means exact: dY = 0)
        (np.random.default_rng(1).uniform(-1, 1, (6, 2)), np.tile([[0.5, 0.25]], (6, 1))),
        (np.array([[0.3, -0.4]]), np.array([[0.0, 0.0]])),
    ):
        mem = Memory(2, 2, neighbourhood_k=None)
        mem.add(acts, outs)
        batch = model.infer_batch(mem, goals, box)
        np.testing.assert_array_equal(batch, model.infer(mem, goals, box))
        anchors = mem.actions[mem.nearest_outcomes(goals, 1)[1][:, 0]]
        np.testing.assert_array_equal(batch, anchors)


def test_neighbourhood_cache_does_not_change_answers() -> None:
    arm = PlanarArm(joints=5)
    cached, plain = filled(arm, 1500, seed=6), filled(arm, 1500, seed=6, neighbourhood_k=None)
    goals = np.random.default_rng(7).uniform(-1, 1, (50, 2))
    model = InverseModel(kind="reliability", distinct=False)
    np.testing.assert_array_equal(
        model.infer(cached, goals, arm.motor_space), model.infer(plain, goals, arm.motor_space)
    )


def test_small_memory_uses_what_there_is_and_output_is_clipped() -> None:
    mem = Memory(2, 2)
    mem.add([[1.0, -1.0], [0.9, -0.8], [1.0, 1.0]], [[0.0, 0.0], [0.1, 0.0], [1.0, 1.0]])
    res = InverseModel(kind="reliability", distinct=False).explain(mem, [0.05, 0.0], Box.cube(2))
    assert res.candidates.shape == (1, 3) and res.neighbourhood.shape == (1, 3)
    np.testing.assert_allclose(res.coefficients.sum(), 1.0)
    small = Box([-0.5, -0.5], [0.5, 0.5])
    a = InverseModel(kind="reliability", distinct=False).infer(mem, [0.05, 0.0], small)
    assert a.shape == (2,) and np.all(np.abs(a) <= 0.5)
    np.testing.assert_array_equal(a, [0.5, -0.5])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"l_max": 0}, "l_max must be a positive integer, got 0"),
        ({"l_max": 2.5}, "l_max must be a positive integer, got 2.5"),
        ({"k_max": True}, "k_max must be a positive integer, got True"),
        ({"k_max": -3}, "k_max must be a positive integer, got -3"),
        ({"alpha": -0.1}, "alpha must be a finite number >= 0, got -0.1"),
        ({"alpha": float("nan")}, "alpha must be a finite number >= 0, got nan"),
        ({"sigma": 0.0}, "sigma must be None or a finite number > 0, got 0.0"),
        ({"sigma": "wide"}, "sigma must be None or a finite number > 0, got 'wide'"),
        ({"sigma_scale": 0}, "sigma_scale must be a finite number > 0, got 0"),
        ({"sigma_cap": -1.0}, "sigma_cap must be None or a finite number > 0, got -1.0"),
        ({"k_gp": 0}, "k_gp must be a positive integer, got 0"),
        ({"gp_mean": "quadratic"}, "gp_mean must be 'constant' or 'linear', got 'quadratic'"),
        ({"gp_hyper": "cv"}, "gp_hyper must be 'fixed' or 'likelihood', got 'cv'"),
        ({"length_scales": ()}, r"length_scales must be a non-empty list of numbers > 0, got \[\]"),
        ({"noise_factors": (1.0, -2.0)}, "noise_factors must be a non-empty list of numbers > 0"),
        ({"iterations": 1.5}, "iterations must be a positive integer, got 1.5"),
        ({"noise": 0.0}, "noise must be a finite number > 0, got 0.0"),
        ({"length_scale": float("inf")}, "length_scale must be a finite number > 0, got inf"),
    ],
)
def test_bad_hyperparameters_raise(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        InverseModel(**kwargs)  # type: ignore[arg-type]


def test_bad_calls_raise() -> None:
    model = InverseModel(kind="reliability", distinct=False)
    with pytest.raises(ValueError, match="memory is empty"):
        model.infer(Memory(2, 2), [0.0, 0.0], Box.cube(2))
    mem = Memory(2, 2)
    mem.add([0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ValueError, match="motor_space has dimension 3, memory actions have 2"):
        model.infer(mem, [0.0, 0.0], Box.cube(3))
    with pytest.raises(ValueError, match=r"goal must have shape \(2,\) or \(Q, 2\), got \(3,\)"):
        model.infer(mem, [0.0, 0.0, 0.0], Box.cube(2))
    with pytest.raises(ValueError, match="goal must be finite"):
        model.infer(mem, [np.inf, 0.0], Box.cube(2))
