"""Small shared types with no sgim dependencies: array aliases and the strategy codes."""

from __future__ import annotations

from enum import IntEnum

import numpy as np
from numpy.typing import NDArray

__all__ = ["STRATEGY_NAMES", "FloatArray", "IntArray", "Strategy"]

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
