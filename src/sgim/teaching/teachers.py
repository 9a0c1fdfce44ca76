"""Teachers: who gives demonstrations to the learners that take them (algorithms §4-5, paper §4).

A teacher interrupts the learner every ``period`` movements, starting at movement ``first``
(the schedule is the teacher's; the learner asks ``demonstrate(memory)`` when one is due) and
gives one ``Demonstration(a_demo, y_demo)``. How it picks one (``choice``):

- ``"unreached"`` (the paper's omniscient scripted teacher, §4.2: "a random demonstration among
  the unreached goals"): demonstration ``i`` is *reached* when some outcome in the learner's
  memory lies within ``radius_i`` of ``y_demo_i`` (default: the half-diagonal of its teaching
  cell); the teacher draws uniformly among the unreached ones, or among all when every one is
  reached. Memory includes earlier demonstrations (registered as the learner's own, algorithms
  §4), so each demonstration is given once before any is repeated.
- ``"random"``: uniformly among all.
- ``"cycle"``: in order, starting again after the last (``repeat=False``: then no more).

Teachers: ``ScriptedTeacher`` over a ``TeachingSet`` (default: the environment's shipped set,
``sgim/data/<env>/teaching.json``) and ``FileTeacher`` replaying demonstrations recorded in a
CSV or JSON file (e.g. from a human), validated row by row (``sgim.teaching.files``).
``sgim.teaching.factory`` builds them from the run configuration's ``teacher`` table.

Teachers that are not omniscient (``Knowledge``, any combination, either kind; paper §6):

- **noisy** (``noise_sd``): ``a = clip_A(a_i + N(0, noise_sd^2 I))``; ``y_demo`` stays the
  teacher's recorded outcome of ``a_i`` (it does not know its own noise);
- **specialist** (``region``: boxes ``[[low...], [high...]]`` of the outcome space): it knows only
  the demonstrations whose ``y_demo`` lies in one of them; asked about a goal elsewhere it
  demonstrates its known outcome nearest to that goal;
- **outcome-only** (``outcome_only``, "a different body"): ``action`` is None, so only emulation is
  possible (SGIM-D and demos-only refuse such a teacher);
- **cost** (``cost``, in movements) and **budget** (``budget``: at most that many
  demonstrations, then ``demonstrate`` and ``request`` return None: a refusal).

``request(goal, memory)`` (a learner asking) answers with the known demonstration whose outcome is
nearest to ``goal`` (the first among ties), then applies noise / drops the action as above.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike

from sgim.learners.base import (  # Teacher: re-exported, the protocol lives with the learners
    Demonstration,
    Teacher,
    rng_state,
    set_rng_state,
)
from sgim.memory import Memory
from sgim.sets.data import TeachingSet
from sgim.spaces import Box, FloatArray
from sgim.teaching.files import load_demonstrations

#: movements between two demonstrations by default (paper §5.1: ``P = 150``); the one source of
#: the teachers' ``period`` and ``Preset.demo_every`` defaults
DEMO_PERIOD = 150

Choice = Literal["unreached", "random", "cycle"]


def reached_mask(memory: Memory, targets: FloatArray, radius: FloatArray) -> np.ndarray:
    """Per target ``y_i``: whether ``min_{y in memory} D(y, y_i) <= radius_i``."""
    if len(memory) == 0:
        return np.zeros(len(targets), dtype=bool)
    dist, _ = memory.nearest_outcomes(np.atleast_2d(targets), 1)
    return np.asarray(dist[:, 0] <= radius)


def check_knowledge(
    noise_sd: float, cost: float, budget: int | None, region: Sequence[Any] | None
) -> None:
    """The ranges of a teacher's ``Knowledge`` fields (also checked where a configuration's
    ``teacher`` table enters, ``TeacherParams``); ``ValueError`` naming the field."""
    if not (math.isfinite(noise_sd) and noise_sd >= 0):
        raise ValueError(f"noise_sd must be >= 0, got {noise_sd!r}")
    if not (math.isfinite(cost) and cost >= 0):
        raise ValueError(f"cost must be >= 0, got {cost!r}")
    if budget is not None and budget < 0:
        raise ValueError(f"budget must be >= 0, got {budget!r}")
    if region is not None and not region:
        raise ValueError("region must hold at least one box [[low...], [high...]]")


@dataclass(frozen=True)
class Knowledge:
    """What makes a teacher less than omniscient (module docstring).

    ``noise_sd``: Gaussian noise of this standard deviation on each coordinate of a demonstrated
    action, ``a = clip_A(a_i + N(0, noise_sd^2 I))`` (``motor_space`` needed to clip);
    ``region``: the boxes of the outcome space it knows (a specialist: it keeps the
    demonstrations whose ``y_demo`` lies in one of them; None: all); ``outcome_only``: it shows
    ``y_demo`` and no action; ``cost``, ``budget``: see ``Teacher``.
    """

    noise_sd: float = 0.0
    region: tuple[Box, ...] | None = None
    outcome_only: bool = False
    cost: float = 1.0
    budget: int | None = None
    motor_space: Box | None = None

    def __post_init__(self) -> None:
        check_knowledge(self.noise_sd, self.cost, self.budget, self.region)
        if self.noise_sd > 0 and self.motor_space is None:
            raise ValueError("noise_sd > 0 needs the motor space (to clip noisy actions)")

    def knows(self, outcomes: FloatArray) -> np.ndarray:
        """Whether each outcome lies in one of the region's (closed) boxes."""
        y = np.atleast_2d(outcomes)
        if self.region is None:
            return np.ones(len(y), dtype=bool)
        return np.any([box.contains(y) for box in self.region], axis=0)


