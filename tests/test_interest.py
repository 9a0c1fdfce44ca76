"""The SAGG-RIAC interest model (algorithms §3): interest, split, goal selection, state."""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sgim.interest import GoalMode, InterestModel, InterestParams, _best_cut
from sgim.io import load_state, save_state
from sgim.spaces import Box

UNIT2 = Box([0.0, 0.0], [1.0, 1.0])


def _feed(model: InterestModel, goals: Any, gammas: Any) -> None:
    for g, c in zip(goals, gammas, strict=True):
        model.update(g, float(c))


def _ref_interest(gam: list[float], zeta: int) -> float:
    """Plain-Python interest: halves of the m newest, m = min(n, zeta) rounded down to even."""
    m = min(len(gam), zeta) // 2 * 2
    if m < 2:
        return 0.0
    w = gam[len(gam) - m :]
    return abs(sum(w[: m // 2]) - sum(w[m // 2 :])) / m


def _ref_best_cut(x: np.ndarray, gam: np.ndarray, zeta: int) -> tuple[int, float] | None:
    """Brute force over every dimension and midpoint; ties: balance, then dim, then value."""
    best: tuple[float, float, int, float] | None = None
    n, d = x.shape
    for j in range(d):
        vals = sorted(set(x[:, j].tolist()))
        for a, b in itertools.pairwise(vals):
            cut = 0.5 * (a + b)
            left = [float(gam[i]) for i in range(n) if x[i, j] <= cut]
            right = [float(gam[i]) for i in range(n) if x[i, j] > cut]
            bal = float(len(left) * len(right))
            score = bal * abs(_ref_interest(left, zeta) - _ref_interest(right, zeta))
            key = (score, bal, -j, -cut)
            if best is None or key > best:
                best = key
    return None if best is None else (-best[2], -best[3])


# ----------------------------------------------------------------------------- interest formula
def test_interest_formula_hand_sequence() -> None:
    model = InterestModel(UNIT2, InterestParams(zeta=4, g_max=1000))
    gammas = [-1.0, -0.8, -0.6, -0.2, -0.1]
    # after 1: no interest; 2: |-1 - -0.8|/2; 3: newest 2 -> |-0.8 - -0.6|/2;
    # 4: |(-1 - 0.8) - (-0.6 - 0.2)|/4; 5: window of 4 slides -> |(-0.8 - 0.6) - (-0.2 - 0.1)|/4
    expected = [0.0, 0.1, 0.1, 0.25, 0.275]
    for c, e in zip(gammas, expected, strict=True):
        model.update([0.5, 0.5], c)
        (leaf,) = model.leaves()
        assert leaf.interest == pytest.approx(e, abs=1e-15)
    assert model.leaves()[0].n_goals == 5


def test_interest_below_zeta_divides_by_goals_used() -> None:
    model = InterestModel(UNIT2)  # zeta = 50
    _feed(model, [[0.2, 0.2]] * 4, [-1.0, -1.0, 0.0, 0.0])
    assert model.leaves()[0].interest == pytest.approx(2.0 / 4)
    model = InterestModel(UNIT2)
    gam = np.random.default_rng(0).uniform(-1, 0, 120)
    _feed(model, np.full((120, 2), 0.3), gam)  # identical goals: never split
    assert model.leaves()[0].interest == pytest.approx(_ref_interest(gam.tolist(), 50))
    assert model.leaves()[0].interest == pytest.approx(abs(gam[70:95].sum() - gam[95:].sum()) / 50)


# ----------------------------------------------------------------------------- split
def test_split_chooses_the_max_score_cut() -> None:
    # x < 0.5: constant competence (interest 0); x > 0.5: competence improving (interest 0.4)
    lx = [0.1, 0.2, 0.3, 0.4]
    rx = [0.6, 0.7, 0.8, 0.9]
    ys = [0.9, 0.1, 0.6, 0.3, 0.2, 0.8, 0.4, 0.7]
    rg = [-1.0, -0.8, -0.2, 0.0]
    goals, gam = [], []
    for i in range(4):  # alternate the two groups in time
        goals += [[lx[i], ys[2 * i]], [rx[i], ys[2 * i + 1]]]
        gam += [-0.5, rg[i]]
    x, g = np.array(goals), np.array(gam)
    assert _ref_best_cut(x, g, 8) == (0, 0.5)
    model = InterestModel(UNIT2, InterestParams(g_max=7, zeta=8))
    _feed(model, x[:7], g[:7])
    assert len(model.leaves()) == 1  # 7 goals: not more than g_max
    model.update(x[7], g[7])
    left, right = model.leaves()
    np.testing.assert_allclose(left.box.high, [0.5, 1.0])
    np.testing.assert_allclose(right.box.low, [0.5, 0.0])
    assert (left.n_goals, right.n_goals, left.depth, right.depth) == (4, 4, 1, 1)
    assert left.interest == 0.0
    assert right.interest == pytest.approx(0.4)


@pytest.mark.parametrize("seed", range(40))
def test_vectorised_cut_search_matches_brute_force(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 60))
    d = int(rng.integers(1, 4))
    zeta = int(rng.choice([2, 4, 8, 50]))
    # coordinates on a coarse grid (duplicates), competences multiples of 1/8 (exact sums, so
    # ties are real ties and the tie-break is tested too)
    x = rng.integers(0, 6, size=(n, d)) / 5.0
    gam = -rng.integers(0, 9, size=n) / 8.0
    got = _best_cut(x, gam, zeta, np.zeros(d), np.ones(d))
    assert got == _ref_best_cut(x, gam, zeta)


def test_no_split_for_identical_goals_then_split_on_a_new_one() -> None:
    model = InterestModel(UNIT2, InterestParams(g_max=5, zeta=4))
    _feed(model, [[0.3, 0.3]] * 12, np.linspace(-1, 0, 12))
    assert [r.n_goals for r in model.leaves()] == [12]
    model.update([0.7, 0.3], -0.5)
    leaves = model.leaves()
    assert sorted(r.n_goals for r in leaves) == [1, 12]
    big = next(r for r in leaves if r.n_goals == 12)
    assert big.box.contains([0.3, 0.3]) and not big.box.contains([0.7, 0.3])
    _feed(model, [[0.3, 0.3]] * 5, [-1.0] * 5)  # still unsplittable, nothing breaks
    assert sorted(r.n_goals for r in model.leaves()) == [1, 17]


def test_max_depth_stops_splitting() -> None:
    rng = np.random.default_rng(1)
    model = InterestModel(UNIT2, InterestParams(g_max=4, zeta=4, max_depth=2))
    _feed(model, rng.uniform(size=(300, 2)), rng.uniform(-1, 0, 300))
    leaves = model.leaves()
    assert len(leaves) == 4 and all(r.depth == 2 for r in leaves)
    assert sum(r.n_goals for r in leaves) == 300
    root_only = InterestModel(UNIT2, InterestParams(g_max=4, max_depth=0))
    _feed(root_only, rng.uniform(size=(50, 2)), rng.uniform(-1, 0, 50))
    assert len(root_only.leaves()) == 1


# ----------------------------------------------------------------------------- invariants
_coord = st.one_of(
    st.sampled_from([0.0, 0.25, 0.5, 1.0]),
    st.floats(-0.5, 1.5, allow_nan=False),
)


@settings(max_examples=60, deadline=None)
@given(
    points=st.lists(st.tuples(_coord, _coord, st.floats(-1.0, 0.0)), min_size=0, max_size=120),
    g_max=st.integers(1, 6),
    zeta=st.sampled_from([2, 4, 6]),
    max_depth=st.integers(0, 8),
)
def test_tree_invariants(
    points: list[tuple[float, float, float]], g_max: int, zeta: int, max_depth: int
) -> None:
    params = InterestParams(g_max=g_max, zeta=zeta, max_depth=max_depth)
    model = InterestModel(UNIT2, params)
    for x, y, c in points:
        model.update([x, y], c)
    leaves = model.leaves()
    st_ = model.state()
    goals, gam, owner = st_["goals"], st_["competences"], st_["leaf_of_goal"]
    # goal counts conserved
    assert model.n_goals == len(points) == sum(r.n_goals for r in leaves) == goals.shape[0]
    # partition: disjoint interiors, total volume = task-space volume
    for a, b in itertools.combinations(leaves, 2):
        overlap = np.minimum(a.box.high, b.box.high) - np.maximum(a.box.low, b.box.low)
        assert np.any(overlap <= 0.0)
    assert math.isclose(sum(r.box.volume for r in leaves), UNIT2.volume, rel_tol=1e-12)
    assert all(np.all(r.box.low >= UNIT2.low) and np.all(r.box.high <= UNIT2.high) for r in leaves)
    # every goal (clipped into the task space) inside its leaf
    for i in range(goals.shape[0]):
        assert leaves[owner[i]].box.contains(goals[i])
    np.testing.assert_array_equal(goals, np.clip([p[:2] for p in points], 0, 1).reshape(-1, 2))
    for s, r in enumerate(leaves):
        mine = owner == s
        assert r.n_goals == int(mine.sum())
        assert r.depth <= max_depth
        assert r.interest == pytest.approx(_ref_interest(gam[mine].tolist(), zeta), abs=1e-12)
        if r.n_goals > g_max:  # only unsplittable leaves hold too many goals
            assert r.depth == max_depth or np.all(goals[mine] == goals[mine][0])
    again = InterestModel.from_state(st_)
    assert _states_equal(again.state(), st_)


# ----------------------------------------------------------------------------- goal selection
def _two_leaf_model(**kw: Any) -> InterestModel:
    """[0,0.5]x[0,1] with interest 0 and [0.5,1]x[0,1] with interest 0.4 (see split test)."""
    model = InterestModel(UNIT2, InterestParams(g_max=7, zeta=8, **kw))
    lx, rx = [0.1, 0.2, 0.3, 0.4], [0.6, 0.7, 0.8, 0.9]
    ys = [0.9, 0.1, 0.6, 0.3, 0.2, 0.8, 0.4, 0.7]
    rg = [-1.0, -0.8, -0.2, 0.0]
    for i in range(4):
        model.update([lx[i], ys[2 * i]], -0.5)
        model.update([rx[i], ys[2 * i + 1]], rg[i])
    assert len(model.leaves()) == 2
    return model


def test_mode_frequencies() -> None:
    rng = np.random.default_rng(42)
    model = InterestModel(UNIT2)
    _feed(model, rng.uniform(size=(400, 2)), rng.uniform(-1, 0, 400))
    n = 20_000
    modes = np.array([int(model.sample(rng)[1]) for _ in range(n)])
    for mode, p in zip((1, 2, 3), (0.7, 0.2, 0.1), strict=True):
        count = int(np.sum(modes == mode))
        assert abs(count - n * p) <= 4 * math.sqrt(n * p * (1 - p)), (mode, count)
    assert set(modes.tolist()) == {1, 2, 3}


@pytest.mark.parametrize(
    ("probs", "allowed"), [((1.0, 0.0, 0.0), {1}), ((0.0, 0.5, 0.5), {2, 3}), ((0, 0, 1), {3})]
)
def test_zero_probability_modes_never_drawn(
    probs: tuple[float, float, float], allowed: set[int]
) -> None:
    rng = np.random.default_rng(0)
    model = _two_leaf_model(mode_probabilities=probs)
    modes = {int(model.sample(rng)[1]) for _ in range(2000)}
    assert modes == allowed


def test_leaf_choice_proportional_to_interest_minus_min() -> None:
    rng = np.random.default_rng(7)
    model = InterestModel(UNIT2, InterestParams(g_max=20, zeta=10, mode_probabilities=(1, 0, 0)))
    for i in range(600):  # competence improving faster on the right
        g = rng.uniform(size=2)
        model.update(g, -float(np.exp(-i * (g[0] + 0.1) / 100)) * rng.uniform(0.5, 1))
    leaves = model.leaves()
    interest = np.array([r.interest for r in leaves])
    assert len(leaves) > 5 and np.ptp(interest) > 0
    p = (interest - interest.min()) / (interest - interest.min()).sum()
    n = 20_000
    draws = [model.sample(rng) for _ in range(n)]
    assert {mode for _, mode in draws} == {GoalMode.INTEREST}
    goals = np.array([g for g, _ in draws])
    inside = np.array([r.box.contains(goals) for r in leaves])  # (leaves, n)
    assert np.all(inside.sum(axis=0) == 1)  # no draw on a boundary
    counts = inside.sum(axis=1)
    assert counts[np.argmin(interest)] == 0
    bound = 4 * np.sqrt(n * p * (1 - p)) + 1
    assert np.all(np.abs(counts - n * p) <= bound)


def test_one_leaf_and_equal_interests_are_uniform() -> None:
    rng = np.random.default_rng(3)
    model = InterestModel(UNIT2, InterestParams(mode_probabilities=(1, 0, 0)))
    goals = np.array([model.sample(rng)[0] for _ in range(4000)])
    assert np.all(UNIT2.contains(goals))
    np.testing.assert_allclose(goals.mean(axis=0), 0.5, atol=0.02)
    # two leaves, every competence equal: interests all 0 -> uniform over the leaves
    model = InterestModel(UNIT2, InterestParams(g_max=3, mode_probabilities=(1, 0, 0)))
    _feed(model, [[0.1, 0.5], [0.2, 0.5], [0.8, 0.5], [0.9, 0.5]], [-1.0] * 4)
    assert len(model.leaves()) == 2
    left = np.mean([model.sample(rng)[0][0] < 0.5 for _ in range(4000)])
    assert abs(left - 0.5) < 4 * math.sqrt(0.25 / 4000)


def test_mode3_goals_in_the_leaf_around_the_lowest_competence() -> None:
    rng = np.random.default_rng(11)
    model = _two_leaf_model(mode_probabilities=(0, 0, 1), mode3_sigma=1.0)
    right = model.leaves()[1]
    goals = np.array([model.sample(rng)[0] for _ in range(3000)])
    assert np.all(right.box.contains(goals))  # clipped to the leaf, never in the 0-weight leaf
    # clipping happened, to points that route to this leaf (x = 0.5 itself belongs to the left)
    assert np.any(goals[:, 0] == np.nextafter(0.5, 1)) and np.any(goals[:, 1] == 1.0)
    assert np.all(goals[:, 0] > 0.5)
    snapshot = model.state()
    for g in goals[goals[:, 0] < 0.5 + 1e-9][:20]:
        copy = InterestModel.from_state(snapshot)
        copy.update(g, -1.0)
        assert copy.state()["leaf_of_goal"][-1] == 1
    # unclipped: mean at the lowest-competence goal of the leaf, std = sigma * leaf size
    model = _two_leaf_model(mode_probabilities=(0, 0, 1), mode3_sigma=0.02)
    goals = np.array([model.sample(rng)[0] for _ in range(3000)])
    np.testing.assert_allclose(goals.mean(axis=0), [0.6, 0.1], atol=0.002)  # gamma -1 there
    np.testing.assert_allclose(goals.std(axis=0), [0.02 * 0.5, 0.02 * 1.0], rtol=0.08)


def test_mode3_ties_go_to_the_most_recent_lowest() -> None:
    rng = np.random.default_rng(2)
    model = InterestModel(UNIT2, InterestParams(mode_probabilities=(0, 0, 1), mode3_sigma=0.0))
    _feed(model, [[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]], [-0.5, -1.0, -0.7])
    assert {model.sample(rng)[0].tobytes() for _ in range(20)} == {np.array([0.3, 0.4]).tobytes()}
    _feed(model, [[0.7, 0.8], [0.9, 0.1]], [-1.0, -0.2])
    goal, mode = model.sample(rng)
    np.testing.assert_array_equal(goal, [0.7, 0.8])
    assert mode == GoalMode.LOW_COMPETENCE


def test_mode3_on_an_empty_model_is_uniform_in_the_leaf() -> None:
    rng = np.random.default_rng(5)
    model = InterestModel(Box([-2.0], [4.0]), InterestParams(mode_probabilities=(0, 0, 1)))
    goals = np.array([model.sample(rng) for _ in range(2000)], dtype=object)
    values = np.array([g[0] for g in goals[:, 0]])
    assert set(goals[:, 1].tolist()) == {GoalMode.LOW_COMPETENCE}
    assert values.min() >= -2.0 and values.max() <= 4.0
    assert abs(values.mean() - 1.0) < 0.15


def test_sample_shape_and_mode2_uniform_in_task_space() -> None:
    rng = np.random.default_rng(0)
    space = Box([-10.0, 0.0, 5.0], [10.0, 1.0, 6.0])
    model = InterestModel(space, InterestParams(mode_probabilities=(0, 1, 0)))
    goal, mode = model.sample(rng)
    assert goal.shape == (3,) and goal.dtype == np.float64 and mode is GoalMode.RANDOM
    goals = np.array([model.sample(rng)[0] for _ in range(5000)])
    assert np.all(space.contains(goals))
    tol = 4 * space.size / math.sqrt(12 * 5000)  # 4 standard errors of a uniform mean
    assert np.all(np.abs(goals.mean(axis=0) - space.centre) <= tol)


# ----------------------------------------------------------------------------- state
def _states_equal(a: dict[str, Any], b: dict[str, Any]) -> bool:
    if a.keys() != b.keys():
        return False
    for k in a:
        x, y = a[k], b[k]
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            if not (np.asarray(x).dtype == np.asarray(y).dtype and np.array_equal(x, y)):
                return False
        elif x != y:
            return False
    return True


def _landscape(goal: np.ndarray, t: int, rng: np.random.Generator) -> float:
    r = float(np.hypot(*(goal - 0.3)))
    if r > 0.4:
        return -1.0
    return -min(1.0, r * math.exp(-t / 800) + 0.05 * rng.random())


def _run(model: InterestModel, rng: np.random.Generator, steps: int, t0: int = 0) -> list[Any]:
    out = []
    for t in range(t0, t0 + steps):
        goal, mode = model.sample(rng)
        model.update(goal, _landscape(goal, t, rng))
        out.append((goal.tobytes(), int(mode)))
    return out


def test_update_many_builds_the_tree_of_one_update_per_goal() -> None:
    rng = np.random.default_rng(4)
    goals = rng.uniform(-0.2, 1.2, (1500, 2))  # some outside: clipped in both
    gammas = -np.exp(-np.arange(1500) * (goals[:, 0] + 0.2) / 300)
    one, many = (InterestModel(UNIT2, InterestParams(g_max=25, zeta=12)) for _ in range(2))
    _feed(one, goals, gammas)
    for i in range(0, 1500, 50):
        many.update_many(goals[i : i + 50], gammas[i : i + 50])
    assert len(one.leaves()) > 20 and _states_equal(one.state(), many.state())
    with pytest.raises(ValueError, match="goals must have shape"):
        many.update_many(goals[:3], gammas[:2])
    with pytest.raises(ValueError, match="finite"):
        many.update_many([[0.1, np.nan]], [-0.5])


def test_batched_goals_follow_the_rules_of_one_goal() -> None:
    """``sample_many``: the modes in their proportions, interest-mode leaves ``∝ interest - min``,
    low-competence goals in their leaf, random ones uniform in the task space."""
    rng = np.random.default_rng(7)
    model = InterestModel(UNIT2, InterestParams(g_max=20, zeta=10))
    for i in range(600):
        g = rng.uniform(size=2)
        model.update(g, -float(np.exp(-i * (g[0] + 0.1) / 100)) * rng.uniform(0.5, 1))
    leaves = model.leaves()
    interest = np.array([r.interest for r in leaves])
    goals, modes = model.sample_many(rng, 30_000)
    assert goals.shape == (30_000, 2) and modes.shape == (30_000,)
    assert np.all(UNIT2.contains(goals))
    n = len(modes)
    for mode, p in zip((1, 2, 3), (0.7, 0.2, 0.1), strict=True):
        count = int(np.sum(modes == mode))
        assert abs(count - n * p) <= 4 * math.sqrt(n * p * (1 - p)), (mode, count)
    inside = np.array([r.box.contains(goals[modes == 1]) for r in leaves])
    p = (interest - interest.min()) / (interest - interest.min()).sum()
    counts, m = inside.sum(axis=1), int(np.sum(modes == 1))
    assert counts[np.argmin(interest)] == 0
    assert np.all(np.abs(counts - m * p) <= 4 * np.sqrt(m * p * (1 - p)) + 1)
    np.testing.assert_allclose(goals[modes == 2].mean(axis=0), 0.5, atol=0.02)
    # low competence: around the lowest-competence goal of a leaf, clipped to that leaf
    low = goals[modes == 3]
    assert np.all(np.array([r.box.contains(low) for r in leaves]).sum(axis=0) >= 1)
    st = model.state()
    centres = []
    for slot in range(len(leaves)):
        ids = np.flatnonzero(st["leaf_of_goal"] == slot)
        if ids.size:
            centres.append(st["goals"][ids[np.argmin(st["competences"][ids])]])

    def to_centres(x: np.ndarray) -> float:
        return float(np.min(np.linalg.norm(x[:, None] - np.array(centres)[None], axis=2), 1).mean())

    assert to_centres(low) < 0.5 * to_centres(goals[modes == 2])  # 0.36 here
    for i in range(600, 900):  # more splits after the first batch: leaf boxes kept in step
        g = rng.uniform(size=2)
        model.update(g, -float(np.exp(-i * (g[0] + 0.1) / 100)) * rng.uniform(0.5, 1))
    leaves = model.leaves()
    assert len(leaves) > len(interest)
    goals, modes = model.sample_many(rng, 20_000)
    inside = np.array([r.box.contains(goals[modes == 1]) for r in leaves])
    weight = np.array([r.interest for r in leaves])
    p = (weight - weight.min()) / (weight - weight.min()).sum()
    counts, m = inside.sum(axis=1), int(np.sum(modes == 1))
    assert np.all(np.abs(counts - m * p) <= 4 * np.sqrt(m * p * (1 - p)) + 1)
    empty = InterestModel(UNIT2)
    g, md = empty.sample_many(rng, 500)
    assert np.all(UNIT2.contains(g)) and set(md.tolist()) <= {1, 2, 3}


def test_state_round_trip_continues_bit_identically(tmp_path: Path) -> None:
    params = InterestParams(g_max=30, zeta=20)
    model = InterestModel(UNIT2, params)
    _run(model, np.random.default_rng(1), 3000)
    assert len(model.leaves()) > 10
    path = tmp_path / "interest.npz"
    save_state(path, {"interest": model.state()})
    loaded = InterestModel.from_state(load_state(path)["interest"])
    direct = InterestModel.from_state(model.state())
    assert [r.interest for r in loaded.leaves()] == [r.interest for r in model.leaves()]
    runs = [_run(m, np.random.default_rng(9), 1500, t0=3000) for m in (model, loaded, direct)]
    assert runs[0] == runs[1] == runs[2]
    assert _states_equal(model.state(), loaded.state())
    assert _states_equal(model.state(), direct.state())
    assert loaded.params == params and loaded.task_space == UNIT2


def test_from_state_rejects_inconsistent_state() -> None:
    model = _two_leaf_model()
    st_ = model.state()
    bad = dict(st_, leaf_of_goal=np.zeros(3, dtype=np.int64))
    with pytest.raises(ValueError, match="leaf_of_goal"):
        InterestModel.from_state(bad)
    bad = dict(st_, leaf_of_goal=1 - st_["leaf_of_goal"])  # goals in the wrong leaves
    with pytest.raises(ValueError, match="outside its box"):
        InterestModel.from_state(bad)
    with pytest.raises(ValueError, match="version"):
        InterestModel.from_state(dict(st_, version=99))


# ----------------------------------------------------------------------------- validation
def test_update_clips_goals_into_the_task_space() -> None:
    model = InterestModel(Box.cube(2))
    model.update([2.0, -3.0], -1.0)
    np.testing.assert_array_equal(model.state()["goals"], [[1.0, -1.0]])
    assert model.n_goals == 1


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"g_max": 0}, "g_max"),
        ({"g_max": 2.5}, "g_max"),
        ({"zeta": 1}, "zeta"),
        ({"zeta": 7}, "zeta"),
        ({"max_depth": -1}, "max_depth"),
        ({"mode_probabilities": (0.7, 0.2, 0.2)}, "mode_probabilities"),
        ({"mode_probabilities": (1.2, -0.2, 0.0)}, "mode_probabilities"),
        ({"mode_probabilities": (0.5, 0.5)}, "mode_probabilities"),
        ({"mode_probabilities": (float("nan"), 0.5, 0.5)}, "mode_probabilities"),
        ({"mode3_sigma": -0.1}, "mode3_sigma"),
        ({"mode3_sigma": float("inf")}, "mode3_sigma"),
    ],
)
def test_bad_params_name_the_field(kwargs: dict[str, Any], field: str) -> None:
    with pytest.raises(ValueError, match=field):
        InterestParams(**kwargs)


