"""SAGG-RIAC: self-generated goals where competence progresses (paper §2; algorithms §1-3).

Each movement: the interest model proposes a goal ``y_g``; the low level (``sgim.lowlevel``:
``"local"`` goal-directed local exploration by default, or ``"paper"``, the paper's §5.2 read
literally) produces one action for it. The outcome enters memory; the goal and its competence
``γ`` enter the interest model.

``PAPER_LOW_LEVEL`` holds the parameters of the reproduction "as written": the ``paper`` low
level with the paper's reliability-weighted inverse model (copies of one action counting as a
neighbourhood, as the paper's text reads).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sgim.competence import check_eps_sim
from sgim.envs.base import Outcomes
from sgim.interest import GoalMode, InterestModel, InterestParams
from sgim.inverse import InverseModel
from sgim.learners.base import (
    Proposal,
    Strategy,
    attempt_competences,
    codes,
    remember,
    rng_state,
    set_rng_state,
)
from sgim.lowlevel import (
    LOW_LEVELS,
    LocalParams,
    LowLevelArgs,
    LowLevelKind,
    exploration_probability,
    reach,
    reach_many,
)
from sgim.memory import Memory
from sgim.spaces import Box, FloatArray
from sgim.types import SAGG_RIAC, IntArray


@dataclass(frozen=True)
class SaggRiacParams:
    interest: InterestParams = InterestParams()
    inverse: InverseModel = InverseModel()
    #: tolerance of competence: a goal counts as reached when Sim > eps_sim (algorithms §1)
    eps_sim: float = -0.05
    #: the low level: ``"local"`` (default) or ``"paper"`` (``sgim.lowlevel``)
    low_level: LowLevelKind = "local"
    #: parameters of the ``local`` low level
    local: LocalParams = LocalParams()
    #: ``paper`` low level: factor on the exploration probability (algorithms §2 default 1)
    explore_scale: float = 1.0
    #: goals drawn per ``ask`` (at most the run's ``batch``, checked when a run is built): ``1``
    #: is the paper's one goal per movement; ``B > 1`` draws ``B`` goals and their actions from
    #: the tree and the memory as they are, so a goal does not see the outcomes of the goals
    #: drawn with it, for ``B`` times fewer calls (docs/performance.md "Goals per ask")
    goals_per_ask: int = 1
    #: the inverse model of :meth:`SaggRiac.infer`, exploitation only (the benchmark
    #: evaluation, algorithms §6); ``None``: ``inverse``. A costlier model here reads the memory
    #: better without slowing learning: the ``gp`` on arm7-classic (docs/inverse_model.md,
    #: "A model to perform, another to explore")
    evaluation_inverse: InverseModel | None = None

    def __post_init__(self) -> None:
        if self.low_level not in LOW_LEVELS:
            raise ValueError(
                f"low_level must be one of {', '.join(LOW_LEVELS)}, got {self.low_level!r}"
            )
        check_eps_sim(self.eps_sim)
        if not self.explore_scale >= 0.0:
            raise ValueError(f"explore_scale must be >= 0, got {self.explore_scale}")
        if (
            isinstance(self.goals_per_ask, bool)
            or not isinstance(self.goals_per_ask, int | np.integer)
            or self.goals_per_ask < 1
        ):
            raise ValueError(f"goals_per_ask must be an integer >= 1, got {self.goals_per_ask!r}")


def one_goal_per_ask(goals_per_ask: int, learner: str) -> None:
    """Refuse ``goals_per_ask > 1`` for a learner whose episodes are built a goal at a time."""
    if goals_per_ask != 1:
        raise ValueError(
            f"goals_per_ask must be 1 for {learner} (its episodes choose one goal at a time), "
            f"got {goals_per_ask!r}"
        )


class SaggRiac:
    """The SAGG-RIAC learner (one goal, one movement per ``ask``)."""

    name = SAGG_RIAC

    def __init__(
        self,
        *,
        motor_space: Box,
        task_space: Box,
        rest_outcome: FloatArray,
        rng: np.random.Generator,
        params: SaggRiacParams | None = None,
    ) -> None:
        self.params = params or SaggRiacParams()
        self.motor_space = motor_space
        self.task_space = task_space
        self.rest_outcome = np.asarray(rest_outcome, dtype=float)
        self.rng = rng
        self.memory = self.params.inverse.new_memory(motor_space.dim, task_space.dim)
        self.interest = InterestModel(task_space, self.params.interest)

    def exploration_probability(self, goal: FloatArray) -> float:
        """The ``paper`` low level's ``min(1, explore_scale * D(y_c, y_g) / D(y_g, y_org))``."""
        return exploration_probability(
            self.memory, goal, self.rest_outcome, self.params.explore_scale
        )

    def reach(self, goal: FloatArray) -> tuple[FloatArray, Strategy]:
        """The low level (``sgim.lowlevel``, algorithms §2): one action aimed at ``goal``."""
        return reach(self.params.low_level, goal=goal, **self._low_level_args())

    def reach_many(self, goals: FloatArray) -> tuple[FloatArray, IntArray]:
        """The low level for a batch of goals ``(B, n_y)`` (``sgim.lowlevel.reach_many``)."""
        return reach_many(self.params.low_level, goals=goals, **self._low_level_args())

    def _low_level_args(self) -> LowLevelArgs:
        p = self.params
        return LowLevelArgs(
            memory=self.memory,
            inverse=p.inverse,
            motor_space=self.motor_space,
            rest_outcome=self.rest_outcome,
            rng=self.rng,
            local=p.local,
            explore_scale=p.explore_scale,
        )

    def ask(self, n_max: int = 1) -> Proposal:
        b = min(self.params.goals_per_ask, max(1, n_max))
        if b > 1:
            goals, modes = self.interest.sample_many(self.rng, b)
            return self._batch_proposal(goals, modes)
        goal, mode = self.interest.sample(self.rng)
        action, strategy = self.reach(goal)
        return Proposal(
            actions=action[None, :],
            goals=goal[None, :],
            strategy=codes(strategy, 1),
            goal_mode=codes(mode, 1),
        )

    def _batch_proposal(self, goals: FloatArray, modes: IntArray) -> Proposal:
        actions, strategies = self.reach_many(goals)
        return Proposal(
            actions=actions,
            goals=goals,
            strategy=strategies.astype(np.int8),
            goal_mode=modes.astype(np.int8),
        )

    def tell(self, proposal: Proposal, outcomes: Outcomes) -> FloatArray:
        y = outcomes.outcomes
        remember(self.memory, proposal.actions, outcomes)
        gamma = attempt_competences(proposal.goals, y, self.rest_outcome, self.params.eps_sim)
        if len(gamma) > 1:  # a batch (goals_per_ask > 1, or SGIM-D's imitations)
            keep = ~np.isnan(gamma)
            self.interest.update_many(proposal.goals[keep], gamma[keep])
            return gamma
        for g, c in zip(proposal.goals, gamma, strict=True):
            if not np.isnan(c):
                self.interest.update(g, float(c))
        return gamma

    def infer(self, goals: FloatArray) -> FloatArray:
        model = self.params.evaluation_inverse or self.params.inverse
        return model.infer(self.memory, goals, self.motor_space)

    def state(self) -> dict[str, Any]:
        return {
            "rng": rng_state(self.rng),
            "memory": self.memory.state(),
            "interest": self.interest.state(),
        }

    def load_state(self, state: dict[str, Any]) -> None:
        set_rng_state(self.rng, state["rng"])
        self.memory = Memory.from_state(state["memory"])
        self.interest = InterestModel.from_state(state["interest"])


class BuiltOnSaggRiac:
    """Base of a learner built on a SAGG-RIAC ``self.sagg`` by composition (SGIM-D, SGIM-ACTS):
    its memory, region tree, generator and inverse model are that SAGG-RIAC's."""

    sagg: SaggRiac

    @property
    def memory(self) -> Memory:
        return self.sagg.memory

    @memory.setter
    def memory(self, value: Memory) -> None:
        self.sagg.memory = value

    @property
    def interest(self) -> InterestModel:
        return self.sagg.interest

    @property
    def rng(self) -> np.random.Generator:
        return self.sagg.rng

    def infer(self, goals: FloatArray) -> FloatArray:
        return self.sagg.infer(goals)


#: ``learner_params`` of the reproduction "as written" (paper §5.2 read literally)
PAPER_INVERSE: dict[str, Any] = {"kind": "reliability", "distinct": False}
PAPER_LOW_LEVEL: dict[str, Any] = {"low_level": "paper", "inverse": PAPER_INVERSE}

__all__ = [
    "PAPER_INVERSE",
    "PAPER_LOW_LEVEL",
    "BuiltOnSaggRiac",
    "GoalMode",
    "SaggRiac",
    "SaggRiacParams",
    "one_goal_per_ask",
]
