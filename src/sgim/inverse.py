"""The reliability-weighted local inverse model ``y_g -> a_g`` (paper §5.2 "Exploitation
Regime"; SPEC §2).

For a goal ``y_g`` and the memory ``D``:

1. ``L``: the ``l_max`` nearest neighbours ``(y_l, a_l)`` of ``y_g`` among the outcomes of ``D``.
2. For each ``l``: ``K_l``, the ``k_max`` nearest neighbours of ``a_l`` among the actions of ``D``
   (``a_l`` itself included), and ``var_l = sum_d Var_{k in K_l}(y_kd)`` (population variance).
3. Reliability ``r_l = D(y_l, y_g) + alpha * var_l``; ``best = argmin_l r_l`` (the first on ties,
   i.e. the candidate whose outcome is nearest to the goal).
4. ``a_g = sum_{k in K_best} coef_k a_k`` with the normalised Gaussian
   ``coef_k = exp(-D(y_k, y_g)^2 / (2 sigma^2)) / sum_j exp(-D(y_j, y_g)^2 / (2 sigma^2))``
   (computed after subtracting the largest exponent), then clipped to the motor space.

The width ``sigma`` (the paper gives none) defaults to the spread of ``K_best``'s outcomes,
capped by the distance from the goal to the nearest of them::

    sigma = min(sigma_scale * sqrt(var_best), sigma_cap * min_k D(y_k, y_g))

``sqrt(var_best)`` is the root-mean-square distance of those outcomes to their centroid: inside a
reproducible neighbourhood the outcomes around the goal weigh comparably and their actions are
averaged (which also averages out outcome noise). The cap matters where the neighbourhood is
scattered compared with how close its best outcome already is: there an average of unrelated
actions would land anywhere, and the cap leaves the weight on the outcomes nearest the goal.
A fixed ``sigma`` (outcome units) may be given instead. ``docs/inverse_model.md`` has the
comparison that chose this rule.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from sgim.memory import FloatArray, IntArray, Memory, outcome_sq_distances
from sgim.spaces import Box

__all__ = ["InverseModel", "InverseResult", "gaussian_coefficients"]


def gaussian_coefficients(sq_dist: ArrayLike, sigma: ArrayLike) -> FloatArray:
    """Normalised Gaussian weights over the last axis (SPEC §2 step 4).

    ``coef_k = exp(-(d_k^2 - min_j d_j^2) / (2 sigma^2)) / sum_j (...)``: the paper's
    ``exp(-d_k^2 / (2 sigma^2))`` normalised to sum 1, computed after subtracting the largest
    exponent so that it cannot underflow to 0/0. ``sigma`` broadcasts against the leading axes;
    ``sigma = 0`` is the limit: equal weights on the points at the smallest distance.
    """
    d2 = np.asarray(sq_dist, dtype=float)
    sig = np.asarray(sigma, dtype=float)
    if d2.ndim == 0 or d2.shape[-1] == 0:
        raise ValueError(f"sq_dist must have at least one entry on its last axis, got {d2.shape}")
    if not np.all(np.isfinite(d2)) or np.any(d2 < 0):
        raise ValueError(f"sq_dist must be finite and >= 0, got {d2.tolist()}")
    if not np.all(np.isfinite(sig)) or np.any(sig < 0):
        raise ValueError(f"sigma must be finite and >= 0, got {sig.tolist()}")
    return _coefficients(d2, np.broadcast_to(sig, d2.shape[:-1]))


def _coefficients(d2: FloatArray, sigma: FloatArray) -> FloatArray:
    """:func:`gaussian_coefficients` without input checks (``sigma`` of shape ``d2.shape[:-1]``)."""
    excess = d2 - d2.min(axis=-1, keepdims=True)
    if np.all(sigma > 0):
        z = excess / (2.0 * sigma * sigma)[..., None]
    else:  # sigma = 0 rows: the limit, exp(-0) = 1 at the minimum and exp(-inf) = 0 elsewhere
        s2 = (2.0 * sigma * sigma)[..., None]
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(s2 > 0, excess / s2, np.inf)
        z[excess == 0] = 0.0
    w = np.exp(-z)
    return w / np.add.reduce(w, axis=-1, keepdims=True)


@dataclass(frozen=True)
class InverseResult:
    """What :meth:`InverseModel.explain` computed, per goal (leading axis ``Q``)."""

    #: ``(Q, n_a)`` the inferred actions, clipped to the motor space
    actions: FloatArray
    #: ``(Q, l')`` memory indices of ``L`` (ascending outcome distance to the goal)
    candidates: IntArray
    #: ``(Q, l')`` ``D(y_l, y_g)``
    distances: FloatArray
    #: ``(Q, l')`` ``var_l``
    variances: FloatArray
    #: ``(Q, l')`` ``r_l = D(y_l, y_g) + alpha var_l``
    reliabilities: FloatArray
    #: ``(Q,)`` position of the chosen candidate in ``candidates``
    best: IntArray
    #: ``(Q, k')`` memory indices of ``K_best``
    neighbourhood: IntArray
    #: ``(Q, k')`` the interpolation weights ``coef_k`` (rows sum to 1)
    coefficients: FloatArray
    #: ``(Q,)`` the Gaussian width used
    sigma: FloatArray


@dataclass(frozen=True, kw_only=True)
class InverseModel:
    """Local inverse model of SPEC §2 (paper §5.2). Hyperparameters (keyword-only):

    * ``l_max`` (10): outcome neighbours of the goal considered;
    * ``k_max`` (5): action neighbours forming each candidate's neighbourhood ``K_l``;
    * ``alpha`` (0.5, paper): weight of the neighbourhood's outcome variance in the reliability;
    * ``sigma`` (``None``): a fixed Gaussian width in outcome units; ``None`` = adaptive,
      ``min(sigma_scale * sqrt(var_best), sigma_cap * min_k D(y_k, y_g))`` (module docstring);
    * ``sigma_scale`` (1.0): factor of the spread in the adaptive width;
    * ``sigma_cap`` (2.0): the adaptive width is at most this many times the distance from the
      goal to the nearest outcome of ``K_best``; ``None``: no cap.

    ``l_max`` and ``k_max`` larger than the memory use what there is. For speed, ``k_max`` should
    equal the memory's ``neighbourhood_k`` (both default to 5); any value gives the same answer.
    """

    l_max: int = 10
    k_max: int = 5
    alpha: float = 0.5
    sigma: float | None = None
    sigma_scale: float = 1.0
    sigma_cap: float | None = 2.0

    def __post_init__(self) -> None:
        for name in ("l_max", "k_max"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 1:
                raise ValueError(f"{name} must be a positive integer, got {v!r}")
        if not _finite_real(self.alpha) or self.alpha < 0:
            raise ValueError(f"alpha must be a finite number >= 0, got {self.alpha!r}")
        if self.sigma is not None and (not _finite_real(self.sigma) or self.sigma <= 0):
            raise ValueError(f"sigma must be None or a finite number > 0, got {self.sigma!r}")
        if not _finite_real(self.sigma_scale) or self.sigma_scale <= 0:
            raise ValueError(f"sigma_scale must be a finite number > 0, got {self.sigma_scale!r}")
        if self.sigma_cap is not None and (not _finite_real(self.sigma_cap) or self.sigma_cap <= 0):
            raise ValueError(
                f"sigma_cap must be None or a finite number > 0, got {self.sigma_cap!r}"
            )

    def infer(self, memory: Memory, goal: ArrayLike, motor_space: Box) -> FloatArray:
        """The action for ``goal`` ``(n_y,) -> (n_a,)``, or for goals ``(Q, n_y) -> (Q, n_a)``,
        clipped to ``motor_space``. Raises ``ValueError`` on an empty memory.

        One goal takes a lean path (the learner's per-movement call) that performs the same
        floating-point operations as the batched :meth:`explain`, so both give identical bits.
        """
        g = np.asarray(goal, dtype=float)
        if (
            g.ndim != 1
            or g.shape[0] != memory.n_y
            or len(memory) == 0
            or motor_space.dim != memory.n_a
            or not np.isfinite(g).all()
        ):
            return self.explain(memory, g, motor_space).actions  # batched, or raises
        d2_l, idx_l = memory._nearest_outcome_sq(g, self.l_max)
        kidx, var = memory._neighbourhoods(idx_l, self.k_max)
        best = int(np.argmin(np.sqrt(d2_l) + self.alpha * var))
        k_best = kidx[best]
        d2 = outcome_sq_distances(memory.outcomes[k_best], g)
        d2_min = d2.min()
        if self.sigma is not None:
            sigma = float(self.sigma)
        else:
            sigma = self.sigma_scale * float(np.sqrt(var[best]))
            if self.sigma_cap is not None:
                sigma = min(sigma, self.sigma_cap * float(np.sqrt(d2_min)))
        # the operations of _coefficients, for one row
        excess = d2 - d2_min
        if sigma > 0:
            w = np.exp(-(excess / (2.0 * sigma * sigma)))
        else:
            w = (excess == 0).astype(float)
        coef = w / np.add.reduce(w)
        a_g = np.add.reduce(memory.actions[k_best] * coef[:, None], axis=0)
        return np.minimum(np.maximum(a_g, motor_space.low), motor_space.high)

    def explain(self, memory: Memory, goal: ArrayLike, motor_space: Box) -> InverseResult:
        """:meth:`infer` with its intermediate quantities (always batched, leading axis ``Q``)."""
        if len(memory) == 0:
            raise ValueError("memory is empty: the inverse model needs at least one (a, y) pair")
        if motor_space.dim != memory.n_a:
            raise ValueError(
                f"motor_space has dimension {motor_space.dim}, memory actions have {memory.n_a}"
            )
        g = np.asarray(goal, dtype=float)
        if g.ndim == 1:
            g = g[None, :]
        if g.ndim != 2 or g.shape[1] != memory.n_y:
            raise ValueError(
                f"goal must have shape ({memory.n_y},) or (Q, {memory.n_y}), got {np.shape(goal)}"
            )
        if not np.all(np.isfinite(g)):
            raise ValueError(f"goal must be finite, got {g.tolist()}")
        nq = g.shape[0]
        dist_l, idx_l = memory.nearest_outcomes(g, self.l_max)  # (Q, l')
        kidx, var = memory._neighbourhoods(idx_l, self.k_max)  # (Q, l', k'), (Q, l')
        rel = dist_l + self.alpha * var
        best = np.argmin(rel, axis=1)  # first minimum: the nearest outcome among equals
        rows = np.arange(nq)
        k_best = kidx[rows, best]  # (Q, k')
        d2 = outcome_sq_distances(memory.outcomes[k_best], g[:, None, :])  # (Q, k')
        if self.sigma is not None:
            sigma = np.full(nq, float(self.sigma))
        else:
            sigma = self.sigma_scale * np.sqrt(var[rows, best])
            if self.sigma_cap is not None:
                sigma = np.minimum(sigma, self.sigma_cap * np.sqrt(d2.min(axis=1)))
        coef = _coefficients(d2, sigma)
        # the sum over K_best runs in order along a non-last axis: per goal, batch-independent
        a_g = np.add.reduce(memory.actions[k_best] * coef[:, :, None], axis=1)
        a_g = np.minimum(np.maximum(a_g, motor_space.low), motor_space.high)
        return InverseResult(
            actions=a_g,
            candidates=idx_l,
            distances=dist_l,
            variances=var,
            reliabilities=rel,
            best=best.astype(np.int64),
            neighbourhood=k_best,
            coefficients=coef,
            sigma=sigma,
        )


def _finite_real(v: object) -> bool:
    return (
        isinstance(v, int | float | np.integer | np.floating)
        and not isinstance(v, bool)
        and bool(np.isfinite(v))
    )
