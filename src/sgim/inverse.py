"""Inverse models ``y_g -> a_g``: the action the learner believes reaches goal ``y_g``.

Four kinds (``InverseModel.kind``; ``docs/inverse_model.md`` has the measured comparison):

- ``"local-linear"`` (default; an environment's ``inverse_defaults`` may name another: the
  fishing rod's is the ``gp`` with ``length_scale=0.5, noise=0.04``): a local forward Jacobian
  fitted on an action neighbourhood and inverted by damped least squares (below);
- ``"reliability"``: the paper's reliability-weighted interpolation (paper §5.2 "Exploitation
  Regime"; algorithms §2), by default over *distinct* actions (``distinct=True``: copies of one
  action are one point, so replays do not pass for a neighbourhood); ``distinct=False`` is the paper
  read literally;
- ``"nearest"``: the action of the outcome nearest to the goal;
- ``"gp"``: a Gaussian-process regression of the forward map on a larger action neighbourhood,
  which averages outcome noise where a linear fit cannot (below).

**Local-linear.** ``i`` = the stored point whose outcome is nearest to ``y_g``, ``a_0 = a_i``;
``K`` = the ``k_local`` stored actions nearest to ``a_0`` (``a_0`` included) with their outcomes.
Centred on the means ``(a_m, y_m)`` of ``K``, the forward map is fitted by ridge regression,
``J = dY^T (dA dA^T + lam I)^-1 dA`` (``lam = ridge * trace(dA dA^T)``), which keeps ``J`` in the
span of the neighbourhood's action differences. The anchor is ``a_0``'s *fitted* outcome
``y_hat = y_m + J (a_0 - a_m)`` (its observed outcome carries the noise that made it the nearest,
the "winner's curse"), and the step is damped least squares,
``da = J^T (J J^T + mu I)^-1 (y_g - y_hat)`` (``mu = damping * trace(J J^T)``), shortened to at
most ``step_limit`` times the neighbourhood's radius ``max_k D(a_k, a_0)`` (the fit is only
trusted where there are data). ``a_g = clip_A(a_0 + da)``. This is the standard local Jacobian of
redundant-arm control; it moves toward the goal instead of replaying a stored action.

**Gaussian process (``"gp"``).** ``a_0`` as above; ``K`` = the ``k_gp`` stored actions nearest
to ``a_0``; length scale ``l = length_scale * sqrt(median_{k != 0} D(a_k, a_0)^2)`` (the median
distance when the neighbours other than ``a_0`` are odd in number, as by default); signal
variance ``s^2`` = the outcomes' variance over ``K``, averaged over outcome dimensions. With
``kern(x, x') = s^2 exp(-D(x, x')^2 / (2 l^2))`` and the assumed outcome-noise sd ``noise``,
``alpha = (kern(K, K) + max(noise^2, 1e-10 s^2) I)^-1 (Y - y_m)`` gives the posterior mean
``y_hat(x) = y_m + kern(x, K) alpha`` and its Jacobian
``J(x) = -sum_k alpha_k kern(x, a_k) (x - a_k)^T / l^2``. Starting at ``a_0``, ``iterations``
damped Gauss-Newton steps ``x <- x + J^T (J J^T + mu I)^-1 (y_g - y_hat(x))`` (``mu`` as above),
each kept within ``step_limit`` radii of ``a_0``, move on the fitted nonlinear map.
``a_g = clip_A(x)``. The noise term is what the linear fit lacks: on ``arm7-classic`` the
outcome noise (sd 0.02) is twice the distance to the nearest true outcome, and the posterior
mean pools the neighbourhood instead of interpolating it (``docs/inverse_model.md``).
With ``gp_mean="linear"`` the prior mean is a linear map instead of the constant ``y_m``:
``J_lin`` fitted on ``K`` as in the local-linear model (centred on ``K``'s means ``a_m``, ``y_m``),
the GP fitted to the residuals ``Y - y_m - (A - a_m) J_lin^T`` with the same ``s^2`` (the raw
outcomes' variance: the residuals' own variance is mostly noise and would smooth the curvature
away), and ``y_hat(x) = y_m + J_lin (x - a_m) + kern(x, K) alpha``, ``J(x) = J_lin + ...``. Away
from the data the posterior reverts to the linear fit, not to a constant, so steps toward far
goals keep the local-linear model's reach.
With ``gp_hyper="likelihood"`` the length scale (in median neighbour distances, from
``length_scales``) and the noise sd (``noise_factors`` x ``noise``) are not fixed: each
neighbourhood takes the grid point of the largest log marginal likelihood
``-1/2 sum_d (Y_d - m_d)^T C^-1 (Y_d - m_d) - n_y/2 log|C|`` (``m`` the prior mean; one
Cholesky factorisation per grid point, the first on ties).

**Reliability-weighted.** For a goal ``y_g`` and the memory ``D``:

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

import math
from dataclasses import dataclass
from functools import cache
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import solve_triangular

from sgim.memory import (
    FloatArray,
    IntArray,
    Memory,
    action_sq_distances,
    outcome_sq_distances,
    outcome_variance,
)
from sgim.spaces import Box

__all__ = ["INVERSE_KINDS", "InverseKind", "InverseModel", "InverseResult", "gaussian_coefficients"]


def gaussian_coefficients(sq_dist: ArrayLike, sigma: ArrayLike) -> FloatArray:
    """Normalised Gaussian weights over the last axis (algorithms §2 step 4).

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