def test_params_json_round_trip_and_hashable() -> None:
    p = InterestParams(g_max=10, zeta=4, max_depth=3, mode_probabilities=(0.5, 0.25, 0.25))
    assert InterestParams.from_json(p.to_json()) == p
    assert hash(p) == hash(InterestParams.from_json(p.to_json()))


@pytest.mark.parametrize(
    ("goal", "competence", "field"),
    [
        ([0.5], -0.5, "goal"),
        ([0.5, np.nan], -0.5, "goal"),
        ([0.5, 0.5], float("nan"), "competence"),
        ([0.5, 0.5], "high", "competence"),
    ],
)
def test_bad_update_names_the_field(goal: Any, competence: Any, field: str) -> None:
    model = InterestModel(UNIT2)
    with pytest.raises(ValueError, match=field):
        model.update(goal, competence)
    assert model.n_goals == 0


def test_bad_constructor_arguments() -> None:
    with pytest.raises(ValueError, match="task_space"):
        InterestModel((0, 1))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="params"):
        InterestModel(UNIT2, {"g_max": 3})  # type: ignore[arg-type]


@pytest.mark.parametrize(("literal", "expected"), [(False, 2.0 / 4), (True, 2.0 / 50)])
def test_interest_below_zeta_divides_by_window_or_zeta(literal: bool, expected: float) -> None:
    model = InterestModel(Box.cube(2), InterestParams(zeta=50, divide_by_zeta=literal))
    for gamma in (-1.0, -1.0, 0.0, 0.0):  # older half sums to -2, newer half to 0
        model.update(np.array([0.1, 0.1]), gamma)
    assert model.leaves()[0].interest == pytest.approx(expected)
    back = InterestModel.from_state(model.state())
    assert back.leaves()[0].interest == pytest.approx(expected)
    with pytest.raises(ValueError, match="divide_by_zeta must be true or false"):
        InterestParams(divide_by_zeta=1)  # type: ignore[arg-type]
