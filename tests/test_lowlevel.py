"""The low levels (``sgim.lowlevel``) and inverse models (``sgim.inverse``) on hand-made cases."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from sgim.budget import exact_replays, replay_share, shares
from sgim.inverse import InverseModel
from sgim.lowlevel import LocalParams, exploration_probability, reach
from sgim.memory import Memory
from sgim.spaces import Box
from sgim.types import Strategy

W = np.array([[1.0, 0.5, -0.2], [0.0, 1.0, 0.3]])  # a linear "arm": y = W a + c
C = np.array([0.1, -0.2])


def _linear_memory(n: int = 40, spread: float = 0.2, seed: int = 0) -> Memory:
    rng = np.random.default_rng(seed)
    a = rng.uniform(-spread, spread, (n, 3))
    mem = InverseModel().new_memory(3, 2)
    mem.add(a, a @ W.T + C)
    return mem


def test_local_sigma_formula() -> None:
    p = LocalParams(sigma_max=0.3, sigma_min=0.03, distance_scale=0.1)
    assert p.sigma(0.0) == 0.03  # next to a known outcome: the floor
    assert p.sigma(0.05) == pytest.approx(0.15)  # sigma_max * d / distance_scale
    assert p.sigma(0.5) == 0.3  # far: capped
    with pytest.raises(ValueError, match="sigma_min"):
        LocalParams(sigma_min=0.5, sigma_max=0.3)
    with pytest.raises(ValueError, match="p_random"):
        LocalParams(p_random=1.5)


def test_local_linear_reaches_a_goal_of_a_linear_map_exactly() -> None:
    mem = _linear_memory()
    goal = np.array([0.15, -0.1])
    a = InverseModel(k_local=10, ridge=1e-9, damping=1e-9).infer(mem, goal, Box.cube(3))
    np.testing.assert_allclose(W @ a + C, goal, atol=1e-6)
    # a plain nearest neighbour only replays the closest stored action
    nn = InverseModel(kind="nearest").infer(mem, goal, Box.cube(3))
    d, i = mem.nearest_outcomes(goal, 1)
    np.testing.assert_array_equal(nn, mem.actions[i[0]])
    assert np.linalg.norm(W @ nn + C - goal) == pytest.approx(d[0])


def test_local_linear_step_is_limited_to_the_neighbourhood() -> None:
    mem = _linear_memory(spread=0.01)
    goal = np.array([0.9, 0.6])  # far outside the data: at most one neighbourhood radius away
    model = InverseModel(k_local=10, step_limit=1.0)
    a = model.infer(mem, goal, Box.cube(3))
    i0 = mem.nearest_outcomes(goal, 1)[1][0]
    hood = mem.action_neighbourhoods(np.array([i0]), 10)[0][0]
    radius = np.max(np.linalg.norm(mem.actions[hood] - mem.actions[i0], axis=1))
    assert np.linalg.norm(a - mem.actions[i0]) == pytest.approx(radius)
    # and the step points toward the goal
    assert np.linalg.norm(W @ a + C - goal) < np.linalg.norm(mem.outcomes[i0] - goal)


def test_gp_one_step_is_the_posterior_mean_gauss_newton_step() -> None:
    """The ``gp`` model on seven points, by hand: length scale (six other neighbours: the root
    of the median squared distance, not the median distance), kernel, posterior mean and
    Jacobian at ``a_0``, one damped step."""
    acts = np.array(
        [[0.0, 0.0], [0.1, 0.0], [0.0, 0.1], [0.1, 0.1], [-0.1, 0.05], [0.05, -0.15], [0.2, 0.15]]
    )
    outs = np.array(
        [
            [0.0, 0.0],
            [0.12, 0.01],
            [-0.01, 0.09],
            [0.1, 0.1],
            [-0.1, 0.04],
            [0.06, -0.1],
            [0.2, 0.17],
        ]
    )
    mem = Memory(2, 2, neighbourhood_k=None)
    mem.add(acts, outs)
    goal = np.array([0.03, 0.02])
    model = InverseModel(
        kind="gp", k_gp=7, length_scale=1.2, noise=0.05, iterations=1, damping=1e-3, step_limit=10.0
    )
    got = model.infer(mem, goal, Box.cube(2))
    a0 = acts[0]  # outcome (0, 0) is the nearest to the goal
    d = np.linalg.norm(acts - a0, axis=1)
    order = np.argsort(d, kind="stable")
    ell2 = 1.2**2 * np.median(d[order][1:] ** 2)
    assert not np.isclose(ell2, (1.2 * np.median(d[order][1:])) ** 2)  # the case tells them apart
    yc = outs - outs.mean(axis=0)
    s2 = np.mean(yc**2)
    sq = ((acts[:, None] - acts[None]) ** 2).sum(-1)
    alpha = np.linalg.solve(s2 * np.exp(-sq / (2 * ell2)) + 0.05**2 * np.eye(7), yc)
    w = s2 * np.exp(-((a0 - acts) ** 2).sum(-1) / (2 * ell2))
    y_hat = outs.mean(axis=0) + w @ alpha
    jac = -(alpha.T * w) @ (a0 - acts) / ell2
    jjt = jac @ jac.T
    want = a0 + jac.T @ np.linalg.solve(jjt + 1e-3 * np.trace(jjt) * np.eye(2), goal - y_hat)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-12)
    assert np.linalg.norm(got - a0) > 0.01  # it moved


def test_gp_linear_mean_one_step_by_hand() -> None:
    """``gp_mean="linear"`` on seven points: a ridge-fitted linear map, the GP on its residuals
    with the raw outcomes' variance as signal variance, one damped step on their sum."""
    rng = np.random.default_rng(5)
    acts = rng.uniform(-0.2, 0.2, (7, 2))
    outs = np.stack([np.sin(3 * acts[:, 0]) + acts[:, 1], acts[:, 0] * acts[:, 1] * 4], 1)
    mem = Memory(2, 2, neighbourhood_k=None)
    mem.add(acts, outs)
    goal = np.array([0.05, -0.02])
    model = InverseModel(
        kind="gp", gp_mean="linear", k_gp=7, length_scale=1.3, noise=0.02, iterations=1,
        ridge=1e-3, damping=1e-3, step_limit=10.0,
    )  # fmt: skip
    got = model.infer(mem, goal, Box.cube(2))
    i0 = int(np.argmin(np.linalg.norm(outs - goal, axis=1)))
    a0 = acts[i0]
    ell2 = 1.3**2 * np.median(np.delete(((acts - a0) ** 2).sum(1), i0))
    y_m, a_m = outs.mean(axis=0), acts.mean(axis=0)
    yc, da = outs - y_m, acts - a_m
    gram = da @ da.T
    j_lin = yc.T @ np.linalg.solve(gram + 1e-3 * np.trace(gram) * np.eye(7), da)
    s2 = np.mean(yc**2)  # of the outcomes, not of the residuals
    sq = ((acts[:, None] - acts[None]) ** 2).sum(-1)
    alpha = np.linalg.solve(s2 * np.exp(-sq / (2 * ell2)) + 0.02**2 * np.eye(7), yc - da @ j_lin.T)
    w = s2 * np.exp(-((a0 - acts) ** 2).sum(-1) / (2 * ell2))
    y_hat = y_m + j_lin @ (a0 - a_m) + w @ alpha
    jac = j_lin - (alpha.T * w) @ (a0 - acts) / ell2
    jjt = jac @ jac.T
    want = a0 + jac.T @ np.linalg.solve(jjt + 1e-3 * np.trace(jjt) * np.eye(2), goal - y_hat)
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)
    assert np.linalg.norm(got - a0) > 0.01  # it moved


