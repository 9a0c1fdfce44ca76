"""Per-run measures behind the claims (``sgim.analysis.claims`` defines them): outcomes over the
occupied benchmark cells (the estimate of the reachable space, algorithms §5), goals,
demonstrations and the active learner's requests, read from a run's trace.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
from scipy.spatial import cKDTree

from sgim.sets.data import BenchmarkSet
from sgim.sweep.records import RunRecord
from sgim.types import FloatArray


def occupied_cells(benchmark: BenchmarkSet) -> np.ndarray:
    """Flat indices of the occupied benchmark cells (the reachable-space estimate)."""
    return np.unique(benchmark.cells)


def cell_centres(benchmark: BenchmarkSet, cells: np.ndarray) -> FloatArray:
    grid = benchmark.grid
    ij = np.stack(np.unravel_index(cells, grid.shape), axis=1).astype(float)
    step = grid.box.size / np.asarray(grid.shape)
    return np.asarray(grid.box.low + (ij + 0.5) * step, dtype=float)


def cell_counts(points: FloatArray, benchmark: BenchmarkSet) -> np.ndarray:
    """Number of ``points`` in each occupied benchmark cell (others are dropped)."""
    occ = occupied_cells(benchmark)
    idx = benchmark.grid.index(points) if len(points) else np.zeros(0, dtype=np.int64)
    pos = np.searchsorted(occ, idx)
    pos = np.clip(pos, 0, len(occ) - 1)
    hit = occ[pos] == idx
    return np.bincount(pos[hit], minlength=len(occ))


def normalised_entropy(counts: np.ndarray) -> float:
    """``-Σ p log p / log K`` over ``K`` cells (``p = counts / Σ counts``); 0 if nothing."""
    total = counts.sum()
    if total == 0 or len(counts) < 2:
        return 0.0
    p = counts[counts > 0] / total
    return float(-(p * np.log(p)).sum() / math.log(len(counts)))


def share_within(points: FloatArray, centre: FloatArray, radius: float) -> float:
    if len(points) == 0:
        return 0.0
    return float(np.mean(np.linalg.norm(points - centre, axis=1) <= radius))


def in_reachable(points: FloatArray, benchmark: BenchmarkSet) -> np.ndarray:
    """Whether each point lies in an occupied benchmark cell."""
    if len(points) == 0:
        return np.zeros(0, dtype=bool)
    return np.isin(benchmark.grid.index(points), occupied_cells(benchmark))


def self_generated_goals(trace: Mapping[str, np.ndarray]) -> FloatArray:
    """Goals chosen by the goal self-generation module (``goal_mode`` 1-3)."""
    goals = np.asarray(trace["goals"], dtype=float)
    mode = np.asarray(trace["goal_mode"])
    keep = (mode > 0) & np.all(np.isfinite(goals), axis=1)
    return goals[keep]


def demonstration_outcomes(runs: Sequence[RunRecord]) -> FloatArray:
    """The distinct demonstrated outcomes ``y_demo`` received by ``runs`` (by teaching source)."""
    seen: dict[tuple[float, ...], FloatArray] = {}
    for r in runs:
        for y, src in zip(r.trace["demo_outcomes"], r.trace["demo_source"], strict=True):
            key = (float(src),) if src >= 0 else tuple(np.round(y, 9))
            seen.setdefault(key, np.asarray(y, dtype=float))
    if not seen:
        return np.zeros((0, 0))
    return np.asarray([seen[k] for k in sorted(seen)])


def concentration_disc(
    random_outcomes: FloatArray, benchmark: BenchmarkSet, area_fraction: float
) -> tuple[FloatArray, float, float]:
    """C1's disc: ``(peak, radius, uniform share)`` (``sgim.analysis.claims``)."""
    occ = occupied_cells(benchmark)
    centres = cell_centres(benchmark, occ)
    cell_area = float(np.prod(benchmark.grid.box.size / np.asarray(benchmark.grid.shape)))
    radius = math.sqrt(area_fraction * len(occ) * cell_area / math.pi)
    near = cKDTree(random_outcomes).query_ball_point(centres, radius, return_length=True)
    peak = centres[int(np.argmax(near))]
    uniform = float(np.mean(np.linalg.norm(centres - peak, axis=1) <= radius))
    return peak, radius, uniform


def demonstrations_used(run: RunRecord) -> int:
    """Demonstrations a run received (its trace's ``demo_movement`` rows)."""
    return int(len(run.trace["demo_movement"]))


def specialist_regions(
    run: RunRecord,
) -> list[tuple[int, str, list[tuple[FloatArray, FloatArray]]]]:
    """``(teacher index, name, boxes)`` of the specialists in a run's ``teacher`` table."""
    out = []
    for i, (name, table) in enumerate((run.config.get("teacher") or {}).items()):
        if isinstance(table, dict) and table.get("region"):
            boxes = [(np.asarray(lo, float), np.asarray(hi, float)) for lo, hi in table["region"]]
            out.append((i, str(name), boxes))
    return out


def in_boxes(points: FloatArray, boxes: Sequence[tuple[FloatArray, FloatArray]]) -> np.ndarray:
    p = np.atleast_2d(points)
    if len(p) == 0:
        return np.zeros(0, dtype=bool)
    return np.any([np.all((p >= lo) & (p <= hi), axis=1) for lo, hi in boxes], axis=0)


def request_shares(
    run: RunRecord, teacher: int, boxes: Sequence[tuple[FloatArray, FloatArray]], after: int
) -> float:
    """Share of the run's requests after movement ``after`` with a goal in ``boxes`` that went to
    ``teacher``; NaN when there is none."""
    t = run.trace
    req = np.asarray(t["demo_request"], dtype=float)
    mask = (np.asarray(t["demo_movement"]) >= after) & in_boxes(req, boxes)
    if not np.any(mask):
        return math.nan
    return float(np.mean(np.asarray(t["demo_teacher"])[mask] == teacher))


__all__ = [
    "cell_centres",
    "cell_counts",
    "concentration_disc",
    "demonstration_outcomes",
    "demonstrations_used",
    "in_boxes",
    "in_reachable",
    "normalised_entropy",
    "occupied_cells",
    "request_shares",
    "self_generated_goals",
    "share_within",
    "specialist_regions",
]