class _Chooser:
    """Demonstrations ``(actions, outcomes)``, the ``choice`` rule (module docstring) and the
    teacher's limits (``Knowledge``)."""

    def __init__(
        self,
        actions: FloatArray,
        outcomes: FloatArray,
        radius: FloatArray,
        rng: np.random.Generator,
        *,
        period: int,
        first: int,
        choice: Choice,
        repeat: bool,
        knowledge: Knowledge | None = None,
    ) -> None:
        if int(period) != period or period < 1:
            raise ValueError(f"period must be an integer >= 1, got {period!r}")
        if int(first) != first or first < 0:
            raise ValueError(f"first must be an integer >= 0, got {first!r}")
        if choice not in ("unreached", "random", "cycle"):
            raise ValueError(f"choice must be unreached, random or cycle, got {choice!r}")
        if len(actions) == 0 or len(actions) != len(outcomes) or len(radius) != len(actions):
            raise ValueError("a teacher needs a non-empty, consistent set of demonstrations")
        self.knowledge = knowledge or Knowledge()
        known = self.knowledge.knows(np.asarray(outcomes, dtype=float))
        if not np.any(known):
            raise ValueError("region: none of the teacher's demonstrations lies in its region")
        #: index in the full set of each known demonstration
        self.sources = np.flatnonzero(known)
        self.actions = np.array(actions, dtype=float)[known]
        self.outcomes = np.array(outcomes, dtype=float)[known]
        self.radius = np.array(radius, dtype=float)[known]
        self.rng = rng
        self.period = int(period)
        self.first = int(first)
        self.choice: Choice = choice
        self.repeat = bool(repeat)
        self.cost = float(self.knowledge.cost)
        self.budget = self.knowledge.budget
        self.gives_actions = not self.knowledge.outcome_only
        self.cursor = 0  #: demonstrations chosen by ``demonstrate`` so far
        self.given = 0  #: demonstrations given (``demonstrate`` and ``request``)
        for arr in (self.actions, self.outcomes, self.radius, self.sources):
            arr.setflags(write=False)

    def __len__(self) -> int:
        return int(self.actions.shape[0])

    @property
    def available(self) -> bool:
        """Whether it still has budget."""
        return self.budget is None or self.given < self.budget

    def demonstrate(self, memory: Memory) -> Demonstration | None:
        if not self.available:
            return None
        n = len(self)
        if self.choice == "cycle":
            if not self.repeat and self.cursor >= n:
                return None
            i = self.cursor % n
        elif self.choice == "random":
            i = int(self.rng.integers(n))
        else:
            unreached = np.flatnonzero(~reached_mask(memory, self.outcomes, self.radius))
            pool = unreached if len(unreached) else np.arange(n)
            i = int(pool[self.rng.integers(len(pool))])
        self.cursor += 1
        return self._give(i)

    def request(self, goal: FloatArray, memory: Memory) -> Demonstration | None:
        if not self.available:
            return None
        g = np.asarray(goal, dtype=float).reshape(-1)
        i = int(np.argmin(np.sum((self.outcomes - g) ** 2, axis=1)))  # first among ties
        return self._give(i, request=g.copy())

    def _give(self, i: int, request: FloatArray | None = None) -> Demonstration:
        self.given += 1
        k = self.knowledge
        action: FloatArray | None = None
        if not k.outcome_only:
            action = self.actions[i].copy()
            if k.noise_sd > 0:
                assert k.motor_space is not None
                noisy = action + self.rng.normal(0.0, k.noise_sd, size=action.shape)
                action = k.motor_space.clip(noisy)
        source = int(self.sources[i])
        return Demonstration(action, self.outcomes[i].copy(), source=source, request=request)

    def state(self) -> dict[str, Any]:
        return {"rng": rng_state(self.rng), "cursor": self.cursor, "given": self.given}

    def load_state(self, state: dict[str, Any]) -> None:
        set_rng_state(self.rng, state["rng"])
        self.cursor = int(state["cursor"])
        self.given = int(state.get("given", self.cursor))


