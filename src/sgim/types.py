"""Small shared types with no sgim dependencies: array aliases, the strategy codes and the
learners' names."""

from __future__ import annotations

from enum import IntEnum
from typing import Final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "DEMOS_ONLY",
    "GOAL_LEARNERS",
    "GOAL_RANDOM",
    "RANDOM",
    "SAGG_RIAC",
    "SGIM_ACTS",
    "SGIM_D",
    "STRATEGY_NAMES",
    "FloatArray",
    "IntArray",
    "Strategy",
]

#: float64 arrays (actions, outcomes, goals, competences)
FloatArray = NDArray[np.float64]
#: int64 arrays (memory indices, grid cells)
IntArray = NDArray[np.int64]


class Strategy(IntEnum):
    """How a movement's action was produced (recorded per movement in ``trace.npz``)."""

    RANDOM = 0  #: motor babbling, no goal
    EXPLORE = 1  #: goal-directed exploration: a uniform random action (algorithms §2)
    EXPLOIT = 2  #: goal-directed exploitation: the inverse model's action (``paper``)
    IMITATE = 3  #: a small variation of a demonstrated action (algorithms §4)
    LOCAL = 4  #: goal-directed local exploration: the inverse model's action perturbed (``local``)
    EMULATE = 5  #: the learner's own low level aimed at a demonstrated outcome (``sgim-acts``)


#: display names, by code
STRATEGY_NAMES: dict[int, str] = {int(s): s.name.lower() for s in Strategy}


# The learners' names: the keys of ``sgim.learners.LEARNERS``, the ``learner`` of a run's
# configuration, and what sweeps, claims and figures pick runs by. Here, below every module that
# names a learner (the registry, the teachers, the sweep, the analysis), so none imports another
# layer for a string.
RANDOM: Final = "random"
GOAL_RANDOM: Final = "goal-random"
SAGG_RIAC: Final = "sagg-riac"
SGIM_D: Final = "sgim-d"
DEMOS_ONLY: Final = "demos-only"
SGIM_ACTS: Final = "sgim-acts"
#: learners that choose goals and reach them with SAGG-RIAC's low level (they take its parameters,
#: and an environment's ``inverse_defaults``)
GOAL_LEARNERS: Final = frozenset({GOAL_RANDOM, SAGG_RIAC, SGIM_D, SGIM_ACTS})
