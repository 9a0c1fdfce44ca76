"""The ``Environment`` protocol: batches of actions in, batches of outcomes and flags out.

An environment knows nothing of learning. Every movement starts from the same rest
posture (paper §5.1), so an environment is a noisy map ``a -> y`` from the motor space ``A`` to
the outcome space.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import IntEnum
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from sgim.spaces import Box, FloatArray


class Status(IntEnum):
    """Per-movement flag. Anything but ``OK`` means the outcome is a substitute (see docs)."""

    OK = 0
    #: the effector never produced an outcome within the time limit (e.g. hook never landed)
    TIMEOUT = 1
    #: the start state was infeasible (e.g. penetrating contacts at rest)
    INFEASIBLE_START = 2
    #: the simulation diverged (non-finite state or a warning from the physics engine)
    DIVERGED = 3


@dataclass(frozen=True)
class Outcomes:
    """Result of executing a batch of ``B`` movements.

    ``outcomes`` is ``(B, n_y)`` and always finite: for a movement whose ``status`` is not ``OK``
    it holds the environment's ``rest_outcome`` (what the learner observes when nothing happened).
    Learners keep such movements out of their memory (``sgim.learners.base.remember``) but count
    them, record them and score their goal's competence on the rest outcome.
    """

    outcomes: FloatArray
    status: NDArray[np.int8]

    @property
    def ok(self) -> NDArray[np.bool_]:
        return np.asarray(self.status == Status.OK)

    def __len__(self) -> int:
        return int(self.outcomes.shape[0])


@runtime_checkable
class Environment(Protocol):
    """What a learner's actions are executed in.

    Optional: a class attribute ``inverse_defaults`` (a mapping of ``InverseModel`` fields), the
    inverse model that suits this environment's map for learners that choose their own goals; a
    run's goal learner starts its ``learner_params.inverse`` from it
    (``sgim.experiment.run_config.learner_params_for``). Optional: a class attribute ``engine``
    (the name of an installed package, e.g. ``"mujoco"``) whose release changes the results;
    runs record its version among their inputs (``sgim.experiment.inputs.run_inputs``).
    """

    name: str

    @property
    def motor_space(self) -> Box:
        """The action box ``A`` (``[-1, 1]^n_a`` for every shipped environment)."""
        ...

    @property
    def outcome_space(self) -> Box:
        """The box of reachable outcomes (normalised units); task spaces derive from it."""
        ...

    @property
    def rest_outcome(self) -> FloatArray:
        """``y_org``: the outcome of the rest posture (algorithms §1)."""
        ...

    def execute(self, actions: ArrayLike, rng: np.random.Generator) -> Outcomes:
        """Execute ``(B, n_a)`` actions; noise is drawn from ``rng`` only."""
        ...

    def params(self) -> dict[str, object]:
        """JSON-able parameters that recreate this environment with ``make_env``."""
        ...


def check_actions(actions: ArrayLike, motor_space: Box) -> FloatArray:
    """Validate a batch of actions: shape ``(B, n_a)``, finite, inside ``motor_space``.

    Raises ``ValueError`` naming the first bad row.
    """
    a = np.asarray(actions, dtype=float)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != motor_space.dim:
        raise ValueError(f"actions must have shape (B, {motor_space.dim}), got {np.shape(actions)}")
    tol = 1e-9
    within = (a >= motor_space.low - tol) & (a <= motor_space.high + tol)  # False for NaN
    if not within.all():  # find the first bad row: a non-finite one first, as the message says
        finite = np.isfinite(a).all(axis=1)
        if not finite.all():
            row = int(np.argmin(finite))
            raise ValueError(f"action row {row} is not finite: {a[row].tolist()}")
        row = int(np.argmin(within.all(axis=1)))
        raise ValueError(
            f"action row {row} is outside the motor space "
            f"[{motor_space.low.min()}, {motor_space.high.max()}]: {a[row].tolist()}"
        )
    return np.minimum(np.maximum(a, motor_space.low), motor_space.high)  # np.clip, cheaper


def execute_analytic(
    forward: Callable[[FloatArray], FloatArray],
    actions: ArrayLike,
    motor_space: Box,
    noise: float,
    rng: np.random.Generator,
) -> Outcomes:
    """``Environment.execute`` of an analytic environment: ``y = forward(a) + N(0, noise^2 I)``
    (no draw from ``rng`` when ``noise == 0``), every movement ``OK`` (the arm, ``rare``)."""
    y = forward(check_actions(actions, motor_space))
    if noise > 0:
        y = y + rng.normal(0.0, noise, size=y.shape)
    return Outcomes(y, np.full(len(y), Status.OK, dtype=np.int8))
