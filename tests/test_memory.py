"""Memory: exact NN against brute force, neighbourhood caches, state round trip, validation."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import sgim.memory as memory_module
from sgim.envs.arm import PlanarArm
from sgim.inverse import InverseModel
from sgim.io import load_state, save_state
from sgim.memory import (
    Memory,
    action_sq_distances,
    outcome_sq_distances,
    outcome_variance,
)


@contextlib.contextmanager
def small_index() -> Iterator[None]:
    """Shrink every size threshold so that small memories use the kd-tree, the float32 scan and
    the sampled scan bound (the code paths of a large memory)."""
    with (
        mock.patch.object(memory_module, "_SCAN_EXACT_MAX", 3),
        mock.patch.object(memory_module, "_SAMPLE_SIZE", 2),
        mock.patch.object(memory_module._OutcomeIndex, "BLOCK", 3),
        mock.patch.object(memory_module._OutcomeIndex, "FACTOR", 2),
        mock.patch.object(memory_module._ActionTiers, "BLOCK", 4),
        mock.patch.object(memory_module._ActionTiers, "FACTOR", 3),
    ):
        yield


def brute(
    points: np.ndarray, q: np.ndarray, k: int, sq: Callable[..., np.ndarray] = action_sq_distances
) -> tuple[np.ndarray, np.ndarray]:
    d2 = sq(points, q)
    order = np.lexsort((np.arange(len(points)), d2))[:k]
    return np.sqrt(d2[order]), order


def check_against_brute(mem: Memory, k: int, queries_y: np.ndarray, queries_a: np.ndarray) -> None:
    A, Y = mem.actions, mem.outcomes
    for q in queries_y:
        dist, idx = mem.nearest_outcomes(q, k)
        bd, bi = brute(Y, q, k, outcome_sq_distances)
        np.testing.assert_array_equal(idx, bi)
        np.testing.assert_array_equal(dist, bd)
    dist, idx = mem.nearest_outcomes(queries_y, k)  # batched path
    for r, q in enumerate(queries_y):
        bd, bi = brute(Y, q, k, outcome_sq_distances)
        np.testing.assert_array_equal(idx[r], bi)
        np.testing.assert_array_equal(dist[r], bd)
    for q in queries_a:
        dist, idx = mem.nearest_actions(q, k)
        bd, bi = brute(A, q, k)
        np.testing.assert_array_equal(idx, bi)
        np.testing.assert_array_equal(dist, bd)
    # neighbourhoods of every stored point: cached (k = neighbourhood_k) and on demand (k + 1)
    for kk in {mem.neighbourhood_k or 5, k}:
        kidx, var = mem.action_neighbourhoods(np.arange(len(mem)), kk)
        for p in range(len(mem)):
            _, bi = brute(A, A[p], kk)
            np.testing.assert_array_equal(kidx[p], bi)
            assert var[p] == outcome_variance(Y[bi])
            np.testing.assert_allclose(var[p], np.var(Y[bi], axis=0).sum(), atol=1e-12)


grid_points = st.integers(-3, 3).map(lambda v: v * 0.5)


@st.composite
def datasets(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, int]:
    n_a = draw(st.integers(1, 4))
    n = draw(st.integers(1, 40))
    coarse = draw(st.booleans())  # coarse grid: many exact ties and duplicates
    if coarse:
        A = np.array(
            draw(
                st.lists(st.lists(grid_points, min_size=n_a, max_size=n_a), min_size=n, max_size=n)
            )
        )
        Y = np.array(
            draw(st.lists(st.lists(grid_points, min_size=2, max_size=2), min_size=n, max_size=n))
        )
    else:
        seed = draw(st.integers(0, 2**32 - 1))
        rng = np.random.default_rng(seed)
        A = rng.uniform(-1, 1, (n, n_a))
        Y = rng.normal(size=(n, 2))
        dup = draw(st.integers(0, n - 1))
        A[dup:] = A[: n - dup] if draw(st.booleans()) else A[dup:]
    k = draw(st.integers(1, 8))
    return A, Y, k


@settings(max_examples=100, deadline=None, derandomize=True)
@given(data=datasets(), small=st.booleans(), neigh=st.sampled_from([None, 1, 3, 5]))
def test_queries_equal_brute_force(
    data: tuple[np.ndarray, np.ndarray, int], small: bool, neigh: int | None
) -> None:
    A, Y, k = data
    ctx = small_index() if small else contextlib.nullcontext()
    with ctx:
        mem = Memory(A.shape[1], 2, neighbourhood_k=neigh)
        # insert one by one and in batches; check as the memory grows
        half = len(A) // 2
        for i in range(half):
            mem.add(A[i], Y[i])
        if half:
            check_against_brute(mem, k, Y[:3] + 0.25, A[:3] + 0.5)
        mem.add(A[half:], Y[half:])
        assert len(mem) == len(A)
        rng = np.random.default_rng(0)
        qy = np.vstack([Y[:4], rng.normal(size=(3, 2)), np.round(rng.normal(size=(2, 2)) * 2) / 2])
        qa = np.vstack([A[:3], rng.uniform(-1, 1, (2, A.shape[1]))])
        check_against_brute(mem, k, qy, qa)
        if small and len(A) >= 8:
            assert mem._oindex.tree is not None  # the kd-tree tiers were exercised
            assert mem._aindex is not None and mem._aindex.tree is not None
            if bin(len(A) // 3).count("1") >= 2:  # several outcome trees (BLOCK 3, FACTOR 2)
                assert len(mem._oindex.trees) >= 2


def test_duplicates_straddling_the_tree_boundary_are_decided_by_index() -> None:
    """Many equal outcomes in both tiers: the tree's extra answer ties with the k-th one, which
    forces the enlarged re-query; the answer must still be the lowest indices."""
    with small_index():
        mem = Memory(1, 2)
        ys = np.zeros((62, 2))
        ys[::3] = 1.0  # every third point elsewhere
        mem.add(np.arange(62.0)[:, None], ys)
        assert 0 < mem._oindex.tree_end < 62 and len(mem._oindex.trees) >= 2
        want = np.flatnonzero(ys[:, 0] == 0)[:7]
        for q in (np.zeros(2), np.zeros((3, 2))):
            dist, idx = mem.nearest_outcomes(q, 7)
            np.testing.assert_array_equal(idx.reshape(-1, 7), np.tile(want, (idx.size // 7, 1)))
            assert np.all(dist == 0.0)


@pytest.mark.parametrize("n_a", [24, 50])
def test_large_scan_paths_equal_brute_force(n_a: int) -> None:
    """Real sizes (float32 scan with sampling, kd-tree + buffer), random and clustered actions."""
    rng = np.random.default_rng(n_a)
    arm = PlanarArm(joints=n_a)
    n = 5000
    A = rng.uniform(-1, 1, (n, n_a))
    A[3000:3500] = np.clip(A[:500] + rng.uniform(-0.02, 0.02, (500, n_a)), -1, 1)  # clusters
    A[3500:3600] = A[100:200]  # exact duplicates
    Y = arm.execute(A, rng).outcomes
    Y[4000:4050] = Y[10:60]  # duplicate outcomes
    mem = Memory(n_a, 2)
    mem.add(A, Y)
    assert mem._oindex.tree is not None and mem._oindex.tree_end < n  # both tiers in use
    qy = np.vstack([Y[rng.integers(0, n, 20)], rng.uniform(-1, 1, (20, 2))])
    qa = np.vstack([A[rng.integers(0, n, 5)], rng.uniform(-1, 1, (5, n_a))])
    for q in qy:
        bd, bi = brute(Y, q, 10, outcome_sq_distances)
        dist, idx = mem.nearest_outcomes(q, 10)
        np.testing.assert_array_equal(idx, bi)
        np.testing.assert_array_equal(dist, bd)
    dist, idx = mem.nearest_outcomes(qy, 10)
    for r, q in enumerate(qy):
        np.testing.assert_array_equal(idx[r], brute(Y, q, 10, outcome_sq_distances)[1])
    for q in qa:
        np.testing.assert_array_equal(mem.nearest_actions(q, 5)[1], brute(A, q, 5)[1])
    points = rng.integers(0, n, 200)
    kidx, var = mem.action_neighbourhoods(points, 5)
    for j, p in enumerate(points):
        _, bi = brute(A, A[p], 5)
        np.testing.assert_array_equal(kidx[j], bi)
        assert var[j] == outcome_variance(Y[bi])


def test_scan_is_exact_for_badly_scaled_actions() -> None:
    """A huge common offset makes the float32 band cover everything: slower, still exact."""
    rng = np.random.default_rng(3)
    A = 1e6 + rng.integers(0, 4, (900, 3)) * 1e-3 + rng.uniform(0, 1e-9, (900, 3))
    Y = rng.normal(size=(900, 2))
    mem = Memory(3, 2, neighbourhood_k=4)
    mem.add(A, Y)
    for p in rng.integers(0, 900, 30):
        np.testing.assert_array_equal(
            mem.action_neighbourhoods(np.array([p]), 4)[0][0], brute(A, A[p], 4)[1]
        )
        np.testing.assert_array_equal(
            mem.nearest_actions(A[p] + 1e-4, 3)[1], brute(A, A[p] + 1e-4, 3)[1]
        )


def test_tied_distances_break_by_lower_index() -> None:
    mem = Memory(1, 2)
    pts = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0], [0.0, 0.0], [0.0, 1.0]])
    mem.add(np.zeros((6, 1)), pts)
    dist, idx = mem.nearest_outcomes(np.zeros(2), 4)
    np.testing.assert_array_equal(idx, [4, 0, 1, 2])
    np.testing.assert_array_equal(dist, [0.0, 1.0, 1.0, 1.0])
    # all six actions are equal: every neighbourhood is the five lowest indices
    kidx, var = mem.action_neighbourhoods(np.arange(6), 5)
    np.testing.assert_array_equal(kidx, np.tile(np.arange(5), (6, 1)))
    np.testing.assert_allclose(var, np.var(pts[:5], axis=0).sum())


def test_small_memory_returns_what_there_is_and_empty_is_empty() -> None:
    mem = Memory(2, 2)
    d, i = mem.nearest_outcomes([0.0, 0.0], 3)
    assert d.shape == (0,) and i.shape == (0,)
    d, i = mem.nearest_actions(np.zeros((4, 2)), 3)
    assert d.shape == (4, 0)
    mem.add([0.5, 0.5], [1.0, 2.0])
    mem.add([0.0, 0.5], [3.0, 2.0])
    d, i = mem.nearest_outcomes([[0.0, 0.0], [3.0, 2.0]], 10)
    assert d.shape == (2, 2)
    np.testing.assert_array_equal(i, [[0, 1], [1, 0]])
    kidx, var = mem.action_neighbourhoods([0, 1], 5)
    np.testing.assert_array_equal(kidx, [[0, 1], [1, 0]])
    np.testing.assert_array_equal(var, [1.0, 1.0])  # Var(1, 3) + Var(2, 2) = 1 + 0


def test_single_query_cache_is_invisible() -> None:
    rng = np.random.default_rng(5)
    mem, fresh = Memory(3, 2), Memory(3, 2)
    A, Y = rng.uniform(-1, 1, (3000, 3)), rng.normal(size=(3000, 2))
    mem.add(A, Y)
    fresh.add(A, Y)
    g = np.array([0.1, -0.2])
    d1, i1 = mem.nearest_outcomes(g, 1)
    d10, i10 = mem.nearest_outcomes(g, 10)  # from the cache of the first call
    i1[0] = -1  # returned arrays are copies: mutating them must not corrupt the cache
    d40, i40 = mem.nearest_outcomes(g, 40)  # more than cached: recomputed
    for k, (d, i) in {10: (d10, i10), 40: (d40, i40)}.items():
        fd, fi = fresh.nearest_outcomes(g, k)
        np.testing.assert_array_equal(i, fi)
        np.testing.assert_array_equal(d, fd)
    assert mem.nearest_outcomes(g, 1)[1][0] == fi[0]
    mem.add(A[0], g)  # an insert invalidates it
    assert mem.nearest_outcomes(g, 1)[1][0] == 3000


def test_views_are_read_only_and_in_insertion_order() -> None:
    mem = Memory(2, 1)
    mem.add([[1.0, 2.0], [3.0, 4.0]], [[5.0], [6.0]])
    np.testing.assert_array_equal(mem.actions, [[1.0, 2.0], [3.0, 4.0]])
    np.testing.assert_array_equal(mem.outcomes, [[5.0], [6.0]])
    with pytest.raises(ValueError):
        mem.actions[0, 0] = 9.0
    with pytest.raises(ValueError):
        mem.outcomes[0, 0] = 9.0


def test_distance_functions_are_batch_independent() -> None:
    """The exactness contract relies on one row's distance not depending on its batch."""
    rng = np.random.default_rng(7)
    for d in (2, 3, 8, 24, 50):
        P, q = rng.normal(size=(300, d)), rng.normal(size=d)
        for f in (action_sq_distances, outcome_sq_distances):
            full = f(P, q)
            assert all(f(P[i : i + 1], q)[0] == full[i] for i in range(0, 300, 7))
            assert all(f(P[i], q) == full[i] for i in range(0, 300, 11))
    Ys = rng.normal(size=(50, 5, 2))
    full = outcome_variance(Ys)
    assert all(outcome_variance(Ys[i]) == full[i] for i in range(50))


