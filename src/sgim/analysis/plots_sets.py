"""Figure F4 (paper Fig. 2): the benchmark and teaching sets over the apparent reachable space."""

from __future__ import annotations

import io
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from sgim.io import atomic_write_bytes
from sgim.sets.data import BenchmarkSet, TeachingSet

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_sets"]


def plot_sets(
    benchmark: BenchmarkSet,
    teaching: TeachingSet | None,
    reachable: ArrayLike | None = None,
    ax: Axes | None = None,
    *,
    title: str | None = None,
    max_points: int = 30_000,
) -> Axes:
    """Map of a 2-D outcome space: reachable points (grey), the benchmark grid's occupied cells
    (light squares), benchmark goals (blue dots), teaching cells (orange frames) and the
    demonstrated outcomes ``y_demo`` (orange stars). Draws on ``ax`` or on a new
    ``matplotlib.figure.Figure``; returns the axes drawn on."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    if benchmark.grid.box.dim != 2:
        raise ValueError(f"plot_sets draws 2-D outcome spaces, got {benchmark.grid.box.dim}-D")
    if ax is None:  # a bare Figure: no pyplot global state, no GUI backend
        ax = Figure(figsize=(8.5, 5), layout="constrained").add_subplot()
    if reachable is not None:
        pts = np.asarray(reachable, dtype=float).reshape(-1, 2)
        if len(pts) > max_points:
            step = int(np.ceil(len(pts) / max_points))
            pts = pts[::step]
        ax.scatter(
            pts[:, 0],
            pts[:, 1],
            s=1,
            c="0.75",
            lw=0,
            label=f"reached ({len(pts)} shown)",
            rasterized=True,
            zorder=1,
        )
    for c in np.unique(benchmark.cells):
        b = benchmark.grid.cell_box(int(c))
        ax.add_patch(Rectangle(tuple(b.low), *b.size, fc="tab:blue", alpha=0.12, lw=0, zorder=0))
    g = benchmark.goals
    ax.scatter(g[:, 0], g[:, 1], s=9, c="tab:blue", zorder=3, label=f"benchmark ({len(g)} goals)")
    if teaching is not None:
        for c in teaching.cells:
            b = teaching.grid.cell_box(int(c))
            ax.add_patch(
                Rectangle(tuple(b.low), *b.size, fill=False, ec="tab:orange", lw=0.8, zorder=2)
            )
        y = teaching.outcomes
        ax.scatter(
            y[:, 0],
            y[:, 1],
            s=70,
            marker="*",
            c="tab:orange",
            ec="k",
            lw=0.4,
            zorder=4,
            label=f"teaching ({len(teaching)} demonstrations)",
        )
    box = benchmark.grid.box
    pad = 0.05 * box.size
    ax.set_xlim(box.low[0] - pad[0], box.high[0] + pad[0])
    ax.set_ylim(box.low[1] - pad[1], box.high[1] + pad[1])
    ax.set_aspect("equal")
    ax.set_xlabel("$y^1$")
    ax.set_ylabel("$y^2$")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, framealpha=0.85)
    if title is not None:
        ax.set_title(title)
    return ax


def shipped_figure(env_name: str, out: str, *, title: str | None = None) -> None:
    """Draw the shipped sets of ``env_name`` (with its shipped reachable cloud, if any) to
    ``out``; ``python -m sgim.analysis.plots_sets fishing docs/figures/sets_fishing.png``."""
    import json
    from importlib import resources

    from sgim.sets.data import BENCHMARK_FILE, REACHABLE_FILE, TEACHING_FILE

    base = resources.files("sgim").joinpath("data", env_name)
    bench = BenchmarkSet.from_json(json.loads(base.joinpath(BENCHMARK_FILE).read_text()))
    teach = TeachingSet.from_json(json.loads(base.joinpath(TEACHING_FILE).read_text()))
    reach = None
    if base.joinpath(REACHABLE_FILE).is_file():
        with base.joinpath(REACHABLE_FILE).open("rb") as fh, np.load(fh) as z:
            reach = np.asarray(z["outcomes"])
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.5, 5), layout="constrained")
    plot_sets(bench, teach, reach, fig.add_subplot(), title=title or f"F4: {env_name} sets")
    buf = io.BytesIO()
    fig.savefig(buf, format=Path(out).suffix.lstrip(".") or "png", dpi=110)
    atomic_write_bytes(out, buf.getvalue())


if __name__ == "__main__":
    import sys

    shipped_figure(sys.argv[1], sys.argv[2])