def test_gp_linear_mean_extrapolates_where_the_constant_mean_stalls() -> None:
    """A linear map sampled in a small ball, a goal far outside it: the constant-mean posterior
    flattens away from the data, the linear mean carries the map on (step limit lifted)."""
    mem = _linear_memory(n=60, spread=0.05)
    goal = np.array([0.5, 0.3])  # the data's outcomes lie within about 0.1 of C
    box = Box.cube(3)
    miss = {
        mean: float(
            np.linalg.norm(
                W @ InverseModel(kind="gp", gp_mean=mean, k_gp=60, step_limit=100.0, iterations=5)
                .infer(mem, goal, box) + C - goal
            )
        )
        for mean in ("constant", "linear")
    }  # fmt: skip
    assert miss["linear"] < 0.01, miss  # ridge and damping only
    assert miss["constant"] > 0.1, miss


def test_gp_likelihood_picks_the_grid_point_of_the_largest_marginal_likelihood() -> None:
    """Outcomes drawn from a GP prior (length 1.0 median distances, noise sd 0.04): the chosen
    grid point is the argmax of scipy's multivariate-normal log density (summed over the two
    outcome dimensions), and it is the generating one."""
    from scipy.stats import multivariate_normal

    rng = np.random.default_rng(11)
    acts = rng.uniform(-1, 1, (160, 4))
    sq = ((acts[:, None] - acts[None]) ** 2).sum(-1)
    a0 = acts[0]
    median_sq = float(np.median(np.sort(((acts - a0) ** 2).sum(1))[1:]))
    true = 0.3 * np.exp(-sq / (2 * 1.0 * median_sq)) + 0.04**2 * np.eye(160)
    y = rng.multivariate_normal(np.zeros(160), true, size=2).T  # (160, 2)
    yc = y - y.mean(axis=0)
    s2 = float(np.mean(yc**2))
    model = InverseModel(kind="gp", gp_hyper="likelihood", noise=0.02)
    fit = model._most_likely(sq, yc, s2, median_sq)
    assert fit is not None
    scale, sd, alpha = fit
    scores = {
        (ls, f): sum(
            multivariate_normal(
                np.zeros(160),
                s2 * np.exp(-sq / (2 * ls * ls * median_sq)) + (f * 0.02) ** 2 * np.eye(160),
            ).logpdf(yc[:, d])
            for d in range(2)
        )
        for ls in model.length_scales
        for f in model.noise_factors
    }
    ls, f = max(scores, key=scores.__getitem__)
    assert (ls, f) == (1.0, 2.0)
    assert scale == ls and sd == pytest.approx(0.04)
    cov = s2 * np.exp(-sq / (2 * ls * ls * median_sq)) + (f * 0.02) ** 2 * np.eye(160)
    np.testing.assert_allclose(alpha, np.linalg.solve(cov, yc), rtol=1e-8, atol=1e-10)
    # the same choice through the public report, on a memory holding these points
    mem = Memory(4, 2, neighbourhood_k=None)
    mem.add(acts, y)
    assert model.gp_hyperparameters(mem, y[0]) == pytest.approx((1.0, 0.04))
    fixed = InverseModel(kind="gp", length_scale=1.5, noise=0.02)
    assert fixed.gp_hyperparameters(mem, y[0]) == (1.5, 0.02)
    with pytest.raises(ValueError, match="only for kind='gp', got 'local-linear'"):
        InverseModel().gp_hyperparameters(mem, y[0])
    with pytest.raises(ValueError, match=r"goal must have shape \(2,\), got \(1, 2\)"):
        model.gp_hyperparameters(mem, y[:1])


