"""The low level of SAGG-RIAC: one movement aimed at one goal (paper §5.2; algorithms §2).

Two strategies, chosen by ``learner_params.low_level`` (``docs/low_level.md`` has the formulas,
their reasons and the measurements that chose the default):

- ``"local"`` (default): goal-directed local exploration. With probability ``p_random`` a
  uniform random action (``Strategy.EXPLORE``, so the learner keeps discovering far outcomes);
  otherwise the inverse model's action plus a Gaussian perturbation (``Strategy.LOCAL``)::

      a = clip_A(a_inv(y_g) + sigma(y_g) * h * eps),   eps ~ N(0, I),
      sigma(y_g) = max(sigma_min, sigma_max * min(1, D(y_c, y_g) / distance_scale)),

  ``h`` the half-widths of the motor box and ``y_c`` the known outcome nearest to the goal. A goal
  far from everything known gets a wide search around the best guess; as the learner's outcomes
  close in on the goal (its competence there grows) the search narrows to refine it.
- ``"paper"``: the paper read literally. With probability
  ``p_explore = min(1, explore_scale * D(y_c, y_g) / D(y_g, y_org))`` a uniform random action
  (``Strategy.EXPLORE``), otherwise the inverse model's action (``Strategy.EXPLOIT``).

Both draw from the learner's generator only, in a fixed order, so runs are reproducible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, TypedDict

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sgim.inverse import InverseModel
from sgim.memory import Memory
from sgim.spaces import Box, FloatArray
from sgim.types import IntArray, Strategy

__all__ = [
    "LOW_LEVELS",
    "LocalParams",
    "LowLevelArgs",
    "LowLevelKind",
    "exploration_probability",
    "reach",
    "reach_many",
]

LowLevelKind = Literal["local", "paper"]
#: the low-level strategies
LOW_LEVELS: tuple[LowLevelKind, ...] = ("local", "paper")


class LowLevelArgs(TypedDict):
    """What :func:`reach` and :func:`reach_many` take besides the kind and the goal(s)."""

    memory: Memory
    inverse: InverseModel
    motor_space: Box
    rest_outcome: FloatArray
    rng: np.random.Generator
    local: LocalParams
    explore_scale: float


@dataclass(frozen=True)
class LocalParams:
    """Parameters of the ``local`` low level (module docstring)."""

    #: probability of a uniform random action
    p_random: float = 0.1
    #: perturbation sd, in half-widths of the motor box, for goals far from known outcomes
    sigma_max: float = 0.3
    #: smallest perturbation sd (goals next to known outcomes still get a little search)
    sigma_min: float = 0.03
    #: outcome distance at which the perturbation reaches ``sigma_max`` (outcome units)
    distance_scale: float = 0.1

    def __post_init__(self) -> None:
        if not _finite(self.p_random) or not 0.0 <= self.p_random <= 1.0:
            raise ValueError(f"p_random must be in [0, 1], got {self.p_random!r}")
        for name in ("sigma_max", "sigma_min", "distance_scale"):
            v = getattr(self, name)
            if not _finite(v) or v <= 0.0:
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        if self.sigma_min > self.sigma_max:
            raise ValueError(
                f"sigma_min ({self.sigma_min}) must not exceed sigma_max ({self.sigma_max})"
            )

    def sigma(self, nearest_distance: ArrayLike) -> FloatArray:
        """``max(sigma_min, sigma_max * min(1, D(y_c, y_g) / distance_scale))``, elementwise (one
        distance, or one per goal of a batch)."""
        ratio = np.minimum(1.0, np.asarray(nearest_distance, dtype=float) / self.distance_scale)
        out: FloatArray = np.maximum(self.sigma_min, self.sigma_max * ratio)
        return out


def exploration_probability(
    memory: Memory, goal: FloatArray, rest_outcome: FloatArray, explore_scale: float
) -> float:
    """The paper's ``p_explore = min(1, explore_scale * D(y_c, y_g) / D(y_g, y_org))``; 1 with
    an empty memory; for a goal at the rest outcome 0 if it is known, else 1."""
    if len(memory) == 0:
        return 1.0
    d_c = float(memory.nearest_outcomes(goal, 1)[0][0])
    d_org = float(np.linalg.norm(goal - rest_outcome))
    return float(_explore_p(np.array(d_c), np.array(d_org), explore_scale))


def _explore_p(d_c: FloatArray, d_org: FloatArray, explore_scale: float) -> FloatArray:
    """``min(1, explore_scale * d_c / d_org)`` elementwise; where ``d_org = 0`` (the goal is the
    rest outcome) 0 if it is known (``d_c = 0``), else 1."""
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.minimum(1.0, explore_scale * d_c / d_org)
    out: FloatArray = np.where(d_org > 0, p, (d_c > 0).astype(float))
    return out


def reach(
    kind: LowLevelKind,
    *,
    memory: Memory,
    goal: FloatArray,
    inverse: InverseModel,
    motor_space: Box,
    rest_outcome: FloatArray,
    rng: np.random.Generator,
    local: LocalParams,
    explore_scale: float,
) -> tuple[FloatArray, Strategy]:
    """One action aimed at ``goal`` and how it was made (module docstring)."""
    if kind == "paper":
        if rng.random() < exploration_probability(memory, goal, rest_outcome, explore_scale):
            return motor_space.sample(rng), Strategy.EXPLORE
        return inverse.infer(memory, goal, motor_space), Strategy.EXPLOIT
    if len(memory) == 0 or rng.random() < local.p_random:
        return motor_space.sample(rng), Strategy.EXPLORE
    d_c = float(memory.nearest_outcomes(goal, 1)[0][0])
    half = 0.5 * (motor_space.high - motor_space.low)
    a = inverse.infer(memory, goal, motor_space)
    a = a + local.sigma(d_c) * half * rng.standard_normal(motor_space.dim)
    return np.minimum(np.maximum(a, motor_space.low), motor_space.high), Strategy.LOCAL


def reach_many(
    kind: LowLevelKind,
    *,
    memory: Memory,
    goals: FloatArray,
    inverse: InverseModel,
    motor_space: Box,
    rest_outcome: FloatArray,
    rng: np.random.Generator,
    local: LocalParams,
    explore_scale: float,
) -> tuple[FloatArray, IntArray]:
    """:func:`reach` for goals ``(B, n_y)`` against one memory: actions ``(B, n_a)`` and their
    :class:`Strategy` codes ``(B,)``. The same rule per goal, the draws made per batch (the
    exploration tests, then the random actions, then the perturbations) and the inverse model's
    :meth:`~sgim.inverse.InverseModel.infer_batch`. SAGG-RIAC's ``goals_per_ask > 1``."""
    b, n_a = goals.shape[0], motor_space.dim
    u = rng.random(b)
    explore: NDArray[np.bool_]
    if len(memory) == 0:
        explore = np.ones(b, dtype=bool)
    elif kind == "paper":
        d_c = memory.nearest_outcomes(goals, 1)[0][:, 0]
        d_org = np.sqrt(np.sum((goals - rest_outcome) ** 2, axis=1))
        explore = np.less(u, _explore_p(d_c, d_org, explore_scale))
    else:
        explore = np.less(u, local.p_random)
    actions = np.empty((b, n_a))
    actions[explore] = rng.uniform(motor_space.low, motor_space.high, size=(explore.sum(), n_a))
    strategy = np.full(b, int(Strategy.EXPLORE), dtype=np.int64)
    aim = np.flatnonzero(~explore)
    if aim.size == 0:
        return actions, strategy
    dist, idx = memory.nearest_outcomes(goals[aim], 1)
    a = inverse.infer_batch(memory, goals[aim], motor_space, nearest=idx[:, 0])
    if kind == "paper":
        actions[aim], strategy[aim] = a, int(Strategy.EXPLOIT)
        return actions, strategy
    d_c = dist[:, 0]
    sigma = local.sigma(d_c)
    half = 0.5 * (motor_space.high - motor_space.low)
    a = a + sigma[:, None] * half * rng.standard_normal((aim.size, n_a))
    actions[aim] = np.minimum(np.maximum(a, motor_space.low), motor_space.high)
    strategy[aim] = int(Strategy.LOCAL)
    return actions, strategy


def _finite(v: object) -> bool:
    return (
        isinstance(v, int | float | np.integer | np.floating)
        and not isinstance(v, bool)
        and math.isfinite(float(v))
    )