def _grow(mem: Memory, A: np.ndarray, Y: np.ndarray, goals: np.ndarray) -> list:
    out = []
    for a, y, g in zip(A, Y, goals, strict=True):
        mem.add(a, y)
        out.append(
            (
                *mem.nearest_outcomes(g, 7),
                *mem.nearest_actions(a + 0.01, 3),
                *mem.action_neighbourhoods(np.array([0, len(mem) - 1]), 5),
            )
        )
    return out


@pytest.mark.parametrize("neigh", [5, None])
def test_state_round_trip_answers_identically(tmp_path: Path, neigh: int | None) -> None:
    rng = np.random.default_rng(11)
    n_a = 6
    A = np.round(rng.uniform(-1, 1, (3000, n_a)), 1)  # coarse: plenty of ties
    Y = np.round(rng.normal(size=(3000, 2)), 1)
    goals = np.round(rng.normal(size=(3000, 2)), 1)
    mem = Memory(n_a, 2, neighbourhood_k=neigh)
    mem.add(A[:2500], Y[:2500])
    save_state(tmp_path / "m.npz", {"memory": mem.state()})
    copy = Memory.from_state(load_state(tmp_path / "m.npz")["memory"])
    assert len(copy) == 2500 and copy.neighbourhood_k == neigh
    np.testing.assert_array_equal(copy.actions, mem.actions)
    assert copy._oindex.tree_end == mem._oindex.tree_end
    if neigh is not None:  # restored in one pass from the saved indices: the same bits
        for name in ("_kidx", "_kd2", "_var", "_rthr"):
            np.testing.assert_array_equal(getattr(copy, name)[:2500], getattr(mem, name)[:2500])
        for x, y in zip(
            copy.action_neighbourhoods(np.arange(2500), 5),
            mem.action_neighbourhoods(np.arange(2500), 5),
            strict=True,
        ):
            np.testing.assert_array_equal(x, y)
    assert mem._aindex is not None and copy._aindex is not None
    assert copy._aindex.tree_end == mem._aindex.tree_end > 0
    ours = _grow(mem, A[2500:], Y[2500:], goals[2500:])
    theirs = _grow(copy, A[2500:], Y[2500:], goals[2500:])
    for a, b in zip(ours, theirs, strict=True):
        for x, y in zip(a, b, strict=True):
            np.testing.assert_array_equal(x, y)
            assert x.dtype == y.dtype


