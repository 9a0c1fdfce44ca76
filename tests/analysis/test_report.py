"""Statistics (tests, claims C1-C6 on constructed runs) and the report of a real tiny sweep."""

from __future__ import annotations

import base64
import csv
import json
import math
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as sps

from sgim.analysis.claims import StatsOptions, evaluate_claims
from sgim.analysis.measures import cell_counts, normalised_entropy
from sgim.analysis.report import build_report
from sgim.analysis.statistics import one_sample, welch, welch_contrast
from sgim.analysis.summary import SUMMARY_COLUMNS
from sgim.experiment import RunConfig
from sgim.experiment.evaluation import EVALUATION_COLUMNS
from sgim.io import atomic_savez, atomic_write_json
from sgim.sets.data import BenchmarkSet, build_benchmark
from sgim.sweep import Preset, load_runs, run_sweep


def rng() -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(7))


# ----------------------------------------------------------------------------------------------
# tests


def test_welch_matches_scipy_and_the_formulas() -> None:
    a, b = np.array([1.0, 2.0, 3.0, 4.0]), np.array([2.0, 4.0, 6.0, 8.0, 10.0])
    t = welch(a, b, alternative="less", rng=rng())
    ref = sps.ttest_ind(a, b, equal_var=False, alternative="less")
    assert t.p_value == pytest.approx(ref.pvalue) and t.statistic == pytest.approx(ref.statistic)
    va, vb = a.var(ddof=1) / 4, b.var(ddof=1) / 5
    assert t.df == pytest.approx((va + vb) ** 2 / (va**2 / 3 + vb**2 / 4))
    sp = math.sqrt((3 * a.var(ddof=1) + 4 * b.var(ddof=1)) / 7)
    assert t.effect_size == pytest.approx((2.5 - 6.0) / sp * (1 - 3 / (4 * 9 - 9)))
    assert t.estimate == pytest.approx(-3.5) and t.ci_low < -3.5 < t.ci_high
    assert welch(a, b, alternative="less", rng=rng()) == t  # the generator decides the CI
    assert welch(a, b, alternative="greater", rng=rng()).p_value == pytest.approx(1 - ref.pvalue)


def test_zero_variance_gives_exact_p_values() -> None:
    assert welch([1, 1], [0, 0], alternative="greater", rng=rng()).p_value == 0.0
    assert welch([1, 1], [0, 0], alternative="less", rng=rng()).p_value == 1.0
    assert welch([0, 0], [0, 0], alternative="greater", rng=rng()).p_value == 1.0
    with pytest.raises(ValueError, match="need >= 2"):
        welch([1.0], [1.0, 2.0], alternative="less", rng=rng())


def test_one_sample_and_contrast() -> None:
    x = np.array([0.3, 0.35, 0.4, 0.32])
    t = one_sample(x, 0.2, alternative="greater", rng=rng())
    ref = sps.ttest_1samp(x, 0.2, alternative="greater")
    assert t.p_value == pytest.approx(ref.pvalue) and t.mean_b == 0.2
    g = [
        np.array([3.0, 3.2, 2.9]),
        np.array([1.0, 1.1, 0.9]),
        np.array([2.0, 2.1, 1.9, 2.05]),
        np.array([1.5, 1.4, 1.6]),
    ]
    c = welch_contrast(g, [1, -1, -1, 1], alternative="greater", rng=rng())
    est = g[0].mean() - g[1].mean() - g[2].mean() + g[3].mean()
    terms = [x.var(ddof=1) / x.size for x in g]
    assert c.estimate == pytest.approx(est)
    assert c.statistic == pytest.approx(est / math.sqrt(sum(terms)))
    df = sum(terms) ** 2 / sum(tm**2 / (x.size - 1) for tm, x in zip(terms, g, strict=True))
    assert c.df == pytest.approx(df) and c.p_value == pytest.approx(sps.t.sf(c.statistic, df))


