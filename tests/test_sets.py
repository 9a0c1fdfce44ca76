"""Benchmark and teaching sets: construction, files, the ``sets build`` command, shipped data."""

from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import ArrayLike
from typer.testing import CliRunner

from sgim.cli_sets import sets_app
from sgim.config import ConfigError
from sgim.envs import PlanarArm, make_env
from sgim.envs.base import Outcomes, Status
from sgim.sets import (
    BENCHMARK_FILE,
    PROVENANCE_FILE,
    REACHABLE_FILE,
    TEACHING_FILE,
    BenchmarkSet,
    GridCells,
    ReachablePool,
    TeachingSet,
    build_benchmark,
    build_sets,
    build_teaching,
    default_benchmark,
    default_teaching,
    pool_reachable,
)
from sgim.spaces import Box, FloatArray


class NoisyPoint:
    """Every action lands near (0.5, 0.5) with noise std ``0.1 * |a_1|``; ``a_0 > 0.95`` fails;
    ``a_0 < -0.95`` lands 0.3 to the right (out of its cell) without noise."""

    name = "noisy-point"

    def __init__(self) -> None:
        self.executed = 0

    @property
    def motor_space(self) -> Box:
        return Box.cube(2)

    @property
    def outcome_space(self) -> Box:
        return Box.cube(2)

    @property
    def rest_outcome(self) -> FloatArray:
        return np.zeros(2)

    def execute(self, actions: ArrayLike, rng: np.random.Generator) -> Outcomes:
        a = np.atleast_2d(np.asarray(actions, dtype=float))
        self.executed += len(a)
        y = 0.5 + 0.1 * np.abs(a[:, 1:2]) * rng.standard_normal((len(a), 2))
        y[a[:, 0] < -0.95] = [0.8, 0.5]
        status = np.where(a[:, 0] > 0.95, Status.TIMEOUT, Status.OK).astype(np.int8)
        return Outcomes(np.where(status[:, None] == 0, y, 0.0), status)

    def params(self) -> dict[str, object]:
        return {}


CELL = Box([0.4, 0.4], [0.6, 0.6])


def test_teaching_keeps_the_least_variance_candidate_of_a_cell() -> None:
    env = NoisyPoint()
    actions = np.array([[0.0, 0.9], [0.0, 0.5], [0.0, 0.1], [0.0, 0.3]])
    known_y = np.full((4, 2), 0.5)
    t = build_teaching(env, actions, known_y, np.random.default_rng(0), box=CELL, shape=(1, 1))
    assert len(t) == 1 and env.executed == 4 * 10
    np.testing.assert_array_equal(t.actions[0], [0.0, 0.1])
    np.testing.assert_allclose(t.outcomes[0], [0.5, 0.5], atol=3 * 0.01 / np.sqrt(10))
    assert 0 < t.variance[0] < 2 * 0.01**2 * 2  # sum over 2 dims of ~0.01^2
    assert t.cells.tolist() == [0]


def test_failed_candidates_are_dropped_and_means_in_the_cell_preferred() -> None:
    env = NoisyPoint()
    # noise-free but failing; noise-free but landing outside the cell; noisy in the cell
    actions = np.array([[0.99, 0.0], [-0.99, 0.0], [0.0, 0.4]])
    t = build_teaching(
        env,
        actions,
        np.full((3, 2), 0.5),
        np.random.default_rng(0),
        box=CELL,
        shape=(1, 1),
        repeats=5,
    )
    np.testing.assert_array_equal(t.actions[0], [0.0, 0.4])
    assert CELL.contains(t.outcomes[0])


