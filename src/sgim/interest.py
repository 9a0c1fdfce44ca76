"""SAGG-RIAC goal interest: a region tree over the task space and goal self-generation.

Paper §2.4 (interest formula) and SAGG-RIAC (Baranes & Oudeyer, RAS 2013: split rule and the
three goal-selection modes); algorithms §3. Formulas, choices and costs: ``docs/interest_model.md``.

* A binary tree of axis-aligned boxes partitions the task space ``Y`` (the root). Each leaf keeps,
  in time order, the goals attempted inside it and their competences ``γ``.
* Interest of a leaf ``R`` over its ``m`` most recent goals, ``m = min(|R|, ζ)`` rounded down to
  an even number (so both halves have ``m/2`` goals):

      interest(R) = |Σ_{older m/2} γ - Σ_{newer m/2} γ| / m                (0 when m < 2)

  For ``|R| >= ζ`` this is the paper's formula; below, the halves of what there is, divided by the
  number of goals used, so that the value keeps the scale ``|mean_old - mean_new| / 2``.
* Split: a leaf with more than ``g_max`` goals (and depth ``< max_depth``) is cut in two along one
  dimension at a midpoint between consecutive distinct goal coordinates, choosing the cut that
  maximises ``|R1| |R2| |interest(R1) - interest(R2)|``; ties go to the most balanced cut, then to
  the lowest dimension and value. Children inherit the goals in time order (``x <= cut`` left).
* Goal selection: mode 1 (INTEREST) a leaf with probability ``∝ interest - min interest`` over
  the leaves (uniform when all equal), a uniform goal in it; mode 2 (RANDOM) uniform in ``Y``;
  mode 3 (LOW_COMPETENCE) a leaf as mode 1, the goal of lowest competence in it plus Gaussian noise
  of std ``mode3_sigma * leaf size`` per dimension, clipped to the leaf.

Cost: interests are cached per leaf (numpy array in leaf order) and recomputed from the leaf's
``ζ`` newest competences after each update (``O(ζ)``); routing is ``O(depth)``; the split search
is vectorised (``O(d n C)`` for ``n ~ g_max`` goals and ``C <= n`` candidate cuts) and happens
about once per ``g_max / 2`` updates; sampling is ``O(#leaves)`` numpy work.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sgim.spaces import Box, FloatArray
from sgim.types import IntArray

__all__ = ["GoalMode", "InterestModel", "InterestParams", "Region"]

#: at most this many candidate cut values per dimension in one split search (evenly spaced among
#: the valid ones); only reached by leaves far above ``g_max`` goals (e.g. at a repeated goal)
MAX_CUTS_PER_DIM = 256
#: the split search works on at most this many (candidate x goal) cells at a time
_CHUNK_CELLS = 1 << 21
_STATE_VERSION = 1
#: mode 1/3 leaf choice is uniform when sum(interest - min interest) is at most this (rounding)
_EQUAL_TOL = 1e-12


class GoalMode(IntEnum):
    """How a goal was chosen (SAGG-RIAC 2013's three modes; ``NONE``: not by the interest model)."""

    NONE = 0
    INTEREST = 1
    RANDOM = 2
    LOW_COMPETENCE = 3


def _is_int(x: object) -> bool:
    return isinstance(x, int | np.integer) and not isinstance(x, bool | np.bool_)


@dataclass(frozen=True, kw_only=True)
class InterestParams:
    """Hyperparameters of the interest model (algorithms §3 defaults)."""

    #: a leaf holding more than ``g_max`` goals is split
    g_max: int = 100
    #: sliding window of the interest (even, >= 2)
    zeta: int = 50
    #: leaves at this depth (root = 0) are never split
    max_depth: int = 20
    #: probabilities of modes 1 (interest), 2 (random), 3 (lowest competence); sum 1
    mode_probabilities: tuple[float, float, float] = (0.7, 0.2, 0.1)
    #: mode 3 noise: std = mode3_sigma * leaf size, per dimension
    mode3_sigma: float = 0.1
    #: divide the progress by ``zeta`` even when a region holds fewer than ``zeta`` goals (the
    #: paper's formula read literally); default: by the number of goals in the window
    divide_by_zeta: bool = False
    _thresholds: tuple[float, float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not _is_int(self.g_max) or self.g_max < 1:
            raise ValueError(f"g_max must be an int >= 1, got {self.g_max!r}")
        if not _is_int(self.zeta) or self.zeta < 2 or self.zeta % 2:
            raise ValueError(f"zeta must be an even int >= 2, got {self.zeta!r}")
        if not isinstance(self.divide_by_zeta, bool):
            raise ValueError(f"divide_by_zeta must be true or false, got {self.divide_by_zeta!r}")
        if not _is_int(self.max_depth) or self.max_depth < 0:
            raise ValueError(f"max_depth must be an int >= 0, got {self.max_depth!r}")
        object.__setattr__(self, "g_max", int(self.g_max))
        object.__setattr__(self, "zeta", int(self.zeta))
        object.__setattr__(self, "max_depth", int(self.max_depth))
        try:
            probs = tuple(float(p) for p in self.mode_probabilities)
        except (TypeError, ValueError):
            raise ValueError(
                f"mode_probabilities must be 3 numbers, got {self.mode_probabilities!r}"
            ) from None
        if (
            len(probs) != 3
            or not all(math.isfinite(p) and p >= 0.0 for p in probs)
            or abs(sum(probs) - 1.0) > 1e-9
        ):
            raise ValueError(
                f"mode_probabilities must be 3 non-negative numbers summing to 1, got {probs!r}"
            )
        object.__setattr__(self, "mode_probabilities", probs)
        sigma = self.mode3_sigma
        if isinstance(sigma, bool) or not isinstance(sigma, int | float | np.floating | np.integer):
            raise ValueError(f"mode3_sigma must be a number >= 0, got {sigma!r}")
        if not (math.isfinite(float(sigma)) and float(sigma) >= 0.0):
            raise ValueError(f"mode3_sigma must be a finite number >= 0, got {sigma!r}")
        object.__setattr__(self, "mode3_sigma", float(sigma))
        # cumulative thresholds for one uniform draw; the last mode of non-zero probability
        # takes everything above, so a mode of probability 0 is never drawn
        c1, c2 = probs[0], probs[0] + probs[1]
        if probs[2] == 0.0:
            c2 = 1.0
            if probs[1] == 0.0:
                c1 = 1.0
        object.__setattr__(self, "_thresholds", (c1, c2))

    def to_json(self) -> dict[str, Any]:
        return {
            "g_max": self.g_max,
            "zeta": self.zeta,
            "max_depth": self.max_depth,
            "mode_probabilities": list(self.mode_probabilities),
            "mode3_sigma": self.mode3_sigma,
            "divide_by_zeta": self.divide_by_zeta,
        }

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> InterestParams:
        return cls(
            g_max=d["g_max"],
            zeta=d["zeta"],
            max_depth=d["max_depth"],
            mode_probabilities=tuple(d["mode_probabilities"]),
            mode3_sigma=d["mode3_sigma"],
            divide_by_zeta=bool(d.get("divide_by_zeta", False)),
        )


@dataclass(frozen=True)
class Region:
    """A leaf of the region tree, as seen from outside."""

    box: Box
    interest: float
    n_goals: int
    depth: int


def _window_interest(gam: FloatArray, zeta: int, literal: bool = False) -> float:
    """``|Σ older half - Σ newer half| / m`` over the ``m`` newest of ``gam`` (time order);
    ``/ zeta`` instead when ``literal``."""
    n = int(gam.shape[0])
    m = min(n, zeta) & ~1
    if m < 2:
        return 0.0
    h = m // 2
    w = gam[n - m :]
    return abs(float(w[:h].sum()) - float(w[h:].sum())) / (zeta if literal else m)


def _subset_interests(
    member: NDArray[np.bool_], gam: FloatArray, zeta: int, literal: bool = False
) -> FloatArray:
    """Interest of each row's subset (``member``: ``(C, n)``, columns in time order)."""
    cnt = member.sum(axis=1)
    m = np.minimum(cnt, zeta) // 2 * 2
    h = m // 2
    # members counted from the newest: 1 for the newest member of the subset, 2 for the next...
    from_end = np.cumsum(member[:, ::-1], axis=1)[:, ::-1]
    newer = member & (from_end <= h[:, None])
    older = member & (from_end > h[:, None]) & (from_end <= m[:, None])
    diff = older.astype(float) @ gam - newer.astype(float) @ gam
    denominator = np.full_like(m, zeta) if literal else np.maximum(m, 1)
    out: FloatArray = np.where(m > 0, np.abs(diff) / denominator, 0.0)
    return out


def _best_cut(
    goals: FloatArray,
    gam: FloatArray,
    zeta: int,
    low: FloatArray,
    high: FloatArray,
    literal: bool = False,
) -> tuple[int, float] | None:
    """The split ``(dim, cut)`` maximising ``|R1| |R2| |interest(R1) - interest(R2)|``.

    ``goals`` ``(n, d)`` and ``gam`` ``(n,)`` in time order; ``R1 = {x[dim] <= cut}``. Candidate
    cuts: midpoints between consecutive distinct sorted coordinates (strictly inside the box).
    Ties: the most balanced cut (max ``|R1| |R2|``), then the lowest dimension, then value.
    ``None`` when no valid cut exists (all goals equal).
    """
    n, d = goals.shape
    scores: list[FloatArray] = []
    balance: list[FloatArray] = []
    dims: list[IntArray] = []
    cuts: list[FloatArray] = []
    for j in range(d):
        x = goals[:, j]
        xs = np.sort(x)
        pos = np.flatnonzero(xs[1:] > xs[:-1])
        if pos.size == 0:
            continue
        a, b = xs[pos], xs[pos + 1]
        cut = 0.5 * (a + b)
        cut = np.where(cut >= b, a, cut)  # adjacent floats: keep a <= cut < b
        cut = cut[(cut > low[j]) & (cut < high[j])]
        if cut.size > MAX_CUTS_PER_DIM:
            cut = cut[np.unique(np.linspace(0, cut.size - 1, MAX_CUTS_PER_DIM).round().astype(int))]
        if cut.size == 0:
            continue
        step = max(1, _CHUNK_CELLS // n)
        for s in range(0, cut.size, step):
            c = cut[s : s + step]
            left = x[None, :] <= c[:, None]
            n_left = left.sum(axis=1)
            i_left = _subset_interests(left, gam, zeta, literal)
            i_right = _subset_interests(~left, gam, zeta, literal)
            bal = n_left.astype(float) * (n - n_left).astype(float)
            scores.append(bal * np.abs(i_left - i_right))
            balance.append(bal)
            dims.append(np.full(c.size, j, dtype=np.int64))
            cuts.append(c)
    if not scores:
        return None
    score = np.concatenate(scores)
    bal_all = np.concatenate(balance)
    best = np.flatnonzero(score == score.max())
    k = int(best[np.argmax(bal_all[best])])
    return int(np.concatenate(dims)[k]), float(np.concatenate(cuts)[k])


class _Leaf:
    """A leaf's goals (ids into the model's arrays) and competences, in time order."""

    __slots__ = ("all_same", "depth", "first", "gam", "high", "ids", "low", "min_pos", "n", "node")

    def __init__(
        self,
        node: int,
        depth: int,
        low: FloatArray,
        high: FloatArray,
        ids: IntArray,
        gam: FloatArray,
        goals: FloatArray,
    ) -> None:
        self.node = node
        self.depth = depth
        self.low = low
        self.high = high
        n = int(ids.shape[0])
        cap = max(16, 2 * n)
        self.ids = np.empty(cap, dtype=np.int64)
        self.ids[:n] = ids
        self.gam = np.empty(cap, dtype=float)
        self.gam[:n] = gam
        self.n = n
        if n:
            self.first: list[float] = goals[0].tolist()
            self.all_same = bool(np.all(goals == goals[0]))
            # lowest competence; among ties the most recent
            self.min_pos = n - 1 - int(np.argmin(gam[::-1]))
        else:
            self.first = []
            self.all_same = True
            self.min_pos = -1

    def append(self, gid: int, c: float, goal: list[float]) -> None:
        n = self.n
        if n == self.ids.shape[0]:
            self.ids = np.concatenate([self.ids, np.empty(n, dtype=np.int64)])
            self.gam = np.concatenate([self.gam, np.empty(n, dtype=float)])
        self.ids[n] = gid
        self.gam[n] = c
        if n == 0:
            self.first = goal
            self.min_pos = 0
        else:
            if self.all_same and goal != self.first:
                self.all_same = False
            if c <= self.gam[self.min_pos]:
                self.min_pos = n
        self.n = n + 1


class InterestModel:
    """The SAGG-RIAC region tree and goal self-generation over ``task_space`` (algorithms §3)."""

    def __init__(self, task_space: Box, params: InterestParams = InterestParams()) -> None:
        if not isinstance(task_space, Box):
            raise ValueError(
                f"task_space must be a sgim.spaces.Box, got {type(task_space).__name__}"
            )
        if not isinstance(params, InterestParams):
            raise ValueError(f"params must be InterestParams, got {type(params).__name__}")
        self._space = task_space
        self._params = params
        self._dim = task_space.dim
        self._goals = np.empty((256, self._dim), dtype=float)
        self._gammas = np.empty(256, dtype=float)
        self._n = 0
        # tree nodes (Python lists: fast scalar access when routing a goal)
        self._node_dim: list[int] = [-1]  # -1: leaf
        self._node_cut: list[float] = [0.0]
        self._node_left: list[int] = [-1]
        self._node_right: list[int] = [-1]
        self._node_slot: list[int] = [0]  # leaf slot, -1 for an internal node
        empty = np.empty(0, dtype=np.int64)
        root = _Leaf(
            0,
            0,
            task_space.low.copy(),
            task_space.high.copy(),
            empty,
            np.empty(0),
            np.empty((0, self._dim)),
        )
        self._leaves: list[_Leaf] = [root]
        #: the leaves' lower and upper corners, in slot order (``sample_many``; None: not made)
        self._bounds: tuple[FloatArray, FloatArray] | None = None
        self._interest = np.zeros(16, dtype=float)  # per leaf slot, in sync with _leaves

    # ----------------------------------------------------------------------------- properties
    @property
    def task_space(self) -> Box:
        return self._space

    @property
    def params(self) -> InterestParams:
        return self._params

    @property
    def n_goals(self) -> int:
        """Number of goals recorded (= number of ``update`` calls)."""
        return self._n

    def leaves(self) -> list[Region]:
        """The leaves, in leaf-slot order (a split keeps the left child in the parent's slot)."""
        return [
            Region(
                box=Box(leaf.low, leaf.high),
                interest=float(self._interest[s]),
                n_goals=leaf.n,
                depth=leaf.depth,
            )
            for s, leaf in enumerate(self._leaves)
        ]

    # ----------------------------------------------------------------------------- sampling
    def sample(self, rng: np.random.Generator) -> tuple[FloatArray, GoalMode]:
        """One goal ``(n_y,)`` inside the task space and the mode that chose it (algorithms §3)."""
        c1, c2 = self._params._thresholds
        u = rng.random()
        if c1 <= u < c2:
            return rng.uniform(self._space.low, self._space.high), GoalMode.RANDOM
        leaf = self._leaves[self._choose_slot(rng)]
        if u < c1 or leaf.n == 0:
            mode = GoalMode.INTEREST if u < c1 else GoalMode.LOW_COMPETENCE
            return rng.uniform(leaf.low, leaf.high), mode
        centre = self._goals[leaf.ids[leaf.min_pos]]
        sigma = self._params.mode3_sigma * (leaf.high - leaf.low)
        # clip to the points routed to this leaf: a lower bound that is a cut belongs to the
        # left neighbour (x <= cut goes left), so clip just above it
        low = np.where(leaf.low > self._space.low, np.nextafter(leaf.low, np.inf), leaf.low)
        goal = np.clip(centre + sigma * rng.standard_normal(self._dim), low, leaf.high)
        return goal, GoalMode.LOW_COMPETENCE

    def sample_many(self, rng: np.random.Generator, b: int) -> tuple[FloatArray, IntArray]:
        """``b`` goals ``(b, n_y)`` from the tree as it is, and their modes ``(b,)``
        (:class:`GoalMode` values): :meth:`sample`'s rule for each, with the draws made per
        batch (all mode draws, then the leaves, then the positions), so the goals differ from
        ``b`` calls of :meth:`sample`. SAGG-RIAC's ``goals_per_ask > 1``."""
        c1, c2 = self._params._thresholds
        u = rng.random(b)
        random = (c1 <= u) & (u < c2)
        modes = np.where(u < c1, int(GoalMode.INTEREST), int(GoalMode.LOW_COMPETENCE))
        modes[random] = int(GoalMode.RANDOM)
        goals = np.empty((b, self._dim))
        n_random = int(random.sum())
        goals[random] = rng.uniform(self._space.low, self._space.high, size=(n_random, self._dim))
        rest = np.flatnonzero(~random)
        slots = self._choose_slots(rng, rest.shape[0])
        if self._bounds is None:  # made on first use, then kept in step by _apply_split
            self._bounds = (
                np.array([leaf.low for leaf in self._leaves]).reshape(-1, self._dim),
                np.array([leaf.high for leaf in self._leaves]).reshape(-1, self._dim),
            )
        low, high = self._bounds[0][slots], self._bounds[1][slots]
        counts = np.array([self._leaves[s].n for s in slots.tolist()], dtype=np.int64)
        goals[rest] = rng.uniform(low, high)
        near = (u[rest] >= c2) & (counts > 0)  # low competence in a leaf with goals
        if np.any(near):
            leaves = [self._leaves[s] for s in slots[near].tolist()]
            centre = self._goals[[leaf.ids[leaf.min_pos] for leaf in leaves]]
            sigma = self._params.mode3_sigma * (high[near] - low[near])
            # clipped to the points routed to the leaf, as in sample
            lo = np.where(low[near] > self._space.low, np.nextafter(low[near], np.inf), low[near])
            noise = rng.standard_normal((len(leaves), self._dim))
            goals[rest[near]] = np.clip(centre + sigma * noise, lo, high[near])
        return goals, modes.astype(np.int64)

    def _choose_slots(self, rng: np.random.Generator, m: int) -> IntArray:
        """``m`` leaf slots drawn as :meth:`_choose_slot` draws one."""
        n_leaves = len(self._leaves)
        if n_leaves == 1 or m == 0:
            return np.zeros(m, dtype=np.int64)
        w = self._interest[:n_leaves]
        w = w - w.min()
        cum = np.cumsum(w)
        total = float(cum[-1])
        if not total > _EQUAL_TOL:
            return np.asarray(rng.integers(n_leaves, size=m), dtype=np.int64)
        k = np.searchsorted(cum, rng.random(m) * total, side="right")
        return np.minimum(k, int(np.flatnonzero(w > 0.0)[-1])).astype(np.int64)

    def _choose_slot(self, rng: np.random.Generator) -> int:
        """A leaf slot with probability ``∝ interest - min interest`` (uniform if all equal)."""
        n_leaves = len(self._leaves)
        if n_leaves == 1:
            return 0
        w = self._interest[:n_leaves]
        w = w - w.min()
        cum = np.cumsum(w)
        total = float(cum[-1])
        if not total > _EQUAL_TOL:  # all interests equal (up to rounding)
            return int(rng.integers(n_leaves))
        k = int(np.searchsorted(cum, rng.random() * total, side="right"))
        if k >= n_leaves:  # u * total rounded up to total
            k = int(np.flatnonzero(w > 0.0)[-1])
        return k

    # ----------------------------------------------------------------------------- updating
    def update(self, goal: ArrayLike, competence: float) -> None:
        """Record an attempt at ``goal`` with competence ``γ`` (algorithms §3).

        A goal outside the task space is clipped into it (e.g. a demonstrated outcome slightly
        outside ``Y``), so that every goal lies in exactly one leaf's closed box.
        """
        g = np.asarray(goal, dtype=float)
        if g.shape != (self._dim,):
            raise ValueError(f"goal must have shape ({self._dim},), got {g.shape}")
        if not np.isfinite(g).all():
            raise ValueError(f"goal must be finite, got {g.tolist()}")
        try:
            c = float(competence)
        except (TypeError, ValueError):
            raise ValueError(f"competence must be a finite number, got {competence!r}") from None
        if not math.isfinite(c):
            raise ValueError(f"competence must be a finite number, got {competence!r}")
        g = np.minimum(np.maximum(g, self._space.low), self._space.high)  # np.clip, cheaper
        self._record(g, c)

    def update_many(self, goals: ArrayLike, competences: ArrayLike) -> None:
        """:meth:`update` for each row of ``goals`` ``(b, n_y)`` with its competence, in order
        (the same tree as ``b`` calls), checked and clipped once for all rows."""
        g = np.asarray(goals, dtype=float)
        c = np.asarray(competences, dtype=float)
        if g.ndim != 2 or g.shape[1] != self._dim or c.shape != (g.shape[0],):
            raise ValueError(
                f"goals must have shape (b, {self._dim}) and competences (b,), got "
                f"{g.shape} and {c.shape}"
            )
        if not (np.isfinite(g).all() and np.isfinite(c).all()):
            raise ValueError("goals and competences must be finite")
        g = np.minimum(np.maximum(g, self._space.low), self._space.high)
        for row, cr in zip(g, c.tolist(), strict=True):
            self._record(row, cr)

    def _record(self, g: FloatArray, c: float) -> None:
        """Store one checked, clipped goal and its competence; route it; split if due."""
        gid = self._n
        if gid == self._gammas.shape[0]:
            self._goals = np.concatenate([self._goals, np.empty_like(self._goals)])
            self._gammas = np.concatenate([self._gammas, np.empty_like(self._gammas)])
        self._goals[gid] = g
        self._gammas[gid] = c
        self._n = gid + 1
        gl: list[float] = g.tolist()
        node = 0
        dims, cuts, lefts, rights = (
            self._node_dim,
            self._node_cut,
            self._node_left,
            self._node_right,
        )
        while dims[node] >= 0:
            node = lefts[node] if gl[dims[node]] <= cuts[node] else rights[node]
        slot = self._node_slot[node]
        leaf = self._leaves[slot]
        leaf.append(gid, c, gl)
        p = self._params
        self._interest[slot] = _window_interest(leaf.gam[: leaf.n], p.zeta, p.divide_by_zeta)
        if self._splittable(leaf):
            self._split_from(slot)

    def _splittable(self, leaf: _Leaf) -> bool:
        p = self._params
        return leaf.n > p.g_max and leaf.depth < p.max_depth and not leaf.all_same

    def _split_from(self, slot: int) -> None:
        todo = [slot]
        while todo:
            s = todo.pop()
            leaf = self._leaves[s]
            if not self._splittable(leaf):
                continue
            ids = leaf.ids[: leaf.n]
            gam = leaf.gam[: leaf.n]
            x = self._goals[ids]
            p = self._params
            found = _best_cut(x, gam, p.zeta, leaf.low, leaf.high, p.divide_by_zeta)
            if found is None:
                continue
            dim, cut = found
            self._apply_split(s, dim, cut)
            todo.extend([s, len(self._leaves) - 1])

    def _apply_split(self, slot: int, dim: int, cut: float) -> None:
        leaf = self._leaves[slot]
        ids = leaf.ids[: leaf.n]
        gam = leaf.gam[: leaf.n]
        x = self._goals[ids]
        go_left = x[:, dim] <= cut
        node = leaf.node
        left_node, right_node = len(self._node_dim), len(self._node_dim) + 1
        self._node_dim[node] = dim
        self._node_cut[node] = cut
        self._node_left[node] = left_node
        self._node_right[node] = right_node
        self._node_slot[node] = -1
        right_slot = len(self._leaves)
        self._node_dim += [-1, -1]
        self._node_cut += [0.0, 0.0]
        self._node_left += [-1, -1]
        self._node_right += [-1, -1]
        self._node_slot += [slot, right_slot]
        l_high = leaf.high.copy()
        l_high[dim] = cut
        r_low = leaf.low.copy()
        r_low[dim] = cut
        depth = leaf.depth + 1
        go_right = ~go_left
        left = _Leaf(left_node, depth, leaf.low, l_high, ids[go_left], gam[go_left], x[go_left])
        right = _Leaf(
            right_node, depth, r_low, leaf.high, ids[go_right], gam[go_right], x[go_right]
        )
        self._leaves[slot] = left
        self._leaves.append(right)
        if self._bounds is not None:  # kept in step: rebuilding it per batch cost O(leaves)
            low, high = self._bounds
            low[slot], high[slot] = left.low, left.high
            self._bounds = (np.vstack([low, right.low]), np.vstack([high, right.high]))
        if right_slot == self._interest.shape[0]:
            self._interest = np.concatenate([self._interest, np.zeros_like(self._interest)])
        zeta, literal = self._params.zeta, self._params.divide_by_zeta
        self._interest[slot] = _window_interest(left.gam[: left.n], zeta, literal)
        self._interest[right_slot] = _window_interest(right.gam[: right.n], zeta, literal)

    # ----------------------------------------------------------------------------- state
    def state(self) -> dict[str, Any]:
        """A snapshot: numpy arrays and JSON values (``sgim.io.save_state``); see ``from_state``."""
        n = self._n
        leaf_of_goal = np.empty(n, dtype=np.int64)
        for s, leaf in enumerate(self._leaves):
            leaf_of_goal[leaf.ids[: leaf.n]] = s
        return {
            "version": _STATE_VERSION,
            "params": self._params.to_json(),
            "task_space": self._space.to_json(),
            "goals": self._goals[:n].copy(),
            "competences": self._gammas[:n].copy(),
            "leaf_of_goal": leaf_of_goal,
            "node_dim": np.asarray(self._node_dim, dtype=np.int64),
            "node_cut": np.asarray(self._node_cut, dtype=float),
            "node_left": np.asarray(self._node_left, dtype=np.int64),
            "node_right": np.asarray(self._node_right, dtype=np.int64),
            "leaf_nodes": np.asarray([leaf.node for leaf in self._leaves], dtype=np.int64),
        }

    @classmethod
    def from_state(cls, state: dict[str, Any]) -> InterestModel:
        """Rebuild a model from ``state()``; it continues bit-identically (same draws, same tree).

        Raises ``ValueError`` on an inconsistent state.
        """
        if state.get("version") != _STATE_VERSION:
            raise ValueError(
                f"state version must be {_STATE_VERSION}, got {state.get('version')!r}"
            )
        model = cls(Box.from_json(state["task_space"]), InterestParams.from_json(state["params"]))
        d = model._dim
        goals = np.asarray(state["goals"], dtype=float).reshape(-1, d)
        gammas = np.asarray(state["competences"], dtype=float).reshape(-1)
        leaf_of_goal = np.asarray(state["leaf_of_goal"], dtype=np.int64).reshape(-1)
        n = goals.shape[0]
        if gammas.shape != (n,) or leaf_of_goal.shape != (n,):
            raise ValueError(
                f"state: goals ({n}), competences {gammas.shape} and leaf_of_goal "
                f"{leaf_of_goal.shape} differ in length"
            )
        node_dim = [int(v) for v in np.asarray(state["node_dim"]).reshape(-1)]
        node_cut = [float(v) for v in np.asarray(state["node_cut"]).reshape(-1)]
        node_left = [int(v) for v in np.asarray(state["node_left"]).reshape(-1)]
        node_right = [int(v) for v in np.asarray(state["node_right"]).reshape(-1)]
        leaf_nodes = [int(v) for v in np.asarray(state["leaf_nodes"]).reshape(-1)]
        n_nodes = len(node_dim)
        if not (n_nodes == len(node_cut) == len(node_left) == len(node_right)) or n_nodes == 0:
            raise ValueError("state: node arrays are empty or differ in length")
        n_leaves = len(leaf_nodes)
        if n and (leaf_of_goal.min() < 0 or leaf_of_goal.max() >= n_leaves):
            raise ValueError(f"state: leaf_of_goal must lie in [0, {n_leaves})")
        node_slot = [-1] * n_nodes
        for s, node in enumerate(leaf_nodes):
            if not 0 <= node < n_nodes or node_dim[node] != -1 or node_slot[node] != -1:
                raise ValueError(f"state: leaf_nodes[{s}] = {node} is not a distinct leaf node")
            node_slot[node] = s
        # boxes and depths, from the root down
        lows: list[FloatArray | None] = [None] * n_nodes
        highs: list[FloatArray | None] = [None] * n_nodes
        depths = [0] * n_nodes
        lows[0], highs[0] = model._space.low.copy(), model._space.high.copy()
        stack, seen = [0], 0
        while stack:
            node = stack.pop()
            seen += 1
            lo, hi = lows[node], highs[node]
            assert lo is not None and hi is not None
            j = node_dim[node]
            if j < 0:
                if node_slot[node] < 0:
                    raise ValueError(f"state: leaf node {node} has no leaf slot")
                continue
            a, b = node_left[node], node_right[node]
            cut = node_cut[node]
            if not (0 <= j < d and 0 < a < n_nodes and 0 < b < n_nodes and lo[j] < cut < hi[j]):
                raise ValueError(f"state: node {node} has a bad split (dim {j}, cut {cut})")
            if lows[a] is not None or lows[b] is not None:
                raise ValueError(f"state: node {node}'s children are reached twice")
            l_hi, r_lo = hi.copy(), lo.copy()
            l_hi[j] = cut
            r_lo[j] = cut
            lows[a], highs[a], lows[b], highs[b] = lo, l_hi, r_lo, hi
            depths[a] = depths[b] = depths[node] + 1
            stack += [b, a]
        if seen != n_nodes:
            raise ValueError(f"state: {n_nodes - seen} node(s) unreachable from the root")
        order = np.argsort(leaf_of_goal, kind="stable")
        bounds = np.searchsorted(leaf_of_goal[order], np.arange(n_leaves + 1))
        leaves: list[_Leaf] = []
        interest = np.zeros(max(16, 2 * n_leaves), dtype=float)
        for s, node in enumerate(leaf_nodes):
            ids = order[bounds[s] : bounds[s + 1]].astype(np.int64)
            lo, hi = lows[node], highs[node]
            assert lo is not None and hi is not None
            x = goals[ids]
            if not np.all((x >= lo) & (x <= hi)):
                raise ValueError(f"state: a goal of leaf {s} lies outside its box")
            leaf = _Leaf(node, depths[node], lo, hi, ids, gammas[ids], x)
            leaves.append(leaf)
            p = model._params
            interest[s] = _window_interest(leaf.gam[: leaf.n], p.zeta, p.divide_by_zeta)
        cap = max(256, 2 * n)
        model._goals = np.empty((cap, d), dtype=float)
        model._goals[:n] = goals
        model._gammas = np.empty(cap, dtype=float)
        model._gammas[:n] = gammas
        model._n = n
        model._node_dim, model._node_cut = node_dim, node_cut
        model._node_left, model._node_right = node_left, node_right
        model._node_slot = node_slot
        model._leaves = leaves
        model._interest = interest
        return model
