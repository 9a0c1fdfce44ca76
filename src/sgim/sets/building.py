"""Building the sets from pooled runs (algorithms §5, paper §5.4): ``sgim sets build``.

The apparent reachable space is a cloud of outcomes actually reached (paper: ~70 000 points from
several random and SAGG-RIAC runs; ``pool_reachable``, on a process pool). ``build_sets`` pools,
then builds the benchmark and teaching sets (``sgim.sets.data``); ``write_sets`` writes them with
their provenance. This module runs learners, so it sits above ``sgim.learners``; the set types
below it do not.
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sgim.envs import make_env
from sgim.envs.base import Environment
from sgim.io import atomic_savez, atomic_write_json
from sgim.learners import LearnerContext, make_learner
from sgim.provenance import git_revision, git_source_changed, versions
from sgim.sets.data import (
    BENCHMARK_FILE,
    BENCHMARK_GRID,
    POOL_MOVEMENTS,
    POOL_RANDOM_RUNS,
    POOL_SAGG_RUNS,
    PROVENANCE_FILE,
    REACHABLE_FILE,
    TEACHING_CANDIDATES,
    TEACHING_FILE,
    TEACHING_GRID,
    TEACHING_REPEATS,
    BenchmarkSet,
    GridCells,
    IntArray,
    TeachingSet,
    build_benchmark,
    build_teaching,
)
from sgim.spaces import FloatArray
from sgim.types import RANDOM, SAGG_RIAC


@dataclass(frozen=True, eq=False)
class ReachablePool:
    """Pooled reached outcomes (the apparent reachable space) and the actions that reached them.

    ``source[i]`` indexes ``labels``: which run (or the oracle) produced point ``i``.
    """

    actions: FloatArray
    outcomes: FloatArray
    source: IntArray
    labels: tuple[str, ...]

    def __len__(self) -> int:
        return int(self.outcomes.shape[0])

    def arrays(self) -> dict[str, np.ndarray]:
        return {
            "actions": self.actions,
            "outcomes": self.outcomes,
            "source": self.source,
            "labels": np.array(self.labels, dtype=str),
        }

    def save(self, path: str | Path) -> None:
        atomic_savez(path, self.arrays())

    @classmethod
    def load(cls, path: str | Path) -> ReachablePool:
        with np.load(path, allow_pickle=False) as z:
            n_y = z["outcomes"].shape[1]
            actions = z["actions"] if "actions" in z.files else np.zeros((len(z["outcomes"]), 0))
            return cls(
                np.asarray(actions, dtype=float),
                np.asarray(z["outcomes"], dtype=float).reshape(-1, n_y),
                np.asarray(z["source"], dtype=np.int64),
                tuple(str(s) for s in z["labels"]),
            )


def children(seed: np.random.SeedSequence, n: int) -> list[np.random.SeedSequence]:
    """``seed.spawn(n)`` of a fresh ``seed``, without changing ``seed`` (a pure function)."""
    return [
        np.random.SeedSequence(
            seed.entropy, spawn_key=(*seed.spawn_key, i), pool_size=seed.pool_size
        )
        for i in range(n)
    ]


def run_learner_outcomes(
    env: Environment,
    learner: str,
    movements: int,
    seed: np.random.SeedSequence,
    *,
    batch: int = 64,
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_]]:
    """Actions, outcomes and OK flags of one ``learner`` run of ``movements`` on ``env``.

    The task space is the environment's outcome box (algorithms §8 "small"); the learner's and the
    environment's generators are spawned from ``seed``.
    """

    learner_ss, env_ss = children(seed, 2)
    context = LearnerContext(
        motor_space=env.motor_space,
        task_space=env.outcome_space,
        rest_outcome=env.rest_outcome,
        rng=np.random.default_rng(learner_ss),
    )
    model = make_learner(learner, context)
    env_rng = np.random.default_rng(env_ss)
    acts, ys, oks = [], [], []
    done = 0
    while done < movements:
        proposal = model.ask(min(batch, movements - done))
        res = env.execute(proposal.actions, env_rng)
        model.tell(proposal, res)
        acts.append(proposal.actions)
        ys.append(res.outcomes)
        oks.append(res.ok)
        done += len(proposal)
    n_a, n_y = env.motor_space.dim, env.outcome_space.dim
    return (
        np.concatenate([np.zeros((0, n_a)), *acts]),
        np.concatenate([np.zeros((0, n_y)), *ys]),
        np.concatenate([np.zeros(0, dtype=bool), *oks]),
    )


def _pool_job(
    env_name: str,
    env_params: dict[str, Any],
    learner: str,
    movements: int,
    seed: np.random.SeedSequence,
) -> tuple[FloatArray, FloatArray, NDArray[np.bool_], float]:

    t0 = time.perf_counter()
    env = make_env(env_name, **env_params)
    a, y, ok = run_learner_outcomes(env, learner, movements, seed)
    return a, y, ok, time.perf_counter() - t0


def pool_reachable(
    env_name: str,
    seed: np.random.SeedSequence,
    *,
    env_params: dict[str, Any] | None = None,
    random_runs: int = POOL_RANDOM_RUNS,
    sagg_runs: int = POOL_SAGG_RUNS,
    movements: int = POOL_MOVEMENTS,
    oracle_points: int = 0,
    workers: int = 1,
    log: Callable[[str], None] | None = None,
) -> tuple[ReachablePool, dict[str, float]]:
    """The apparent reachable space (algorithms §5): outcomes (status OK) of pooled runs.

    ``random_runs`` random-babbling and ``sagg_runs`` SAGG-RIAC runs of ``movements`` each, plus
    ``oracle_points`` outcomes of ``env.sample_reachable`` actions (only for purpose-built
    environments that know their reachable space, e.g. ``rare``). Run ``i`` uses
    ``children(seed, n)[i]``, so the pool depends on ``seed`` only (not on ``workers``).
    Returns the pool and the wall time of each run.
    """

    params = dict(env_params or {})
    for name, v in (
        ("random_runs", random_runs),
        ("sagg_runs", sagg_runs),
        ("movements", movements),
        ("oracle_points", oracle_points),
    ):
        if v < 0:
            raise ValueError(f"{name} must be >= 0, got {v}")
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    jobs = [RANDOM] * random_runs + [SAGG_RIAC] * sagg_runs
    seeds = children(seed, len(jobs) + 1)
    env = make_env(env_name, **params)
    results: list[tuple[FloatArray, FloatArray, NDArray[np.bool_], float]] = []
    if workers == 1 or len(jobs) <= 1:
        for i, job in enumerate(jobs):
            results.append(_pool_job(env_name, params, job, movements, seeds[i]))
            if log is not None:
                log(f"run {i + 1}/{len(jobs)} ({job}) done in {results[-1][3]:.1f} s")
    else:
        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
            futures = [
                pool.submit(_pool_job, env_name, params, job, movements, seeds[i])
                for i, job in enumerate(jobs)
            ]
            for i, fut in enumerate(futures):
                results.append(fut.result())
                if log is not None:
                    log(f"run {i + 1}/{len(jobs)} ({jobs[i]}) done in {results[-1][3]:.1f} s")
    labels = list(jobs)
    acts = [r[0][r[2]] for r in results]
    ys = [r[1][r[2]] for r in results]
    src = [np.full(int(r[2].sum()), i, dtype=np.int64) for i, r in enumerate(results)]
    times = {f"run{i}_{job}": r[3] for i, (job, r) in enumerate(zip(jobs, results, strict=True))}
    if oracle_points > 0:
        sampler = getattr(env, "sample_reachable", None)
        if sampler is None:
            raise ValueError(
                f"oracle_points: environment {env_name!r} has no sample_reachable; use 0"
            )
        t0 = time.perf_counter()
        rng = np.random.default_rng(seeds[-1])
        oa = np.asarray(sampler(oracle_points, rng), dtype=float)
        res = env.execute(oa, rng)
        acts.append(oa[res.ok])
        ys.append(res.outcomes[res.ok])
        src.append(np.full(int(res.ok.sum()), len(labels), dtype=np.int64))
        labels.append("oracle")
        times["oracle"] = time.perf_counter() - t0
    n_a, n_y = env.motor_space.dim, env.outcome_space.dim
    pool_ = ReachablePool(
        np.concatenate([np.zeros((0, n_a)), *acts]),
        np.concatenate([np.zeros((0, n_y)), *ys]),
        np.concatenate([np.zeros(0, dtype=np.int64), *src]),
        tuple(labels),
    )
    return pool_, times


@dataclass(frozen=True, eq=False)
class BuiltSets:
    """What ``build_sets`` produces."""

    benchmark: BenchmarkSet
    teaching: TeachingSet
    pool: ReachablePool
    provenance: dict[str, Any]


def build_sets(
    env_name: str,
    *,
    seed: int,
    env_params: dict[str, Any] | None = None,
    random_runs: int = POOL_RANDOM_RUNS,
    sagg_runs: int = POOL_SAGG_RUNS,
    movements: int = POOL_MOVEMENTS,
    oracle_points: int = 0,
    repeats: int = TEACHING_REPEATS,
    max_candidates: int = TEACHING_CANDIDATES,
    benchmark_grid: tuple[int, ...] = BENCHMARK_GRID,
    teaching_grid: tuple[int, ...] = TEACHING_GRID,
    workers: int = 1,
    command: str = "",
    log: Callable[[str], None] | None = None,
) -> BuiltSets:
    """Algorithms §5 end to end: pool, benchmark set, teaching set, provenance (deterministic).

    ``SeedSequence(seed).spawn(3)`` seeds the pool, the benchmark draw and the teaching-set
    executions. Both grids span the bounding box of the pooled outcomes.
    """

    if seed < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    params = dict(env_params or {})
    env = make_env(env_name, **params)
    pool_ss, bench_ss, teach_ss = np.random.SeedSequence(seed).spawn(3)
    t0 = time.perf_counter()
    pool_, times = pool_reachable(
        env_name,
        pool_ss,
        env_params=params,
        random_runs=random_runs,
        sagg_runs=sagg_runs,
        movements=movements,
        oracle_points=oracle_points,
        workers=workers,
        log=log,
    )
    t_pool = time.perf_counter() - t0
    if len(pool_) < 2:
        raise ValueError("the pooled runs reached fewer than 2 outcomes; add runs or movements")
    desc = command or f"build_sets({env_name!r}, seed={seed})"
    benchmark = build_benchmark(
        pool_.outcomes,
        np.random.default_rng(bench_ss),
        shape=benchmark_grid,
        provenance=f"{desc}; {len(pool_)} pooled outcomes",
    )
    if log is not None:
        log(f"benchmark set: {len(benchmark.goals)} goals; building the teaching set")
    t1 = time.perf_counter()
    teaching = build_teaching(
        env,
        pool_.actions,
        pool_.outcomes,
        np.random.default_rng(teach_ss),
        box=benchmark.grid.box,
        shape=teaching_grid,
        repeats=repeats,
        max_candidates=max_candidates,
        provenance=f"{desc}; repeats {repeats}",
    )
    t_teach = time.perf_counter() - t1
    provenance = {
        "command": command,
        "seed": seed,
        "env": env_name,
        "env_params": env.params(),
        "random_runs": random_runs,
        "sagg_runs": sagg_runs,
        "movements": movements,
        "oracle_points": oracle_points,
        "repeats": repeats,
        "max_candidates": max_candidates,
        "max_std": "teaching cell half-diagonal",
        "benchmark_grid": list(benchmark_grid),
        "teaching_grid": list(teaching_grid),
        "pool_points": len(pool_),
        "pool_points_per_source": {
            f"{i}:{lab}": int(np.sum(pool_.source == i)) for i, lab in enumerate(pool_.labels)
        },
        "benchmark_goals": int(len(benchmark.goals)),
        "teaching_demonstrations": len(teaching),
        "teaching_executions": _candidate_count(teaching.grid, pool_.outcomes, max_candidates)
        * repeats,
        "wall_s": {"pool": t_pool, "teaching": t_teach, **times},
        "box": benchmark.grid.box.to_json(),
        "versions": versions(),
        "git_revision": git_revision(),
        "git_source_changed": git_source_changed(),
    }
    return BuiltSets(benchmark, teaching, pool_, provenance)


def _candidate_count(grid: GridCells, outcomes: FloatArray, max_candidates: int) -> int:
    cell = grid.index(outcomes)
    _, counts = np.unique(cell[cell >= 0], return_counts=True)
    return int(np.minimum(counts, max_candidates).sum())


def write_sets(out: str | Path, built: BuiltSets, *, actions: bool = True) -> list[Path]:
    """Write ``benchmark.json``, ``teaching.json``, ``reachable.npz``, ``provenance.json``.

    ``actions=False`` leaves the pool's actions out of ``reachable.npz`` (smaller shipped data).
    """
    d = Path(out)
    d.mkdir(parents=True, exist_ok=True)
    built.benchmark.save(d / BENCHMARK_FILE)
    built.teaching.save(d / TEACHING_FILE)
    arrays = built.pool.arrays()
    if not actions:
        del arrays["actions"]
    atomic_savez(d / REACHABLE_FILE, arrays)
    atomic_write_json(d / PROVENANCE_FILE, built.provenance)
    return [d / f for f in (BENCHMARK_FILE, TEACHING_FILE, REACHABLE_FILE, PROVENANCE_FILE)]