InverseKind = Literal["local-linear", "reliability", "nearest", "gp"]
GpMean = Literal["constant", "linear"]
GpHyper = Literal["fixed", "likelihood"]


@dataclass(frozen=True)
class _GpFit:
    """A ``gp`` posterior on one action neighbourhood: its actions ``(k, n_a)``, the outcomes'
    mean ``y_m`` and variance ``s2``, ``alpha = C^-1 (Y - prior mean)``, the squared length
    scale ``ell2`` (action units) and the length scale in median distances, the noise sd, the step
    limit (action units) and, for ``gp_mean="linear"``, the linear map and its centre."""

    actions: FloatArray
    y_m: FloatArray
    alpha: FloatArray
    s2: float
    ell2: float
    length_scale: float
    noise: float
    limit: float
    jac_lin: FloatArray | None
    a_m: FloatArray


#: the inverse-model kinds, in the order of the docs
INVERSE_KINDS: tuple[InverseKind, ...] = ("local-linear", "reliability", "nearest", "gp")


@dataclass(frozen=True, kw_only=True)
class InverseModel:
    """An inverse model (module docstring). Hyperparameters (keyword-only):

    * ``kind`` (``"local-linear"``): ``"local-linear"``, ``"reliability"``, ``"nearest"`` or
      ``"gp"``;
    * local-linear: ``k_local`` (10) action neighbours fitted; ``ridge`` (1e-3) and ``damping``
      (1e-3) the relative regularisations of the fit and of the step; ``step_limit`` (1.0) the
      longest step in neighbourhood radii;
    * gp (with ``damping`` and ``step_limit``): ``k_gp`` (160) action neighbours;
      ``length_scale`` (1.5) the kernel width in median neighbour distances; ``noise`` (0.02)
      the assumed outcome-noise sd in outcome units; ``iterations`` (3) Gauss-Newton steps;
      ``gp_mean`` (``"constant"``) the prior mean, ``"linear"``: a ridge-fitted linear map
      (with ``ridge``); ``gp_hyper`` (``"fixed"``): ``"likelihood"`` picks the length scale
      among ``length_scales`` (0.5, 1, 1.5, 2.5, 4; median neighbour distances) and the noise
      sd among ``noise_factors`` (0.5, 1, 2) x ``noise`` per neighbourhood, by the largest
      marginal likelihood;
    * reliability (algorithms §2): ``l_max`` (10) outcome neighbours of the goal considered;
      ``k_max`` (5) action neighbours forming each candidate's neighbourhood ``K_l``;
      ``alpha`` (0.5, paper) the weight of the neighbourhood's outcome variance; ``sigma``
      (``None``) a fixed Gaussian width in outcome units, ``None`` = adaptive
      ``min(sigma_scale * sqrt(var_best), sigma_cap * min_k D(y_k, y_g))``; ``sigma_scale``
      (1.0); ``sigma_cap`` (2.0, ``None``: no cap); ``distinct`` (True): neighbourhoods of
      distinct actions (False: the paper read literally, where copies of one action count).

    ``l_max``/``k_max``/``k_local`` larger than the memory use what there is.
    """

    kind: InverseKind = "local-linear"
    k_local: int = 10
    ridge: float = 1e-3
    damping: float = 1e-3
    step_limit: float = 1.0
    l_max: int = 10
    k_max: int = 5
    alpha: float = 0.5
    sigma: float | None = None
    sigma_scale: float = 1.0
    sigma_cap: float | None = 2.0
    distinct: bool = True
    k_gp: int = 160
    length_scale: float = 1.5
    noise: float = 0.02
    iterations: int = 3
    gp_mean: GpMean = "constant"
    gp_hyper: GpHyper = "fixed"
    length_scales: tuple[float, ...] = (0.5, 1.0, 1.5, 2.5, 4.0)
    noise_factors: tuple[float, ...] = (0.5, 1.0, 2.0)

    def __post_init__(self) -> None:
        if self.kind not in INVERSE_KINDS:
            raise ValueError(f"kind must be one of {', '.join(INVERSE_KINDS)}, got {self.kind!r}")
        for name in ("l_max", "k_max", "k_local", "k_gp", "iterations"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < 1:
                raise ValueError(f"{name} must be a positive integer, got {v!r}")
        for name in ("ridge", "damping", "step_limit", "length_scale", "noise"):
            v = getattr(self, name)
            if not _finite_real(v) or v <= 0:
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        if self.gp_mean not in ("constant", "linear"):
            raise ValueError(f"gp_mean must be 'constant' or 'linear', got {self.gp_mean!r}")
        if self.gp_hyper not in ("fixed", "likelihood"):
            raise ValueError(f"gp_hyper must be 'fixed' or 'likelihood', got {self.gp_hyper!r}")
        for name in ("length_scales", "noise_factors"):
            grid = getattr(self, name)
            if (
                not isinstance(grid, tuple | list)
                or not grid
                or not all(_finite_real(v) and v > 0 for v in grid)
            ):
                shown = list(grid) if isinstance(grid, tuple | list) else grid
                raise ValueError(f"{name} must be a non-empty list of numbers > 0, got {shown!r}")
            object.__setattr__(self, name, tuple(float(v) for v in grid))
        if not isinstance(self.distinct, bool):
            raise ValueError(f"distinct must be true or false, got {self.distinct!r}")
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

    @property
    def neighbourhood_k(self) -> int | None:
        """The action-neighbourhood size a memory should keep up to date on every insert for
        this model: ``k_max`` for the paper's model (ten look-ups per movement), none for the
        others, which need at most one neighbourhood per goal and get it on demand
        (``docs/performance.md``)."""
        if self.kind == "reliability" and not self.distinct:
            return self.k_max
        return None

    def new_memory(self, n_a: int, n_y: int) -> Memory:
        """An empty memory indexed for this model (answers do not depend on the indexing)."""
        return Memory(n_a, n_y, neighbourhood_k=self.neighbourhood_k)

    def infer(self, memory: Memory, goal: ArrayLike, motor_space: Box) -> FloatArray:
        """The action for ``goal`` ``(n_y,) -> (n_a,)``, or for goals ``(Q, n_y) -> (Q, n_a)``,
        clipped to ``motor_space``. Raises ``ValueError`` on an empty memory.

        One goal takes a lean path (the learner's per-movement call) that performs the same
        floating-point operations as the batched :meth:`explain`, so both give identical bits.
        """
        g = np.asarray(goal, dtype=float)
        if self.kind != "reliability" or self.distinct:
            return self._infer_per_goal(memory, g, motor_space)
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

    def infer_batch(
        self,
        memory: Memory,
        goals: ArrayLike,
        motor_space: Box,
        nearest: IntArray | None = None,
    ) -> FloatArray:
        """The actions for goals ``(Q, n_y) -> (Q, n_a)``, the local-linear model computed for all
        goals at once (stacked products and solves; other kinds: :meth:`infer`). ``nearest``:
        the index of each goal's nearest stored outcome, if the caller has it.

        The same formulas as :meth:`infer`, but the stacked products may round differently in
        the last bits, so this serves only SAGG-RIAC's ``goals_per_ask > 1`` (a batch of goals
        per ask); evaluation and one goal per movement keep :meth:`infer`."""
        g = _checked_goals(memory, np.asarray(goals, dtype=float), motor_space)
        if self.kind != "local-linear":
            out: FloatArray = self.infer(memory, g, motor_space)
            return out
        if nearest is None:
            nearest = memory.nearest_outcomes(g, 1)[1][:, 0]
        out = self._local_linear_batch(memory, g, np.asarray(nearest, dtype=np.int64))
        return np.minimum(np.maximum(out, motor_space.low), motor_space.high)

    def _local_linear_batch(self, memory: Memory, g: FloatArray, i0: IntArray) -> FloatArray:
        """:meth:`_local_linear` for goals ``g`` ``(Q, n_y)`` with nearest points ``i0``
        ``(Q,)``, before clipping; a goal whose fit or step is degenerate keeps ``a_0``."""
        kidx = memory.neighbour_indices(i0, self.k_local)  # (Q, k), each anchor first
        a = memory.actions[kidx]
        y = memory.outcomes[kidx]
        a0 = a[:, 0]
        if kidx.shape[1] < 2:
            return a0.copy()
        a_m = a.mean(axis=1)
        y_m = y.mean(axis=1)
        da = a - a_m[:, None, :]
        dy = y - y_m[:, None, :]
        gram = da @ da.transpose(0, 2, 1)  # (Q, k, k)
        lam = self.ridge * np.trace(gram, axis1=1, axis2=2)
        fit = lam > 0.0  # else all neighbours are one action: nothing to fit
        eye_k = _identity(kidx.shape[1])
        lhs = np.where(fit[:, None, None], gram + lam[:, None, None] * eye_k, eye_k)
        jac = dy.transpose(0, 2, 1) @ np.linalg.solve(lhs, da)  # (Q, n_y, n_a)
        residual = g - (y_m + np.einsum("qij,qj->qi", jac, a0 - a_m))
        jjt = jac @ jac.transpose(0, 2, 1)
        mu = self.damping * np.trace(jjt, axis1=1, axis2=2)
        move = fit & (mu > 0.0)  # else the outcomes do not vary over the neighbourhood
        eye_y = _identity(jac.shape[1])
        lhs_y = np.where(move[:, None, None], jjt + mu[:, None, None] * eye_y, eye_y)
        coef = np.linalg.solve(lhs_y, residual[:, :, None])[:, :, 0]
        step = np.einsum("qji,qj->qi", jac, coef)  # J^T (J J^T + mu I)^-1 residual
        radius = np.sqrt(np.max(np.sum((a - a0[:, None, :]) ** 2, axis=2), axis=1))
        norm = np.sqrt(np.sum(step * step, axis=1))
        limit = self.step_limit * radius
        with np.errstate(divide="ignore", invalid="ignore"):  # norm 0: no shortening needed
            scale = np.where(norm > limit, limit / norm, 1.0)
        out: FloatArray = np.where(move[:, None], a0 + step * scale[:, None], a0)
        return out

    def _infer_per_goal(self, memory: Memory, g: FloatArray, motor_space: Box) -> FloatArray:
        """The kinds computed goal by goal (identical bits whatever the batch)."""
        goals = _checked_goals(memory, g, motor_space)
        one = {
            "local-linear": self._local_linear,
            "nearest": self._nearest,
            "reliability": self._reliability_distinct,
            "gp": self._gaussian_process,
        }[self.kind]
        out = np.empty((goals.shape[0], memory.n_a))
        for q in range(goals.shape[0]):
            out[q] = one(memory, goals[q])
        out = np.minimum(np.maximum(out, motor_space.low), motor_space.high)
        return out[0] if g.ndim == 1 else out

    def _nearest(self, memory: Memory, g: FloatArray) -> FloatArray:
        return memory.actions[memory._nearest_outcome_sq(g, 1)[1][0]]

    def _local_linear(self, memory: Memory, g: FloatArray) -> FloatArray:
        """One goal of the local-linear model (module docstring), before clipping."""
        i0 = int(memory._nearest_outcome_sq(g, 1)[1][0])
        kidx = memory._neighbours(i0, self.k_local)
        a = memory.actions[kidx]
        y = memory.outcomes[kidx]
        a0 = a[0]  # K_p lists p itself first (distance 0, ties by index: p is first or a copy)
        if len(kidx) < 2:
            return a0.copy()
        a_m = np.add.reduce(a, axis=0) / len(kidx)
        y_m = np.add.reduce(y, axis=0) / len(kidx)
        da = a - a_m
        dy = y - y_m
        jac = self._ridge_map(da, dy)
        if jac is None:  # all neighbours are one action: nothing to fit
            return a0.copy()
        step = self._damped_step(jac, g - (y_m + jac @ (a0 - a_m)))
        if step is None:  # the outcomes do not vary over the neighbourhood
            return a0.copy()
        radius = float(np.sqrt(action_sq_distances(a, a0).max()))
        norm = float(np.sqrt(step @ step))
        limit = self.step_limit * radius
        if norm > limit:
            step = step * (limit / norm)
        return a0 + step

    def _ridge_map(self, da: FloatArray, dy: FloatArray) -> FloatArray | None:
        """The centred linear fit ``J = dY^T (dA dA^T + lam I)^-1 dA``, ``lam = ridge *
        trace(dA dA^T)`` (``(n_y, n_a)``; the ``(k, k)`` form, as ``k << n_a`` costs
        ``O(k^2 n_a)``); ``None`` when all actions are one (nothing to fit)."""
        gram = da @ da.T
        lam = self.ridge * float(np.trace(gram))
        if not lam > 0.0:
            return None
        jac: FloatArray = dy.T @ np.linalg.solve(gram + lam * _identity(len(da)), da)
        return jac

    def _damped_step(self, jac: FloatArray, residual: FloatArray) -> FloatArray | None:
        """``J^T (J J^T + mu I)^-1 residual`` with ``mu = damping * trace(J J^T)``; ``None`` when
        ``J`` is zero (no direction to move in)."""
        jjt = jac @ jac.T
        mu = self.damping * float(np.trace(jjt))
        if not mu > 0.0:
            return None
        step: FloatArray = jac.T @ np.linalg.solve(jjt + mu * _identity(jac.shape[0]), residual)
        return step

    def _gaussian_process(self, memory: Memory, g: FloatArray) -> FloatArray:
        """One goal of the Gaussian-process model (module docstring), before clipping."""
        i0 = int(memory._nearest_outcome_sq(g, 1)[1][0])
        a0 = memory.actions[i0]
        fit = self._gp_fit(memory, i0)
        if fit is None:
            return a0.copy()
        a, ell2, alpha = fit.actions, fit.ell2, fit.alpha
        x = a0.copy()
        # far from the data the kernel weights underflow and the relatively damped step of a
        # vanishing J overflows (seen on the rod with width 0.5); that is handled below (a
        # non-finite step is dropped, a huge one pulled back), so numpy is not to warn about it
        # (the warning reached the console of `sgim reproduce`)
        with np.errstate(over="ignore", invalid="ignore"):
            for _ in range(self.iterations):
                diff = x - a  # (k, n_a)
                w = fit.s2 * np.exp(action_sq_distances(diff, 0.0) / (-2.0 * ell2))
                y_hat = fit.y_m + w @ alpha
                jac = (alpha.T * w) @ diff / (-ell2)  # (n_y, n_a)
                if fit.jac_lin is not None:
                    y_hat = y_hat + fit.jac_lin @ (x - fit.a_m)
                    jac = jac + fit.jac_lin
                step = self._damped_step(jac, g - y_hat)
                if step is None or not np.isfinite(step).all():  # flat, or overflowed: stop
                    break
                x = x + step
                off = float(np.sqrt(action_sq_distances(x, a0)))
                if off > fit.limit:
                    d = x - a0
                    if not np.isfinite(off):  # the squares overflowed: measure a rescaled d
                        d = d / float(np.abs(d).max())
                        off = float(np.sqrt(d @ d))
                    x = a0 + d * (fit.limit / off)
        return x

    def gp_hyperparameters(self, memory: Memory, goal: ArrayLike) -> tuple[float, float]:
        """``(length scale in median neighbour distances, noise sd)`` of the ``gp`` model's fit
        for ``goal`` ``(n_y,)``: ``(length_scale, noise)``, or with ``gp_hyper="likelihood"``
        the grid point it chose (the sd as on the grid, before the ``1e-10 s^2`` variance
        floor); ``(nan, nan)`` where the neighbourhood is degenerate."""
        if self.kind != "gp":
            raise ValueError(f"gp_hyperparameters: only for kind='gp', got {self.kind!r}")
        g = np.asarray(goal, dtype=float)
        if g.shape != (memory.n_y,):
            raise ValueError(f"goal must have shape ({memory.n_y},), got {g.shape}")
        g = _checked_goals(memory, g, Box.cube(memory.n_a))[0]
        fit = self._gp_fit(memory, int(memory._nearest_outcome_sq(g, 1)[1][0]))
        if fit is None:
            return math.nan, math.nan
        return fit.length_scale, fit.noise

    def _gp_fit(self, memory: Memory, i0: int) -> _GpFit | None:
        """The posterior of the ``gp`` model on the action neighbourhood of stored point ``i0``
        (module docstring); ``None`` where there is nothing to fit."""
        kidx = memory._neighbours(i0, self.k_gp)
        a = memory.actions[kidx]
        y = memory.outcomes[kidx]
        a0 = memory.actions[i0]
        d2 = action_sq_distances(a, a0)
        median_sq = float(np.median(d2[1:])) if len(kidx) > 2 else 0.0
        ell2 = (self.length_scale * float(np.sqrt(median_sq))) ** 2
        if not ell2 > 0.0:  # too few distinct neighbours to fit a map
            return None
        y_m = np.add.reduce(y, axis=0) / len(kidx)
        yc = y - y_m
        # (k, k) squared distances by the Gram identity (one BLAS product, not a (k, k, n_a)
        # array: 10 MB per movement at k = 160 in 50-D); rounding only blurs the kernel slightly
        norms = np.add.reduce(a * a, axis=1)
        gram_a = a @ a.T
        jac_lin: FloatArray | None = None  # the linear prior mean's map (gp_mean="linear")
        a_m = a0
        s2 = float(np.add.reduce(yc * yc, axis=None)) / (len(kidx) * memory.n_y)
        if not s2 > 0.0:  # the outcomes do not vary over the neighbourhood
            return None
        if self.gp_mean == "linear":
            a_m = np.add.reduce(a, axis=0) / len(kidx)
            da = a - a_m
            jac_lin = self._ridge_map(da, yc)
            if jac_lin is not None:
                yc = yc - da @ jac_lin.T
        sq = np.maximum(norms[:, None] + norms[None, :] - 2.0 * gram_a, 0.0)
        scale, noise = self.length_scale, self.noise
        if self.gp_hyper == "likelihood":
            chosen = self._most_likely(sq, yc, s2, median_sq)
            if chosen is None:  # no grid point gave a positive definite matrix
                return None
            scale, noise, alpha = chosen
            ell2 = scale * scale * median_sq
        else:
            # the floor keeps the matrix invertible when the neighbourhood repeats an action and
            # the assumed noise is tiny against the outcomes' spread (condition number <= k/1e-10)
            nugget = max(self.noise**2, _GP_JITTER * s2)
            cov = s2 * np.exp(sq / (-2.0 * ell2)) + nugget * _identity(len(kidx))
            alpha = np.linalg.solve(cov, yc)  # (k, n_y)
        limit = self.step_limit * float(np.sqrt(d2.max()))
        return _GpFit(a, y_m, alpha, s2, ell2, scale, noise, limit, jac_lin, a_m)

    def _most_likely(
        self, sq: FloatArray, yc: FloatArray, s2: float, median_sq: float
    ) -> tuple[float, float, FloatArray] | None:
        """``(length_scale, sd, alpha)`` of the grid point ``(length_scales x noise_factors)``
        with the largest log marginal likelihood ``-1/2 sum_d yc_d^T C^-1 yc_d - n_y/2 log|C|``
        (up to a constant; outputs share the kernel; the first on ties),
        ``C = s^2 exp(-sq / (2 l^2)) + max(sd^2, 1e-10 s^2) I``, ``l^2 = length_scale^2 *
        median_sq``, ``sd = noise_factor * noise``; ``None`` if no ``C`` is positive definite.
        ``yc``: the outcomes minus the prior mean (the residuals of the linear mean with
        ``gp_mean="linear"``)."""
        best: tuple[float, float, float, FloatArray, FloatArray] | None = None  # log ML first
        eye = _identity(sq.shape[0])
        for scale in self.length_scales:
            ell2 = scale * scale * median_sq
            kern = s2 * np.exp(sq / (-2.0 * ell2))
            for factor in self.noise_factors:
                sd = factor * self.noise
                try:
                    chol = np.asarray(
                        np.linalg.cholesky(kern + max(sd * sd, _GP_JITTER * s2) * eye), dtype=float
                    )
                except np.linalg.LinAlgError:  # rounding made it indefinite: skip this point
                    continue
                z: FloatArray = solve_triangular(chol, yc, lower=True, check_finite=False)
                log_ml = -0.5 * float(np.add.reduce(z * z, axis=None)) - yc.shape[1] * float(
                    np.add.reduce(np.log(np.diagonal(chol)))
                )
                if best is None or log_ml > best[0]:
                    best = (log_ml, scale, sd, chol, z)
        if best is None:
            return None
        _, scale, sd, chol, z = best
        return scale, sd, solve_triangular(chol, z, lower=True, trans="T", check_finite=False)

    def _reliability_distinct(self, memory: Memory, g: FloatArray) -> FloatArray:
        """The reliability-weighted model over neighbourhoods of distinct actions."""
        d2_l, idx_l = memory._nearest_outcome_sq(g, self.l_max)
        hoods = [_distinct_neighbours(memory, int(p), self.k_max) for p in idx_l]
        var = np.array([outcome_variance(memory.outcomes[h]) for h in hoods])
        best = int(np.argmin(np.sqrt(d2_l) + self.alpha * var))
        k_best = hoods[best]
        d2 = outcome_sq_distances(memory.outcomes[k_best], g)
        if self.sigma is not None:
            sigma = float(self.sigma)
        else:
            sigma = self.sigma_scale * float(np.sqrt(var[best]))
            if self.sigma_cap is not None:
                sigma = min(sigma, self.sigma_cap * float(np.sqrt(d2.min())))
        coef = _coefficients(d2[None, :], np.array([sigma]))[0]
        return np.add.reduce(memory.actions[k_best] * coef[:, None], axis=0)

    def explain(self, memory: Memory, goal: ArrayLike, motor_space: Box) -> InverseResult:
        """:meth:`infer` with its intermediate quantities (always batched, leading axis ``Q``),
        for ``kind="reliability"`` with ``distinct=False`` (the paper read literally)."""
        if self.kind != "reliability" or self.distinct:
            raise ValueError("explain: only for kind='reliability' with distinct=False")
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


def _checked_goals(memory: Memory, g: FloatArray, motor_space: Box) -> FloatArray:
    if len(memory) == 0:
        raise ValueError("memory is empty: the inverse model needs at least one (a, y) pair")
    if motor_space.dim != memory.n_a:
        raise ValueError(
            f"motor_space has dimension {motor_space.dim}, memory actions have {memory.n_a}"
        )
    goals = g[None, :] if g.ndim == 1 else g
    if goals.ndim != 2 or goals.shape[1] != memory.n_y:
        raise ValueError(
            f"goal must have shape ({memory.n_y},) or (Q, {memory.n_y}), got {g.shape}"
        )
    if not np.isfinite(goals).all():
        raise ValueError(f"goal must be finite, got {goals.tolist()}")
    return goals


def _distinct_neighbours(memory: Memory, p: int, k: int) -> IntArray:
    """The ``k`` stored points nearest to ``a_p`` counting each distinct action once (the first
    stored copy stands for all), ``p``'s own action first."""
    n = len(memory)
    want = min(4 * k, n)
    while True:
        idx = memory._nearest_action_sq(memory.actions[p], want)[1]
        _, first = np.unique(memory.actions[idx], axis=0, return_index=True)
        keep = idx[np.sort(first)][:k]
        if len(keep) >= k or want >= n:
            return keep
        want = min(2 * want, n)


#: the smallest noise variance of the ``gp`` model, relative to its signal variance
_GP_JITTER = 1e-10


@cache
def _identity(n: int) -> FloatArray:
    """``np.eye(n)``, made once per size (read-only; the local-linear fit asks for it twice per
    movement)."""
    eye = np.eye(n)
    eye.flags.writeable = False
    return eye


def _finite_real(v: object) -> bool:
    return (
        isinstance(v, int | float | np.integer | np.floating)
        and not isinstance(v, bool)
        and bool(np.isfinite(v))
    )
