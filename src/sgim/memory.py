"""The learner's memory ``D``: a growing ``(a, y)`` dataset with exact, incremental NN search.

Algorithms §2 needs, per movement, the nearest outcomes of a goal (``n_y = 2``: a kd-tree problem)
and, for each of the ``l_max`` candidates, its ``k_max`` nearest neighbours among **actions**
(24-D or 50-D, where a kd-tree is slower than a scan). The paper used an approximate search
(FLANN); this module is exact. ``docs/inverse_model.md`` has the design and the measured costs.

* **Outcomes**: ``cKDTree`` s over consecutive row ranges ``[0, b)`` (a logarithmic method: one
  tree per nonzero base-8 digit of ``n // 2048``, a pure function of ``len``) and a scanned
  buffer ``[b, n)`` of fewer than 2048 points, so the amortised build cost per insert is
  O(log^2 n), nothing is rebuilt per movement and a query asks a few trees (:class:`_Tiers`).
* **Action queries on demand** (``neighbourhood_k=None``): up to 12-D a kd-tree tier like the
  outcomes' (buffer filtered by the float32 scan below); above, the float32 scan. Each asked
  point's neighbourhood is cached, so that asking it again searches only the actions added since.
* **Kept action neighbourhoods** ``K_p`` (``neighbourhood_k`` set: the ``k`` nearest stored
  actions of each stored action ``a_p``, ``p`` itself included) are kept for every point and
  updated exactly on each insert: a new action ``x`` enters ``K_p`` iff ``D(x, a_p)`` is below
  ``K_p``'s current ``k``-th distance.
  One float32 matrix-vector product against all stored actions gives, within a rigorous rounding
  band, every ``D(x, a_p)^2``; it selects the few lists that change and the candidates for
  ``K_x``, which are then decided with float64 distances. Each ``K_p``'s outcome variance is
  cached with it, so the inverse model's ``l_max`` neighbourhood look-ups cost O(1).

Exactness contract: every query returns the exact ``k`` nearest points under the canonical float64
squared distance of its space (:func:`action_sq_distances`, :func:`outcome_sq_distances`), in
ascending ``(distance, index)`` order (ties broken by lower index). Results are therefore a pure
function of the inserted sequence, and ``Memory.from_state(m.state())`` answers bit-identically
to ``m`` from then on.

Performance note: the action scan is one BLAS ``sgemv`` per insert. Pin BLAS to one thread
(``OPENBLAS_NUM_THREADS=1``, as the sweep does): a multi-threaded ``sgemv`` on a busy machine can be
tens of times slower.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial import cKDTree

from sgim.types import FloatArray, IntArray

Float32Array = NDArray[np.float32]

__all__ = [
    "FloatArray",
    "IntArray",
    "Memory",
    "action_sq_distances",
    "outcome_sq_distances",
    "outcome_variance",
]

_STATE_VERSION = 2
#: earlier state versions that :meth:`Memory.from_state` still reads
_OLD_STATE_VERSIONS = (1,)
#: index sentinel for empty neighbourhood slots (sorts after every real index)
_NO_INDEX = np.iinfo(np.int64).max
#: up to this many stored actions, action queries are plain float64 scans
_SCAN_EXACT_MAX = 512
#: above ``_TREE_MAX_DIM``, the smallest memory where a batch's cached points scan their newer
#: rows one by one (below it one product for all is cheaper: ``benchmarks/learner_cost.py``)
_ALONE_MIN_ROWS = 8192
#: action spaces of at most this many dimensions get a kd-tree (it prunes there; in 24-D it
#: visits most points and is slower than the scan: docs/performance.md)
_TREE_MAX_DIM = 12
#: rows per block when neighbourhood distances are recomputed from a saved state
_RESTORE_BLOCK = 1 << 15
#: the float32 scan takes its k-th-distance bound from about this many sampled points
_SAMPLE_SIZE = 2048
#: single outcome queries compute at least this many neighbours and remember the last answer
_OUTCOME_CACHE_K = 16
_EPS32 = 2.0**-24  # float32 unit roundoff
_MAX_NORM2 = 1e30  # squared action norms above this could overflow the float32 scan
#: ``float32(x * _UP32) >= x`` for every float64 ``x >= 0`` (float32 rounding errs by <= 2^-24)
_UP32 = 1.0 + 2.0**-22


def action_sq_distances(points: ArrayLike, query: ArrayLike) -> FloatArray:
    """Canonical action-space squared distances ``sum_i (p_i - q_i)^2`` over the last axis.

    float64, reduced by numpy along the contiguous last axis (pairwise summation), so one row's
    value does not depend on the other rows or the batch it is computed in.
    """
    diff = np.asarray(points, dtype=float) - np.asarray(query, dtype=float)
    return np.add.reduce(diff * diff, axis=-1)


def outcome_sq_distances(points: ArrayLike, query: ArrayLike) -> FloatArray:
    """Canonical outcome-space squared distances: ``(p_0 - q_0)^2 + (p_1 - q_1)^2 + ...``
    summed in dimension order (float64), over the last axis of broadcast ``points``/``query``."""
    p = np.asarray(points, dtype=float)
    q = np.asarray(query, dtype=float)
    return _sq_in_order(p, q, lambda a, j: a[..., j], p.shape[-1])


def _sq_cols(cols: FloatArray, q: FloatArray) -> FloatArray:
    """:func:`outcome_sq_distances` for dimension-first ``cols`` and ``q``."""
    return _sq_in_order(cols, q, lambda a, j: a[j], cols.shape[0])


def _sq_in_order(
    p: FloatArray, q: FloatArray, dim: Callable[[FloatArray, int], FloatArray], n: int
) -> FloatArray:
    s = np.subtract(dim(p, 0), dim(q, 0))
    s *= s
    for j in range(1, n):
        t = dim(p, j) - dim(q, j)
        t *= t
        s += t
    return s


def outcome_variance(ys: ArrayLike) -> FloatArray:
    """Population variance of ``(..., k, n_y)`` outcome sets, summed over outcome dimensions:
    ``var = sum_d mean_k (y_kd - mean_k y_kd)^2`` (algorithms §2 step 2).

    Sums over ``k`` run in order and the sum over dimensions along the last axis, so one set's
    value does not depend on the batch it is computed in.
    """
    y = np.asarray(ys, dtype=float)
    k = y.shape[-2]
    dev = y - np.add.reduce(y, axis=-2, keepdims=True) / k
    dev *= dev
    return np.add.reduce(np.add.reduce(dev, axis=-2), axis=-1) / k


def _smallest(d2: FloatArray, ix: IntArray | None, kk: int) -> tuple[FloatArray, IntArray]:
    """Per row of ``d2`` ``(Q, m)``, the ``kk`` smallest in ascending ``(d2, index)`` order, with
    the indices ``ix`` (``None``: the column numbers)."""
    if ix is None:
        ix = np.broadcast_to(np.arange(d2.shape[1]), d2.shape)
    order = np.lexsort((ix, d2), axis=-1)[:, :kk]
    return np.take_along_axis(d2, order, 1), np.take_along_axis(ix, order, 1)


def _tree(points: FloatArray) -> cKDTree:
    return cKDTree(np.array(points, dtype=float), leafsize=16, balanced_tree=False)


class _Tiers:
    """kd-trees over consecutive row ranges ``[0, tree_end)`` of a growing array, and a scanned
    buffer ``[tree_end, n)`` of fewer than ``BLOCK`` rows (a logarithmic method).

    The ranges are a pure function of ``n``: with ``m = n // BLOCK`` written in base ``FACTOR``,
    ``m = sum_j d_j FACTOR^j``, each nonzero digit ``d_j`` (highest first) is one tree over
    ``d_j FACTOR^j BLOCK`` rows. When ``m`` grows only the ranges that change are rebuilt, so a
    row takes part in about ``FACTOR / 2`` builds per digit, ``log_FACTOR(n / BLOCK)`` digits in
    all, and a query asks at most as many trees (3 at 1M rows) plus a scan of the buffer. Before
    (one tree and a buffer of up to ``n / 16`` rows) the buffer scan grew linearly with ``n``
    (``docs/performance.md``). Tree answers are re-scored canonically; each tree is asked for one
    point more than needed, and if that extra point is not clearly farther (relative slack
    ``_REL``, far above the rounding differences) than the ``k``-th answer, the query is repeated
    asking for more, so ties and near-ties are decided exactly.
    """

    BLOCK = 2048
    FACTOR = 8
    _REL = 1e-10

    def __init__(self) -> None:
        self.tree_end = 0
        self._blocks = 0  # n // BLOCK at the last build
        #: ``(start, end, tree)`` per range, in row order
        self.trees: list[tuple[int, int, cKDTree]] = []

    @property
    def tree(self) -> cKDTree | None:
        """The first (largest) tree, ``None`` while every row is in the buffer."""
        return self.trees[0][2] if self.trees else None

    def bounded(self, d2k: FloatArray, last: float) -> bool:
        """Whether ``last``, the smallest of the trees' farthest returned distances (``inf`` for
        a tree asked for all its rows), proves ``d2k`` complete."""
        return not last < np.inf or bool(d2k[-1] < last * last * (1.0 - self._REL))

    def ranges(self, n: int) -> list[tuple[int, int]]:
        """The trees' row ranges for ``n`` rows (class docstring)."""
        m = n // self.BLOCK
        p = 1
        while p * self.FACTOR <= m:
            p *= self.FACTOR
        out: list[tuple[int, int]] = []
        start = 0
        while p >= 1 and m > 0:
            d, m = divmod(m, p)
            if d:
                out.append((start, start + d * p * self.BLOCK))
                start += d * p * self.BLOCK
            p //= self.FACTOR
        return out

    def grew(self, y: FloatArray, n: int) -> None:
        """Update after the rows ``y`` (row-major) grew to ``n``."""
        if n // self.BLOCK != self._blocks:
            self._build(y, n)

    def rebuild(self, y: FloatArray, n: int) -> None:
        """The index of an array grown one row at a time to ``n`` rows."""
        self.trees = []
        self._build(y, n)

    def _build(self, y: FloatArray, n: int) -> None:
        old = {(s, e): t for s, e, t in self.trees}
        self.trees = [
            (s, e, old[(s, e)] if (s, e) in old else _tree(y[s:e])) for s, e in self.ranges(n)
        ]
        self.tree_end = self.trees[-1][1] if self.trees else 0
        self._blocks = n // self.BLOCK

    def ask(self, q: FloatArray, kk: int, extra: int) -> tuple[list[IntArray], FloatArray]:
        """Each tree's ``min(kk + extra, size)`` nearest rows to the queries ``q`` ``(Q, d)``:
        global row indices ``(Q, m_i)`` per tree, and per query the smallest farthest distance
        among the trees not asked for all their rows (``inf`` if none)."""
        nq = q.shape[0]
        last = np.full(nq, np.inf)
        found: list[IntArray] = []
        for start, end, tree in self.trees:
            m = min(kk + extra, end - start)
            dist, loc = tree.query(q, k=m)
            found.append(np.asarray(loc, dtype=np.int64).reshape(nq, m) + start)
            if m < end - start:
                last = np.minimum(last, np.asarray(dist, dtype=float).reshape(nq, m)[:, -1])
        return found, last

    def ask_one(self, x: FloatArray, kk: int, extra: int, since: int = 0) -> tuple[IntArray, float]:
        """:meth:`ask` for one point ``x`` ``(d,)``, asking only the trees with rows at or after
        ``since``: their global row indices, concatenated, and the smallest farthest distance."""
        last = math.inf
        found: list[IntArray] = []
        for start, end, tree in self.trees:
            if end <= since:
                continue
            m = min(kk + extra, end - start)  # >= 2: a tree holds at least BLOCK rows
            dist, loc = tree.query(x, k=m)
            found.append(loc + start)
            if m < end - start:
                last = min(last, float(dist[-1]))
        if len(found) == 1:
            return found[0], last
        return (np.concatenate(found) if found else np.empty(0, dtype=np.int64)), last


