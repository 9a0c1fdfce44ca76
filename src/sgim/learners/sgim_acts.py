"""SGIM-ACTS: a learner that chooses when to ask, whom to ask and how to learn (docs/sgim_acts.md).

Beyond the paper (its §6 future work; after Nguyen & Oudeyer's SGIM-ACTS, 2012). SAGG-RIAC
(``sgim.learners.sagg_riac``) is used by composition: its memory, its region tree and its low
level ``SaggRiac.reach(goal) -> (action, Strategy)``. Each **episode** the learner picks a
strategy ``s`` and a goal ``g``:

- ``s = autonomous``: ``imitations`` movements ``SaggRiac.reach(g)`` (SAGG-RIAC's low level);
- ``s = mimicry of teacher i``: it asks teacher ``i`` about ``g``; the teacher answers with a
  demonstration ``(a_d, y_d)`` (its known outcome nearest to ``g``) or refuses (out of budget);
  then ``imitations`` movements ``clip_A(a_d + u)``, ``u ~ U(-epsilon, epsilon)^n_a``;
- ``s = emulation of teacher i``: the same request, then ``imitations`` movements
  ``SaggRiac.reach(y_d)``: the learner's own means aimed at the shown outcome (the only way to
  use an outcome-only teacher).

Every movement of the episode is an attempt at ``g`` (its competence goes to the region tree).
A mimicked demonstration enters memory as the learner's own (``remember_demonstrations``, as
SGIM-D's emulation does); an emulated one does not (it may carry no action).

**Progress of an episode** ``e`` (goal ``g_e``): with ``γ_M(g) = γ(g, y_c)``, ``y_c`` the
outcome in memory nearest to ``g`` (``γ = -1`` with an empty memory; algorithms §1),

    Δ_e = γ_{M after e}(g_e) - γ_{M before e}(g_e)  >= 0,
    c_e = n_e * movement_cost + (teacher cost if a demonstration was given),

``n_e`` the movements of the episode. **Interest** of strategy ``s`` in region ``R`` (a leaf of
SAGG-RIAC's tree), over ``W(s, R)`` = the episodes of ``s`` among the last ``window`` episodes
(of any strategy) whose goal lies in ``R``, so that a strategy not used lately in a region has
no interest there (``window_of = "region"``; ``"pair"``: the last ``window`` episodes of ``s`` in
``R``, however old):

    I(s, R) = Σ_{e in W(s, R)} Δ_e / Σ_{e in W(s, R)} c_e,

progress per unit of cost. A pair with no episode in its window has ``I = 0`` (it is reached
through the random choices below), except that a strategy never tried has ``I = +inf``
everywhere (each is tried once). A strategy whose teacher is out of budget (it refused) is no
longer available.

**Choice** (SAGG-RIAC's share of random choices kept, ``interest.mode_probabilities[1]``): with
that probability the goal is uniform in the task space and ``s`` is drawn with probability
``∝ 1 / c̄(s)``, ``c̄(s)`` the expected cost of an episode of ``s`` (each strategy gets the same
expected share of what is spent at random; ``GoalMode.RANDOM``); otherwise a pair ``(s, R)``
is drawn with probability ``∝ I(s, R)`` over all available pairs and ``g`` is uniform in
``R`` (``GoalMode.INTEREST``). Pairs of infinite interest are drawn uniformly before any
other; all zero: uniformly.

Variants (parameters; docs/sgim_acts.md §2 and §4.3 measure them, with ``window_of``):
``choice = "region"`` draws the goal by SAGG-RIAC's interest model and then ``s ∝ I(s, R(g))``
(autonomous where all are 0); ``progress_at = "shown"`` measures a social episode's ``Δ`` at the
shown outcome ``y_d``, from the learner's own movements only; ``teacher_choice = "answers"``
makes the interest one of the kind (``I(k, R)``: the episodes of every teacher of kind ``k``
pooled, held by the kind's first strategy, ``kind_rep``) and asks, for the chosen kind and goal,
the teacher whose shown outcomes ``S_j`` come nearest: ``argmin_j min_{y in S_j} D(g, y)``
(``answering_teacher``; docs/sgim_acts.md §4.4).

``state()``/``load_state()`` (``STATE_VERSION``; a version-1 state loads with the goal as the
probe) hold everything, so a run resumes exactly.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import IntEnum
from typing import Any, Literal

import numpy as np

from sgim.competence import competence
from sgim.config import ConfigError, build_dataclass
from sgim.envs.base import Outcomes
from sgim.interest import GoalMode
from sgim.learners.base import (
    Demonstration,
    Learner,
    LearnerContext,
    LearnerFactory,
    Proposal,
    Strategy,
    Teacher,
    codes,
)
from sgim.learners.sagg_riac import BuiltOnSaggRiac, SaggRiac, SaggRiacParams, one_goal_per_ask
from sgim.learners.sgim_d import imitation_variations
from sgim.spaces import Box, FloatArray
from sgim.types import SGIM_ACTS

__all__ = [
    "FACTORIES",
    "STATE_VERSION",
    "Kind",
    "SgimActs",
    "SgimActsParams",
    "choose_pair",
    "leaf_index",
    "strategy_interest",
]

STATE_VERSION = 3


class Kind(IntEnum):
    """The three ways to learn (a strategy is a kind and, unless autonomous, a teacher)."""

    AUTONOMOUS = 0
    MIMICRY = 1
    EMULATION = 2


@dataclass(frozen=True)
class SgimActsParams(SaggRiacParams):
    """SAGG-RIAC's parameters plus the strategy choice's (module docstring)."""

    #: movements of an episode (autonomous, mimicry or emulation)
    imitations: int = 10
    #: half-width of the uniform action noise of a mimicry movement
    epsilon: float = 0.05
    #: episodes in the interest's window: the region's last ones (``region``) or the
    #: strategy's in the region (``pair``)
    window: int = 5
    #: cost of one movement (a teacher's cost is in the same unit)
    movement_cost: float = 1.0
    #: mimicry: add the demonstration ``(a_d, y_d)`` to memory as the learner's own (as SGIM-D's
    #: emulation does); False: only the learner's own movements enter memory
    remember_demonstrations: bool = True
    #: random share: the strategy of a random goal ``∝ 1/c̄(s)`` (``cost``) or ``∝ I(s, R(g))``
    #: (``interest``, ``∝ 1/c̄`` where all are 0)
    random_strategy: Literal["cost", "interest"] = "cost"
    #: where a social episode's progress is measured: at the outcome the teacher showed, from
    #: the learner's own movements (``shown``), or at the requested goal (``goal``; autonomous
    #: episodes always use their goal)
    progress_at: Literal["shown", "goal"] = "goal"
    #: the window of ``I(s, R)``: the episodes of ``s`` among the last ``window`` episodes in
    #: ``R`` of any strategy (``region``: a strategy not used lately in a region has no interest
    #: there), or the last ``window`` episodes of ``s`` in ``R`` however old (``pair``)
    window_of: Literal["region", "pair"] = "region"
    #: how a goal and a strategy are chosen: a pair ``(s, R)`` by ``I(s, R)`` (``joint``), or
    #: the goal by SAGG-RIAC's interest model and then the strategy by ``I(s, R(g))``,
    #: autonomous where no strategy has interest there (``region``)
    choice: Literal["joint", "region"] = "joint"
    #: whom to ask once a social strategy is chosen (by interest or at random): its own
    #: teacher (``interest``), or, among the teachers offering its kind, the one whose shown
    #: outcomes come nearest to the goal (``answers``: ``argmin_j min_{y in S_j} D(g, y)``,
    #: ``S_j`` the outcomes teacher ``j`` has shown; a teacher not yet heard first)
    teacher_choice: Literal["interest", "answers"] = "interest"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.imitations < 1:
            raise ValueError(f"imitations must be >= 1, got {self.imitations}")
        if not 0.0 <= self.epsilon <= 1.0:
            raise ValueError(f"epsilon must be in [0, 1], got {self.epsilon}")
        if self.window < 1:
            raise ValueError(f"window must be >= 1, got {self.window}")
        if not self.movement_cost > 0:
            raise ValueError(f"movement_cost must be > 0, got {self.movement_cost}")
        one_goal_per_ask(self.goals_per_ask, "sgim-acts")


def strategy_interest(deltas: FloatArray, costs: FloatArray, window: int) -> float:
    """``Σ Δ / Σ c`` over the last ``window`` entries (time order); NaN when there are none."""
    d = np.asarray(deltas, dtype=float)[-window:]
    c = np.asarray(costs, dtype=float)[-window:]
    if d.size == 0:
        return float("nan")
    total = float(c.sum())
    return float(d.sum()) / total if total > 0 else float("inf")


def choose_pair(
    interest: FloatArray, rng: np.random.Generator, fallback: FloatArray | None = None
) -> tuple[int, ...]:
    """An index of ``interest`` (any shape) drawn with probability ``∝ interest``; entries of
    ``+inf`` uniformly first; all zero: ``∝ fallback`` (same shape; default: uniformly among
    all). NaN or negative entries are 0 (unavailable). One uniform draw from ``rng``."""
    w = np.nan_to_num(np.asarray(interest, dtype=float).ravel(), nan=0.0, posinf=np.inf)
    w = np.where(w > 0, w, 0.0)
    inf = np.isinf(w)
    if np.any(inf):
        w = inf.astype(float)
    elif not w.sum() > 0:
        w = np.ones_like(w) if fallback is None else np.asarray(fallback, dtype=float).ravel()
    cum = np.cumsum(w)
    k = int(np.searchsorted(cum, rng.random() * cum[-1], side="right"))
    k = min(k, int(np.flatnonzero(w > 0)[-1]))
    return tuple(int(i) for i in np.unravel_index(k, np.shape(interest)))


def leaf_index(goals: FloatArray, low: FloatArray, high: FloatArray, space: Box) -> np.ndarray:
    """The leaf of each goal ``(E, d)`` among leaves ``low, high`` ``(L, d)``, routed as the
    region tree routes (``x <= cut`` goes left: a leaf holds ``low < x <= high``, closed at the
    task space's lower edge); goals are clipped into the task space first."""
    g = space.clip(np.atleast_2d(goals))[:, None, :]
    above = (g > low[None]) | (low[None] <= space.low[None, None, :])
    member = np.all(above & (g <= high[None]), axis=2)
    return np.asarray(np.argmax(member, axis=1), dtype=np.int64)


class SgimActs(BuiltOnSaggRiac):
    """The active learner of the module docstring."""

    name = SGIM_ACTS

    def __init__(
        self,
        *,
        motor_space: Box,
        task_space: Box,
        rest_outcome: FloatArray,
        rng: np.random.Generator,
        teachers: Mapping[str, Teacher] | None,
        params: SgimActsParams | None = None,
    ) -> None:
        if not teachers:
            raise ConfigError("teacher: sgim-acts needs named teachers (teacher.<name>.<option>)")
        self.params = params or SgimActsParams()
        self.sagg = SaggRiac(
            motor_space=motor_space,
            task_space=task_space,
            rest_outcome=rest_outcome,
            rng=rng,
            params=self.params,
        )
        self.teacher_names = [str(n) for n in teachers]
        self.teachers: list[Teacher] = list(teachers.values())
        #: ``(kind, teacher index)``; autonomous first, then per teacher mimicry (if it gives
        #: actions) and emulation
        self.strategies: list[tuple[Kind, int]] = [(Kind.AUTONOMOUS, -1)]
        for i, t in enumerate(self.teachers):
            if t.gives_actions:
                self.strategies.append((Kind.MIMICRY, i))
            self.strategies.append((Kind.EMULATION, i))
        #: the first strategy of each strategy's kind: with ``teacher_choice = "answers"`` the
        #: interest is that of the kind (episodes of all its teachers pooled), held by it
        self.kind_rep = np.array(
            [
                next(t for t, (k, _) in enumerate(self.strategies) if k == kind)
                for kind, _ in self.strategies
            ],
            dtype=np.int64,
        )
        n_y = task_space.dim
        # episodes, in time order
        self.ep_goal = np.zeros((0, n_y))
        self.ep_strategy = np.zeros(0, dtype=np.int64)
        self.ep_delta = np.zeros(0)
        self.ep_cost = np.zeros(0)
        self.refused = np.zeros(len(self.teachers), dtype=bool)
        self.refusals = 0
        #: every outcome shown so far, and by which teacher (``teacher_choice = "answers"``)
        self.shown_outcome = np.zeros((0, n_y))
        self.shown_teacher = np.zeros(0, dtype=np.int64)
        self._reset_episode()
        self._leaf_low = np.zeros((0, n_y))
        self._leaf_high = np.zeros((0, n_y))
        self.ep_leaf = np.zeros(0, dtype=np.int64)
        self._own = np.zeros((len(self.strategies), 0))
        self._overall = np.zeros(len(self.strategies))
        self._sync_regions(force=True)

    def strategy_label(self, s: int) -> str:
        kind, i = self.strategies[s]
        if kind == Kind.AUTONOMOUS:
            return "autonomous"
        return f"{'mimicry' if kind == Kind.MIMICRY else 'emulation'} {self.teacher_names[i]}"

    # ------------------------------------------------------------------ interest
    def _reset_episode(self) -> None:
        n_a, n_y = self.sagg.motor_space.dim, self.sagg.task_space.dim
        self.cur_goal = np.full(n_y, np.nan)
        self.cur_strategy = -1
        self.cur_mode = int(GoalMode.NONE)
        self.cur_probe = np.full(n_y, np.nan)  #: where the episode's progress is measured
        self.cur_before = 0.0
        self.cur_after = 0.0
        self.cur_movements = 0
        self.cur_demo = False
        self.pending = np.zeros((0, n_a))  #: mimicry actions not yet proposed
        self.emulations = 0  #: emulation movements not yet proposed
        self.autonomous = 0  #: autonomous movements not yet proposed
        self.target = np.full(n_y, np.nan)  #: the shown outcome emulation aims at
        self.undelivered: list[Demonstration] = []

    def _sync_regions(self, force: bool = False) -> bool:
        """Regions = the tree's leaves; on a split every episode is routed again and every
        interest recomputed. Returns whether that happened."""
        leaves = self.sagg.interest.leaves()
        if not force and len(leaves) == self._leaf_low.shape[0]:
            return False
        space = self.sagg.task_space
        self._leaf_low = np.array([r.box.low for r in leaves]).reshape(len(leaves), space.dim)
        self._leaf_high = np.array([r.box.high for r in leaves]).reshape(len(leaves), space.dim)
        self.ep_leaf = leaf_index(self.ep_goal, self._leaf_low, self._leaf_high, space)
        n_s = len(self.strategies)
        self._own = np.full((n_s, len(leaves)), np.nan)
        self._overall = np.full(n_s, np.nan)
        w = self.params.window
        for leaf in np.unique(self.ep_leaf):
            self._own[:, int(leaf)] = self._leaf_interests(int(leaf))
        keys = self._ep_keys()
        for st in range(n_s):
            mine = keys == st
            self._overall[st] = strategy_interest(self.ep_delta[mine], self.ep_cost[mine], w)
        return True

    def _ep_keys(self) -> np.ndarray:
        """Whose interest each episode counts for: its strategy, or its kind's representative
        (``teacher_choice = "answers"``)."""
        if self.params.teacher_choice == "answers":
            return np.asarray(self.kind_rep[self.ep_strategy], dtype=np.int64)
        return self.ep_strategy

    def _leaf_interests(self, leaf: int) -> FloatArray:
        """``I(s, R)`` of every strategy in leaf ``R`` (NaN: no episode in its window)."""
        w = self.params.window
        here = np.flatnonzero(self.ep_leaf == leaf)
        if self.params.window_of == "region":
            here = here[-w:]
        out = np.full(len(self.strategies), np.nan)
        keys = self._ep_keys()
        for st in np.unique(keys[here]):
            mine = here[keys[here] == st]
            out[int(st)] = strategy_interest(self.ep_delta[mine], self.ep_cost[mine], w)
        return out

    def interests(self) -> FloatArray:
        """``I(s, R)``, shape ``(strategies, leaves)`` (module docstring); unavailable
        strategies 0."""
        fallback = np.where(np.isnan(self._overall), np.inf, 0.0)
        out = np.where(np.isnan(self._own), fallback[:, None], self._own)
        out[self._available() == 0.0] = 0.0
        return np.asarray(out, dtype=float)

    def expected_cost(self, s: int) -> float:
        """``c̄(s)``: movements of an episode of ``s`` times ``movement_cost``, plus the teacher's
        cost for a social strategy."""
        kind, i = self.strategies[s]
        p = self.params
        if kind == Kind.AUTONOMOUS:
            return p.imitations * p.movement_cost
        return p.imitations * p.movement_cost + self.teachers[i].cost

    def random_weights(self, goal: FloatArray | None = None) -> FloatArray:
        """Random choice of a strategy: ``∝ 1 / c̄(s)`` over the available ones (each strategy
        gets the same expected share of the cost spent at random). With ``teacher_choice =
        "answers"`` and a goal, a kind's ``c̄`` is that of the teacher the answers would ask about
        it (not of the kind's first teacher, which may cost otherwise or have refused)."""
        n_s = len(self.strategies)
        asked: list[int] = list(range(n_s))
        if self.params.teacher_choice == "answers" and goal is not None:
            asked = [self.answering_teacher(s, goal) for s in range(n_s)]
        w = np.array([1.0 / self.expected_cost(t) for t in asked])
        return np.asarray(w * self._available(), dtype=float)

    def record_episode(self, goal: FloatArray, strategy: int, delta: float, cost: float) -> None:
        """Add one finished episode and update the interests (also used by tests)."""
        g = np.asarray(goal, dtype=float).reshape(1, -1)
        s = int(strategy)
        self.ep_goal = np.concatenate([self.ep_goal, g])
        self.ep_strategy = np.concatenate([self.ep_strategy, [s]])
        self.ep_delta = np.concatenate([self.ep_delta, [float(delta)]])
        self.ep_cost = np.concatenate([self.ep_cost, [float(cost)]])
        if self._sync_regions():
            return
        leaf = leaf_index(g, self._leaf_low, self._leaf_high, self.sagg.task_space)
        self.ep_leaf = np.concatenate([self.ep_leaf, leaf])
        w = self.params.window
        keys = self._ep_keys()
        key = int(keys[-1])
        mine = np.flatnonzero(keys == key)
        self._overall[key] = strategy_interest(self.ep_delta[mine], self.ep_cost[mine], w)
        self._own[:, leaf[0]] = self._leaf_interests(int(leaf[0]))

    def _competence_now(self, goal: FloatArray) -> float:
        """``γ_M(g)``: competence of the outcome in memory nearest to ``g``."""
        rest = self.sagg.rest_outcome
        if len(self.memory) == 0:
            y_c = rest
        else:
            _, idx = self.memory.nearest_outcomes(goal, 1)
            y_c = self.memory.outcomes[int(np.asarray(idx).reshape(-1)[0])]
        return float(competence(goal, y_c, rest, eps_sim=self.params.eps_sim))

    # ------------------------------------------------------------------ ask / tell
    def _available(self) -> FloatArray:
        """1 for each strategy that can be used, 0 for those of a teacher that refused; with
        ``teacher_choice = "answers"`` a kind is chosen through its representative (available
        while any teacher of the kind is), the other strategies not at all."""
        ok = np.array(
            [0.0 if k != Kind.AUTONOMOUS and self.refused[i] else 1.0 for k, i in self.strategies]
        )
        if self.params.teacher_choice != "answers":
            return ok
        rep = np.zeros_like(ok)
        np.maximum.at(rep, self.kind_rep, ok)
        return rep

    def _random_goal_strategy(self, goal: FloatArray, interest: FloatArray) -> int:
        """The strategy of a random goal: ``∝ 1/c̄(s)``, or ``∝ I(s, R(g))`` (``interest``)."""
        if self.params.random_strategy == "interest":
            space = self.sagg.task_space
            leaf = int(leaf_index(goal, self._leaf_low, self._leaf_high, space)[0])
            here = interest[:, leaf]
            if np.nan_to_num(here, posinf=1.0).max() > 0:
                return choose_pair(here, self.rng)[0]
        return choose_pair(self.random_weights(goal), self.rng)[0]

    def answering_teacher(self, s: int, goal: FloatArray) -> int:
        """The strategy of ``s``'s kind whose teacher's shown outcomes come nearest to ``goal``
        (``teacher_choice = "answers"``): ``argmin_j min_{y in S_j} D(goal, y)`` over the
        available teachers offering that kind, a teacher with nothing shown yet first, ties by
        table order. Autonomous: ``s`` itself."""
        kind, _ = self.strategies[s]
        if kind == Kind.AUTONOMOUS:
            return s
        best, best_gap = s, np.inf
        for t, (k, j) in enumerate(self.strategies):
            if k != kind or self.refused[j]:
                continue
            mine = self.shown_outcome[self.shown_teacher == j]
            gap = -np.inf if len(mine) == 0 else float(np.min(np.sum((mine - goal) ** 2, 1)))
            if gap < best_gap:
                best, best_gap = t, gap
        return best

    def _choose(self) -> tuple[int, FloatArray, GoalMode]:
        s, goal, mode = self._choose_by_interest()
        if self.params.teacher_choice == "answers":
            s = self.answering_teacher(s, goal)
        return s, goal, mode

    def _choose_by_interest(self) -> tuple[int, FloatArray, GoalMode]:
        rng, space = self.rng, self.sagg.task_space
        interest = self.interests()
        if self.params.choice == "region":
            goal, mode = self.sagg.interest.sample(rng)
            if mode == GoalMode.RANDOM:
                return self._random_goal_strategy(goal, interest), goal, mode
            leaf = int(leaf_index(goal, self._leaf_low, self._leaf_high, space)[0])
            here = np.nan_to_num(interest[:, leaf], nan=0.0, posinf=np.inf)
            if not np.any(here > 0):
                return 0, goal, mode  # nothing known here: the learner's own means
            (s,) = choose_pair(here, rng)
            return s, goal, mode
        p_random = self.sagg.params.interest.mode_probabilities[1]
        if rng.random() < p_random:
            goal = rng.uniform(space.low, space.high)
            return self._random_goal_strategy(goal, interest), goal, GoalMode.RANDOM
        available = np.broadcast_to(self._available()[:, None], interest.shape)
        s, leaf = choose_pair(interest, rng, fallback=available)
        goal = rng.uniform(self._leaf_low[leaf], self._leaf_high[leaf])
        return s, goal, GoalMode.INTEREST

    def _start_episode(self) -> None:
        while True:
            s, goal, mode = self._choose()
            kind, i = self.strategies[s]
            demo = None
            if kind != Kind.AUTONOMOUS:
                demo = self.teachers[i].request(goal, self.memory)
                if demo is None:  # out of budget: a refusal, and no more requests to it
                    self.refused[i] = True
                    self.refusals += 1
                    continue
            break
        self.cur_goal, self.cur_strategy, self.cur_mode = goal, s, int(mode)
        self.cur_probe = goal.copy()
        if demo is not None and self.params.progress_at == "shown":
            self.cur_probe = np.asarray(demo.outcome, dtype=float).copy()
        self.cur_before = self.cur_after = self._competence_now(self.cur_probe)
        self.cur_movements, self.cur_demo = 0, demo is not None
        if demo is None:
            self.autonomous = self.params.imitations
            return
        d = Demonstration(
            None if demo.action is None else np.asarray(demo.action, dtype=float),
            np.asarray(demo.outcome, dtype=float),
            source=int(demo.source),
            teacher=i,
            request=goal.copy(),
        )
        self.undelivered.append(d)
        self.shown_outcome = np.concatenate([self.shown_outcome, d.outcome[None, :]])
        self.shown_teacher = np.concatenate([self.shown_teacher, [i]])
        k = self.params.imitations
        if kind == Kind.MIMICRY:
            assert d.action is not None
            if self.params.remember_demonstrations:
                self.memory.add(d.action[None, :], d.outcome[None, :])
                if self.params.progress_at == "goal":
                    self.cur_after = max(self.cur_after, self._competence_now(goal))
            block = np.repeat(d.action[None, :], k, axis=0)
            self.pending = imitation_variations(
                block, self.params.epsilon, self.sagg.motor_space, self.rng
            )
        else:
            self.emulations, self.target = k, d.outcome.copy()

    def ask(self, n_max: int = 1) -> Proposal:
        if self.cur_strategy < 0:
            self._start_episode()
        g = self.cur_goal
        if len(self.pending):
            b = min(max(1, n_max), len(self.pending))
            actions, self.pending = self.pending[:b], self.pending[b:]
            strategy = Strategy.IMITATE
        elif self.emulations:
            action, _ = self.sagg.reach(self.target)
            actions, b, strategy = action[None, :], 1, Strategy.EMULATE
            self.emulations -= 1
        else:
            action, strategy = self.sagg.reach(g)
            actions, b = action[None, :], 1
            self.autonomous -= 1
        demos, self.undelivered = tuple(self.undelivered), []
        return Proposal(
            actions=actions,
            goals=np.repeat(g[None, :], b, axis=0),
            strategy=codes(strategy, b),
            goal_mode=codes(self.cur_mode, b),
            demonstrations=demos,
        )

    def tell(self, proposal: Proposal, outcomes: Outcomes) -> FloatArray:
        gamma = self.sagg.tell(proposal, outcomes)
        ok = outcomes.ok
        if np.any(ok):
            at_probe = gamma[ok]  # the movements' competences at the episode's goal
            if not np.array_equal(self.cur_probe, self.cur_goal):  # progress_at = shown
                reached = np.asarray(outcomes.outcomes, dtype=float)[ok]
                at_probe = competence(
                    np.broadcast_to(self.cur_probe, reached.shape),
                    reached,
                    self.sagg.rest_outcome,
                    eps_sim=self.params.eps_sim,
                )
            self.cur_after = max(self.cur_after, float(np.max(at_probe)))
        self.cur_movements += len(proposal)
        if not len(self.pending) and not self.emulations and not self.autonomous:
            kind, i = self.strategies[self.cur_strategy]
            cost = self.cur_movements * self.params.movement_cost
            if self.cur_demo:
                cost += self.teachers[i].cost
            self.record_episode(
                self.cur_goal, self.cur_strategy, self.cur_after - self.cur_before, cost
            )
            self._reset_episode()
        return gamma

    # ------------------------------------------------------------------ state
    def summary(self) -> dict[str, Any]:
        """For ``result.json``: the teachers' names (index ``i`` is the trace's
        ``demo_teacher = i``) and the indices of those that refused a request because their
        budget was spent; each refuses once and is not asked again."""
        return {
            "teachers": list(self.teacher_names),
            "refused_teachers": np.flatnonzero(self.refused).tolist(),
        }

    def state(self) -> dict[str, Any]:
        n_a, n_y = self.sagg.motor_space.dim, self.sagg.task_space.dim
        und = self.undelivered
        return {
            "version": STATE_VERSION,
            "sagg": self.sagg.state(),
            "teachers": {str(i): t.state() for i, t in enumerate(self.teachers)},
            "ep_goal": self.ep_goal.copy(),
            "ep_strategy": self.ep_strategy.copy(),
            "ep_delta": self.ep_delta.copy(),
            "ep_cost": self.ep_cost.copy(),
            "refused": self.refused.copy(),
            "refusals": self.refusals,
            "shown_outcome": self.shown_outcome.copy(),
            "shown_teacher": self.shown_teacher.copy(),
            "episode": {
                "goal": self.cur_goal.tolist(),
                "probe": self.cur_probe.tolist(),
                "strategy": self.cur_strategy,
                "mode": self.cur_mode,
                "before": self.cur_before,
                "after": self.cur_after,
                "movements": self.cur_movements,
                "demo": self.cur_demo,
                "emulations": self.emulations,
                "autonomous": self.autonomous,
                "target": self.target.tolist(),
            },
            "pending": self.pending.copy(),
            "undelivered_actions": np.array(
                [np.full(n_a, np.nan) if d.action is None else d.action for d in und]
            ).reshape(len(und), n_a),
            "undelivered_outcomes": np.array([d.outcome for d in und]).reshape(len(und), n_y),
            "undelivered_info": np.array(
                [[d.source, d.teacher] for d in und], dtype=np.int64
            ).reshape(len(und), 2),
            "undelivered_request": np.array(
                [np.full(n_y, np.nan) if d.request is None else d.request for d in und]
            ).reshape(len(und), n_y),
        }

    def load_state(self, state: dict[str, Any]) -> None:
        version = state.get("version")
        if version not in (1, 2, STATE_VERSION):  # 1: before ``progress_at`` (probe = goal);
            raise ValueError(  # 2: before the shown outcomes of ``teacher_choice``
                f"sgim-acts state version must be 1, 2 or {STATE_VERSION}, got {version!r}"
            )
        self.sagg.load_state(state["sagg"])
        for i, t in enumerate(self.teachers):
            t.load_state(state["teachers"][str(i)])
        n_a, n_y = self.sagg.motor_space.dim, self.sagg.task_space.dim
        self.ep_goal = np.asarray(state["ep_goal"], dtype=float).reshape(-1, n_y)
        self.ep_strategy = np.asarray(state["ep_strategy"], dtype=np.int64).reshape(-1)
        self.ep_delta = np.asarray(state["ep_delta"], dtype=float).reshape(-1)
        self.ep_cost = np.asarray(state["ep_cost"], dtype=float).reshape(-1)
        self.refused = np.asarray(state["refused"], dtype=bool).reshape(len(self.teachers))
        self.refusals = int(state["refusals"])
        # versions 1-2 (before ``teacher_choice``) kept no shown outcomes: none is then known
        self.shown_outcome = np.asarray(state.get("shown_outcome", np.zeros((0, n_y))), dtype=float)
        self.shown_outcome = self.shown_outcome.reshape(-1, n_y)
        self.shown_teacher = np.asarray(
            state.get("shown_teacher", np.zeros(0)), dtype=np.int64
        ).reshape(-1)
        e = state["episode"]
        self.cur_goal = np.asarray(e["goal"], dtype=float)
        self.cur_probe = np.asarray(e["probe"] if version != 1 else e["goal"], dtype=float)
        self.cur_strategy, self.cur_mode = int(e["strategy"]), int(e["mode"])
        self.cur_before, self.cur_after = float(e["before"]), float(e["after"])
        self.cur_movements, self.cur_demo = int(e["movements"]), bool(e["demo"])
        self.emulations, self.autonomous = int(e["emulations"]), int(e["autonomous"])
        self.target = np.asarray(e["target"], dtype=float)
        self.pending = np.asarray(state["pending"], dtype=float).reshape(-1, n_a)
        ua = np.asarray(state["undelivered_actions"], dtype=float).reshape(-1, n_a)
        uy = np.asarray(state["undelivered_outcomes"], dtype=float).reshape(-1, n_y)
        ui = np.asarray(state["undelivered_info"], dtype=np.int64).reshape(-1, 2)
        ur = np.asarray(state["undelivered_request"], dtype=float).reshape(-1, n_y)
        self.undelivered = [
            Demonstration(
                None if np.isnan(ua[k]).all() else ua[k].copy(),
                uy[k].copy(),
                source=int(ui[k, 0]),
                teacher=int(ui[k, 1]),
                request=None if np.isnan(ur[k]).all() else ur[k].copy(),
            )
            for k in range(len(ui))
        ]
        self._sync_regions(force=True)


def _sgim_acts(ctx: LearnerContext, params: dict[str, Any]) -> Learner:
    p = build_dataclass(SgimActsParams, params, "learner_params")
    return SgimActs(
        motor_space=ctx.motor_space,
        task_space=ctx.task_space,
        rest_outcome=ctx.rest_outcome,
        rng=ctx.rng,
        teachers=ctx.named_teachers(),
        params=p,
    )


#: learner name -> factory (``sgim.learners.registry``)
FACTORIES: dict[str, LearnerFactory] = {SGIM_ACTS: _sgim_acts}
