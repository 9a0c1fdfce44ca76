"""Goal babbling with random goals: SAGG-RIAC without its interest model (the ablation).

Each movement a goal uniform in the task space ``Y`` (``GoalMode.RANDOM``), then the same low
level as SAGG-RIAC (``sgim.lowlevel``). Comparing it with SAGG-RIAC shows what the choice of
goals by competence progress (paper §2.4) adds; comparing it with random motor babbling shows
what goal-directed exploration adds.
"""

from __future__ import annotations

import numpy as np

from sgim.envs.base import Outcomes
from sgim.interest import GoalMode
from sgim.learners.base import Proposal, attempt_competences, codes, remember
from sgim.learners.sagg_riac import SaggRiac, SaggRiacParams
from sgim.spaces import FloatArray
from sgim.types import GOAL_RANDOM

__all__ = ["GoalRandom", "GoalRandomParams"]

#: the same parameters as SAGG-RIAC's (its ``interest`` table is unused)
GoalRandomParams = SaggRiacParams


class GoalRandom(SaggRiac):
    """Random goals, SAGG-RIAC's low level; the interest model stays empty."""

    name = GOAL_RANDOM

    def ask(self, n_max: int = 1) -> Proposal:
        b = min(self.params.goals_per_ask, max(1, n_max))
        if b > 1:
            modes = np.full(b, int(GoalMode.RANDOM), dtype=np.int64)
            return self._batch_proposal(self.task_space.sample(self.rng, b), modes)
        goal = self.task_space.sample(self.rng)
        action, strategy = self.reach(goal)
        return Proposal(
            actions=action[None, :],
            goals=goal[None, :],
            strategy=codes(strategy, 1),
            goal_mode=codes(GoalMode.RANDOM, 1),
        )

    def tell(self, proposal: Proposal, outcomes: Outcomes) -> FloatArray:
        remember(self.memory, proposal.actions, outcomes)
        return attempt_competences(
            proposal.goals, outcomes.outcomes, self.rest_outcome, self.params.eps_sim
        )