def test_too_variable_candidates_are_dropped() -> None:
    env = NoisyPoint()
    actions = np.array([[0.0, 1.0], [0.0, 0.8]])  # outcome std 0.1 and 0.08 per dimension
    y = np.full((2, 2), 0.5)
    with pytest.raises(ValueError, match="too variable"):
        build_teaching(
            env, actions, y, np.random.default_rng(0), box=CELL, shape=(1, 1), max_std=0.05
        )
    t = build_teaching(
        env, actions, y, np.random.default_rng(0), box=CELL, shape=(1, 1), max_std=0.5
    )
    np.testing.assert_array_equal(t.actions[0], [0.0, 0.8])
    # default bound: the half-diagonal of the cell (0.1414): both pass here
    t = build_teaching(env, actions, y, np.random.default_rng(0), box=CELL, shape=(1, 1))
    assert len(t) == 1


def test_candidates_are_capped_per_cell() -> None:
    env = NoisyPoint()
    rng = np.random.default_rng(1)
    actions = np.column_stack([np.zeros(100), rng.uniform(0.1, 0.9, 100)])
    t = build_teaching(
        env,
        actions,
        np.full((100, 2), 0.5),
        rng,
        box=CELL,
        shape=(1, 1),
        repeats=3,
        max_candidates=5,
    )
    assert env.executed == 5 * 3 and len(t) == 1


def test_one_demonstration_per_occupied_cell_on_the_rare_env() -> None:
    env = make_env("rare", noise=0.0)
    rng = np.random.default_rng(2)
    a = env.sample_reachable(4000, rng)  # type: ignore[attr-defined]
    y = env.execute(a, rng).outcomes
    box = Box(y.min(axis=0), y.max(axis=0))
    t = build_teaching(env, a, y, rng, box=box, shape=(6, 4))
    grid = GridCells(box, (6, 4))
    occupied = np.unique(grid.index(y))
    np.testing.assert_array_equal(np.sort(t.cells), occupied)
    np.testing.assert_array_equal(grid.index(t.outcomes), t.cells)  # noise-free: mean in cell
    np.testing.assert_allclose(t.variance, 0.0, atol=1e-20)
    assert t.cell_half_diagonal == pytest.approx(np.linalg.norm(box.size / [6, 4]) / 2)


def test_build_teaching_rejects_bad_input() -> None:
    env = NoisyPoint()
    with pytest.raises(ValueError, match="repeats must be >= 2"):
        build_teaching(
            env,
            np.zeros((1, 2)),
            np.full((1, 2), 0.5),
            np.random.default_rng(0),
            box=CELL,
            repeats=1,
        )
    with pytest.raises(ValueError, match="no known outcome falls inside"):
        build_teaching(
            env, np.zeros((1, 2)), np.full((1, 2), 5.0), np.random.default_rng(0), box=CELL
        )


def test_teaching_set_file_round_trip_and_validation(tmp_path: Path) -> None:
    t = default_teaching(make_env("rare"))
    t.save(tmp_path / "t.json")
    back = TeachingSet.load(tmp_path / "t.json")
    np.testing.assert_array_equal(back.actions, t.actions)
    np.testing.assert_array_equal(back.outcomes, t.outcomes)
    np.testing.assert_array_equal(back.cells, t.cells)
    assert back.grid.shape == t.grid.shape and back.grid.box == t.grid.box
    d = json.loads((tmp_path / "t.json").read_text())
    del d["demonstrations"][0]["variance"]
    with pytest.raises(ValueError, match="malformed file"):
        TeachingSet.from_json(d)
    d = json.loads((tmp_path / "t.json").read_text())
    d["demonstrations"][3]["outcome"][1] = float("nan")
    with pytest.raises(ValueError, match="demonstration 3: outcome not finite"):
        TeachingSet.from_json(d)


def test_benchmark_one_goal_per_occupied_cell() -> None:
    rng = np.random.default_rng(0)
    pts = np.concatenate([rng.uniform(0, 1, (500, 2)), [[3.0, 2.0]]])
    b = build_benchmark(pts, rng, shape=(6, 4))
    occupied = np.unique(b.grid.index(pts))
    np.testing.assert_array_equal(np.sort(b.cells), occupied)
    assert len(b.goals) == len(occupied)
    assert b.coverage(pts) == 1.0 and b.coverage(pts[:1]) == pytest.approx(1 / len(occupied))