class ScriptedTeacher(_Chooser):
    """The paper's omniscient teacher over a teaching set (algorithms §4, §5; module docstring)."""

    def __init__(
        self,
        teaching: TeachingSet,
        rng: np.random.Generator,
        *,
        period: int = DEMO_PERIOD,
        first: int = 0,
        choice: Choice = "unreached",
        radius: float | None = None,
        knowledge: Knowledge | None = None,
    ) -> None:
        r = teaching.radius if radius is None else np.full(len(teaching), float(radius))
        super().__init__(
            teaching.actions,
            teaching.outcomes,
            r,
            rng,
            period=period,
            first=first,
            choice=choice,
            repeat=True,
            knowledge=knowledge,
        )
        self.teaching = teaching


class FileTeacher(_Chooser):
    """Replays demonstrations loaded by ``load_demonstrations`` (default ``choice="cycle"``)."""

    def __init__(
        self,
        actions: ArrayLike,
        outcomes: ArrayLike,
        rng: np.random.Generator,
        *,
        radius: float,
        period: int = DEMO_PERIOD,
        first: int = 0,
        choice: Choice = "cycle",
        repeat: bool = True,
        path: str = "",
        knowledge: Knowledge | None = None,
    ) -> None:
        a = np.asarray(actions, dtype=float)
        if not radius > 0:
            raise ValueError(f"radius must be > 0, got {radius!r}")
        super().__init__(
            a,
            np.asarray(outcomes, dtype=float),
            np.full(len(a), float(radius)),
            rng,
            period=period,
            first=first,
            choice=choice,
            repeat=repeat,
            knowledge=knowledge,
        )
        self.path = path

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        motor_space: Box,
        outcome_space: Box,
        rng: np.random.Generator,
        *,
        outcome_tolerance: float = 0.0,
        **kwargs: Any,
    ) -> FileTeacher:
        a, y = load_demonstrations(path, motor_space, outcome_space, outcome_tolerance)
        return cls(a, y, rng, path=str(path), **kwargs)


__all__ = [
    "DEMO_PERIOD",
    "Choice",
    "FileTeacher",
    "Knowledge",
    "check_knowledge",
    "ScriptedTeacher",
    "Teacher",
    "reached_mask",
]
