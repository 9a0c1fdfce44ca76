"""Figures F1-F4 of the paper (algorithms §8), each a function of saved data.

Every function takes arrays (never run directories), draws on the ``ax``/``fig`` it is given or
on a new ``matplotlib.figure.Figure`` (no pyplot: no global state, no GUI backend), and returns
what it drew on. The numbers behind a figure come from a separate pure function
(``cumulative_histograms``, ``error_band``, ``goal_histograms``) so that tests check the data,
not pixels; :mod:`sgim.analysis.report` gathers the data from a sweep.

- F1 (paper Fig. 3): histograms of explored outcomes, cumulative over time; one row per
  algorithm (random, SAGG-RIAC, SGIM-D), one column per time slice.
- F2 (paper Fig. 4): mean benchmark error vs movements, mean and 95% t-interval over seeds,
  one panel for the small and one for the large task space.
- F3 (paper Fig. 5): histograms of self-generated goals in the large task space, SAGG-RIAC vs
  SGIM-D, one panel per run, zoomed on the reachable space.
- F4 (paper Fig. 2): the benchmark and teaching sets (``sgim.analysis.plots_sets.plot_sets``).
- F5 (beyond the paper): the active learner's share of each strategy and teacher over time per
  specialist region, and error curves with the demonstrations used on a second axis.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from sgim.analysis.plots_sets import plot_sets
from sgim.analysis.statistics import mean_ci
from sgim.sets.data import BenchmarkSet, TeachingSet
from sgim.spaces import Box, FloatArray
from sgim.types import DEMOS_ONLY, GOAL_RANDOM, RANDOM, SAGG_RIAC, SGIM_ACTS, SGIM_D

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: display names and colours of the learners
LABELS = {
    RANDOM: "random",
    GOAL_RANDOM: "random goals",
    SAGG_RIAC: "SAGG-RIAC",
    SGIM_D: "SGIM-D",
    DEMOS_ONLY: "demonstrations only",
    SGIM_ACTS: "SGIM-ACTS",
    "sgim-d-A": "SGIM-D (specialist A)",
    "sgim-d-B": "SGIM-D (specialist B, noisy)",
}
COLOURS = {
    RANDOM: "tab:gray",
    GOAL_RANDOM: "tab:orange",
    SAGG_RIAC: "tab:blue",
    SGIM_D: "tab:red",
    DEMOS_ONLY: "tab:green",
    SGIM_ACTS: "tab:purple",
    "sgim-d-A": "tab:olive",
    "sgim-d-B": "tab:brown",
}


def _new_figure(width: float, height: float) -> Figure:
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def _grid_axes(fig: Figure, rows: int, cols: int) -> NDArray[np.object_]:
    axes = fig.subplots(rows, cols, squeeze=False, sharex=True, sharey=True)
    return np.asarray(axes, dtype=object)


def label(learner: str) -> str:
    return LABELS.get(learner, learner)


def _bins(box: Box, bins: tuple[int, int]) -> tuple[FloatArray, FloatArray]:
    return (
        np.linspace(box.low[0], box.high[0], bins[0] + 1),
        np.linspace(box.low[1], box.high[1], bins[1] + 1),
    )


def histogram2d(points: FloatArray, box: Box, bins: tuple[int, int]) -> NDArray[np.int64]:
    """Counts of ``(N, 2)`` points in a ``bins`` grid over ``box`` (points outside dropped)."""
    ex, ey = _bins(box, bins)
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    h, _, _ = np.histogram2d(p[:, 0], p[:, 1], bins=(ex, ey))
    return h.astype(np.int64)


def cumulative_histograms(
    outcomes: FloatArray, slices: Sequence[int], box: Box, bins: tuple[int, int]
) -> NDArray[np.int64]:
    """F1's data: ``H[s]`` = histogram of the first ``slices[s]`` outcomes, ``(S, bx, by)``."""
    y = np.asarray(outcomes, dtype=float)
    return np.stack([histogram2d(y[: int(n)], box, bins) for n in slices])


def _draw_hist(ax: Axes, h: NDArray[np.int64], box: Box, bins: tuple[int, int]) -> None:
    from matplotlib.colors import LogNorm

    ex, ey = _bins(box, bins)
    masked = np.ma.masked_equal(h.T.astype(float), 0)
    vmax = max(float(h.max()), 1.0)
    ax.pcolormesh(ex, ey, masked, cmap="viridis", norm=LogNorm(vmin=1, vmax=max(vmax, 1.1)))
    ax.set_xlim(box.low[0], box.high[0])
    ax.set_ylim(box.low[1], box.high[1])
    ax.set_aspect("equal")


