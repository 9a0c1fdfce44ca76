"""SGIM-D and the demonstrations-only baseline (paper §4, §5.1, §5.5; algorithms §4).

**SGIM-D** is SAGG-RIAC (``sgim.learners.sagg_riac``, used by composition) interrupted by a
teacher (``sgim.teaching``). A demonstration is due when the number of movements done
reaches ``teacher.first + k * teacher.period`` (defaults 0 and 150); it is not a movement. Then:

1. **emulation**: ``(a_demo, y_demo)`` is added to memory as if it were the learner's own, and
   ``y_demo`` is given to the interest model as an attempted goal with competence
   ``γ_emul``: with ``emulation_competence = "prior"`` (default)
   ``γ_emul = γ(y_demo, y_c, y_org)``, ``y_c`` the outcome in memory closest to ``y_demo``
   *before* the demonstration (``y_org`` with an empty memory), i.e. the competence the learner
   had for that goal; with ``"reached"`` ``γ_emul = 0``.
2. **imitation**: ``imitations`` movements (default 10) ``a = clip_A(a_demo + u)``,
   ``u ~ U(-epsilon, epsilon)^n_a`` (default 0.05), each an attempt at goal ``y_demo``: its
   competence goes to the interest model (``Strategy.IMITATE``, ``GoalMode.NONE``). They count in
   the movement budget and are returned as one batch (split across ``ask`` calls when
   ``n_max`` is smaller). A demonstration due during a block cancels the rest of the block.
3. SAGG-RIAC resumes.

**Demonstrations only** (``demos-only``): the same teacher and schedule, emulation into memory
(no interest model) and the same imitation block; every other movement is an imitation variation
``clip_A(a_demo + u)`` of a demonstration drawn uniformly among those received so far, aimed at
its ``y_demo``. Such movements are independent, so ``ask(n_max)`` batches them up to the next
demonstration. Before any demonstration (``teacher.first > 0``) it babbles at random.

The teacher's state (its generator, its cursor) is part of ``state()``, so a checkpointed run
resumes exactly.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from sgim.competence import check_eps_sim, competence
from sgim.config import ConfigError, build_dataclass
from sgim.envs.base import Outcomes
from sgim.interest import GoalMode
from sgim.inverse import InverseModel
from sgim.learners.base import (
    Demonstration,
    Learner,
    LearnerContext,
    LearnerFactory,
    Proposal,
    Strategy,
    Teacher,
    attempt_competences,
    codes,
    no_goals,
    remember,
    rng_state,
    set_rng_state,
)
from sgim.learners.sagg_riac import BuiltOnSaggRiac, SaggRiac, SaggRiacParams, one_goal_per_ask
from sgim.memory import Memory
from sgim.spaces import Box, FloatArray
from sgim.types import DEMOS_ONLY, SGIM_D

__all__ = [
    "FACTORIES",
    "DemosOnly",
    "DemosOnlyParams",
    "SgimD",
    "SgimDParams",
    "Tutoring",
]

EmulationCompetence = Literal["prior", "reached"]


def _check_imitation(imitations: int, epsilon: float) -> None:
    if imitations < 0:
        raise ValueError(f"imitations must be >= 0, got {imitations}")
    if not 0.0 <= epsilon <= 1.0:
        raise ValueError(f"epsilon must be in [0, 1], got {epsilon}")


@dataclass(frozen=True)
class SgimDParams(SaggRiacParams):
    """SAGG-RIAC's parameters plus the imitation module's (algorithms §4)."""

    #: imitation movements after each demonstration (algorithms §4 default 10)
    imitations: int = 10
    #: half-width of the uniform action noise of an imitation, per dimension (algorithms §4: 0.05)
    epsilon: float = 0.05
    #: competence recorded for the emulated goal ``y_demo`` (module docstring)
    emulation_competence: EmulationCompetence = "prior"

    def __post_init__(self) -> None:
        super().__post_init__()
        _check_imitation(self.imitations, self.epsilon)
        one_goal_per_ask(self.goals_per_ask, "sgim-d")


@dataclass(frozen=True)
class DemosOnlyParams:
    """Parameters of the demonstrations-only baseline."""

    #: the inverse model used to evaluate what it has learnt (algorithms §2)
    inverse: InverseModel = InverseModel()
    #: tolerance of the recorded competences (algorithms §1)
    eps_sim: float = -0.05
    imitations: int = 10
    epsilon: float = 0.05

    def __post_init__(self) -> None:
        check_eps_sim(self.eps_sim)
        _check_imitation(self.imitations, self.epsilon)


def imitation_variations(
    actions: FloatArray, epsilon: float, motor_space: Box, rng: np.random.Generator
) -> FloatArray:
    """``clip_A(a + u)``, ``u ~ U(-epsilon, epsilon)`` per dimension (algorithms §4)."""
    u = rng.uniform(-epsilon, epsilon, size=actions.shape)
    return motor_space.clip(actions + u)


class Tutoring:
    """The teacher's schedule, the demonstrations received and the pending imitation block."""

    def __init__(
        self,
        teacher: Teacher | None,
        motor_space: Box,
        n_y: int,
        *,
        imitations: int,
        epsilon: float,
    ) -> None:
        if teacher is None:
            raise ConfigError("teacher: this learner needs a teacher (see sgim.teaching.teachers)")
        self.teacher: Teacher = teacher
        self.motor_space = motor_space
        self.n_y = n_y
        self.imitations = int(imitations)
        self.epsilon = float(epsilon)
        self.movements = 0  #: movements told so far
        self.next_demo = int(teacher.first)
        n_a = motor_space.dim
        self.pending = np.zeros((0, n_a))  #: imitation actions not yet proposed
        self.pending_goal = np.full(n_y, np.nan)
        self.undelivered: list[Demonstration] = []  #: not yet attached to a proposal
        self.received_actions = np.zeros((0, n_a))
        self.received_outcomes = np.zeros((0, n_y))
        self.received_source = np.zeros(0, dtype=np.int64)

    @property
    def due(self) -> bool:
        return self.movements >= self.next_demo

    def receive(
        self, memory: Memory, rng: np.random.Generator, emulate: Callable[[Demonstration], None]
    ) -> Demonstration | None:
        """Ask the teacher; on a demonstration run ``emulate`` and queue the imitation block."""
        while self.next_demo <= self.movements:
            self.next_demo += self.teacher.period
        demo = self.teacher.demonstrate(memory)
        if demo is None:
            return None
        if demo.action is None:
            raise ValueError("SGIM-D imitates actions; an outcome-only teacher gave none")
        a = np.asarray(demo.action, dtype=float).reshape(-1)
        y = np.asarray(demo.outcome, dtype=float).reshape(-1)
        demo = Demonstration(a, y, int(demo.source))
        emulate(demo)
        self.undelivered.append(demo)
        self.received_actions = np.concatenate([self.received_actions, a[None, :]])
        self.received_outcomes = np.concatenate([self.received_outcomes, y[None, :]])
        self.received_source = np.concatenate([self.received_source, [demo.source]])
        self.pending = self.variations(np.repeat(a[None, :], self.imitations, axis=0), rng)
        self.pending_goal = y.copy()
        return demo

    def variations(self, actions: FloatArray, rng: np.random.Generator) -> FloatArray:
        """``clip_A(a + u)``, ``u ~ U(-epsilon, epsilon)`` per dimension."""
        return imitation_variations(actions, self.epsilon, self.motor_space, rng)

    def take_pending(self, n_max: int) -> Proposal:
        # never past the next demonstration, which cancels the rest of the block: the schedule
        # must not depend on how the experiment loop batches movements
        b = min(max(1, n_max), len(self.pending), max(1, self.next_demo - self.movements))
        actions, self.pending = self.pending[:b], self.pending[b:]
        return self.proposal(
            actions,
            np.repeat(self.pending_goal[None, :], b, axis=0),
            Strategy.IMITATE,
            np.full(b, GoalMode.NONE, dtype=np.int8),
        )

    def proposal(
        self, actions: FloatArray, goals: FloatArray, strategy: Strategy, modes: np.ndarray
    ) -> Proposal:
        demos, self.undelivered = tuple(self.undelivered), []
        return Proposal(
            actions=actions,
            goals=goals,
            strategy=codes(strategy, len(actions)),
            goal_mode=np.asarray(modes, dtype=np.int8),
            demonstrations=demos,
        )

    def state(self) -> dict[str, Any]:
        return {
            "teacher": self.teacher.state(),
            "movements": self.movements,
            "next_demo": self.next_demo,
            "pending": self.pending.copy(),
            "pending_goal": self.pending_goal.copy(),
            "undelivered_actions": np.array([d.action for d in self.undelivered]).reshape(
                len(self.undelivered), self.motor_space.dim
            ),
            "undelivered_outcomes": np.array([d.outcome for d in self.undelivered]).reshape(
                len(self.undelivered), self.n_y
            ),
            "undelivered_source": np.array([d.source for d in self.undelivered], dtype=np.int64),
            "received_actions": self.received_actions.copy(),
            "received_outcomes": self.received_outcomes.copy(),
            "received_source": self.received_source.copy(),
        }

    def load_state(self, state: dict[str, Any]) -> None:
        self.teacher.load_state(state["teacher"])
        self.movements = int(state["movements"])
        self.next_demo = int(state["next_demo"])
        n_a = self.motor_space.dim
        self.pending = np.asarray(state["pending"], dtype=float).reshape(-1, n_a)
        self.pending_goal = np.asarray(state["pending_goal"], dtype=float).reshape(self.n_y)
        ua = np.asarray(state["undelivered_actions"], dtype=float).reshape(-1, n_a)
        uy = np.asarray(state["undelivered_outcomes"], dtype=float).reshape(-1, self.n_y)
        us = np.asarray(state["undelivered_source"], dtype=np.int64).reshape(-1)
        self.undelivered = [
            Demonstration(ua[i].copy(), uy[i].copy(), int(us[i])) for i in range(len(us))
        ]
        self.received_actions = np.asarray(state["received_actions"], dtype=float).reshape(-1, n_a)
        self.received_outcomes = np.asarray(state["received_outcomes"], dtype=float).reshape(
            -1, self.n_y
        )
        self.received_source = np.asarray(state["received_source"], dtype=np.int64).reshape(-1)