def _run(mem: Memory, rng: np.random.Generator, steps: int, arm: PlanarArm) -> None:
    model = InverseModel(kind="reliability", distinct=False)
    motor = arm.motor_space
    for _ in range(steps):
        g = rng.uniform(-1, 1, 2)
        a = model.infer(mem, g, motor) if rng.random() < 0.7 else motor.sample(rng)
        mem.add(a, arm.execute(a[None, :], rng).outcomes[0])


def test_version_1_state_is_read_by_reinserting() -> None:
    rng = np.random.default_rng(4)
    mem = Memory(3, 2)
    mem.add(rng.uniform(-1, 1, (700, 3)), rng.normal(size=(700, 2)))
    old = {k: v for k, v in mem.state().items() if k != "neighbourhoods"} | {"version": 1}
    copy = Memory.from_state(old)
    for name in ("_kidx", "_kd2", "_var", "_rthr"):
        np.testing.assert_array_equal(getattr(copy, name)[:700], getattr(mem, name)[:700])
    with pytest.raises(ValueError, match="missing field 'neighbourhoods'"):
        Memory.from_state({**old, "version": 2})
    bad = {**mem.state(), "neighbourhoods": mem.state()["neighbourhoods"][:, ::-1]}
    with pytest.raises(ValueError, match="not sorted by distance"):
        Memory.from_state(bad)
    bad = {**mem.state(), "neighbourhoods": mem.state()["neighbourhoods"] + 700}
    with pytest.raises(ValueError, match=r"indices in \[0, 700\)"):
        Memory.from_state(bad)


