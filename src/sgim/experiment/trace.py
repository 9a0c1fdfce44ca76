"""The per-movement record of a run (``trace.npz``): actions, outcomes, goals, competences,
strategies, goal modes, statuses and the demonstrations received."""

from __future__ import annotations

import numpy as np

from sgim.envs import Status
from sgim.learners.base import Proposal
from sgim.spaces import FloatArray

#: arrays of ``trace.npz`` with one row per movement
MOVEMENT_ARRAYS = ("actions", "outcomes", "goals", "competence", "strategy", "goal_mode", "status")


class Trace:
    """Per-movement records, appended batch by batch."""

    def __init__(self, n_a: int, n_y: int) -> None:
        self.n_a, self.n_y = n_a, n_y
        self.parts: dict[str, list[np.ndarray]] = {k: [] for k in self.empty()}

    def empty(self) -> dict[str, np.ndarray]:
        n_a, n_y = self.n_a, self.n_y
        return {
            "actions": np.zeros((0, n_a)),
            "outcomes": np.zeros((0, n_y)),
            "goals": np.zeros((0, n_y)),
            "competence": np.zeros(0),
            "strategy": np.zeros(0, dtype=np.int8),
            "goal_mode": np.zeros(0, dtype=np.int8),
            "status": np.zeros(0, dtype=np.int8),
            "demo_movement": np.zeros(0, dtype=np.int64),
            "demo_actions": np.zeros((0, n_a)),
            "demo_outcomes": np.zeros((0, n_y)),
            "demo_source": np.zeros(0, dtype=np.int64),
            "demo_teacher": np.zeros(0, dtype=np.int64),
            "demo_request": np.zeros((0, n_y)),
        }

    def append(
        self,
        movement: int,
        proposal: Proposal,
        outcomes: FloatArray,
        status: np.ndarray,
        competence: FloatArray,
    ) -> None:
        p = self.parts
        p["actions"].append(proposal.actions)
        p["outcomes"].append(outcomes)
        p["goals"].append(proposal.goals)
        p["competence"].append(np.asarray(competence, dtype=float))
        p["strategy"].append(proposal.strategy)
        p["goal_mode"].append(proposal.goal_mode)
        p["status"].append(np.asarray(status, dtype=np.int8))
        for demo in proposal.demonstrations:
            p["demo_movement"].append(np.array([movement], dtype=np.int64))
            no_action = np.full((1, self.n_a), np.nan)  # an outcome-only demonstration
            p["demo_actions"].append(no_action if demo.action is None else demo.action[None, :])
            p["demo_outcomes"].append(demo.outcome[None, :])
            p["demo_source"].append(np.array([demo.source], dtype=np.int64))
            p["demo_teacher"].append(np.array([demo.teacher], dtype=np.int64))
            request = np.full(self.n_y, np.nan) if demo.request is None else demo.request
            p["demo_request"].append(np.asarray(request, dtype=float)[None, :])

    def arrays(self) -> dict[str, np.ndarray]:
        """The whole trace; the parts are compacted into one array each (a long run appends
        millions of one-row arrays, whose per-object overhead would dominate its memory)."""
        empty = self.empty()
        whole = {
            k: np.concatenate([empty[k], *v]).astype(empty[k].dtype) for k, v in self.parts.items()
        }
        self.parts = {k: [v] for k, v in whole.items()}
        return {k: v.copy() for k, v in whole.items()}

    def own_outcomes(self) -> FloatArray:
        """Outcomes of the movements whose status is OK (demonstrations are not movements)."""
        if not self.parts["outcomes"]:
            return np.zeros((0, self.n_y))
        for k in ("outcomes", "status"):
            if len(self.parts[k]) > 1:
                self.parts[k] = [np.concatenate(self.parts[k])]
        outcomes, status = self.parts["outcomes"][0], self.parts["status"][0]
        return outcomes[status == Status.OK]

    def load(self, arrays: dict[str, np.ndarray]) -> None:
        self.parts = {k: [np.asarray(arrays[k])] for k in self.empty()}