def test_entropy_and_cell_counts() -> None:
    bench = _bench()
    occupied = len(np.unique(bench.cells))
    assert normalised_entropy(np.ones(occupied)) == pytest.approx(1.0)
    assert normalised_entropy(np.r_[5, np.zeros(occupied - 1)]) == 0.0
    pts = np.array([[0.05, 0.05], [0.06, 0.05], [50.0, 50.0]])
    counts = cell_counts(pts, bench)
    assert counts.sum() == 2 and counts.max() == 2 and len(counts) == occupied


# ----------------------------------------------------------------------------------------------
# claims on constructed runs (a disc of radius 1 is the reachable space)


def _bench() -> BenchmarkSet:
    g = np.random.default_rng(11)
    r, th = np.sqrt(g.uniform(0, 1, 20000)), g.uniform(0, 2 * np.pi, 20000)
    return build_benchmark(np.c_[r * np.cos(th), r * np.sin(th)], g, shape=(10, 10))


def _fake_run(
    root: Path,
    learner: str,
    space: str,
    k: int,
    *,
    error: float,
    outcomes: np.ndarray,
    goals: np.ndarray | None = None,
    demos: np.ndarray | None = None,
    coverage: float = 0.5,
) -> None:
    """A run directory as ``experiment.run`` writes it, with chosen numbers."""
    d = root / "runs" / f"{learner}-{space}" / f"seed-{k}"
    cfg = RunConfig(env="arm3", learner=learner, task_space=space, seed=k, movements=len(outcomes))
    atomic_write_json(d / "config.json", {"config": cfg.to_dict()})
    rows = [
        [0, 1.0, 1.0, 1.0, 1.0, 0.0, 0],
        [len(outcomes), error, error, error, error, coverage, 0],
    ]
    (d / "evaluation.csv").write_text(
        ",".join(EVALUATION_COLUMNS) + "\n" + "".join(",".join(map(str, r)) + "\n" for r in rows)
    )
    n = len(outcomes)
    goals = np.full((n, 2), np.nan) if goals is None else goals
    demos = np.zeros((0, 2)) if demos is None else demos
    atomic_savez(
        d / "trace.npz",
        {
            "outcomes": outcomes,
            "goals": goals,
            "goal_mode": np.where(np.isnan(goals[:, 0]), 0, 1),
            "demo_outcomes": demos,
            "demo_source": np.arange(len(demos)),
        },
    )
    atomic_write_json(
        d / "result.json",
        {"timing_s": {"environment": 1.0, "learner": 2.0, "evaluation": 0.5, "io": 0.1}},
    )


def _paper_like(root: Path, *, good: bool) -> None:
    """Runs where every claim holds (``good``) or where SGIM-D is no better than SAGG-RIAC."""
    g = np.random.default_rng(5)
    iso = np.array([-0.6, -0.4])
    err = {
        ("sagg-riac", "small"): 0.20,
        ("sagg-riac", "large"): 0.27,
        ("goal-random", "small"): 0.25,
        ("goal-random", "large"): 0.33,
        ("sgim-d", "small"): 0.10 if good else 0.25,
        ("sgim-d", "large"): 0.12 if good else 0.5,
        ("demos-only", "small"): 0.30,
        ("demos-only", "large"): 0.30,
        ("random", "small"): 0.3,
        ("random", "large"): 0.4,
    }
    for (learner, space), e in err.items():
        for k in range(4):
            if learner == "random":
                y = g.normal([0.5, 0.0], 0.08, (500, 2))
            else:
                y = g.uniform(-0.7, 0.7, (500, 2))
            if learner == "sgim-d" and good:
                y[:60] = iso + g.normal(0, 0.02, (60, 2))
            goals = None
            if learner in ("sagg-riac", "sgim-d", "goal-random"):
                goals = g.uniform(-20, 20, (500, 2))
                if learner == "sgim-d" and good:
                    goals[:400] = g.uniform(-0.5, 0.5, (400, 2))
            demos = np.array([[0.5, 0.0], iso]) if learner in ("sgim-d", "demos-only") else None
            _fake_run(
                root,
                learner,
                space,
                k,
                error=e + 0.01 * g.standard_normal(),
                outcomes=y,
                goals=goals,
                demos=demos,
                coverage=(0.3 if learner == "random" else 0.6) + 0.01 * g.standard_normal(),
            )