def test_tree_ranges_are_the_base_factor_digits_of_the_block_count() -> None:
    """Ranges tile ``[0, (n // BLOCK) BLOCK)`` in order, one per nonzero base-``FACTOR`` digit of
    ``n // BLOCK`` (highest first), and growing by one block rebuilds only the ranges it changes."""
    for block, factor in ((2048, 8), (3, 2), (5, 3), (1, 8)):
        with (
            mock.patch.object(memory_module._Tiers, "BLOCK", block),
            mock.patch.object(memory_module._Tiers, "FACTOR", factor),
        ):
            tiers = memory_module._Tiers()
            for m in range(0, 3000):
                ranges = tiers.ranges(m * block + block - 1)
                assert ranges == tiers.ranges(m * block)
                ends = [e for _, e in ranges]
                assert [s for s, _ in ranges] == [0, *ends][: len(ranges)]
                assert (ends[-1] if ranges else 0) == m * block
                digits, rest = [], m
                while rest:
                    rest, d = divmod(rest, factor)
                    digits.append(d)
                sizes = [d * factor**j * block for j, d in enumerate(digits) if d][::-1]
                assert [e - s for s, e in ranges] == sizes
    with (
        mock.patch.object(memory_module._Tiers, "BLOCK", 2),
        mock.patch.object(memory_module._Tiers, "FACTOR", 2),
    ):
        tiers = memory_module._Tiers()
        y = np.arange(40.0).reshape(20, 2)
        for n in range(1, 21):
            before = {(s, e): id(t) for s, e, t in tiers.trees}
            tiers.grew(y, n)
            after = {(s, e): id(t) for s, e, t in tiers.trees}
            assert all(after[r] == before[r] for r in after.keys() & before.keys())
        assert [(s, e) for s, e, _ in tiers.trees] == [(0, 16), (16, 20)]  # 10 blocks = 0b1010
        fresh = memory_module._Tiers()
        fresh.rebuild(y, 20)
        assert [(s, e) for s, e, _ in fresh.trees] == [(0, 16), (16, 20)]


