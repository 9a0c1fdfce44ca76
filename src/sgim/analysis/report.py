"""A self-contained report of a sweep, rebuilt from its saved runs only (algorithms §8).

``build_report(results)`` reads ``results/runs/*/seed-*/`` (``sgim.sweep.load_runs``), the sweep's
``sweep.json`` (failures, sessions) and the ``benchmark.json``/``teaching.json`` the sweep saved,
and writes

- ``report.html`` (``sgim.analysis.report_html``): figures F1-F5 embedded as base64 PNG (also
  written to ``figures/F*.png``; their data: ``sgim.analysis.figures``), per-condition results,
  the claims C1-C6, L1 (the goal-random ablation) and C7-C8 (the active learner) with verdicts
  and test numbers (``sgim.analysis.claims``), where the time went (each run's ``result.json``
  ``timing_s``: environment, learner, evaluation, io), failed runs, the preset;
- ``summary.csv`` (``sgim.analysis.summary``): one row per run (condition, seed, status, final
  errors, coverage, times);
- ``claims.json``: the claims as data.

The bootstrap generator is ``default_rng(SeedSequence(REPORT_SEED))`` unless one is passed, so a
report of the same runs is the same report.
"""

from __future__ import annotations

import base64
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sgim.analysis.claims import (
    Claim,
    ConditionSummary,
    StatsOptions,
    evaluate_claims,
    summarise_conditions,
)
from sgim.analysis.figures import make_figures, png_base64
from sgim.analysis.report_html import render_html
from sgim.analysis.summary import summary_rows, write_summary_csv
from sgim.config import ConfigError
from sgim.io import atomic_write_bytes, atomic_write_json, atomic_write_text
from sgim.sets.data import BenchmarkSet, TeachingSet
from sgim.sweep.records import (
    BENCHMARK_FILE,
    TEACHING_FILE,
    RunRecord,
    load_runs,
    read_sweep_file,
)
from sgim.teaching.factory import TEACHING_LEARNERS

if TYPE_CHECKING:
    pass

REPORT_FILE = "report.html"
SUMMARY_FILE = "summary.csv"
CLAIMS_FILE = "claims.json"
#: the report's figures as PNG files, next to report.html
FIGURES_DIR = "figures"
#: seed of the report's bootstrap generator
REPORT_SEED = 20110824


@dataclass
class Report:
    """What :func:`build_report` computed and where it wrote it."""

    html_path: Path
    summary_path: Path
    claims_path: Path
    claims: list[Claim]
    conditions: list[ConditionSummary]
    rows: list[dict[str, Any]]
    figures: dict[str, str] = field(default_factory=dict)  #: name -> base64 PNG


def load_benchmark(results: Path, runs: Sequence[RunRecord]) -> BenchmarkSet:
    """The sweep's saved benchmark set, else the one the first run's configuration implies."""
    path = results / BENCHMARK_FILE
    if path.is_file():
        return _load_set(BenchmarkSet.load, path)
    if not runs:
        raise ConfigError(f"results: {results} holds no runs and no {BENCHMARK_FILE}")
    from sgim.envs import make_env
    from sgim.sets.data import default_benchmark

    cfg = runs[0].config
    if cfg.get("benchmark"):
        return BenchmarkSet.load(cfg["benchmark"])
    return default_benchmark(make_env(cfg["env"], **cfg.get("env_params", {})))


def load_teaching(results: Path, runs: Sequence[RunRecord]) -> TeachingSet | None:
    """The sweep's saved teaching set, else the one the first teaching run's scripted teacher
    used (its ``teacher.teaching_set``, or the environment's default); None without one."""
    path = results / TEACHING_FILE
    if path.is_file():
        return _load_set(TeachingSet.load, path)
    for r in runs:
        teacher = r.config.get("teacher") or {}
        if r.learner not in TEACHING_LEARNERS or teacher.get("kind", "scripted") != "scripted":
            continue
        if teacher.get("teaching_set"):
            return TeachingSet.load(teacher["teaching_set"])
        from sgim.envs import make_env
        from sgim.sets.data import default_teaching

        return default_teaching(make_env(r.config["env"], **r.config.get("env_params", {})))
    return None


def _load_set(load: Any, path: Path) -> Any:
    try:
        return load(path)
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise ConfigError(f"results: {path} is damaged ({exc})") from None


def build_report(
    results: str | Path,
    *,
    html_path: str | Path | None = None,
    rng: np.random.Generator | None = None,
    options: StatsOptions | None = None,
    figures: bool = True,
) -> Report:
    """Rebuild ``report.html``, ``summary.csv`` and ``claims.json`` in ``results`` from its runs."""
    root = Path(results)
    if not root.is_dir():
        raise ConfigError(f"results: {root} is not a directory")
    sweep = read_sweep_file(root)
    all_runs = load_runs(root, complete_only=False)
    damaged = [r for r in all_runs if r.result is not None and r.problem is not None]
    if damaged:
        raise ConfigError(
            f"run {damaged[0].path}: {damaged[0].problem}; rerun sgim reproduce with the same "
            "options to repair it"
        )
    if not all_runs and sweep is None:
        raise ConfigError(f"results: {root} holds no sgim runs (no runs/*/seed-*/config.json)")
    runs = [r for r in all_runs if r.complete]
    benchmark = load_benchmark(root, all_runs)
    teaching = load_teaching(root, all_runs)
    rng = rng if rng is not None else np.random.default_rng(np.random.SeedSequence(REPORT_SEED))
    claims = evaluate_claims(runs, benchmark, rng, options, teaching=teaching)
    conditions = summarise_conditions(runs)
    rows = summary_rows(all_runs, sweep)
    pngs: dict[str, str] = {}
    if figures and runs:
        for name, fig in make_figures(runs, benchmark, teaching).items():
            pngs[name] = png_base64(fig)
    preset = (sweep or {}).get("preset") or {}
    title = f"sgim reproduction: {preset.get('name', root.name)} on {preset.get('env', '?')}"
    html_out = Path(html_path) if html_path is not None else root / "report.html"
    atomic_write_text(
        html_out,
        render_html(
            title=title,
            claims=claims,
            conditions=conditions,
            rows=rows,
            figures=pngs,
            runs=all_runs,
            sweep=sweep,
            benchmark=benchmark,
        ),
    )
    write_summary_csv(rows, root / SUMMARY_FILE)
    atomic_write_json(root / CLAIMS_FILE, [asdict(c) for c in claims])
    for name, data in pngs.items():  # the same figures as files, for papers and READMEs
        atomic_write_bytes(root / FIGURES_DIR / f"{name}.png", base64.b64decode(data))
    return Report(html_out, root / SUMMARY_FILE, root / CLAIMS_FILE, claims, conditions, rows, pngs)


__all__ = ["Report", "build_report"]
