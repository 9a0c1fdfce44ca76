"""SAGG-RIAC: self-generated goals where competence progresses (paper §2; SPEC §1-3).

Each movement: the interest model proposes a goal ``y_g``; the low level then either explores
(a uniform random action) with probability

    p_explore = min(1, explore_scale * D(y_c, y_g) / D(y_g, y_org)),

where ``y_c`` is the outcome in memory closest to the goal (paper §5.2: "a probability
proportional to dist(y_c, y_g)"; the normalisation by ``D(y_g, y_org)`` puts it on the scale of
``Sim``), or exploits the reliability-weighted inverse model. The outcome enters memory; the goal
and its competence ``γ`` enter the interest model.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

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
from sgim.memory import Memory
from sgim.spaces import Box, FloatArray


@dataclass(frozen=True)
class SaggRiacParams:
    interest: InterestParams = InterestParams()
    inverse: InverseModel = InverseModel()
    #: tolerance of competence: a goal counts as reached when Sim > eps_sim (SPEC §1)
    eps_sim: float = -0.05
    #: factor on the exploration probability (SPEC §2 default 1)
    explore_scale: float = 1.0

    def __post_init__(self) -> None:
        if not -1.0 <= self.eps_sim <= 0.0:
            raise ValueError(f"eps_sim must be in [-1, 0], got {self.eps_sim}")
        if not self.explore_scale >= 0.0:
            raise ValueError(f"explore_scale must be >= 0, got {self.explore_scale}")


class SaggRiac:
    """The SAGG-RIAC learner (one goal, one movement per ``ask``)."""

    name = "sagg-riac"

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
        self.memory = Memory(motor_space.dim, task_space.dim)
        self.interest = InterestModel(task_space, self.params.interest)

    def exploration_probability(self, goal: FloatArray) -> float:
        """``min(1, explore_scale * D(y_c, y_g) / D(y_g, y_org))``; 1 with an empty memory."""
        if len(self.memory) == 0:
            return 1.0
        dist, _ = self.memory.nearest_outcomes(goal, 1)
        d_c = float(dist[0])
        d_org = float(np.linalg.norm(goal - self.rest_outcome))
        if d_org == 0.0:
            return 0.0 if d_c == 0.0 else 1.0
        return min(1.0, self.params.explore_scale * d_c / d_org)

    def reach(self, goal: FloatArray) -> tuple[FloatArray, Strategy]:
        """The low level (SPEC §2): one action aimed at ``goal``."""
        if self.rng.random() < self.exploration_probability(goal):
            return self.motor_space.sample(self.rng), Strategy.EXPLORE
        return self.params.inverse.infer(self.memory, goal, self.motor_space), Strategy.EXPLOIT

    def ask(self, n_max: int = 1) -> Proposal:
        goal, mode = self.interest.sample(self.rng)
        action, strategy = self.reach(goal)
        return Proposal(
            actions=action[None, :],
            goals=goal[None, :],
            strategy=codes(strategy, 1),
            goal_mode=codes(mode, 1),
        )

    def tell(self, proposal: Proposal, outcomes: Outcomes) -> FloatArray:
        y = outcomes.outcomes
        remember(self.memory, proposal.actions, outcomes)
        gamma = attempt_competences(proposal.goals, y, self.rest_outcome, self.params.eps_sim)
        for g, c in zip(proposal.goals, gamma, strict=True):
            if not np.isnan(c):
                self.interest.update(g, float(c))
        return gamma

    def infer(self, goals: FloatArray) -> FloatArray:
        return self.params.inverse.infer(self.memory, goals, self.motor_space)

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


__all__ = ["GoalMode", "SaggRiac", "SaggRiacParams"]