@pytest.mark.parametrize("n_a", [3, 16])
def test_on_demand_neighbourhoods_stay_exact_as_the_memory_grows(n_a: int) -> None:
    """The per-point cache extended by the new actions only, in the kd-tree tier (3-D: only the
    trees holding new rows are asked) and the scanned one (16-D), with coarse values (many ties)
    and the same points asked again after inserts."""
    rng = np.random.default_rng(n_a)
    A = np.round(rng.uniform(-1, 1, (1500, n_a)), 1)
    A[1000:1100] = A[:100]
    Y = rng.normal(size=(1500, 2))
    with small_index():
        mem = Memory(n_a, 2, neighbourhood_k=None)
        mem.add(A[:40], Y[:40])
        for i in range(40, 1500, 7):
            mem.add(A[i : i + 7], Y[i : i + 7])
            points = rng.integers(0, len(mem), 3)
            if i % 3 == 0:
                points[0] = 5  # a point asked again and again
            for k in (6, 4):  # 4: not the cached k
                kidx, var = mem.action_neighbourhoods(points, k)
                for j, p in enumerate(points):
                    _, bi = brute(mem.actions, mem.actions[p], k)
                    np.testing.assert_array_equal(kidx[j], bi)
                    assert var[j] == outcome_variance(mem.outcomes[bi])
        assert (mem._aindex is None) == (n_a > memory_module._TREE_MAX_DIM)
        assert mem._hood_k == 6 and int(mem._hood_at[5]) > 1400  # the cache served point 5
        if mem._aindex is not None:
            assert len(mem._aindex.trees) >= 2  # answers merged across straddling trees