class _OutcomeIndex(_Tiers):
    """Exact kNN over a growing outcome array (:class:`_Tiers`), re-scored with
    :func:`outcome_sq_distances`."""

    def query_one(
        self, yt: FloatArray, n: int, q: FloatArray, k: int, extra: int = 1
    ) -> tuple[FloatArray, IntArray]:
        """:meth:`query` for one point ``q`` ``(d,)``: squared distances and indices ``(k',)``."""
        kk = min(k, n)
        t_end = self.tree_end
        d2 = _sq_cols(yt[:, t_end:n], q)
        last = np.inf
        if not self.trees:
            ix = np.flatnonzero(d2 <= np.partition(d2, kk - 1)[kk - 1]) if n > kk else None
        else:
            tix, last = self.ask_one(q, kk, extra)
            td2 = _sq_cols(yt[:, tix], q)
            if tix.shape[0] >= kk:  # buffer points beyond the trees' kk-th cannot be in the top kk
                ix = np.flatnonzero(d2 <= np.partition(td2, kk - 1)[kk - 1])
            else:
                ix = None
        if ix is None:
            ix = np.arange(t_end, n)
        else:
            d2 = d2[ix]
            ix += t_end
        if self.trees:
            ix = np.concatenate((tix, ix))
            d2 = np.concatenate((td2, d2))
        order = np.lexsort((ix, d2))[:kk]
        d2k = d2[order]
        # ask the trees for more points unless their answers already bound the k-th distance;
        # with every tree asked for all its rows (``last`` = inf) the answer is exact: stop
        if not self.bounded(d2k, last):
            return self.query_one(yt, n, q, k, extra=max(2 * extra, 8))
        return d2k, ix[order]

    def query(
        self, yt: FloatArray, n: int, q: FloatArray, k: int, extra: int = 1
    ) -> tuple[FloatArray, IntArray]:
        """Exact ``k' = min(k, n)`` nearest of the first ``n`` outcomes (columns of ``yt``) to each
        row of ``q`` ``(Q, d)``: squared distances and indices ``(Q, k')``, ascending
        ``(distance, index)``."""
        nq = q.shape[0]
        kk = min(k, n)
        t_end = self.tree_end
        qc = q.T[:, :, None]  # (d, Q, 1)
        parts_d2: list[FloatArray] = []
        parts_ix: list[IntArray] = []
        last = np.full(nq, np.inf)
        thr = np.full((nq, 1), np.inf)
        if self.trees:
            found, last = self.ask(q, kk, extra)
            loc = np.concatenate(found, axis=1)
            td2 = _sq_cols(yt[:, loc], qc)
            parts_ix.append(loc)
            parts_d2.append(td2)
            if loc.shape[1] >= kk:
                thr = np.partition(td2, kk - 1, axis=1)[:, kk - 1 : kk]
        if n > t_end:
            d2b = _sq_cols(yt[:, None, t_end:n], qc)  # (Q, nb)
            if not self.trees and n > kk:
                thr = np.partition(d2b, kk - 1, axis=1)[:, kk - 1 : kk]
            rows, cols = np.nonzero(d2b <= thr)  # row-major: rows ascending
            counts = np.bincount(rows, minlength=nq)
            width = int(counts.max()) if rows.shape[0] else 0
            slot = np.arange(rows.shape[0]) - (np.cumsum(counts) - counts)[rows]
            sel_d2 = np.full((nq, width), np.inf)
            sel_ix = np.full((nq, width), _NO_INDEX, dtype=np.int64)
            sel_d2[rows, slot] = d2b[rows, cols]
            sel_ix[rows, slot] = cols + t_end
            parts_d2.append(sel_d2)
            parts_ix.append(sel_ix)
        d2 = np.concatenate(parts_d2, axis=1)
        ix = np.concatenate(parts_ix, axis=1)
        order = np.lexsort((ix, d2), axis=-1)[:, :kk]
        d2k = np.take_along_axis(d2, order, 1)
        ixk = np.take_along_axis(ix, order, 1)
        bad = ~(d2k[:, -1] < last * last * (1.0 - self._REL))
        if np.any(bad):  # near-ties or duplicates at the tree's boundary: ask for more
            rows_bad = np.flatnonzero(bad)
            d2r, ixr = self.query(yt, n, q[rows_bad], k, extra=max(2 * extra, 8))
            d2k[rows_bad], ixk[rows_bad] = d2r, ixr
        return d2k, ixk