# ----------------------------------------------------------------------------- build_sets
SMALL = {"random_runs": 1, "sagg_runs": 1, "movements": 300, "oracle_points": 2000}


def test_build_sets_is_deterministic_and_pools_every_source() -> None:
    a = build_sets("rare", seed=4, **SMALL)  # type: ignore[arg-type]
    b = build_sets("rare", seed=4, **SMALL)  # type: ignore[arg-type]
    c = build_sets("rare", seed=5, **SMALL)  # type: ignore[arg-type]
    assert a.benchmark.to_json() == b.benchmark.to_json()
    assert a.teaching.to_json() == b.teaching.to_json()
    assert a.benchmark.to_json()["goals"] != c.benchmark.to_json()["goals"]
    assert a.pool.labels == ("random", "sagg-riac", "oracle")
    np.testing.assert_array_equal(np.bincount(a.pool.source), [300, 300, 2000])
    p = a.provenance
    assert (p["seed"], p["pool_points"], p["benchmark_goals"]) == (4, 2600, len(a.benchmark.goals))
    assert p["teaching_demonstrations"] == len(a.teaching)
    box = a.benchmark.grid.box
    np.testing.assert_allclose(box.low, a.pool.outcomes.min(axis=0))
    np.testing.assert_allclose(box.high, a.pool.outcomes.max(axis=0))
    assert a.teaching.grid.box == box and a.teaching.grid.shape == (13, 8)


def test_pool_does_not_depend_on_workers() -> None:
    ss = np.random.SeedSequence(9)
    one, _ = pool_reachable("arm3", ss, random_runs=1, sagg_runs=1, movements=200)
    two, _ = pool_reachable("arm3", ss, random_runs=1, sagg_runs=1, movements=200, workers=2)
    np.testing.assert_array_equal(one.outcomes, two.outcomes)
    np.testing.assert_array_equal(one.actions, two.actions)


def test_oracle_points_need_an_env_that_knows_its_reachable_space() -> None:
    with pytest.raises(ValueError, match="oracle_points: environment 'arm3' has no"):
        pool_reachable(
            "arm3", np.random.SeedSequence(0), random_runs=0, sagg_runs=0, oracle_points=10
        )


def test_sets_build_command_writes_the_files(tmp_path: Path) -> None:
    out = tmp_path / "sets"
    args = [
        "build",
        "--env",
        "rare",
        "--out",
        str(out),
        "--seed",
        "3",
        "--random-runs",
        "1",
        "--sagg-runs",
        "1",
        "--movements",
        "200",
        "--oracle-points",
        "1000",
        "--teaching-grid",
        "6x4",
    ]
    res = CliRunner().invoke(sets_app, args)
    assert res.exit_code == 0, res.output
    assert {p.name for p in out.iterdir()} == {
        BENCHMARK_FILE,
        TEACHING_FILE,
        REACHABLE_FILE,
        PROVENANCE_FILE,
    }
    prov = json.loads((out / PROVENANCE_FILE).read_text())
    assert prov["seed"] == 3 and prov["teaching_grid"] == [6, 4] and prov["pool_points"] == 1400
    assert prov["command"].startswith("sgim sets build --env rare")
    bench = BenchmarkSet.load(out / BENCHMARK_FILE)
    teach = TeachingSet.load(out / TEACHING_FILE)
    assert len(bench.goals) == prov["benchmark_goals"] and len(teach) <= 24
    pool = ReachablePool.load(out / REACHABLE_FILE)
    assert pool.actions.shape == (1400, 5)
    again = CliRunner().invoke(sets_app, args)
    assert isinstance(again.exception, ConfigError) and "--force" in str(again.exception)
    bad = CliRunner().invoke(sets_app, [*args, "--force", "--benchmark-grid", "26xq"])
    assert isinstance(bad.exception, ConfigError) and "benchmark_grid" in str(bad.exception)