def test_every_claim_holds_on_paper_like_runs(tmp_path: Path) -> None:
    _paper_like(tmp_path, good=True)
    claims = evaluate_claims(load_runs(tmp_path), _bench(), rng())
    assert [c.id for c in claims] == ["C1", "C2", "C3", "C4", "C5", "C6", "L1", "C7", "C8"]
    assert {c.id: c.verdict for c in claims} == {
        **dict.fromkeys(["C1", "C2", "C3", "C4", "C5", "C6", "L1"], "held"),
        **dict.fromkeys(["C7", "C8"], "not tested"),  # no active learner in these runs
    }, [c.summary for c in claims]
    assert len(claims[6].tests) == 4  # two comparisons in each task space
    c1, c3 = claims[0], claims[2]
    assert np.hypot(c1.numbers["peak_x"] - 0.5, c1.numbers["peak_y"]) < 0.2
    assert c1.numbers["ratio"] > 2
    assert (c3.numbers["centre_x"], c3.numbers["centre_y"]) == (-0.6, -0.4)
    assert c3.numbers["reference"] == "held-out random runs"


def test_claims_fail_when_the_data_say_so(tmp_path: Path) -> None:
    _paper_like(tmp_path, good=False)
    claims = {c.id: c for c in evaluate_claims(load_runs(tmp_path), _bench(), rng())}
    for cid in ("C3", "C4", "C5", "C6"):
        assert claims[cid].verdict == "not held", claims[cid].summary
    # L1 fails when random goals do as well as curiosity
    for k in range(4):
        for space in ("small", "large"):
            y = np.random.default_rng(k).uniform(-0.7, 0.7, (500, 2))
            _fake_run(tmp_path / "l1", "sagg-riac", space, k, error=0.3, outcomes=y)
            _fake_run(tmp_path / "l1", "goal-random", space, k, error=0.2 + 0.01 * k, outcomes=y)
            _fake_run(tmp_path / "l1", "random", space, k, error=0.5 + 0.01 * k, outcomes=y)
    l1 = {c.id: c for c in evaluate_claims(load_runs(tmp_path / "l1"), _bench(), rng())}["L1"]
    assert l1.verdict == "not held" and l1.tests[0].p_value > 0.5
    assert claims["C4"].tests[0].p_value > 0.5  # SGIM-D worse than SAGG-RIAC
    # C1 with uniform random outcomes: no natural outcome
    g = np.random.default_rng(9)
    for k in range(3):
        _fake_run(
            tmp_path / "u", "random", "small", k, error=0.3, outcomes=g.uniform(-0.7, 0.7, (500, 2))
        )
    assert evaluate_claims(load_runs(tmp_path / "u"), _bench(), rng())[0].verdict == "not held"


def test_claims_without_their_conditions_are_not_tested(tmp_path: Path) -> None:
    g = np.random.default_rng(1)
    for k in range(2):
        _fake_run(tmp_path, "random", "small", k, error=0.3, outcomes=g.normal(0, 0.1, (50, 2)))
    claims = evaluate_claims(load_runs(tmp_path), _bench(), rng(), StatsOptions(n_boot=200))
    assert [c.verdict for c in claims][1:] == ["not tested"] * 8
    assert "sagg-riac-small" in claims[1].summary


# ----------------------------------------------------------------------------------------------
# the report of a real sweep