class SgimD(BuiltOnSaggRiac):
    """SGIM-D: SAGG-RIAC bootstrapped by demonstrations (module docstring)."""

    name = SGIM_D

    def __init__(
        self,
        *,
        motor_space: Box,
        task_space: Box,
        rest_outcome: FloatArray,
        rng: np.random.Generator,
        teacher: Teacher | None,
        params: SgimDParams | None = None,
    ) -> None:
        self.params = params or SgimDParams()
        self.sagg = SaggRiac(
            motor_space=motor_space,
            task_space=task_space,
            rest_outcome=rest_outcome,
            rng=rng,
            params=self.params,
        )
        self.tutoring = Tutoring(
            teacher,
            motor_space,
            task_space.dim,
            imitations=self.params.imitations,
            epsilon=self.params.epsilon,
        )

    @property
    def teacher(self) -> Teacher:
        return self.tutoring.teacher

    def emulate(self, demo: Demonstration) -> None:
        """Emulation (algorithms §4): the demonstration enters memory and the interest model."""
        y = demo.outcome
        rest = self.sagg.rest_outcome
        if self.params.emulation_competence == "reached":
            gamma = 0.0
        else:
            if len(self.memory) == 0:
                y_c = rest
            else:
                _, idx = self.memory.nearest_outcomes(y, 1)
                y_c = self.memory.outcomes[int(np.asarray(idx).reshape(-1)[0])]
            gamma = float(competence(y, y_c, rest, eps_sim=self.params.eps_sim))
        assert demo.action is not None  # Tutoring.receive refuses outcome-only demonstrations
        self.memory.add(demo.action[None, :], y[None, :])
        self.interest.update(y, gamma)

    def ask(self, n_max: int = 1) -> Proposal:
        t = self.tutoring
        if t.due:
            t.receive(self.memory, self.rng, self.emulate)
        if len(t.pending):
            return t.take_pending(n_max)
        p = self.sagg.ask(1)
        return t.proposal(p.actions, p.goals, Strategy(int(p.strategy[0])), p.goal_mode)

    def tell(self, proposal: Proposal, outcomes: Outcomes) -> FloatArray:
        gamma = self.sagg.tell(proposal, outcomes)
        self.tutoring.movements += len(proposal)
        return gamma

    def state(self) -> dict[str, Any]:
        return {"sagg": self.sagg.state(), "tutoring": self.tutoring.state()}

    def load_state(self, state: dict[str, Any]) -> None:
        self.sagg.load_state(state["sagg"])
        self.tutoring.load_state(state["tutoring"])


