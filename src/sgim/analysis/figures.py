"""The data of the report's figures F1-F5 (paper §5.4-5.5, algorithms §8) from saved runs, and
the figures themselves (``sgim.analysis.plots`` draws them)."""

from __future__ import annotations

import base64
import io
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from sgim.analysis import plots
from sgim.analysis.claims import (
    ACTIVE,
)
from sgim.analysis.measures import (
    in_boxes,
    in_reachable,
    self_generated_goals,
    specialist_regions,
)
from sgim.analysis.summary import ordered_learners
from sgim.sets.data import BenchmarkSet, TeachingSet
from sgim.sweep.records import (
    RunRecord,
    group_runs,
)
from sgim.types import RANDOM, SAGG_RIAC, SGIM_D

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def f1_data(runs: Sequence[RunRecord]) -> dict[str, np.ndarray]:
    """F1: the outcomes of the first run (lowest seed index) of random, SAGG-RIAC and SGIM-D in
    the small task space (the large one if there is no small run)."""
    groups = group_runs(runs)
    out = {}
    for learner in (RANDOM, SAGG_RIAC, SGIM_D):
        rs = groups.get((learner, "small")) or groups.get((learner, "large")) or []
        if rs:
            out[learner] = np.asarray(min(rs, key=lambda r: r.seed_index).trace["outcomes"])
    return out


def f2_data(runs: Sequence[RunRecord]) -> dict[str, dict[str, tuple[np.ndarray, np.ndarray]]]:
    """F2: per task space, per learner, ``(movements, errors (n_runs, T))`` of complete runs."""
    groups = group_runs(runs)
    panels: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
    for space in ("small", "large"):
        curves = {}
        for learner in ordered_learners([lr for lr, ts in groups if ts == space]):
            rs = groups[(learner, space)]
            t = min(len(r.evaluations["movement"]) for r in rs)
            movements = rs[0].evaluations["movement"][:t]
            curves[learner] = (movements, np.stack([r.evaluations["mean_error"][:t] for r in rs]))
        if curves:
            panels[space] = curves
    return panels


def f3_data(
    runs: Sequence[RunRecord], benchmark: BenchmarkSet, max_runs: int = 5
) -> tuple[dict[str, list[np.ndarray]], dict[str, list[float]]]:
    """F3: self-generated goals of up to ``max_runs`` large-space runs of SAGG-RIAC and SGIM-D,
    and per run the share of those goals outside the reachable space (occupied cells)."""
    groups = group_runs(runs)
    goals: dict[str, list[np.ndarray]] = {}
    outside: dict[str, list[float]] = {}
    for learner in (SAGG_RIAC, SGIM_D):
        rs = sorted(groups.get((learner, "large"), []), key=lambda r: r.seed_index)[:max_runs]
        if rs:
            goals[learner] = [self_generated_goals(r.trace) for r in rs]
            outside[learner] = [
                float(1 - in_reachable(g, benchmark).mean()) if len(g) else math.nan
                for g in goals[learner]
            ]
    return goals, outside


F5_BIN = 500


def movement_strategies(run: RunRecord) -> tuple[np.ndarray, list[str]]:
    """Per movement of an active run, the index of its strategy in the returned labels:
    ``autonomous`` (explore/exploit), ``mimicry <teacher>``, ``emulation <teacher>``; the teacher
    of a movement is that of the latest demonstration before it."""
    from sgim.learners.base import Strategy

    t = run.trace
    names = list(run.config.get("teacher") or {})
    labels = ["autonomous"] + [f"{k} {n}" for n in names for k in ("mimicry", "emulation")]
    code = np.asarray(t["strategy"])
    dm = np.asarray(t["demo_movement"])
    dt = np.asarray(t["demo_teacher"])
    m = np.arange(len(code))
    last = np.searchsorted(dm, m, side="right") - 1
    teacher = np.where(last >= 0, dt[np.maximum(last, 0)] if len(dt) else -1, -1)
    out = np.zeros(len(code), dtype=np.int64)
    for kind, value in ((0, Strategy.IMITATE), (1, Strategy.EMULATE)):
        sel = (code == value) & (teacher >= 0)
        out[sel] = 1 + 2 * teacher[sel] + kind
    return out, labels


