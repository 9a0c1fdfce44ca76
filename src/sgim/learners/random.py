"""Random motor babbling: every movement a uniform random action in ``A`` (algorithms §4).

The baseline of the paper (§5.5).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from sgim.envs.base import Outcomes
from sgim.inverse import InverseModel
from sgim.learners.base import (
    Proposal,
    Strategy,
    codes,
    no_goals,
    remember,
    rng_state,
    set_rng_state,
)
from sgim.memory import Memory
from sgim.spaces import Box, FloatArray
from sgim.types import RANDOM


@dataclass(frozen=True)
class RandomParams:
    #: the inverse model used to evaluate what babbling has learnt (algorithms §2)
    inverse: InverseModel = InverseModel()


class RandomBabbling:
    """Proposes ``n_max`` independent uniform actions per ``ask``; learns only a memory."""

    name = RANDOM

    def __init__(
        self,
        *,
        motor_space: Box,
        n_outcomes: int,
        rng: np.random.Generator,
        params: RandomParams | None = None,
    ) -> None:
        self.motor_space = motor_space
        self.params = params or RandomParams()
        self.rng = rng
        self.memory = self.params.inverse.new_memory(motor_space.dim, n_outcomes)

    def ask(self, n_max: int = 1) -> Proposal:
        b = max(1, int(n_max))
        return Proposal(
            actions=self.motor_space.sample(self.rng, b),
            goals=no_goals(b, self.memory.n_y),
            strategy=codes(Strategy.RANDOM, b),
            goal_mode=codes(0, b),
        )

    def tell(self, proposal: Proposal, outcomes: Outcomes) -> FloatArray:
        remember(self.memory, proposal.actions, outcomes)
        return np.full(len(proposal), np.nan)

    def infer(self, goals: FloatArray) -> FloatArray:
        return self.params.inverse.infer(self.memory, goals, self.motor_space)

    def state(self) -> dict[str, Any]:
        return {"rng": rng_state(self.rng), "memory": self.memory.state()}

    def load_state(self, state: dict[str, Any]) -> None:
        set_rng_state(self.rng, state["rng"])
        self.memory = Memory.from_state(state["memory"])