@pytest.mark.parametrize("n_a", [3, 16])
@pytest.mark.parametrize("shrunk", [True, False])
@pytest.mark.parametrize("alone_min", [0, memory_module._ALONE_MIN_ROWS])
def test_batched_neighbourhoods_equal_brute_force(
    n_a: int, shrunk: bool, alone_min: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``neighbour_indices`` (all points at once: one query per kd-tree tier and a tree over the
    buffer, or one float32 matrix product; above 12-D the cached points extended one by one
    where ``_ALONE_MIN_ROWS`` allows) gives each point's exact ``K_p``, ties by index, with
    coarse values (many ties), copies of one action, and points asked twice."""
    monkeypatch.setattr(memory_module, "_ALONE_MIN_ROWS", alone_min)
    rng = np.random.default_rng(10 + n_a)
    n = 700 if shrunk else 3000  # unshrunk: above _SCAN_EXACT_MAX and one action BLOCK
    A = np.round(rng.uniform(-1, 1, (n, n_a)), 1)
    A[n - 60 :] = A[7]  # 61 copies of one action: more than a tree is first asked for
    Y = rng.normal(size=(n, 2))
    with small_index() if shrunk else contextlib.nullcontext():
        mem = Memory(n_a, 2, neighbourhood_k=None)
        for i in range(0, n, 97):
            mem.add(A[i : i + 97], Y[i : i + 97])
            points = rng.integers(0, len(mem), 12)
            points[:3] = [7, 7, len(mem) - 1]
            for k in (10, 1):  # 10 first: the cached k, so cached answers are extended
                kidx = mem.neighbour_indices(points, k)
                assert kidx.shape == (12, min(k, len(mem)))
                for j, p in enumerate(points):
                    np.testing.assert_array_equal(kidx[j], brute(mem.actions, mem.actions[p], k)[1])
        # both tiers keep each asked point's answer, extended later by the rows added since
        assert mem._hood_k == 10 and int(mem._hood_at[7]) == len(mem)


def test_resumed_run_ends_identical_to_uninterrupted_run() -> None:
    arm = PlanarArm(joints=7)
    start = np.random.default_rng(1)
    base = Memory(7, 2)
    a0 = arm.motor_space.sample(start, 1200)
    base.add(a0, arm.execute(a0, start).outcomes)
    whole, rng_whole = Memory.from_state(base.state()), np.random.default_rng(2)
    _run(whole, rng_whole, 600, arm)
    part, rng_part = Memory.from_state(base.state()), np.random.default_rng(2)
    _run(part, rng_part, 250, arm)
    checkpoint, rng_state = part.state(), rng_part.bit_generator.state
    resumed = Memory.from_state(checkpoint)
    rng_resumed = np.random.default_rng()
    rng_resumed.bit_generator.state = rng_state
    _run(resumed, rng_resumed, 350, arm)
    np.testing.assert_array_equal(resumed.actions, whole.actions)
    np.testing.assert_array_equal(resumed.outcomes, whole.outcomes)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: Memory(0, 2), "n_a must be a positive integer, got 0"),
        (
            lambda: Memory(2, 1.5),  # type: ignore[arg-type]
            "n_y must be a positive integer, got 1.5",
        ),
        (lambda: Memory(2, 2, neighbourhood_k=0), "neighbourhood_k must be a positive integer"),
        (lambda: Memory(2, 2).add([1.0, 2.0, 3.0], [1.0, 2.0]), r"actions must have shape \(2,\)"),
        (lambda: Memory(2, 2).add([[1.0, 2.0]], [[1.0, 2.0]] * 2), "differ in batch size: 1 != 2"),
        (lambda: Memory(2, 2).add([1.0, np.nan], [1.0, 2.0]), "actions row 0 is not finite"),
        (lambda: Memory(2, 2).add([1.0, 2.0], [np.inf, 2.0]), "outcomes row 0 is not finite"),
        (lambda: Memory(2, 2).add([1e20, 2.0], [1.0, 2.0]), "actions row 0 has a norm above"),
        (lambda: Memory(2, 2).nearest_outcomes([0.0, 0.0], 0), "k must be a positive integer"),
        (lambda: Memory(2, 2).nearest_outcomes([0.0], 1), r"y must have shape \(2,\)"),
        (lambda: Memory(2, 2).nearest_actions([np.nan, 0.0], 1), "a must be finite"),
        (lambda: Memory(2, 2).action_neighbourhoods([0], 1), r"points must be indices in \[0, 0\)"),
        (lambda: Memory.from_state({"version": 1}), "missing field 'n_a'"),
        (
            lambda: Memory.from_state({**Memory(1, 1).state(), "version": 9}),
            "version must be 2, got 9",
        ),
    ],
)
def test_bad_input_raises_naming_the_field(call: Callable[[], object], match: str) -> None:
    with pytest.raises(ValueError, match=match):
        call()


def test_one_pair_may_come_with_a_batch_axis() -> None:
    rng = np.random.default_rng(9)
    A, Y = rng.uniform(-1, 1, (700, 4)), rng.normal(size=(700, 2))
    flat, batched = Memory(4, 2), Memory(4, 2)
    for a, y in zip(A, Y, strict=True):
        flat.add(a, y)
        batched.add(a[None, :], y[None, :])
    np.testing.assert_array_equal(flat.actions, batched.actions)
    np.testing.assert_array_equal(
        flat.action_neighbourhoods(np.arange(700), 5)[0],
        batched.action_neighbourhoods(np.arange(700), 5)[0],
    )
    with pytest.raises(ValueError, match=r"actions must have shape \(4,\) or \(B, 4\)"):
        flat.add(A[:1].T, Y[0])
