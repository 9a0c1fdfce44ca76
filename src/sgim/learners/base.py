"""The learner protocol: ``ask`` for movements, ``tell`` their outcomes.

A learner never calls the environment. ``ask(n_max)`` proposes ``1 <= B <= n_max`` movements that
may be executed together (B > 1 only when they do not depend on each other's outcomes, e.g.
random babbling or a block of imitations); ``tell`` receives their outcomes and returns the
competence of each attempt (NaN where a movement had no goal).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from sgim.competence import competence
from sgim.config import ConfigError
from sgim.envs.base import Outcomes
from sgim.memory import Memory
from sgim.spaces import Box, FloatArray
from sgim.types import Strategy as Strategy  # re-exported: the learners' vocabulary


@dataclass(frozen=True)
class Demonstration:
    """A teacher's example ``(a_demo, y_demo)`` (paper §4.3).

    ``action`` is None for a teacher that shows only the outcome (``outcome_only``: "a different
    body"), so that only emulation is possible.
    """

    action: FloatArray | None
    outcome: FloatArray
    #: index in the teaching set it came from, -1 if none
    source: int = -1
    #: index of the teacher among the learner's teachers (``sgim-acts``), -1 if there is one
    teacher: int = -1
    #: the goal the learner asked about (``sgim-acts``), None when the teacher chose
    request: FloatArray | None = None


@dataclass(frozen=True)
class Proposal:
    """``B`` movements to execute, with what the learner meant by each."""

    actions: FloatArray  #: (B, n_a)
    goals: FloatArray  #: (B, n_y), NaN rows for movements without a goal
    strategy: NDArray[np.int8]  #: (B,) ``Strategy`` codes
    goal_mode: NDArray[np.int8]  #: (B,) ``sgim.interest.GoalMode`` codes (0 = no goal selection)
    #: demonstrations received just before these movements (they are not movements)
    demonstrations: tuple[Demonstration, ...] = field(default=())

    def __post_init__(self) -> None:
        b = self.actions.shape[0]
        if not (self.goals.shape[0] == self.strategy.shape[0] == self.goal_mode.shape[0] == b):
            raise ValueError("proposal arrays disagree on the batch size")

    def __len__(self) -> int:
        return int(self.actions.shape[0])


@runtime_checkable
class Teacher(Protocol):
    """Gives demonstrations: when the learner's schedule says one is due (``demonstrate``, SGIM-D)
    or when the learner asks about a goal (``request``, ``sgim-acts``)."""

    #: movements between two demonstrations (paper: 150)
    period: int
    #: the movement count at which the first demonstration is given
    first: int
    #: what one demonstration costs the learner, in units of one movement (``sgim-acts``)
    cost: float
    #: most demonstrations it gives (None: no limit); then it refuses
    budget: int | None
    #: demonstrations given so far
    given: int
    #: False for an outcome-only teacher: its demonstrations carry no action
    gives_actions: bool

    def demonstrate(self, memory: Memory) -> Demonstration | None:
        """The next demonstration, seeing the learner's memory; None when it has none to give."""
        ...

    def request(self, goal: FloatArray, memory: Memory) -> Demonstration | None:
        """A demonstration for ``goal``: the known one whose outcome is nearest to it; None when
        out of budget (a refusal)."""
        ...

    def state(self) -> dict[str, Any]: ...

    def load_state(self, state: dict[str, Any]) -> None: ...


@runtime_checkable
class Learner(Protocol):
    """An ask/tell learner of an inverse model ``y -> a``.

    Optional: a method ``summary() -> dict`` of JSON values, what a finished run's
    ``result.json`` should record of the learner beyond its trace (``"learner"``; e.g. the
    teachers that refused SGIM-ACTS's requests)."""

    name: str
    memory: Memory

    def ask(self, n_max: int = 1) -> Proposal: ...

    def tell(self, proposal: Proposal, outcomes: Outcomes) -> FloatArray: ...

    def infer(self, goals: FloatArray) -> FloatArray:
        """Exploitation only (no exploration, no learning): actions for ``(Q, n_y)`` goals."""
        ...

    def state(self) -> dict[str, Any]: ...

    def load_state(self, state: dict[str, Any]) -> None: ...


@dataclass(frozen=True)
class LearnerContext:
    """What a learner may know of its setting (never the environment itself)."""

    motor_space: Box
    task_space: Box
    rest_outcome: FloatArray
    rng: np.random.Generator
    #: who teaches (``sgim.teaching.teachers``): one ``Teacher`` for the learners it interrupts on
    #: its schedule (SGIM-D, demos-only), named teachers for an active learner (``sgim-acts``),
    #: else None; a learner reads it through ``one_teacher`` or ``named_teachers``
    teacher: Teacher | Mapping[str, Teacher] | None = None

    def one_teacher(self) -> Teacher | None:
        """``teacher`` for a learner taught by one teacher; ``ConfigError`` for named ones."""
        if isinstance(self.teacher, Mapping):
            raise ConfigError(
                f"teacher: this learner takes one teacher, got named teachers {list(self.teacher)}"
            )
        return self.teacher

    def named_teachers(self) -> Mapping[str, Teacher] | None:
        """``teacher`` for a learner that asks named teachers; ``ConfigError`` for a single one."""
        if self.teacher is None or isinstance(self.teacher, Mapping):
            return self.teacher
        raise ConfigError("teacher: this learner takes named teachers (teacher.<name>.<option>)")


LearnerFactory = Callable[[LearnerContext, dict[str, Any]], Learner]


def attempt_competences(
    goals: FloatArray, outcomes: FloatArray, rest: FloatArray, eps_sim: float
) -> FloatArray:
    """``γ(y_g)`` of each movement (algorithms §1); NaN for movements without a goal."""
    has_goal = ~np.isnan(goals[:, 0])
    if has_goal.all():  # e.g. SAGG-RIAC's one goal-directed movement
        return competence(goals, outcomes, rest, eps_sim=eps_sim)
    gamma = np.full(len(goals), np.nan)
    if has_goal.any():
        gamma[has_goal] = competence(goals[has_goal], outcomes[has_goal], rest, eps_sim=eps_sim)
    return gamma


def remember(memory: Memory, actions: FloatArray, outcomes: Outcomes) -> None:
    """Add the movements whose status is OK to ``memory``.

    A failed movement (the hook never landed, the simulation diverged, ...) observed the rest
    outcome as a stand-in; in memory it would teach the inverse model "this action -> rest".
    It still counts in the budget, in the trace and, as a failed attempt at its goal, in the
    interest model.
    """
    ok = outcomes.ok
    if ok.all():
        memory.add(actions, outcomes.outcomes)
    elif ok.any():
        memory.add(actions[ok], outcomes.outcomes[ok])


def no_goals(b: int, n_y: int) -> FloatArray:
    return np.full((b, n_y), np.nan)


def codes(value: int, b: int) -> NDArray[np.int8]:
    return np.full(b, value, dtype=np.int8)


def rng_state(rng: np.random.Generator) -> dict[str, Any]:
    return dict(rng.bit_generator.state)


def set_rng_state(rng: np.random.Generator, state: dict[str, Any]) -> None:
    rng.bit_generator.state = state
