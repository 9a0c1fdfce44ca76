"""Similarity and competence of a reaching attempt (paper §2.3, §5.2; algorithms §1).

For a goal ``y_g``, the reached outcome ``y_f`` and the rest outcome ``y_org``:

    Sim(y_g, y_f, y_org) = -min(1, D(y_g, y_f) / D(y_g, y_org))            in [-1, 0]
    γ(y_g) = Sim  if Sim <= eps_sim  else 0                               (eps_sim < 0: tolerance)

``D`` is the Euclidean distance. Guard (algorithms §1): when the goal is the rest outcome,
``D(y_g, y_org) = 0`` and the ratio is undefined; we set ``Sim = 0`` if ``y_f == y_g`` exactly
(the goal was reached) and ``Sim = -1`` otherwise, which is the limit of the formula as
``D(y_g, y_org) -> 0`` with ``D(y_g, y_f) > 0`` fixed.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from sgim.types import FloatArray

__all__ = ["check_eps_sim", "competence", "similarity"]


def _as_points(name: str, value: ArrayLike) -> FloatArray:
    x = np.asarray(value, dtype=float)
    if x.ndim not in (1, 2) or x.shape[-1] == 0:
        raise ValueError(f"{name} must have shape (n_y,) or (B, n_y), got {x.shape}")
    if not np.isfinite(x).all():
        raise ValueError(f"{name} must be finite, got {x.tolist()}")
    return x


def similarity(goals: ArrayLike, outcomes: ArrayLike, rest: ArrayLike) -> FloatArray:
    """``Sim = -min(1, D(y_g, y_f) / D(y_g, y_org))`` (paper §5.2, algorithms §1).

    ``goals`` and ``outcomes`` have the same shape, ``(n_y,)`` or ``(B, n_y)``; ``rest`` is
    ``(n_y,)`` or the shape of ``goals``. Returns a float array of shape ``()`` or ``(B,)``.
    Goal at the rest outcome (``D(y_g, y_org) = 0``): ``0`` if ``y_f == y_g`` else ``-1``.
    Raises ``ValueError`` naming a bad argument (shape, non-finite values).
    """
    g = _as_points("goals", goals)
    f = _as_points("outcomes", outcomes)
    r = _as_points("rest", rest)
    if f.shape != g.shape:
        raise ValueError(f"outcomes must have the shape of goals {g.shape}, got {f.shape}")
    if r.shape != g.shape and r.shape != g.shape[-1:]:
        raise ValueError(f"rest must have shape {g.shape[-1:]} or {g.shape}, got {r.shape}")
    d_f = np.sqrt(np.sum((g - f) ** 2, axis=-1))
    d_org = np.sqrt(np.sum((g - r) ** 2, axis=-1))
    at_rest = d_org == 0.0
    if not at_rest.any():  # the usual case: no guard (the same division)
        ratio = d_f / d_org
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(
                at_rest, np.where(d_f == 0.0, 0.0, 1.0), d_f / np.where(at_rest, 1.0, d_org)
            )
    # "+ 0.0" turns -0.0 into 0.0; asarray keeps a 0-d array for one goal
    sim: FloatArray = np.asarray(0.0 - np.minimum(1.0, ratio), dtype=float)
    return sim


def check_eps_sim(eps_sim: float) -> float:
    """``eps_sim`` as a float, or ``ValueError`` naming it unless it is in ``[-1, 0]``.

    The one check of the tolerance, shared by :func:`competence` and every learner's parameters.
    """
    eps = float(eps_sim)
    if not (math.isfinite(eps) and -1.0 <= eps <= 0.0):
        raise ValueError(f"eps_sim must be in [-1, 0], got {eps_sim!r}")
    return eps


def competence(
    goals: ArrayLike, outcomes: ArrayLike, rest: ArrayLike, *, eps_sim: float = -0.05
) -> FloatArray:
    """``γ = Sim if Sim <= eps_sim else 0`` (paper §2.4, algorithms §1); shapes as
    in ``similarity``.

    ``eps_sim`` is the tolerance: an attempt with ``Sim > eps_sim`` counts as reached (``γ = 0``).
    The paper requires ``eps_sim < 0``; ``[-1, 0]`` is accepted (``0``: no tolerance).
    """
    eps = check_eps_sim(eps_sim)
    sim = similarity(goals, outcomes, rest)
    gamma: FloatArray = np.asarray(np.where(sim <= eps, sim, 0.0), dtype=float)
    return gamma
