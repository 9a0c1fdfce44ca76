"""The set types and the shipped defaults (algorithms §5, paper §5.4).

The benchmark set is a ``26 x 16`` grid over the bounding box of the apparent reachable space with
one point drawn uniformly inside each occupied cell (paper: 129 points; ``build_benchmark``). The
teaching set is one reproducible demonstration per occupied cell of a coarser grid (paper: 27;
``build_teaching``). The shipped sets live in ``sgim/data/<env>/`` (``default_benchmark``,
``default_teaching``); ``sgim.sets.building`` pools the reachable space from learners' runs and
builds new ones.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from sgim.envs.base import Environment
from sgim.io import atomic_write_json
from sgim.spaces import Box, FloatArray
from sgim.types import IntArray

#: paper §5.4: grid of the benchmark set
BENCHMARK_GRID = (26, 16)
#: seed of the shipped/derived default benchmark sets (fixed so every run uses the same goals)
DEFAULT_SET_SEED = 2011


@dataclass(frozen=True, eq=False)
class GridCells:
    """A regular grid of ``shape`` cells over ``box``."""

    box: Box
    shape: tuple[int, ...]

    def index(self, points: ArrayLike) -> IntArray:
        """Flat cell index of each point, ``-1`` outside the box."""
        p = np.atleast_2d(np.asarray(points, dtype=float))
        shape = np.asarray(self.shape)
        rel = (p - self.box.low) / self.box.size
        ij = np.floor(rel * shape).astype(np.int64)
        ij = np.where(rel == 1.0, shape - 1, ij)  # the upper faces belong to the last cell
        inside = np.all((ij >= 0) & (ij < shape), axis=1) & np.all(np.isfinite(p), axis=1)
        flat = np.ravel_multi_index(tuple(np.clip(ij, 0, shape - 1).T), self.shape)
        return np.where(inside, flat, -1).astype(np.int64)

    def cell_box(self, flat: int) -> Box:
        ij = np.array(np.unravel_index(flat, self.shape), dtype=float)
        step = self.box.size / np.asarray(self.shape)
        low = self.box.low + ij * step
        return Box(low, low + step)


def _numbers(value: Any, name: str) -> FloatArray:
    """A JSON array of numbers as floats; strings, booleans, ragged lists and numbers beyond
    float range raise ``ValueError`` naming ``name`` (no silent coercion)."""
    try:
        arr = np.asarray(value)
    except ValueError:
        raise ValueError(f"{name}: expected a regular array of numbers") from None
    if arr.size and arr.dtype.kind not in "iuf":
        raise ValueError(f"{name}: expected numbers, got {arr.dtype.kind!r}-typed values")
    try:
        return arr.astype(float)
    except OverflowError:
        raise ValueError(f"{name}: number out of range") from None


def _integer(value: Any, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{name}: expected an integer, got {value!r}")
    return value


def _grid_json(d: Any) -> GridCells:
    """``{"box": ..., "shape": [...]}``: one cell count (an integer >= 1) per box dimension."""
    box = Box(
        _numbers(d["box"]["low"], "grid.box.low"), _numbers(d["box"]["high"], "grid.box.high")
    )
    shape = d["shape"]
    if not isinstance(shape, list) or len(shape) != box.dim:
        raise ValueError(f"grid.shape: expected {box.dim} cell counts, got {shape!r}")
    for s in shape:
        if _integer(s, "grid.shape") < 1:
            raise ValueError(f"grid.shape: cell counts must be >= 1, got {shape!r}")
    if np.prod(np.asarray(shape, dtype=float)) > 2**40:
        raise ValueError(f"grid.shape: at most 2**40 cells, got {shape!r}")
    return GridCells(box, tuple(shape))


@dataclass(frozen=True, eq=False)
class BenchmarkSet:
    """Test goals, one per occupied grid cell, and the grid they came from."""

    goals: FloatArray
    grid: GridCells
    provenance: str = ""

    @property
    def cells(self) -> IntArray:
        """The occupied cells (one per goal)."""
        return self.grid.index(self.goals)

    def coverage(self, outcomes: ArrayLike) -> float:
        """Share of occupied benchmark cells holding one of ``outcomes`` or more (algorithms §6)."""
        occupied = np.unique(self.cells)
        if len(occupied) == 0:
            return 0.0
        y = np.asarray(outcomes, dtype=float)
        if y.size == 0:
            return 0.0
        reached = np.unique(self.grid.index(y))
        return float(np.isin(occupied, reached).mean())

    def to_json(self) -> dict[str, Any]:
        return {
            "goals": self.goals.tolist(),
            "grid": {"box": self.grid.box.to_json(), "shape": list(self.grid.shape)},
            "provenance": self.provenance,
        }

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> BenchmarkSet:
        try:
            goals = _numbers(d["goals"], "goals")
            grid = _grid_json(d["grid"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"benchmark set: malformed file ({exc})") from None
        if goals.ndim != 2 or goals.shape[1] != grid.box.dim or not np.all(np.isfinite(goals)):
            raise ValueError(f"benchmark set: goals must be finite, shape (N, {grid.box.dim})")
        return cls(goals, grid, str(d.get("provenance", "")))

    def save(self, path: str | Path) -> None:
        atomic_write_json(path, self.to_json())

    @classmethod
    def load(cls, path: str | Path) -> BenchmarkSet:
        with Path(path).open() as fh:
            return cls.from_json(json.load(fh))


def build_benchmark(
    points: ArrayLike,
    rng: np.random.Generator,
    *,
    shape: tuple[int, ...] = BENCHMARK_GRID,
    provenance: str = "",
) -> BenchmarkSet:
    """Algorithms §5: a grid over the bounding box of ``points``, one uniform point per cell."""
    p = np.asarray(points, dtype=float)
    p = p[np.all(np.isfinite(p), axis=1)]
    if len(p) < 2:
        raise ValueError("benchmark set: need at least 2 finite reached points")
    grid = GridCells(Box(p.min(axis=0), p.max(axis=0)), shape)
    occupied = np.unique(grid.index(p))
    goals = np.array([grid.cell_box(int(c)).sample(rng) for c in occupied if c >= 0])
    return BenchmarkSet(goals, grid, provenance)


#: paper §5.4: a coarser grid for the teaching set (each teaching cell is 2 x 2 benchmark cells)
TEACHING_GRID = (13, 8)
#: algorithms §5: executions of each candidate demonstration
TEACHING_REPEATS = 10
#: most candidate actions tried per teaching cell (a random subset of those known)
TEACHING_CANDIDATES = 20
#: default pool of the apparent reachable space (paper: ~70 000 points)
POOL_RANDOM_RUNS = 4
POOL_SAGG_RUNS = 4
POOL_MOVEMENTS = 5000
#: files written by ``write_sets`` (and shipped in ``sgim/data/<env>/``)
BENCHMARK_FILE = "benchmark.json"
TEACHING_FILE = "teaching.json"
REACHABLE_FILE = "reachable.npz"
PROVENANCE_FILE = "provenance.json"


@dataclass(frozen=True, eq=False)
class TeachingSet:
    """One demonstration ``(a_demo, y_demo)`` per occupied teaching cell (algorithms §5).

    ``y_demo`` is the mean outcome of ``a_demo`` over ``repeats`` executions and ``variance`` the
    summed per-dimension variance of those outcomes. ``radius`` is the half-diagonal of a teaching
    cell: the learner has "reached" demonstration ``i`` when one of its outcomes lies within
    ``radius`` of ``y_demo`` (algorithms §4).
    """

    actions: FloatArray
    outcomes: FloatArray
    cells: IntArray
    grid: GridCells
    variance: FloatArray
    provenance: str = ""

    def __post_init__(self) -> None:
        n = self.actions.shape[0]
        if self.actions.ndim != 2 or self.outcomes.ndim != 2 or n == 0:
            raise ValueError("teaching set: actions and outcomes must be non-empty 2-D arrays")
        if not (self.outcomes.shape[0] == self.cells.shape[0] == self.variance.shape[0] == n):
            raise ValueError("teaching set: actions, outcomes, cells, variance differ in length")
        if self.outcomes.shape[1] != self.grid.box.dim:
            raise ValueError(
                f"teaching set: outcomes have {self.outcomes.shape[1]} dimensions, "
                f"the grid {self.grid.box.dim}"
            )

    def __len__(self) -> int:
        return int(self.actions.shape[0])

    @property
    def cell_half_diagonal(self) -> float:
        """``|cell size| / 2``: the reach tolerance of every demonstration."""
        return float(np.linalg.norm(self.grid.box.size / np.asarray(self.grid.shape)) / 2.0)

    @property
    def radius(self) -> FloatArray:
        """Per demonstration, the distance within which it counts as reached."""
        return np.full(len(self), self.cell_half_diagonal)

    def to_json(self) -> dict[str, Any]:
        demos = [
            {
                "action": self.actions[i].tolist(),
                "outcome": self.outcomes[i].tolist(),
                "cell": int(self.cells[i]),
                "variance": float(self.variance[i]),
            }
            for i in range(len(self))
        ]
        return {
            "demonstrations": demos,
            "grid": {"box": self.grid.box.to_json(), "shape": list(self.grid.shape)},
            "provenance": self.provenance,
        }

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> TeachingSet:
        try:
            grid = _grid_json(d["grid"])
            demos = d["demonstrations"]
            actions = _numbers([x["action"] for x in demos], "action")
            outcomes = _numbers([x["outcome"] for x in demos], "outcome")
            cells = np.asarray([_integer(x["cell"], "cell") for x in demos], dtype=np.int64)
            variance = _numbers([x["variance"] for x in demos], "variance")
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(
                f"teaching set: malformed file ({type(exc).__name__}: {exc})"
            ) from None
        if actions.ndim != 2 or outcomes.ndim != 2 or len(actions) == 0:
            raise ValueError("teaching set: need a non-empty list of demonstrations")
        for name, arr in (("action", actions), ("outcome", outcomes), ("variance", variance)):
            bad = ~np.all(np.isfinite(arr.reshape(len(arr), -1)), axis=1)
            if np.any(bad):
                raise ValueError(
                    f"teaching set: demonstration {int(np.argmax(bad))}: {name} not finite"
                )
        return cls(actions, outcomes, cells, grid, variance, str(d.get("provenance", "")))

    def save(self, path: str | Path) -> None:
        atomic_write_json(path, self.to_json())

    @classmethod
    def load(cls, path: str | Path) -> TeachingSet:
        with Path(path).open() as fh:
            return cls.from_json(json.load(fh))


def build_teaching(
    env: Environment,
    actions: ArrayLike,
    outcomes: ArrayLike,
    rng: np.random.Generator,
    *,
    box: Box,
    shape: tuple[int, ...] = TEACHING_GRID,
    repeats: int = TEACHING_REPEATS,
    max_candidates: int = TEACHING_CANDIDATES,
    max_std: float | None = None,
    provenance: str = "",
    chunk: int = 4096,
) -> TeachingSet:
    """Algorithms §5: per occupied cell of ``GridCells(box, shape)``, the most reproducible action.

    Candidates of a cell: the known actions whose outcome falls in it (a uniform random subset of
    at most ``max_candidates``). Each is executed ``repeats`` times; a candidate with any failed
    execution (status not OK) is dropped. Kept: among candidates whose mean outcome stays in the
    cell, the one of least ``var = Σ_d Var(y_d)``; if no mean stays in the cell, the least
    ``var`` overall. ``y_demo`` = its mean outcome. A candidate whose outcome spread
    ``sqrt(var)`` exceeds ``max_std`` (default: the cell's half-diagonal) is dropped too: it does
    not reliably land in its cell, so it teaches nothing about it. Cells without a valid
    candidate are skipped.
    """
    a = np.asarray(actions, dtype=float)
    y = np.asarray(outcomes, dtype=float)
    if a.ndim != 2 or y.ndim != 2 or len(a) != len(y):
        raise ValueError(f"actions {a.shape} and outcomes {y.shape} must be (N, n_a), (N, n_y)")
    if repeats < 2:
        raise ValueError(f"repeats must be >= 2 (a variance needs two executions), got {repeats}")
    if max_candidates < 1:
        raise ValueError(f"max_candidates must be >= 1, got {max_candidates}")
    grid = GridCells(box, shape)
    if max_std is None:
        max_std = float(np.linalg.norm(box.size / np.asarray(shape, dtype=float)) / 2.0)
    if not max_std > 0:
        raise ValueError(f"max_std must be > 0, got {max_std}")
    cell = grid.index(y)
    occupied = np.unique(cell[cell >= 0])
    chosen: list[IntArray] = []
    for c in occupied:
        idx = np.flatnonzero(cell == c)
        chosen.append(rng.permutation(idx)[:max_candidates])
    if not chosen:
        raise ValueError("teaching set: no known outcome falls inside the grid")
    cand = np.concatenate(chosen)
    owner = np.concatenate([np.full(len(ix), c) for ix, c in zip(chosen, occupied, strict=True)])
    cand_actions = env.motor_space.clip(a[cand])
    rep = np.repeat(cand_actions, repeats, axis=0)
    ys, oks = [], []
    for s in range(0, len(rep), chunk):
        res = env.execute(rep[s : s + chunk], rng)
        ys.append(res.outcomes)
        oks.append(res.ok)
    ry = np.concatenate(ys).reshape(len(cand), repeats, -1)
    mean = ry.mean(axis=1)
    var = ry.var(axis=1).sum(axis=1)
    ok = np.concatenate(oks).reshape(len(cand), repeats).all(axis=1) & (np.sqrt(var) <= max_std)
    in_cell = grid.index(mean) == owner
    keep: list[int] = []
    for c in occupied:
        mine = np.flatnonzero((owner == c) & ok)
        if len(mine) == 0:
            continue
        pref = mine[in_cell[mine]] if np.any(in_cell[mine]) else mine
        keep.append(int(pref[np.argmin(var[pref])]))
    if not keep:
        raise ValueError("teaching set: every candidate failed or was too variable")
    k = np.asarray(keep)
    return TeachingSet(
        cand_actions[k], mean[k], owner[k].astype(np.int64), grid, var[k], provenance
    )


def random_amplitude_babbling(
    env: Environment, n: int, rng: np.random.Generator
) -> tuple[FloatArray, FloatArray]:
    """Actions ``a = c + s (u - c)`` (``u`` uniform in ``A``, ``s ~ U(0, 1)``, ``c`` the centre of
    ``A``) and their outcomes, status OK only."""
    u = env.motor_space.sample(rng, n)
    s = rng.uniform(0.0, 1.0, size=(n, 1))
    centre = env.motor_space.centre
    a = centre + s * (u - centre)
    res = env.execute(a, rng)
    return a[res.ok], res.outcomes[res.ok]


def explore_reachable(env: Environment, n: int, rng: np.random.Generator) -> FloatArray:
    """A cheap apparent reachable space: outcomes of random actions of random amplitude.

    ``a = s * u`` with ``u`` uniform in ``A`` and ``s ~ U(0, 1)``: small amplitudes reach the
    outcomes near the rest posture that plain babbling rarely visits (e.g. the outer ring of a
    many-joint arm). Only outcomes with status OK are kept.
    """
    return random_amplitude_babbling(env, n, rng)[1]


def shipped_set_path(env_name: str, filename: str) -> Traversable | None:
    """``sgim/data/<env_name>/<filename>`` if the package ships it."""
    p = resources.files("sgim").joinpath("data", env_name, filename)
    return p if p.is_file() else None


def default_benchmark(env: Environment) -> BenchmarkSet:
    """The shipped benchmark set of ``env`` if there is one, else one derived with a fixed seed."""
    shipped = shipped_set_path(env.name, BENCHMARK_FILE)
    if shipped is not None:
        return BenchmarkSet.from_json(json.loads(shipped.read_text()))
    rng = np.random.default_rng(np.random.SeedSequence(DEFAULT_SET_SEED))
    points = explore_reachable(env, 20_000, rng)
    return build_benchmark(
        points, rng, provenance=f"explore_reachable(n=20000), seed {DEFAULT_SET_SEED}"
    )


def default_teaching(env: Environment) -> TeachingSet:
    """The shipped teaching set of ``env`` if there is one, else one derived with a fixed seed.

    Derived: ``random_amplitude_babbling`` of 20 000 actions as the known actions, the teaching
    grid over their outcomes' bounding box (the box of the derived benchmark set).
    """
    shipped = shipped_set_path(env.name, TEACHING_FILE)
    if shipped is not None:
        return TeachingSet.from_json(json.loads(shipped.read_text()))
    rng = np.random.default_rng(np.random.SeedSequence(DEFAULT_SET_SEED))
    a, y = random_amplitude_babbling(env, 20_000, rng)
    box = Box(y.min(axis=0), y.max(axis=0))
    return build_teaching(
        env,
        a,
        y,
        rng,
        box=box,
        provenance=f"random_amplitude_babbling(n=20000), seed {DEFAULT_SET_SEED}",
    )