# ----------------------------------------------------------------------------- shipped data
SHIPPED = sorted(p.name for p in resources.files("sgim").joinpath("data").iterdir() if p.is_dir())


def test_shipped_sets_exist_for_fishing_rare_and_the_arms() -> None:
    assert {"fishing", "rare", "arm", "arm3", "arm7", "arm50"} <= set(SHIPPED)


#: the classic arm presets ship test goals only (``benchmarks/classic_arm_goals.py``)
CLASSIC = ("arm50-classic", "arm7-classic")


@pytest.mark.parametrize("name", CLASSIC)
def test_classic_arm_goals_are_reachable_and_inside_the_task_space(name: str) -> None:
    env = make_env(name)
    bench = default_benchmark(env)
    assert bench.goals.shape == (100, 2)
    assert env.outcome_space.contains(bench.goals).all()
    assert np.all(np.linalg.norm(bench.goals, axis=1) <= 1.0)  # links sum to 1
    assert "classic_arm_goals.py" in bench.provenance and "seed 2011" in bench.provenance
    # uniform in the reachable area, not clustered where random babbling lands
    assert np.ptp(bench.goals[:, 0]) > 1.0 and np.ptp(bench.goals[:, 1]) > 1.0


@pytest.mark.parametrize("name", [n for n in SHIPPED if n not in ("fishing", *CLASSIC)])
def test_shipped_sets_match_their_environment(name: str) -> None:
    env = make_env(name)
    bench, teach = default_benchmark(env), default_teaching(env)
    prov = json.loads(resources.files("sgim").joinpath("data", name, PROVENANCE_FILE).read_text())
    assert prov["env"] == name and prov["seed"] == 2011
    assert prov["benchmark_goals"] == len(bench.goals) >= 100
    assert prov["teaching_demonstrations"] == len(teach) >= 20
    assert teach.actions.shape[1] == env.motor_space.dim
    assert env.motor_space.contains(teach.actions).all()
    assert teach.grid.box == bench.grid.box


def test_shipped_fishing_sets() -> None:
    base = resources.files("sgim").joinpath("data", "fishing")
    bench = BenchmarkSet.from_json(json.loads(base.joinpath(BENCHMARK_FILE).read_text()))
    teach = TeachingSet.from_json(json.loads(base.joinpath(TEACHING_FILE).read_text()))
    prov = json.loads(base.joinpath(PROVENANCE_FILE).read_text())
    assert prov["seed"] == 2011 and prov["pool_points"] >= 30_000
    assert bench.grid.shape == (26, 16) and len(bench.goals) == prov["benchmark_goals"]
    assert teach.actions.shape == (len(teach), 24) and len(teach) >= 20
    assert np.all(np.abs(teach.actions) <= 1.0)


def test_derived_sets_for_an_env_without_shipped_data() -> None:
    env = PlanarArm(joints=4, noise=0.0, name="arm-unshipped")
    bench, teach = default_benchmark(env), default_teaching(env)
    assert "seed 2011" in bench.provenance and "seed 2011" in teach.provenance
    assert teach.grid.box == bench.grid.box  # same pool, same box
    assert len(teach) >= 20


# ----------------------------------------------------------------------------- figure F4
def test_plot_sets_draws_every_set() -> None:

    from matplotlib.patches import Rectangle

    from sgim.plots_sets import plot_sets

    env = make_env("rare")
    bench, teach = default_benchmark(env), default_teaching(env)
    pts = np.random.default_rng(0).uniform(-0.5, 0.5, (500, 2))
    ax = plot_sets(bench, teach, pts)
    rects = [p for p in ax.patches if isinstance(p, Rectangle)]
    assert len(rects) == len(np.unique(bench.cells)) + len(teach)
    offsets = [c.get_offsets().shape[0] for c in ax.collections]
    assert offsets == [500, len(bench.goals), len(teach)]
    with pytest.raises(ValueError, match="2-D"):
        plot_sets(BenchmarkSet(np.zeros((1, 3)), GridCells(Box.cube(3), (2, 2, 2))), None)