def f5_data(
    runs: Sequence[RunRecord],
) -> dict[str, Any] | None:
    """F5: for the active learner (small task space if any, else large), per specialist region
    the share of movements of each strategy per bin of ``F5_BIN`` movements (mean over runs); and
    per teaching condition the error curves and the cumulative demonstrations at each evaluation.
    """
    groups = group_runs(runs)
    space = "small" if groups.get((ACTIVE, "small")) else "large"
    acts = groups.get((ACTIVE, space))
    if not acts:
        return None
    regions = specialist_regions(acts[0])
    n = min(len(r.trace["strategy"]) for r in acts)
    edges = np.arange(0, n + F5_BIN, F5_BIN)
    edges[-1] = min(edges[-1], n)
    shares: dict[str, dict[str, np.ndarray]] = {}
    labels: list[str] = []
    for _, name, boxes in regions:
        per_run = []
        for r in acts:
            idx, labels = movement_strategies(r)
            inside = in_boxes(np.asarray(r.trace["goals"], dtype=float)[:n], boxes)
            counts = np.zeros((len(labels), len(edges) - 1))
            for b in range(len(edges) - 1):
                sel = inside[edges[b] : edges[b + 1]]
                ids = idx[edges[b] : edges[b + 1]][sel]
                if len(ids):
                    counts[:, b] = np.bincount(ids, minlength=len(labels)) / len(ids)
            per_run.append(counts)
        mean = np.mean(per_run, axis=0)
        # strategies never used (e.g. mimicry of an outcome-only teacher) are left out
        shares[name] = {k: mean[j] for j, k in enumerate(labels) if j == 0 or mean[j].any()}
    curves: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
    for (label, ts), rs in sorted(groups.items()):
        if ts != space or not (label == ACTIVE or rs[0].learner in (SGIM_D, SAGG_RIAC)):
            continue
        t = min(len(r.evaluations["movement"]) for r in rs)
        mv = rs[0].evaluations["movement"][:t]
        err = np.stack([r.evaluations["mean_error"][:t] for r in rs])
        demos = np.stack(
            [np.searchsorted(np.asarray(r.trace["demo_movement"]), mv, side="right") for r in rs]
        )
        curves[label] = (mv, err, demos.astype(float))
    return {"space": space, "edges": edges, "shares": shares, "curves": curves}


def make_figures(
    runs: Sequence[RunRecord], benchmark: BenchmarkSet, teaching: TeachingSet | None
) -> dict[str, Figure]:
    """F1-F5 of complete runs; a figure whose data is missing is left out."""
    runs = [r for r in runs if r.complete]
    figs: dict[str, Figure] = {}
    box = plots.zoom_box(benchmark)
    f1 = f1_data(runs)
    if f1:
        n = min(len(y) for y in f1.values())
        slices = sorted({max(1, round(n * q)) for q in (0.25, 0.5, 0.75, 1.0)})
        figs["F1"] = plots.plot_outcome_histograms(f1, slices=slices, box=box)
    f2 = f2_data(runs)
    if f2:
        figs["F2"] = plots.plot_error_figure(f2)
    goals, outside = f3_data(runs, benchmark)
    if goals:
        figs["F3"] = plots.plot_goal_histograms(goals, box=box, outside=outside)
    f5 = f5_data(runs)
    if f5 is not None:
        figs["F5"] = plots.plot_active_figure(f5)
    reach = [np.asarray(r.trace["outcomes"]) for r in runs if r.learner == RANDOM]
    from matplotlib.figure import Figure

    figs["F4"] = Figure(figsize=(6.5, 4.8), layout="constrained")
    plots.plot_sets_map(
        benchmark,
        teaching,
        reachable=np.concatenate(reach) if reach else None,
        ax=figs["F4"].subplots(),
    )
    return figs


def png_base64(fig: Figure, dpi: int = 100) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode("ascii")