class DemosOnly:
    """Learning from demonstrations and their variations only (paper §5.5; module docstring)."""

    name = DEMOS_ONLY

    def __init__(
        self,
        *,
        motor_space: Box,
        n_outcomes: int,
        rest_outcome: FloatArray,
        rng: np.random.Generator,
        teacher: Teacher | None,
        params: DemosOnlyParams | None = None,
    ) -> None:
        self.params = params or DemosOnlyParams()
        self.motor_space = motor_space
        self.rest_outcome = np.asarray(rest_outcome, dtype=float)
        self.rng = rng
        self.memory = self.params.inverse.new_memory(motor_space.dim, n_outcomes)
        self.tutoring = Tutoring(
            teacher,
            motor_space,
            n_outcomes,
            imitations=self.params.imitations,
            epsilon=self.params.epsilon,
        )

    @property
    def teacher(self) -> Teacher:
        return self.tutoring.teacher

    def emulate(self, demo: Demonstration) -> None:
        assert demo.action is not None  # Tutoring.receive refuses outcome-only demonstrations
        self.memory.add(demo.action[None, :], demo.outcome[None, :])

    def ask(self, n_max: int = 1) -> Proposal:
        t = self.tutoring
        if t.due:
            t.receive(self.memory, self.rng, self.emulate)
        if len(t.pending):
            return t.take_pending(n_max)
        b = max(1, min(int(n_max), t.next_demo - t.movements))
        modes = np.zeros(b, dtype=np.int8)
        n_recv = len(t.received_source)
        if n_recv == 0:
            return t.proposal(
                self.motor_space.sample(self.rng, b),
                no_goals(b, self.memory.n_y),
                Strategy.RANDOM,
                modes,
            )
        # one movement at a time (pick, then its noise), so that the random stream is consumed
        # the same way whatever the batch size and the evaluation period
        pick = np.empty(b, dtype=np.int64)
        actions = np.empty((b, self.motor_space.dim))
        for i in range(b):
            pick[i] = self.rng.integers(n_recv)
            actions[i] = t.variations(t.received_actions[pick[i]][None, :], self.rng)[0]
        return t.proposal(actions, t.received_outcomes[pick].copy(), Strategy.IMITATE, modes)

    def tell(self, proposal: Proposal, outcomes: Outcomes) -> FloatArray:
        y = outcomes.outcomes
        remember(self.memory, proposal.actions, outcomes)
        gamma = attempt_competences(proposal.goals, y, self.rest_outcome, self.params.eps_sim)
        self.tutoring.movements += len(proposal)
        return gamma

    def infer(self, goals: FloatArray) -> FloatArray:
        return self.params.inverse.infer(self.memory, goals, self.motor_space)

    def state(self) -> dict[str, Any]:
        return {
            "rng": rng_state(self.rng),
            "memory": self.memory.state(),
            "tutoring": self.tutoring.state(),
        }

    def load_state(self, state: dict[str, Any]) -> None:
        set_rng_state(self.rng, state["rng"])
        self.memory = Memory.from_state(state["memory"])
        self.tutoring.load_state(state["tutoring"])


def _sgim_d(ctx: LearnerContext, params: dict[str, Any]) -> Learner:
    p = build_dataclass(SgimDParams, params, "learner_params")
    return SgimD(
        motor_space=ctx.motor_space,
        task_space=ctx.task_space,
        rest_outcome=ctx.rest_outcome,
        rng=ctx.rng,
        teacher=ctx.one_teacher(),
        params=p,
    )


def _demos_only(ctx: LearnerContext, params: dict[str, Any]) -> Learner:
    p = build_dataclass(DemosOnlyParams, params, "learner_params")
    return DemosOnly(
        motor_space=ctx.motor_space,
        n_outcomes=ctx.task_space.dim,
        rest_outcome=ctx.rest_outcome,
        rng=ctx.rng,
        teacher=ctx.one_teacher(),
        params=p,
    )


#: learner name -> factory ``(LearnerContext, params) -> Learner`` (``sgim.learners.registry``)
FACTORIES: dict[str, LearnerFactory] = {
    SGIM_D: _sgim_d,
    DEMOS_ONLY: _demos_only,
}
