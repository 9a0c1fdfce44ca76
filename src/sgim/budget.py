"""Where a run's movement budget went: the share of movements per strategy, and exact replays.

``shares(strategy)`` counts each ``sgim.types.Strategy`` code among a run's movements.
A movement is an *exact replay* when its action equals, bit for bit, the action of an earlier
movement or of a demonstration received before it: the learner then spent a movement to learn
nothing new about its body (the degeneracy of the paper's low level read literally, where
exploitation interpolates over copies of one action). ``replay_share`` is their share among the
goal-directed movements that used the inverse model (``EXPLOIT`` and ``LOCAL``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from sgim.types import STRATEGY_NAMES, Strategy

__all__ = ["budget", "exact_replays", "replay_share", "shares"]


def shares(strategy: NDArray[np.integer]) -> dict[str, float]:
    """``{strategy name: share of movements}`` over every ``Strategy`` (0 for unused ones)."""
    s = np.asarray(strategy)
    n = max(len(s), 1)
    return {name: float(np.sum(s == code)) / n for code, name in STRATEGY_NAMES.items()}


def exact_replays(
    actions: NDArray[np.floating],
    demo_actions: NDArray[np.floating] | None = None,
    demo_movement: NDArray[np.integer] | None = None,
) -> NDArray[np.bool_]:
    """Per movement: does its action repeat, bit for bit, an earlier movement's action or a
    demonstration received at or before its movement index?"""
    a = np.ascontiguousarray(np.asarray(actions, dtype=float))
    n = len(a)
    if demo_actions is None or len(demo_actions) == 0:
        rows, when = a, np.arange(n)
    else:
        d = np.ascontiguousarray(np.asarray(demo_actions, dtype=float))
        # a demonstration given before movement m is known at m: order it just before m
        rows = np.concatenate([d, a])
        when = np.concatenate([np.asarray(demo_movement, dtype=float) - 0.5, np.arange(n)])
    keys = rows.view(np.dtype((np.void, rows.dtype.itemsize * rows.shape[1]))).ravel()
    order = np.lexsort((when, keys))  # by action, then by time
    first_time = np.empty(len(rows))
    sk = keys[order]
    starts = np.r_[True, sk[1:] != sk[:-1]]
    group = np.cumsum(starts) - 1
    first_time[order] = when[order][starts][group]
    own = when[-n:] if n else when[:0]
    return first_time[-n:] < own if n else np.zeros(0, dtype=bool)


def replay_share(strategy: NDArray[np.integer], replays: NDArray[np.bool_]) -> float:
    """Share of exact replays among the ``EXPLOIT`` and ``LOCAL`` movements (0 if none)."""
    s = np.asarray(strategy)
    used = (s == Strategy.EXPLOIT) | (s == Strategy.LOCAL)
    return float(replays[used].mean()) if np.any(used) else 0.0


def budget(trace: dict[str, NDArray[np.generic]]) -> dict[str, float]:
    """Strategy shares and ``exact_replays`` (share among inverse-model movements) of a trace
    (the arrays of ``trace.npz``)."""
    rep = exact_replays(
        trace["actions"],  # type: ignore[arg-type]
        trace.get("demo_actions"),  # type: ignore[arg-type]
        trace.get("demo_movement"),  # type: ignore[arg-type]
    )
    out = shares(trace["strategy"])  # type: ignore[arg-type]
    out["exact_replays"] = replay_share(trace["strategy"], rep)  # type: ignore[arg-type]
    return out
