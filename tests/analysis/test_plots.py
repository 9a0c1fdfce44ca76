"""Figures F1-F4: the data each panel draws (not pixels), from arrays and from saved runs."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from matplotlib.collections import PolyCollection, QuadMesh
from matplotlib.figure import Figure
from scipy import stats as sps

from sgim.analysis import plots
from sgim.analysis.figures import f1_data, f2_data, f3_data, make_figures
from sgim.analysis.measures import self_generated_goals
from sgim.sets.data import BenchmarkSet, build_benchmark
from sgim.spaces import Box
from sgim.sweep import Preset, load_runs, run_sweep

BOX = Box([-1, -1], [1, 1])


def _mesh(ax: object) -> np.ndarray:
    meshes = [c for c in ax.collections if isinstance(c, QuadMesh)]  # type: ignore[attr-defined]
    assert len(meshes) == 1
    return np.ma.filled(meshes[0].get_array(), 0).astype(int)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sweep")
    preset = Preset(env="arm3", seeds=2, movements=200, eval_every=50, demo_every=50)
    with ThreadPoolExecutor(1) as pool:
        assert run_sweep(preset, out, pool).ok
    return out


def test_histogram2d_counts_known_points() -> None:
    pts = np.array([[-0.9, -0.9], [-0.9, -0.8], [0.9, 0.9], [0.1, -0.1], [5.0, 0.0]])
    h = plots.histogram2d(pts, BOX, (2, 2))
    assert h.tolist() == [[2, 0], [1, 1]]  # [x bin][y bin]; the point outside is dropped


def test_cumulative_histograms_grow_with_time() -> None:
    rng = np.random.default_rng(0)
    y = rng.uniform(-1, 1, size=(400, 2))
    hs = plots.cumulative_histograms(y, [100, 200, 400], BOX, (5, 4))
    assert hs.shape == (3, 5, 4)
    assert hs.sum(axis=(1, 2)).tolist() == [100, 200, 400]
    assert np.all(np.diff(hs, axis=0) >= 0)
    assert np.array_equal(hs[0], plots.histogram2d(y[:100], BOX, (5, 4)))


def test_f1_panels_hold_the_cumulative_counts() -> None:
    rng = np.random.default_rng(1)
    data = {"random": rng.normal(0.5, 0.1, (300, 2)), "sagg-riac": rng.uniform(-1, 1, (300, 2))}
    fig = plots.plot_outcome_histograms(data, slices=[100, 300], box=BOX, bins=(8, 6))
    assert isinstance(fig, Figure)
    axes = np.array(fig.axes).reshape(2, 2)
    for i, name in enumerate(data):
        hs = plots.cumulative_histograms(data[name], [100, 300], BOX, (8, 6))
        for j in range(2):
            assert np.array_equal(_mesh(axes[i, j]), hs[j].T)
    assert axes[0, 1].get_title() == "movements 1-300"
    assert "SAGG-RIAC" in axes[1, 0].get_ylabel()


def test_error_band_is_the_t_interval() -> None:
    e = np.array([[1.0, 0.5], [0.8, 0.3], [0.9, 0.4]])
    mean, lo, hi = plots.error_band(e)
    assert np.allclose(mean, [0.9, 0.4])
    half = sps.t.ppf(0.975, 2) * e.std(axis=0, ddof=1) / np.sqrt(3)
    assert np.allclose(lo, mean - half) and np.allclose(hi, mean + half)
    m1, l1, h1 = plots.error_band(e[:1])
    assert np.array_equal(m1, e[0]) and np.array_equal(l1, e[0]) and np.array_equal(h1, e[0])


def test_f2_lines_are_the_means_and_bands_the_intervals() -> None:
    mv = np.array([0.0, 250.0, 500.0])
    curves = {
        "sagg-riac": (mv, np.array([[1.0, 0.6, 0.4], [1.0, 0.5, 0.3]])),
        "sgim-d": (mv, np.array([[1.0, 0.4, 0.2], [1.0, 0.3, 0.1], [1.0, 0.35, 0.15]])),
    }
    fig = plots.plot_error_figure({"small": curves, "large": curves})
    ax = fig.axes[0]
    lines = ax.get_lines()
    assert [ln.get_label() for ln in lines] == ["SAGG-RIAC (n=2)", "SGIM-D (n=3)"]
    for ln, (_, errors) in zip(lines, curves.values(), strict=True):
        assert np.array_equal(ln.get_xdata(), mv)
        assert np.allclose(ln.get_ydata(), errors.mean(axis=0))
    bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
    _, lo, hi = plots.error_band(curves["sgim-d"][1])
    verts = bands[1].get_paths()[0].vertices
    assert np.allclose(verts[:, 1].min(), lo.min()) and np.allclose(verts[:, 1].max(), hi.max())
    assert [a.get_title() for a in fig.axes] == ["small task space", "large task space"]


def test_f3_panels_hold_each_runs_goals() -> None:
    rng = np.random.default_rng(2)
    goals = {
        "sagg-riac": [rng.uniform(-20, 20, (200, 2)) for _ in range(3)],
        "sgim-d": [rng.normal(0, 0.3, (200, 2)) for _ in range(2)],
    }
    outside = {"sagg-riac": [0.99, 0.98, 1.0], "sgim-d": [0.1, 0.2]}
    fig = plots.plot_goal_histograms(goals, box=BOX, bins=(10, 10), outside=outside)
    axes = np.array(fig.axes).reshape(2, 3)
    for i, name in enumerate(goals):
        for j, g in enumerate(goals[name]):
            assert np.array_equal(_mesh(axes[i, j]), plots.histogram2d(g, BOX, (10, 10)).T)
    assert axes[1, 1].get_title() == "run 1: 20% outside"
    assert not axes[1, 2].axison  # SGIM-D has only two runs


def _bench() -> BenchmarkSet:
    rng = np.random.default_rng(3)
    return build_benchmark(rng.uniform(-1, 1, (2000, 2)), rng, shape=(6, 4))


def test_f4_draws_the_benchmark_goals() -> None:
    bench = _bench()
    ax = plots.plot_sets_map(bench)
    offsets = [c.get_offsets() for c in ax.collections if len(c.get_offsets()) == len(bench.goals)]
    assert any(np.allclose(o, bench.goals) for o in offsets)


def test_figures_from_saved_runs(sweep: Path) -> None:
    runs = load_runs(sweep)
    bench = BenchmarkSet.load(sweep / "benchmark.json")
    f1 = f1_data(runs)
    assert list(f1) == ["random", "sagg-riac", "sgim-d"]
    with np.load(sweep / "runs/sagg-riac-small/seed-0/trace.npz") as t:
        assert np.array_equal(f1["sagg-riac"], t["outcomes"])
    f2 = f2_data(runs)
    assert list(f2) == ["small", "large"]
    assert list(f2["small"]) == ["random", "goal-random", "sagg-riac", "sgim-d", "demos-only"]
    mv, err = f2["large"]["sgim-d"]
    assert mv.tolist() == [0, 50, 100, 150, 200] and err.shape == (2, 5)
    assert err[1, -1] == pytest.approx(
        [r for r in runs if r.condition == "sgim-d-large" and r.seed_index == 1][0].final_error
    )
    goals, outside = f3_data(runs, bench)
    assert list(goals) == ["sagg-riac", "sgim-d"] and len(goals["sgim-d"]) == 2
    r0 = [r for r in runs if r.condition == "sgim-d-large" and r.seed_index == 0][0]
    assert np.array_equal(goals["sgim-d"][0], self_generated_goals(r0.trace))
    assert all(0 <= s <= 1 for s in outside["sagg-riac"])
    figs = make_figures(runs, bench, None)
    assert sorted(figs) == ["F1", "F2", "F3", "F4"]
    f2_lines = figs["F2"].axes[0].get_lines()
    assert np.allclose(f2_lines[0].get_ydata(), f2["small"]["random"][1].mean(axis=0))