@pytest.fixture(scope="module")
def sweep(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("sweep")
    preset = Preset(
        env="arm3",
        seeds=2,
        movements=200,
        eval_every=100,
        demo_every=50,
    )
    for k in range(2):  # 4 failing runs: their directories hold something else
        for space in ("small", "large"):
            junk = out / "runs" / f"demos-only-{space}" / f"seed-{k}"
            junk.mkdir(parents=True)
            (junk / "no_such_param.txt").write_text("not a run")
    with ThreadPoolExecutor(2) as pool:
        result = run_sweep(preset, out, pool)
    assert result.count("done") == 16 and result.count("failed") == 4
    return out


def test_report_builds_with_claims_figures_timing(sweep: Path) -> None:
    rep = build_report(sweep)
    html = rep.html_path.read_text()
    assert rep.html_path == sweep / "report.html"
    assert '<table id="claims">' in html
    for cid in ("C1", "C2", "C3", "C4", "C5", "C6"):
        assert f'<td class="l">{cid}</td>' in html
    assert sorted(rep.figures) == ["F1", "F2", "F3", "F4"]
    assert html.count("data:image/png;base64,") == 4
    for name in ("F1", "F2", "F3", "F4"):  # the same images as files
        png = (sweep / "figures" / f"{name}.png").read_bytes()
        assert png.startswith(b"\x89PNG") and base64.b64encode(png).decode() == rep.figures[name]
    assert all(f'id="{f}"' in html for f in ("F1", "F2", "F3", "F4"))
    assert "Where the time went" in html and "environment %" in html
    assert "no_such_param" in html  # the failed runs are listed with their error
    assert 'src="http' not in html and "<script" not in html  # self-contained
    # C4 needs demos-only runs, which all failed
    assert {c.id: c.verdict for c in rep.claims}["C4"] == "not tested"


def test_summary_csv_has_one_row_per_run(sweep: Path) -> None:
    rep = build_report(sweep, figures=False)
    with rep.summary_path.open() as fh:
        rows = list(csv.DictReader(fh))
    assert tuple(rows[0]) == SUMMARY_COLUMNS and len(rows) == 20
    assert [r["condition"] for r in rows[:4]] == ["random-small"] * 2 + ["random-large"] * 2
    done = [r for r in rows if r["status"] == "done"]
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(done) == 16 and {r["learner"] for r in failed} == {"demos-only"}
    r = next(r for r in done if r["condition"] == "sgim-d-large" and r["seed_index"] == "1")
    run = next(x for x in load_runs(sweep) if x.condition == "sgim-d-large" and x.seed_index == 1)
    assert float(r["final_mean_error"]) == pytest.approx(run.final_error, rel=1e-5)
    parts = sum(float(r[f"{k}_s"]) for k in ("environment", "learner", "evaluation", "io"))
    assert float(r["compute_s"]) == pytest.approx(parts, rel=1e-4)
    assert int(r["movements"]) == 200 and int(r["seed"]) == run.seed
    assert float(r["wall_s"]) >= float(r["compute_s"]) > 0


def test_report_is_rebuilt_from_saved_runs_only(sweep: Path, tmp_path: Path) -> None:
    first = json.loads((build_report(sweep, figures=False).claims_path).read_text())
    again = json.loads((build_report(sweep, figures=False).claims_path).read_text())
    assert first == again  # same runs, same report
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(sweep / "runs", copy / "runs")  # no sweep.json, no benchmark.json
    rep = build_report(copy, figures=False)
    assert [c["verdict"] for c in json.loads(rep.claims_path.read_text())] == [
        c["verdict"] for c in first
    ]
    assert len(rep.rows) == 16


def test_report_of_nothing_is_an_error(tmp_path: Path) -> None:
    from sgim.config import ConfigError

    with pytest.raises(ConfigError, match="no sgim runs"):
        build_report(tmp_path)
    with pytest.raises(ConfigError, match="not a directory"):
        build_report(tmp_path / "missing")