class _ActionTiers(_Tiers):
    """The tiers of the action kd-tree (queried by ``Memory._nearest_action_sq``, which scans
    the buffer with the float32 filter and re-scores with :func:`action_sq_distances`)."""


def _positive_int(name: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise ValueError(f"{name} must be a positive integer, got {value!r}")
    return int(value)


class Memory:
    """Growing ``(a, y)`` dataset with incremental exact nearest-neighbour search in outcome and
    action space (algorithms §2).

    ``neighbourhood_k`` (keyword, default 5: algorithms §2's ``k_max``) is the size of the
    action-space neighbourhood ``K_p`` kept up to date for every stored point, so that
    :meth:`action_neighbourhoods` with that ``k`` is a look-up (each insert then scans all
    stored actions); ``None`` keeps none (inserts are then O(1) amortised and neighbourhoods are
    computed on demand). Answers are identical either way.
    """

    def __init__(self, n_a: int, n_y: int, *, neighbourhood_k: int | None = 5) -> None:
        self._n_a = _positive_int("n_a", n_a)
        self._n_y = _positive_int("n_y", n_y)
        self._k = (
            None if neighbourhood_k is None else _positive_int("neighbourhood_k", neighbourhood_k)
        )
        self._n = 0
        self._cap = 0
        k = self._k or 1
        self._a = np.empty((0, self._n_a))
        self._y = np.empty((0, self._n_y))
        self._yt = np.empty((self._n_y, 0))  # outcomes, dimension-first (fast scans)
        self._mt = np.empty((self._n_a + 2, 0), dtype=np.float32)  # scan matrix: a; |a|^2; 1
        self._kidx = np.empty((0, k), dtype=np.int64)  # K_p, ascending (d2, index)
        self._kd2 = np.empty((0, k))  # their squared distances (inf = empty slot)
        self._var = np.empty(0)  # var_p
        self._rthr = np.empty(0, dtype=np.float32)  # float32 upper bound of K_p's k-th d2
        self._v = np.ones(self._n_a + 2, dtype=np.float32)  # scan vector: -2x; 1; |x|^2 - band
        self._max_norm = 0.0
        self._oindex = _OutcomeIndex()
        self._ocache: tuple[int, bytes, FloatArray, IntArray] | None = None
        # on-demand action queries: a kd-tree tier in low dimension, else the float32 scan with
        # a per-point cache of computed neighbourhoods (``_hood``)
        self._aindex = _ActionTiers() if self._n_a <= _TREE_MAX_DIM else None
        self._hood_k = 0  # k of the cached neighbourhoods (0: none cached yet)
        self._hood_idx = np.empty((0, 0), dtype=np.int64)
        self._hood_d2 = np.empty((0, 0))
        self._hood_at = np.empty(0, dtype=np.int64)  # memory size each was exact for; -1: none
        self._grow(1024)

    # ------------------------------------------------------------------ basics
    @property
    def n_a(self) -> int:
        return self._n_a

    @property
    def n_y(self) -> int:
        return self._n_y

    @property
    def neighbourhood_k(self) -> int | None:
        return self._k

    def __len__(self) -> int:
        return self._n

    def __repr__(self) -> str:
        return f"Memory(n_a={self._n_a}, n_y={self._n_y}, neighbourhood_k={self._k}, len={self._n})"

    @property
    def actions(self) -> FloatArray:
        """``(n, n_a)`` read-only view of the stored actions, in insertion order."""
        view = self._a[: self._n]
        view.flags.writeable = False
        return view

    @property
    def outcomes(self) -> FloatArray:
        """``(n, n_y)`` read-only view of the stored outcomes, in insertion order."""
        view = self._y[: self._n]
        view.flags.writeable = False
        return view

    def _grow(self, cap: int) -> None:
        n = self._n

        def grown(old: NDArray[Any], shape: tuple[int, ...], axis: int = 0) -> NDArray[Any]:
            new = np.empty(shape, dtype=old.dtype)
            if axis == 0:
                new[:n] = old[:n]
            else:
                new[:, :n] = old[:, :n]
            return new

        self._a = grown(self._a, (cap, self._n_a))
        self._y = grown(self._y, (cap, self._n_y))
        self._yt = grown(self._yt, (self._n_y, cap), axis=1)
        self._mt = grown(self._mt, (self._n_a + 2, cap), axis=1)
        if self._k is not None:
            self._kidx = grown(self._kidx, (cap, self._k))
            self._kd2 = grown(self._kd2, (cap, self._k))
            self._var = grown(self._var, (cap,))
            self._rthr = grown(self._rthr, (cap,))
        if self._hood_k:
            self._hood_idx = grown(self._hood_idx, (cap, self._hood_k))
            self._hood_d2 = grown(self._hood_d2, (cap, self._hood_k))
            self._hood_at = grown(self._hood_at, (cap,))
            self._hood_at[n:] = -1
        self._cap = cap

    # ------------------------------------------------------------------ insertion
    def add(self, actions: ArrayLike, outcomes: ArrayLike) -> None:
        """Append one pair (``(n_a,)``, ``(n_y,)``) or a batch (``(B, n_a)``, ``(B, n_y)``).

        Values must be finite, and each action's norm at most ``1e15`` (the float32 scan)."""
        a = np.asarray(actions, dtype=float)
        y = np.asarray(outcomes, dtype=float)
        if a.shape in ((self._n_a,), (1, self._n_a)) and y.shape in ((self._n_y,), (1, self._n_y)):
            a = a.reshape(self._n_a)  # one movement, (n_a,) or (1, n_a): cheap checks
            y = y.reshape(self._n_y)
            xx = float(a @ a)
            if xx <= _MAX_NORM2 and math.isfinite(float(y @ y)):
                self._add_one(a, y, xx)
                return
        a, y = self._validated(a, y)
        for i in range(a.shape[0]):
            self._add_one(a[i], y[i], float(a[i] @ a[i]))

    def _validated(self, actions: ArrayLike, outcomes: ArrayLike) -> tuple[FloatArray, FloatArray]:
        a = np.array(actions, dtype=float, ndmin=1)
        y = np.array(outcomes, dtype=float, ndmin=1)
        if a.ndim == 1:
            a = a[None, :]
        if y.ndim == 1:
            y = y[None, :]
        if a.ndim != 2 or a.shape[1] != self._n_a:
            raise ValueError(
                f"actions must have shape ({self._n_a},) or (B, {self._n_a}), "
                f"got {np.shape(actions)}"
            )
        if y.ndim != 2 or y.shape[1] != self._n_y:
            raise ValueError(
                f"outcomes must have shape ({self._n_y},) or (B, {self._n_y}), "
                f"got {np.shape(outcomes)}"
            )
        if a.shape[0] != y.shape[0]:
            raise ValueError(
                f"actions and outcomes differ in batch size: {a.shape[0]} != {y.shape[0]}"
            )
        for name, arr in (("actions", a), ("outcomes", y)):
            finite = np.all(np.isfinite(arr), axis=1)
            if not np.all(finite):
                row = int(np.argmin(finite))
                raise ValueError(f"{name} row {row} is not finite: {arr[row].tolist()}")
        big = np.einsum("ij,ij->i", a, a) > _MAX_NORM2
        if np.any(big):
            row = int(np.argmax(big))
            raise ValueError(f"actions row {row} has a norm above {_MAX_NORM2**0.5:g}")
        return a, y

    def _add_one(self, x: FloatArray, y: FloatArray, xx: float) -> None:
        n = self._n
        if n == self._cap:
            self._grow(2 * self._cap)
        self._a[n] = x
        self._y[n] = y
        self._yt[:, n] = y
        if self._k is not None:
            self._update_neighbourhoods(x, xx, n)
        col = self._mt[:, n]
        col[: self._n_a] = x
        col[self._n_a] = xx
        col[self._n_a + 1] = 1.0
        self._max_norm = max(self._max_norm, xx**0.5)
        self._n = n + 1
        self._ocache = None
        self._oindex.grew(self._y, self._n)
        if self._aindex is not None:
            self._aindex.grew(self._a, self._n)

    def _band(self, xx: float) -> float:
        """Bound on ``|scan - exact|`` of the squared distances from ``x`` (``|x|^2 = xx``).

        A scanned value is a float32 dot product of ``m = n_a + 2`` terms whose absolute sum is at
        most ``(|x| + max|a|)^2``; rounding the inputs to float32 and summing in any order errs by
        at most ``(m + 3) u (|x| + max|a|)^2`` (``u = 2^-24``). The band is twice that plus a floor.
        """
        s = (xx**0.5 + self._max_norm) ** 2
        return 2.0 * (self._n_a + 5) * _EPS32 * s * 1.01 + 1e-30

    def _scan(self, x: FloatArray, xx: float, n: int, band: float, start: int = 0) -> Float32Array:
        """float32 ``g_p`` with ``exact_p - 3 band / 2 <= g_p <= exact_p - band / 2`` for the
        squared distances from ``x`` to the stored actions ``[start, n)`` (one ``sgemv``)."""
        v = self._v
        v[: self._n_a] = x
        v[: self._n_a] *= -2.0
        v[self._n_a + 1] = xx - band
        return v @ self._mt[:, start:n]

    @staticmethod
    def _scan_threshold(g: Float32Array, kk: int, band: float) -> np.float32:
        """A float32 ``t`` with ``g_p <= t`` for every point among the ``kk`` nearest."""
        n = g.shape[0]
        if kk <= 0:
            return np.float32(2.0 * band * _UP32)
        sample = g[:: n // _SAMPLE_SIZE] if n >= 2 * _SAMPLE_SIZE else g
        if sample.shape[0] < kk:
            return np.float32(np.inf)
        # kk sampled points have exact d2 <= g + 3 band / 2 <= s_k + 2 band, so the kk-th nearest
        # has exact d2 <= s_k + 2 band, and any point at least as near has g <= its exact d2.
        s_k = float(np.partition(sample, kk - 1)[kk - 1])
        return np.float32((s_k + 2.0 * band) * _UP32)

    def _update_neighbourhoods(self, x: FloatArray, xx: float, n: int) -> None:
        """Exact update of every ``K_p`` for the new action ``x`` (index ``n``, already in ``_a``)
        and its own ``K_x``."""
        k = self._k
        assert k is not None
        kd2 = self._kd2
        if n <= _SCAN_EXACT_MAX:
            fwd_d = action_sq_distances(self._a[: n + 1], x)  # x itself included (0.0)
            fwd_i = np.arange(n + 1, dtype=np.int64)
            hits = np.flatnonzero(fwd_d[:n] < kd2[:n, k - 1])
            d2h = fwd_d[hits]
        else:
            band = self._band(xx)
            g = self._scan(x, xx, n, band)
            # points whose K_p may change, or that may be among K_x; exact check below
            rthr = self._rthr[:n]
            mask = g < rthr
            mask |= g <= self._scan_threshold(g, k - 1, band)
            cand = np.flatnonzero(mask)
            if cand.shape[0] > 4 * k:  # a tighter bound for K_x from the candidates themselves
                gc = g[cand]
                keep = (gc <= self._scan_threshold(gc, k - 1, band)) | (gc < rthr[cand])
                cand = cand[keep]
            fwd_i = np.append(cand, n)
            fwd_d = action_sq_distances(self._a[fwd_i], x)
            old = fwd_i[:-1]
            inside = fwd_d[:-1] < kd2[old, k - 1]
            hits = old[inside]
            d2h = fwd_d[:-1][inside]
        # K_x: fwd_i is ascending, so a stable sort on distance orders by (d2, index)
        kk = min(k, n + 1)
        order = np.argsort(fwd_d, kind="stable")[:kk]
        if kk < k:
            self._kidx[n] = np.concatenate((fwd_i[order], np.full(k - kk, _NO_INDEX)))
            kd2[n] = np.concatenate((fwd_d[order], np.full(k - kk, np.inf)))
        else:
            self._kidx[n] = fwd_i[order]
            kd2[n] = fwd_d[order]
        self._rthr[n] = kd2[n, k - 1] * _UP32
        nh = hits.shape[0]
        if nh:
            # x joins K_p after the entries at equal distance (its index is the largest)
            cat_d = np.concatenate((kd2[hits], d2h[:, None]), axis=1)
            cat_i = np.concatenate((self._kidx[hits], np.full((nh, 1), n)), axis=1)
            sel = np.argsort(cat_d, axis=1, kind="stable")[:, :k]
            sel += np.arange(0, nh * (k + 1), k + 1)[:, None]
            new_d = cat_d.reshape(-1)[sel]
            kd2[hits] = new_d
            self._kidx[hits] = cat_i.reshape(-1)[sel]
            self._rthr[hits] = new_d[:, k - 1] * _UP32
            changed = np.append(hits, n)
            self._var[changed] = outcome_variance(self._y[self._kidx[changed, :kk]])
        else:
            self._var[n] = outcome_variance(self._y[self._kidx[n, :kk]])

    # ------------------------------------------------------------------ queries
    def _as_queries(self, q: ArrayLike, dim: int, name: str) -> tuple[FloatArray, bool]:
        arr = np.asarray(q, dtype=float)
        single = arr.ndim == 1
        if single:
            arr = arr[None, :]
        if arr.ndim != 2 or arr.shape[1] != dim:
            raise ValueError(f"{name} must have shape ({dim},) or (Q, {dim}), got {np.shape(q)}")
        if not np.isfinite(arr).all():
            raise ValueError(f"{name} must be finite, got {arr.tolist()}")
        return np.ascontiguousarray(arr), single

    def nearest_outcomes(self, y: ArrayLike, k: int) -> tuple[FloatArray, IntArray]:
        """The ``k' = min(k, len)`` stored outcomes nearest to ``y``: distances and indices.

        ``y`` of shape ``(n_y,)`` gives arrays of shape ``(k',)``; ``(Q, n_y)`` gives
        ``(Q, k')``. Ascending distance, ties broken by lower index; exact. A single query
        computes at least 16 neighbours and keeps them until the next insert, so a second query
        for the same point (the inverse model after the exploration test) is a look-up.
        """
        k = _positive_int("k", k)
        q, single = self._as_queries(y, self._n_y, "y")
        n = self._n
        if n == 0:
            shape = (0,) if single else (q.shape[0], 0)
            return np.empty(shape), np.empty(shape, dtype=np.int64)
        if q.shape[0] > 1:
            d2, ix = self._oindex.query(self._yt, n, q, k)
            return np.sqrt(d2), ix
        d2, ix = self._nearest_outcome_sq(q[0], k)
        dist, idx = np.sqrt(d2), ix.copy()
        return (dist, idx) if single else (dist[None, :], idx[None, :])

    def _nearest_outcome_sq(self, q: FloatArray, k: int) -> tuple[FloatArray, IntArray]:
        """Squared distances and indices of the ``min(k, n)`` outcomes nearest to one valid
        query ``q`` (``n >= 1``). The arrays are shared with the cache: do not modify them."""
        n = self._n
        kk = min(k, n)
        key = q.tobytes()
        c = self._ocache
        if c is None or c[0] != n or c[1] != key or c[2].shape[0] < kk:
            d2c, ixc = self._oindex.query_one(self._yt, n, q, max(k, _OUTCOME_CACHE_K))
            c = (n, key, d2c, ixc)
            self._ocache = c
        return c[2][:kk], c[3][:kk]

    def nearest_actions(self, a: ArrayLike, k: int) -> tuple[FloatArray, IntArray]:
        """The ``k' = min(k, len)`` stored actions nearest to ``a``; shapes as in
        :meth:`nearest_outcomes`. Exact (float32 scan as a filter, float64 decision)."""
        k = _positive_int("k", k)
        q, single = self._as_queries(a, self._n_a, "a")
        kk = min(k, self._n)
        d2 = np.empty((q.shape[0], kk))
        ix = np.empty((q.shape[0], kk), dtype=np.int64)
        for r in range(q.shape[0]):
            d2[r], ix[r] = self._nearest_action_sq(q[r], kk)
        if single:
            return np.sqrt(d2[0]), ix[0]
        return np.sqrt(d2), ix

    def _nearest_action_sq(
        self,
        x: FloatArray,
        kk: int,
        since: int = 0,
        known: tuple[FloatArray, IntArray] | None = None,
    ) -> tuple[FloatArray, IntArray]:
        """Exact squared distances and indices of the ``kk`` stored actions nearest to ``x``.

        ``known``: the exact ``kk`` nearest among the first ``since`` actions (a cached answer);
        then only the actions added since are searched: the ``kk`` nearest of all are among the
        known ones and those of ``[since, n)`` at most as far as the known ``kk``-th.
        """
        if kk == 0:
            return np.empty(0), np.empty(0, dtype=np.int64)
        xx = float(x @ x)
        kd2, kix = known if known is not None else (np.empty(0), np.empty(0, dtype=np.int64))
        bound = np.inf if known is None else float(kd2[-1])
        t = self._aindex
        if t is None or t.tree_end <= since or not xx <= _MAX_NORM2:
            d2, ix = self._action_candidates(x, xx, kk, since, bound)
            d2 = np.concatenate((kd2, d2))
            ix = np.concatenate((kix, ix))
            order = np.lexsort((ix, d2))[:kk]  # ties by index
            return d2[order], ix[order]
        extra = 1
        while True:  # kd-tree tiers [0, tree_end) and scanned buffer (see _Tiers)
            tix, last = t.ask_one(x, kk, extra, since)
            if since:  # a tree straddling ``since``: its older rows are in ``known``
                tix = tix[tix >= since]
            td2 = action_sq_distances(self._a[tix], x)
            if known is None and tix.shape[0] >= kk:
                bound = float(np.partition(td2, kk - 1)[kk - 1])
            bd2, bix = self._action_candidates(x, xx, kk, t.tree_end, bound)
            d2 = np.concatenate((kd2, td2, bd2))
            ix = np.concatenate((kix, tix, bix))
            order = np.lexsort((ix, d2))[:kk]
            d2k = d2[order]
            if t.bounded(d2k, last):
                return d2k, ix[order]
            extra = max(2 * extra, 8)

    def _action_candidates(
        self, x: FloatArray, xx: float, kk: int, start: int, bound: float
    ) -> tuple[FloatArray, IntArray]:
        """Canonical squared distances and ascending indices of stored actions in
        ``[start, n)``, a superset of those among the ``kk`` nearest to ``x`` there whose
        distance is at most ``bound``: all of them for short ranges, else the float32 scan's
        candidates (``g_p <= exact_p``, so ``exact_p <= t`` implies ``g_p <= t``)."""
        n = self._n
        if n - start <= _SCAN_EXACT_MAX or not xx <= _MAX_NORM2:
            ix = np.arange(start, n, dtype=np.int64)
            d2 = action_sq_distances(self._a[start:n], x)
            if bound < np.inf:
                keep = d2 <= bound
                return d2[keep], ix[keep]
            return d2, ix
        band = self._band(xx)
        g = self._scan(x, xx, n, band, start)
        if bound < np.inf:  # a known bound (the tree's or the cache's kk-th) is enough
            cand = np.flatnonzero(g <= np.float32(bound * _UP32))
        else:
            cand = np.flatnonzero(g <= self._scan_threshold(g, kk, band))
        if cand.shape[0] > 4 * kk:  # a tighter bound from the candidates themselves
            cand = cand[g[cand] <= self._scan_threshold(g[cand], kk, band)]
        ix = cand + start
        return action_sq_distances(self._a[ix], x), ix

    def _hood(self, p: int, kk: int) -> IntArray:
        """``K_p`` (``kk`` nearest stored actions of ``a_p``), computed on demand.

        Each point's last answer is cached with the memory size ``s`` it was exact for; the next
        query for ``p`` only searches the actions added since (``_nearest_action_sq`` with
        ``known``): the scanned rows ``[s, n)``, or in the kd-tree tier only the trees holding
        rows of ``[s, n)`` and the buffer. Answers are identical to a full search. In a run about
        two thirds of the asked points were asked before (half of them under 2 048 movements
        earlier: then no tree is asked), so this saves most tree queries and scans."""
        x = self._a[p]
        n = self._n
        if kk < 1:
            return self._nearest_action_sq(x, kk)[1]
        if self._hood_k == 0 and kk == n:  # not yet: n = kk means kk may still grow
            return self._nearest_action_sq(x, kk)[1]
        if self._hood_k == 0:
            self._hood_k = kk
            self._hood_idx = np.empty((self._cap, kk), dtype=np.int64)
            self._hood_d2 = np.empty((self._cap, kk))
            self._hood_at = np.full(self._cap, -1, dtype=np.int64)
        if kk != self._hood_k:
            return self._nearest_action_sq(x, kk)[1]
        s = int(self._hood_at[p])
        if s < 0:
            d2k, ixk = self._nearest_action_sq(x, kk)
        elif s < n:
            d2k, ixk = self._nearest_action_sq(x, kk, s, (self._hood_d2[p], self._hood_idx[p]))
        else:
            return self._hood_idx[p].copy()
        self._hood_d2[p] = d2k
        self._hood_idx[p] = ixk
        self._hood_at[p] = n
        return ixk

    def action_neighbourhoods(self, points: ArrayLike, k: int) -> tuple[IntArray, FloatArray]:
        """``K_p`` for stored points ``p``: the ``k' = min(k, len)`` stored actions nearest to
        ``a_p`` (``p`` itself included, ties by lower index), and ``var_p``, the population
        variance of their outcomes summed over dimensions (algorithms §2 step 2).

        ``points`` of shape ``S`` gives indices ``S + (k',)`` and variances ``S``. A look-up when
        ``k == neighbourhood_k``, otherwise computed exactly on demand (one scan per point).
        """
        k = _positive_int("k", k)
        p = np.asarray(points)
        if p.size and (not np.issubdtype(p.dtype, np.integer) or p.min() < 0 or p.max() >= self._n):
            raise ValueError(f"points must be indices in [0, {self._n}), got {p.tolist()}")
        return self._neighbourhoods(p, k)

    def _neighbours(self, p: int, k: int) -> IntArray:
        """``K_p``'s indices for one valid stored point ``p`` (no variance: the local-linear
        model's one look-up per movement)."""
        kk = min(k, self._n)
        if k == self._k:
            return self._kidx[p, :kk]
        return self._hood(p, kk)

    def neighbour_indices(self, points: IntArray, k: int) -> IntArray:
        """``K_p``'s indices ``(Q, k')`` for valid stored points ``points`` ``(Q,)``, each point's
        own first (as :meth:`action_neighbourhoods`, without the variances), searched for all
        points at once (:meth:`_nearest_actions_batch`); a point asked twice is searched once."""
        kk = min(k, self._n)
        uniq, inv = np.unique(np.asarray(points, dtype=np.int64), return_inverse=True)
        if k == self._k:
            kidx = self._kidx[uniq, :kk]
        else:
            kidx = self._hoods_batch(uniq, kk)
        return kidx[inv.reshape(-1)]

    def _hoods_batch(self, pts: IntArray, kk: int) -> IntArray:
        """:meth:`_hood` for distinct points ``pts``: the cached answers, extended by the rows
        added since they were cached: in the kd-tree tier one batched search for all points;
        in the scan tier (above ``_TREE_MAX_DIM``) each cached point scans only its rows since
        and the points never asked share one matrix product."""
        n = self._n
        if kk < 1 or (self._hood_k == 0 and kk == n):
            return self._nearest_actions_batch(self._a[pts], kk)[1]
        if self._hood_k == 0:
            self._hood(int(pts[0]), kk)  # sets the cache up, as one query would
        if kk != self._hood_k:
            return self._nearest_actions_batch(self._a[pts], kk)[1]
        at = self._hood_at[pts]
        out = np.empty((pts.shape[0], kk), dtype=np.int64)
        done = at >= n
        out[done] = self._hood_idx[pts[done]]
        rows = np.flatnonzero(~done)
        if rows.size and self._aindex is None:
            # a point cached at s scans rows [s, n) alone when they are few (most points were
            # asked < 2 048 movements before): cheaper than its share of one product over all n
            # rows, once n is large enough that the product, not the per-call overhead, costs
            alone = (at[rows] >= 0) & (n >= _ALONE_MIN_ROWS) & (n - at[rows] <= n // 4)
            full = rows[~alone]
            if full.size:
                p = pts[full]
                d2k, ixk = self._nearest_actions_batch(self._a[p], kk)
                self._hood_d2[p], self._hood_idx[p], self._hood_at[p] = d2k, ixk, n
                out[full] = ixk
            for r in rows[alone]:
                out[r] = self._hood(int(pts[r]), kk)
        elif rows.size:
            p = pts[rows]
            since = np.maximum(at[rows], 0)
            d2k, ixk = self._nearest_actions_batch(
                self._a[p], kk, since, (self._hood_d2[p], self._hood_idx[p])
            )
            self._hood_d2[p], self._hood_idx[p], self._hood_at[p] = d2k, ixk, n
            out[rows] = ixk
        return out

    def _nearest_actions_batch(
        self,
        x: FloatArray,
        kk: int,
        since: IntArray | None = None,
        known: tuple[FloatArray, IntArray] | None = None,
    ) -> tuple[FloatArray, IntArray]:
        """:meth:`_nearest_action_sq` for the rows of ``x`` ``(Q, n_a)``, ``1 <= kk <= n``: the
        same exact answers (canonical distances, ties by index), with one kd-tree query per
        tier, or one float32 matrix product, for all rows instead of one per row.

        ``since`` ``(Q,)`` and ``known`` (kd-tree tier only): row ``r``'s exact ``kk`` nearest
        among the first ``since[r]`` actions (ignored where ``since[r] == 0``); then only the
        trees holding rows at or after ``since[r]`` are asked for it."""
        n, nq = self._n, x.shape[0]
        xx = action_sq_distances(x, 0.0)
        t = self._aindex
        if n <= _SCAN_EXACT_MAX or not np.all(xx <= _MAX_NORM2):
            return _smallest(action_sq_distances(self._a[None, :n], x[:, None]), None, kk)
        if t is None:  # the float32 scan for all rows: one matrix product
            band = 2.0 * (self._n_a + 5) * _EPS32 * (np.sqrt(xx) + self._max_norm) ** 2 * 1.01
            band += 1e-30
            v = np.ones((nq, self._n_a + 2), dtype=np.float32)
            v[:, : self._n_a] = -2.0 * x
            v[:, self._n_a + 1] = xx - band
            g = v @ self._mt[:, :n]
            d2k = np.empty((nq, kk))
            ixk = np.empty((nq, kk), dtype=np.int64)
            for r in range(nq):  # the candidates of each row, as _action_candidates decides
                gr = g[r]
                cand = np.flatnonzero(gr <= self._scan_threshold(gr, kk, float(band[r])))
                if cand.shape[0] > 4 * kk:
                    cand = cand[gr[cand] <= self._scan_threshold(gr[cand], kk, float(band[r]))]
                d2 = action_sq_distances(self._a[cand], x[r])
                order = np.lexsort((cand, d2))[:kk]
                d2k[r], ixk[r] = d2[order], cand[order]
            return d2k, ixk
        # the kd-tree tiers [0, tree_end) and, for this batch, a tree over the buffer
        # [tree_end, n) (built once for all rows instead of scanning it per row); answers
        # re-scored canonically and, where a tree's farthest answer does not bound the kk-th
        # (near-ties, copies), asked again for more (see _Tiers)
        trees = list(t.trees)
        if n > t.tree_end:
            trees.append((t.tree_end, n, _tree(self._a[t.tree_end : n])))
        start_at = np.zeros(nq, dtype=np.int64) if since is None else since
        if known is None:
            kd2, kix = np.full((nq, kk), np.inf), np.full((nq, kk), _NO_INDEX, dtype=np.int64)
        else:  # rows without a known answer (since 0) get nothing from it
            fresh = (start_at == 0)[:, None]
            kd2 = np.where(fresh, np.inf, known[0])
            kix = np.where(fresh, _NO_INDEX, known[1])
        d2k = np.empty((nq, kk))
        ixk = np.empty((nq, kk), dtype=np.int64)
        rows, extra = np.arange(nq), 1
        while rows.size:
            xr, sr = x[rows], start_at[rows]
            last = np.full(rows.size, np.inf)
            parts_d2, parts_ix = [kd2[rows]], [kix[rows]]
            for start, end, tree in trees:
                ask = np.flatnonzero(sr < end)  # rows with stored actions in this tree to see
                if ask.size == 0:
                    continue
                m = min(kk + extra, end - start)
                dist, loc = tree.query(xr[ask], k=m)
                loc = np.asarray(loc, dtype=np.int64).reshape(ask.size, m) + start
                if m < end - start:
                    last[ask] = np.minimum(last[ask], np.asarray(dist).reshape(ask.size, m)[:, -1])
                d2 = np.full((rows.size, m), np.inf)
                ix = np.full((rows.size, m), _NO_INDEX, dtype=np.int64)
                seen = loc >= sr[ask, None]  # rows before ``since`` are in the known answer
                d2[ask] = np.where(seen, action_sq_distances(self._a[loc], xr[ask, None]), np.inf)
                ix[ask] = np.where(seen, loc, _NO_INDEX)
                parts_d2.append(d2)
                parts_ix.append(ix)
            d2r, ixr = _smallest(np.concatenate(parts_d2, 1), np.concatenate(parts_ix, 1), kk)
            fin = ~(last < np.inf) | (d2r[:, -1] < last * last * (1.0 - t._REL))
            d2k[rows[fin]], ixk[rows[fin]] = d2r[fin], ixr[fin]
            rows, extra = rows[~fin], max(2 * extra, 8)
        return d2k, ixk

    def _neighbourhoods(self, p: NDArray[np.integer[Any]], k: int) -> tuple[IntArray, FloatArray]:
        """:meth:`action_neighbourhoods` for valid indices ``p``."""
        kk = min(k, self._n)
        if k == self._k:
            kidx = self._kidx[p]
            return (kidx if kk == k else kidx[..., :kk]), self._var[p]
        if p.size == 1:  # the local-linear model's one point per movement
            kidx = self._hood(int(p.reshape(-1)[0]), kk)[None, :]
            return kidx.reshape(*p.shape, kk), outcome_variance(self._y[kidx]).reshape(p.shape)
        uniq, inv = np.unique(p.reshape(-1).astype(np.int64), return_inverse=True)
        kidx = np.empty((uniq.shape[0], kk), dtype=np.int64)
        for j, pt in enumerate(uniq):
            kidx[j] = self._hood(int(pt), kk)
        var = outcome_variance(self._y[kidx])
        return kidx[inv].reshape(*p.shape, kk), var[inv].reshape(p.shape)

    # ------------------------------------------------------------------ state
    def state(self) -> dict[str, Any]:
        """Nested dict of arrays + JSON (``sgim.io.save_state``): the pairs and, with
        ``neighbourhood_k`` set, the kept neighbourhoods' indices (the rest is rebuilt)."""
        st: dict[str, Any] = {
            "version": _STATE_VERSION,
            "n_a": self._n_a,
            "n_y": self._n_y,
            "neighbourhood_k": self._k,
            "actions": self._a[: self._n].copy(),
            "outcomes": self._y[: self._n].copy(),
        }
        if self._k is not None:
            st["neighbourhoods"] = self._kidx[: self._n].copy()
        return st

    @classmethod
    def from_state(cls, state: dict[str, Any]) -> Memory:
        """Rebuild a memory from :meth:`state`; it answers bit-identically to the original.

        One vectorised pass: the arrays are copied, the kd-trees built once, and kept
        neighbourhoods' distances and variances recomputed canonically from their saved indices
        (a version-1 state, which has no indices, re-inserts the points in order)."""
        try:
            version = state["version"]
            n_a, n_y, k = state["n_a"], state["n_y"], state["neighbourhood_k"]
            actions = np.asarray(state["actions"], dtype=float)
            outcomes = np.asarray(state["outcomes"], dtype=float)
            hoods = state.get("neighbourhoods") if k is not None else None
            if version == _STATE_VERSION and k is not None and hoods is None:
                raise KeyError("neighbourhoods")
        except KeyError as exc:
            raise ValueError(f"memory state: missing field {exc.args[0]!r}") from None
        if version != _STATE_VERSION and version not in _OLD_STATE_VERSIONS:
            raise ValueError(f"memory state: version must be {_STATE_VERSION}, got {version!r}")
        mem = cls(n_a, n_y, neighbourhood_k=k)
        a, y = mem._validated(actions.reshape(-1, mem.n_a), outcomes.reshape(-1, mem.n_y))
        if mem._k is not None and hoods is None:
            mem.add(a, y)
            return mem
        m = a.shape[0]
        cap = mem._cap
        while cap < m:
            cap *= 2
        mem._grow(cap)
        mem._a[:m] = a
        mem._y[:m] = y
        mem._yt[:, :m] = y.T
        mem._mt[: mem.n_a, :m] = a.T
        norms2 = np.einsum("ij,ij->i", a, a)
        mem._mt[mem.n_a, :m] = norms2
        mem._mt[mem.n_a + 1, :m] = 1.0
        mem._max_norm = float(np.sqrt(norms2.max())) if m else 0.0
        mem._n = m
        mem._oindex.rebuild(mem._y, m)
        if mem._aindex is not None:
            mem._aindex.rebuild(mem._a, m)
        if hoods is not None:
            mem._restore_neighbourhoods(np.asarray(hoods))
        return mem

    def _restore_neighbourhoods(self, kidx: NDArray[Any]) -> None:
        """Kept neighbourhoods from their saved indices: distances, variances and bounds are
        recomputed with the canonical functions (batch-independent, so the bits are those of
        the inserts), block by block to bound the temporary memory."""
        k, n = self._k, self._n
        assert k is not None
        if kidx.shape != (n, k) or not np.issubdtype(kidx.dtype, np.integer):
            raise ValueError(
                f"memory state: neighbourhoods must be integers of shape ({n}, {k}), "
                f"got {kidx.dtype} {kidx.shape}"
            )
        kk = min(k, n)
        real = kidx[:, :kk]
        if n and (real.min() < 0 or real.max() >= n or np.any(kidx[:, kk:] != _NO_INDEX)):
            raise ValueError(f"memory state: neighbourhoods must hold indices in [0, {n})")
        self._kidx[:n] = kidx
        self._kd2[:n, kk:] = np.inf
        for lo in range(0, n, _RESTORE_BLOCK):
            hi = min(n, lo + _RESTORE_BLOCK)
            blk = real[lo:hi]
            d2 = action_sq_distances(self._a[blk], self._a[lo:hi, None, :])
            if np.any(np.diff(d2, axis=1) < 0):
                raise ValueError("memory state: neighbourhoods are not sorted by distance")
            self._kd2[lo:hi, :kk] = d2
            self._var[lo:hi] = outcome_variance(self._y[blk])
        self._rthr[:n] = self._kd2[:n, k - 1] * _UP32