@pytest.mark.parametrize("step", ["huge", "overflow", "invalid"])
def test_gp_step_that_overflows_stays_finite_and_within_the_limit(
    step: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Far from the data a vanishing Jacobian's damped step can overflow (a NaN action ended a
    rod run with width 0.5): a huge finite step is pulled back to the step limit, a non-finite
    one is dropped, and neither makes numpy warn (warnings are errors here: the warning had
    reached the console of ``sgim reproduce``)."""
    mem = _linear_memory(n=40, spread=0.2)
    model = InverseModel(kind="gp", iterations=2, step_limit=1.0)
    plain = model.infer(mem, np.array([0.15, -0.1]), Box.cube(3, 10.0))
    made = {
        "huge": lambda: np.full(3, 1e300),
        "overflow": lambda: np.full(3, 1e300) * 1e300,  # inf, with an overflow
        "invalid": lambda: np.full(3, np.inf) * 0.0,  # NaN, with an invalid operation
    }[step]
    monkeypatch.setattr(InverseModel, "_damped_step", lambda self, jac, r: made())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = model.infer(mem, np.array([0.15, -0.1]), Box.cube(3, 10.0))
    assert np.isfinite(got).all() and np.isfinite(plain).all()
    i0 = int(mem.nearest_outcomes(np.array([0.15, -0.1]), 1)[1][0])
    a0 = mem.actions[i0]
    radius = float(np.max(np.linalg.norm(mem.actions - a0, axis=1)))  # k_gp >= 40: all points
    if step == "huge":  # pulled back along (1, 1, 1) to the limit
        np.testing.assert_allclose(got - a0, np.full(3, radius / np.sqrt(3)), rtol=1e-12)
    else:  # dropped: the start action
        np.testing.assert_array_equal(got, a0)


def test_gp_survives_repeated_actions_with_a_tiny_assumed_noise() -> None:
    """Each action stored three times, outcomes spread over 1e4, noise 1e-6: the kernel matrix
    is singular without the relative floor on the noise variance."""
    rng = np.random.default_rng(0)
    acts = np.repeat(rng.uniform(-1, 1, (60, 7)), 3, axis=0)
    mem = Memory(7, 2, neighbourhood_k=None)
    mem.add(acts, rng.normal(size=(180, 2)) * 1e4)
    out = InverseModel(kind="gp", noise=1e-6).infer(mem, rng.normal(size=(5, 2)) * 1e4, Box.cube(7))
    assert out.shape == (5, 7) and np.isfinite(out).all() and (np.abs(out) <= 1.0).all()


def test_gp_averages_outcome_noise_that_the_linear_fit_keeps() -> None:
    """A smooth map observed with noise (sd 0.03): the posterior mean's action lands nearer the
    goals than the local-linear one (noise-free errors, 60 goals inside the data)."""
    rng = np.random.default_rng(3)
    acts = rng.uniform(-0.5, 0.5, (1500, 3))

    def f(a: np.ndarray) -> np.ndarray:
        return np.stack([np.sin(a[:, 0] + a[:, 1]), np.cos(a[:, 1]) * a[:, 2] + a[:, 0] ** 2], 1)

    mem = Memory(3, 2, neighbourhood_k=None)
    mem.add(acts, f(acts) + rng.normal(0.0, 0.03, (1500, 2)))
    goals = f(rng.uniform(-0.35, 0.35, (60, 3)))
    box = Box.cube(3, 0.5)
    err = {
        kind: float(
            np.linalg.norm(
                f(InverseModel(kind=kind, noise=0.03).infer(mem, goals, box)) - goals, axis=1
            ).mean()
        )
        for kind in ("local-linear", "gp")
    }
    assert err["gp"] < 0.8 * err["local-linear"], err


def test_reliability_ignores_copies_of_one_action_when_distinct() -> None:
    mem = Memory(2, 2, neighbourhood_k=None)
    copy = np.array([[0.0, 0.0]])
    mem.add(np.repeat(copy, 5, axis=0), np.array([[0.0, 0.0]] * 5))
    mem.add(np.array([[0.1, 0.0], [0.0, 0.1]]), np.array([[0.2, 0.0], [0.0, 0.2]]))
    goal = np.array([0.05, 0.05])
    literal = InverseModel(kind="reliability", distinct=False, k_max=5)
    # read literally, K_best is five copies of one action: the answer is a replay
    np.testing.assert_array_equal(literal.infer(mem, goal, Box.cube(2)), [0.0, 0.0])
    fixed = InverseModel(kind="reliability", distinct=True, k_max=3, sigma=1.0)
    a = fixed.infer(mem, goal, Box.cube(2))
    assert a[0] > 0 and a[1] > 0  # interpolates toward the two distinct neighbours


def test_local_reach_is_the_perturbed_inverse_action() -> None:
    mem = _linear_memory()
    goal = np.array([0.15, -0.1])
    inv = InverseModel()
    local = LocalParams(p_random=0.0, sigma_max=0.3, sigma_min=0.03, distance_scale=0.1)
    motor = Box.cube(3)
    a, strategy = reach(
        "local",
        memory=mem,
        goal=goal,
        inverse=inv,
        motor_space=motor,
        rest_outcome=np.zeros(2),
        rng=np.random.default_rng(7),
        local=local,
        explore_scale=1.0,
    )
    rng = np.random.default_rng(7)
    rng.random()  # the draw that decided against a random action
    d_c = float(mem.nearest_outcomes(goal, 1)[0][0])
    expected = inv.infer(mem, goal, motor) + local.sigma(d_c) * rng.standard_normal(3)
    np.testing.assert_array_equal(a, np.clip(expected, -1, 1))
    assert strategy == Strategy.LOCAL


def test_local_reach_takes_random_actions_at_rate_p_random() -> None:
    mem = _linear_memory()
    rng = np.random.default_rng(0)
    kinds = [
        reach(
            "local",
            memory=mem,
            goal=np.array([0.1, 0.0]),
            inverse=InverseModel(),
            motor_space=Box.cube(3),
            rest_outcome=np.zeros(2),
            rng=rng,
            local=LocalParams(p_random=0.2),
            explore_scale=1.0,
        )[1]
        for _ in range(2000)
    ]
    share = np.mean([k == Strategy.EXPLORE for k in kinds])
    assert abs(share - 0.2) < 3 * np.sqrt(0.2 * 0.8 / 2000)  # binomial, 3 sd


def test_paper_reach_explores_with_the_papers_probability() -> None:
    mem = Memory(1, 2, neighbourhood_k=None)
    mem.add(np.array([[0.0]]), np.array([[1.0, 0.0]]))
    rest = np.array([0.0, 0.0])
    # D(y_c, y_g) = 1, D(y_g, y_org) = 2: p = min(1, 0.5 * explore_scale)
    goal = np.array([2.0, 0.0])
    assert exploration_probability(mem, goal, rest, 1.0) == 0.5
    assert exploration_probability(mem, goal, rest, 4.0) == 1.0
    rng = np.random.default_rng(1)
    kinds = [
        reach(
            "paper",
            memory=mem,
            goal=goal,
            inverse=InverseModel(kind="nearest"),
            motor_space=Box.cube(1),
            rest_outcome=rest,
            rng=rng,
            local=LocalParams(),
            explore_scale=1.0,
        )
        for _ in range(2000)
    ]
    explore = np.mean([s == Strategy.EXPLORE for _, s in kinds])
    assert abs(explore - 0.5) < 3 * np.sqrt(0.25 / 2000)
    assert all(a[0] == 0.0 for a, s in kinds if s == Strategy.EXPLOIT)  # the stored action


def test_budget_shares_and_exact_replays() -> None:
    s = np.array([Strategy.LOCAL, Strategy.LOCAL, Strategy.EXPLORE, Strategy.EXPLOIT])
    sh = shares(s)
    assert sh["local"] == 0.5 and sh["explore"] == 0.25 and sh["exploit"] == 0.25
    assert sh["imitate"] == 0.0 and sum(sh.values()) == 1.0
    a = np.array([[0.0, 1.0], [1.0, 1.0], [2.0, 0.0], [0.0, 1.0]])
    rep = exact_replays(a)
    assert rep.tolist() == [False, False, False, True]
    # a demonstration received at movement 1 makes movement 1's identical action a replay
    assert exact_replays(a, np.array([[1.0, 1.0]]), np.array([1])).tolist() == [
        False,
        True,
        False,
        True,
    ]
    assert replay_share(s, rep) == pytest.approx(1 / 3)  # 3 inverse-model movements, 1 replay