def plot_outcome_histograms(
    outcomes: Mapping[str, FloatArray],
    *,
    slices: Sequence[int],
    box: Box,
    bins: tuple[int, int] = (40, 40),
    fig: Figure | None = None,
) -> Figure:
    """F1: one row per learner (``outcomes[learner]`` = one run's outcomes in time order), one
    column per slice: the log-scaled histogram of the outcomes of the first ``slices[s]``
    movements. The ``QuadMesh`` of each panel holds the counts (transposed: rows are ``y^2``)."""
    names = list(outcomes)
    fig = fig or _new_figure(2.4 * len(slices) + 0.6, 2.1 * len(names) + 0.4)
    axes = _grid_axes(fig, len(names), len(slices))
    for i, name in enumerate(names):
        hs = cumulative_histograms(outcomes[name], slices, box, bins)
        for j, n in enumerate(slices):
            ax = axes[i, j]
            _draw_hist(ax, hs[j], box, bins)
            if i == 0:
                ax.set_title(f"movements 1-{int(n)}", fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{label(name)}\n$y^2$")
            if i == len(names) - 1:
                ax.set_xlabel("$y^1$")
    fig.suptitle("F1: explored outcomes, cumulative (log colour scale)")
    return fig


def error_band(
    errors: FloatArray, level: float = 0.95
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """F2's data: per column of ``(n_seeds, T)`` errors the mean and the Student-t interval
    ``mean ± t_{(1+level)/2, n-1} s / sqrt(n)`` (the interval collapses to the mean if n = 1)."""
    e = np.atleast_2d(np.asarray(errors, dtype=float))
    cols = [mean_ci(e[:, t], level) for t in range(e.shape[1])]
    mean = np.array([c[0] for c in cols])
    lo = np.array([c[1] for c in cols])
    hi = np.array([c[2] for c in cols])
    if e.shape[0] < 2:
        lo, hi = mean.copy(), mean.copy()
    return mean, lo, hi


def plot_error_curves(
    curves: Mapping[str, tuple[FloatArray, FloatArray]],
    *,
    ax: Axes | None = None,
    title: str | None = None,
) -> Axes:
    """One F2 panel: for each learner ``(movements (T,), errors (n_seeds, T))``, the mean error
    (a line, in ``curves`` order) and its 95% interval over seeds (a shaded band)."""
    if ax is None:
        ax = _new_figure(5, 3.6).subplots()
    for name, (movements, errors) in curves.items():
        mean, lo, hi = error_band(errors)
        n = np.atleast_2d(errors).shape[0]
        colour = COLOURS.get(name)
        ax.plot(movements, mean, color=colour, label=f"{label(name)} (n={n})")
        ax.fill_between(movements, lo, hi, color=colour, alpha=0.2, lw=0)
    ax.set_xlabel("movements")
    ax.set_ylabel("mean benchmark error")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    if title:
        ax.set_title(title)
    return ax


def plot_error_figure(
    panels: Mapping[str, Mapping[str, tuple[FloatArray, FloatArray]]], *, fig: Figure | None = None
) -> Figure:
    """F2: one panel per task space (``panels[space]`` as in :func:`plot_error_curves`)."""
    fig = fig or _new_figure(5.0 * len(panels), 3.8)
    axes = fig.subplots(1, len(panels), squeeze=False, sharey=True)[0]
    for ax, (space, curves) in zip(axes, panels.items(), strict=True):
        plot_error_curves(curves, ax=ax, title=f"{space} task space")
    fig.suptitle("F2: mean benchmark error, mean and 95% interval over seeds")
    return fig


def goal_histograms(
    goals: Sequence[FloatArray], box: Box, bins: tuple[int, int]
) -> NDArray[np.int64]:
    """F3's data: one histogram per run of its goals inside ``box``, shape ``(R, bx, by)``."""
    return np.stack([histogram2d(g, box, bins) for g in goals])


def plot_goal_histograms(
    goals: Mapping[str, Sequence[FloatArray]],
    *,
    box: Box,
    bins: tuple[int, int] = (30, 30),
    outside: Mapping[str, Sequence[float]] | None = None,
    fig: Figure | None = None,
) -> Figure:
    """F3: one row per learner, one panel per run: histogram of its self-generated goals in
    ``box`` (the reachable space, zoomed). ``outside[learner][k]``, if given, is the share of run
    ``k``'s goals outside the reachable space, shown in the panel title."""
    names = list(goals)
    cols = max(len(v) for v in goals.values())
    fig = fig or _new_figure(2.3 * cols + 0.6, 2.2 * len(names) + 0.4)
    axes = _grid_axes(fig, len(names), cols)
    for i, name in enumerate(names):
        runs = list(goals[name])
        hs = goal_histograms(runs, box, bins) if runs else np.zeros((0, *bins), dtype=np.int64)
        for j in range(cols):
            ax = axes[i, j]
            if j >= len(hs):
                ax.set_axis_off()
                continue
            _draw_hist(ax, hs[j], box, bins)
            t = f"run {j}"
            if outside is not None:
                t += f": {outside[name][j]:.0%} outside"
            ax.set_title(t, fontsize=8)
            if j == 0:
                ax.set_ylabel(f"{label(name)}\n$y^2$")
            if i == len(names) - 1:
                ax.set_xlabel("$y^1$")
    fig.suptitle("F3: self-generated goals, large task space\n(zoomed on the reachable space)")
    return fig


def plot_sets_map(
    benchmark: BenchmarkSet,
    teaching: TeachingSet | None = None,
    *,
    reachable: FloatArray | None = None,
    ax: Axes | None = None,
) -> Axes:
    """F4: the benchmark and teaching sets, drawn by ``sgim.analysis.plots_sets.plot_sets``."""
    if ax is None:
        ax = _new_figure(6, 4.5).subplots()
    plot_sets(benchmark, teaching, reachable, ax=ax)
    ax.set_title("F4: benchmark and teaching sets")
    return ax


def plot_active_figure(data: Mapping[str, object], *, fig: Figure | None = None) -> Figure:
    """F5 (``sgim.analysis.report.f5_data``): one stacked-share panel per specialist region
    (share of movements per strategy over time), and the error curves with the cumulative number of
    demonstrations used on a second axis (dashed)."""
    shares = dict(data["shares"])  # type: ignore[call-overload]
    curves = dict(data["curves"])  # type: ignore[call-overload]
    edges = np.asarray(data["edges"])
    n = len(shares) + 1
    fig = fig or _new_figure(4.6 * n, 3.8)
    axes = fig.subplots(1, n, squeeze=False)[0]
    mids = 0.5 * (edges[:-1] + edges[1:])
    for ax, (region, parts) in zip(axes, shares.items(), strict=False):
        names = list(parts)
        ax.stackplot(mids, *[parts[k] for k in names], labels=names, alpha=0.85)
        ax.set_ylim(0, 1)
        ax.set_xlabel("movements")
        ax.set_ylabel("share of movements")
        ax.set_title(f"goals in {region}'s region", fontsize=9)
        ax.legend(fontsize=6, loc="upper right")
    ax = axes[-1]
    twin = ax.twinx()
    for k, (name, (mv, err, demos)) in enumerate(curves.items()):
        colour = COLOURS.get(name, f"C{k}")
        mean, lo, hi = error_band(err)
        ax.plot(mv, mean, color=colour, label=f"{label(name)} (n={len(err)})")
        ax.fill_between(mv, lo, hi, color=colour, alpha=0.15, lw=0)
        if np.any(demos > 0):
            twin.plot(mv, np.mean(demos, axis=0), color=colour, ls="--", lw=1)
    ax.set_xlabel("movements")
    ax.set_ylabel("mean benchmark error")
    ax.set_yscale("log")
    twin.set_ylabel("demonstrations used (dashed)")
    ax.legend(fontsize=7)
    ax.set_title(f"error, {data['space']} task space", fontsize=9)
    fig.suptitle("F5: the active learner's strategies, and what its demonstrations bought")
    return fig


def zoom_box(benchmark: BenchmarkSet, margin: float = 0.1) -> Box:
    """The benchmark grid's box (the apparent reachable space) widened by ``margin`` per side."""
    box = benchmark.grid.box
    pad = margin * box.size
    return Box(box.low - pad, box.high + pad)


__all__ = [
    "cumulative_histograms",
    "error_band",
    "goal_histograms",
    "histogram2d",
    "plot_error_curves",
    "plot_active_figure",
    "plot_error_figure",
    "plot_goal_histograms",
    "plot_outcome_histograms",
    "plot_sets_map",
    "zoom_box",
]
