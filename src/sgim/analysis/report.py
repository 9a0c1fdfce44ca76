"""A self-contained report of a sweep, rebuilt from its saved runs only (algorithms §8).

``build_report(results)`` reads ``results/runs/*/seed-*/`` (``sgim.sweep.load_runs``), the sweep's
``sweep.json`` (failures, sessions) and the ``benchmark.json``/``teaching.json`` the sweep saved,
and writes

- ``report.html``: figures F1-F5 embedded as base64 PNG (also written to ``figures/F*.png``),
  per-condition results, the claims C1-C6, L1 (the goal-random ablation) and C7-C8 (the active
  learner)
  with verdicts and test numbers (``sgim.analysis.claims``), where the time went (each run's
  ``result.json`` ``timing_s``: environment, learner, evaluation, io), failed runs, the preset;
- ``summary.csv``: one row per run (condition, seed, status, final errors, coverage, times);
- ``claims.json``: the claims as data.

The bootstrap generator is ``default_rng(SeedSequence(REPORT_SEED))`` unless one is passed, so a
report of the same runs is the same report.
"""

from __future__ import annotations

import base64
import csv
import html
import io
import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sgim import __version__
from sgim.analysis import claims as claims_module
from sgim.analysis import plots
from sgim.analysis.claims import (
    ACTIVE,
    Claim,
    ConditionSummary,
    StatsOptions,
    evaluate_claims,
    summarise_conditions,
)
from sgim.analysis.measures import (
    in_boxes,
    in_reachable,
    self_generated_goals,
    specialist_regions,
)
from sgim.config import ConfigError
from sgim.io import atomic_write_bytes, atomic_write_json, atomic_write_text
from sgim.sets.data import BenchmarkSet, TeachingSet
from sgim.sweep.preset import ALL_LEARNERS
from sgim.sweep.records import (
    BENCHMARK_FILE,
    TEACHING_FILE,
    RunRecord,
    group_runs,
    load_runs,
    read_sweep_file,
)
from sgim.teaching.teachers import TEACHING_LEARNERS
from sgim.types import RANDOM, SAGG_RIAC, SGIM_D, STRATEGY_NAMES

if TYPE_CHECKING:
    from matplotlib.figure import Figure

REPORT_FILE = "report.html"
SUMMARY_FILE = "summary.csv"
CLAIMS_FILE = "claims.json"
#: the report's figures as PNG files, next to report.html
FIGURES_DIR = "figures"
#: seed of the report's bootstrap generator
REPORT_SEED = 20110824
#: parts of a run's time in ``result.json`` ``timing_s``
TIME_PARTS = ("environment", "learner", "evaluation", "io")
#: ``result.json`` ``budget`` entries in the summary (``sgim.budget``)
BUDGET_COLUMNS = (*(f"share_{n}" for n in STRATEGY_NAMES.values()), "exact_replays")
SUMMARY_COLUMNS = (
    "condition",
    "learner",
    "task_space",
    "seed_index",
    "seed",
    "status",
    "movements",
    "final_mean_error",
    "final_median_error",
    "final_coverage",
    "wall_s",
    "compute_s",
    "environment_s",
    "learner_s",
    "evaluation_s",
    "io_s",
    *BUDGET_COLUMNS,
    "error",
)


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


# ----------------------------------------------------------------------------------------------
# data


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


def run_time(result: dict[str, Any] | None) -> dict[str, float]:
    """``timing_s`` parts of a run (cumulative over resumed sessions) and their sum ``compute``."""
    t = (result or {}).get("timing_s") or {}
    parts = {k: float(t.get(k, math.nan)) for k in TIME_PARTS}
    parts["compute"] = float(sum(parts.values()))
    return parts


def summary_rows(runs: Sequence[RunRecord], sweep: dict[str, Any] | None) -> list[dict[str, Any]]:
    """One row per run: every run of ``sweep.json`` (failed ones too) and every run directory."""
    rows: dict[str, dict[str, Any]] = {}
    for key, st in ((sweep or {}).get("runs") or {}).items():
        rows[key] = {
            "condition": st["condition"],
            "learner": st["learner"],
            "task_space": st["task_space"],
            "seed_index": st["seed_index"],
            "seed": st["seed"],
            "status": "done" if st["status"] == "skipped" else st["status"],
            "error": st.get("error") or "",
        }
        if st.get("wall_s") is not None:
            rows[key]["wall_s"] = float(st["wall_s"])
    for r in runs:
        key = f"{r.condition}/seed-{r.seed_index}"
        row = rows.setdefault(
            key,
            {
                "condition": r.condition,
                "learner": r.learner,
                "task_space": r.task_space,
                "seed_index": r.seed_index,
                "seed": r.seed,
                "error": "",
            },
        )
        row["status"] = (
            "done" if r.complete else ("failed" if row.get("status") == "failed" else "incomplete")
        )
        ev = r.evaluations
        if len(ev.get("movement", [])):
            row["movements"] = int(ev["movement"][-1])
            row["final_mean_error"] = float(ev["mean_error"][-1])
            row["final_median_error"] = float(ev["median_error"][-1])
            row["final_coverage"] = float(ev["coverage"][-1])
        if r.result is not None:
            t = run_time(r.result)
            row.update({f"{k}_s": v for k, v in t.items()})
            b = r.result.get("budget") or {}
            row.update(
                {
                    c: float(b[c.removeprefix("share_")])
                    for c in BUDGET_COLUMNS
                    if c.removeprefix("share_") in b
                }
            )
    return [rows[k] for k in sorted(rows, key=_row_order(rows))]


def _row_order(rows: dict[str, dict[str, Any]]) -> Any:
    def key(k: str) -> tuple[int, str, int, int]:
        r = rows[k]
        lr = r["learner"]
        li = ALL_LEARNERS.index(lr) if lr in ALL_LEARNERS else len(ALL_LEARNERS)
        return (li, lr, 0 if r["task_space"] == "small" else 1, int(r["seed_index"]))

    return key


def write_summary_csv(rows: Sequence[dict[str, Any]], path: Path) -> None:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(SUMMARY_COLUMNS), lineterminator="\n")
    w.writeheader()
    for row in rows:
        w.writerow(
            {
                k: (f"{row[k]:.6g}" if isinstance(row.get(k), float) else row.get(k, ""))
                for k in SUMMARY_COLUMNS
            }
        )
    atomic_write_text(path, buf.getvalue())


# ----------------------------------------------------------------------------------------------
# figures


def _order(names: Sequence[str]) -> list[str]:
    known = [n for n in ALL_LEARNERS if n in names]
    return known + sorted(n for n in names if n not in ALL_LEARNERS)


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
        for learner in _order([lr for lr, ts in groups if ts == space]):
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


# ----------------------------------------------------------------------------------------------
# html

CAPTIONS = {
    "F1": "Histograms of the outcomes explored, cumulative over time (one run per algorithm, "
    "small task space; paper Fig. 3).",
    "F2": "Mean benchmark error vs movements: mean and 95% t-interval over seeds (paper Fig. 4).",
    "F3": "Self-generated goals in the large task space, one panel per run, zoomed on the "
    "reachable space (paper Fig. 5).",
    "F4": "Benchmark set, teaching set and the outcomes of the random runs (paper Fig. 2).",
    "F5": "The active learner (beyond the paper): share of movements per strategy and teacher, "
    "over time, for goals in each specialist's region (mean over runs); error curves with the "
    "demonstrations used so far (dashed, right axis).",
}

CSS = """
body{font-family:system-ui,sans-serif;margin:2em auto;max-width:1150px;color:#222}
table{border-collapse:collapse;margin:0.6em 0 1.4em;font-size:13px}
th,td{border:1px solid #ccc;padding:3px 7px;text-align:right}
th{background:#f0f0f0} td.l,th.l{text-align:left}
.held{background:#dff0d8}.not-held{background:#f2dede}.not-tested{background:#eee}
img{max-width:100%;border:1px solid #ddd} figcaption{font-size:13px;color:#555}
pre{background:#f7f7f7;padding:0.6em;font-size:12px;overflow-x:auto}
"""


def _e(x: object) -> str:
    return html.escape(str(x))


def _num(x: object, fmt: str = ".4g") -> str:
    if isinstance(x, float | int) and not isinstance(x, bool):
        return "" if isinstance(x, float) and math.isnan(x) else format(x, fmt)
    return _e(x)


def _table(header: Sequence[str], rows: Sequence[Sequence[object]], left: int = 1) -> str:
    h = "".join(f'<th class="{"l" if i < left else ""}">{_e(c)}</th>' for i, c in enumerate(header))
    body = []
    for row in rows:
        cells = "".join(
            f'<td class="{"l" if i < left else ""}">{_num(c)}</td>' for i, c in enumerate(row)
        )
        body.append(f"<tr>{cells}</tr>")
    return f"<table><tr>{h}</tr>{''.join(body)}</table>"


def _claims_html(claims: Sequence[Claim]) -> str:
    rows = []
    for c in claims:
        cls = c.verdict.replace(" ", "-")
        rows.append(
            f'<tr class="{cls}"><td class="l">{_e(c.id)}</td><td class="l">{_e(c.statement)}</td>'
            f'<td class="l"><b>{_e(c.verdict)}</b></td><td class="l">{_e(c.summary)}</td></tr>'
        )
    head = (
        '<table id="claims"><tr><th class="l">claim</th><th class="l">statement</th>'
        '<th class="l">verdict</th><th class="l">numbers</th></tr>'
    )
    tests = [
        (
            c.id,
            t.description,
            t.test,
            t.alternative,
            t.n_a,
            t.n_b,
            t.mean_a,
            t.mean_b,
            t.estimate,
            f"[{t.ci_low:.3g}, {t.ci_high:.3g}]",
            t.statistic,
            t.df,
            t.p_value,
            t.effect_size,
        )
        for c in claims
        for t in c.tests
    ]
    detail = _table(
        [
            "claim",
            "test",
            "kind",
            "H1",
            "n a",
            "n b",
            "mean a",
            "mean b / ref",
            "estimate",
            "bootstrap 95% CI",
            "t",
            "df",
            "p",
            "effect size",
        ],
        tests,
        left=4,
    )
    return head + "".join(rows) + "</table>" + "<h3>Tests</h3>" + detail


def _budget_html(rows: Sequence[dict[str, Any]]) -> str:
    """Mean share of movements per strategy, and of exact replays, per condition."""
    by: dict[str, list[dict[str, Any]]] = {}
    for r in rows:
        if r.get("status") == "done" and "exact_replays" in r:
            by.setdefault(r["condition"], []).append(r)
    table = [
        (cond, len(rs), *(f"{np.mean([r.get(c, 0.0) for r in rs]):.1%}" for c in BUDGET_COLUMNS))
        for cond, rs in by.items()
    ]
    head = ["condition", "runs", *STRATEGY_NAMES.values(), "exact replays"]
    note = (
        "<p>Share of movements per strategy; exact replays: share of the inverse-model "
        "movements (exploit, local) whose action repeats an earlier one bit for bit.</p>"
    )
    return note + _table(head, table)


def _timing_html(runs: Sequence[RunRecord], sweep: dict[str, Any] | None) -> str:
    rows = []
    total = dict.fromkeys((*TIME_PARTS, "compute"), 0.0)
    for (learner, space), rs in sorted(group_runs(runs).items()):
        ts = [run_time(r.result) for r in rs if r.result is not None]
        if not ts:
            continue
        mean = {k: float(np.mean([t[k] for t in ts])) for k in total}
        for k in total:
            total[k] += float(np.sum([t[k] for t in ts]))
        shares = [f"{mean[k] / mean['compute']:.0%}" if mean["compute"] else "" for k in TIME_PARTS]
        rows.append(
            (
                f"{learner}-{space}",
                len(ts),
                mean["compute"],
                *[mean[k] for k in TIME_PARTS],
                *shares,
            )
        )
    out = _table(
        [
            "condition",
            "runs",
            "mean s/run",
            *[f"{k} s" for k in TIME_PARTS],
            *[f"{k} %" for k in TIME_PARTS],
        ],
        rows,
    )
    if total["compute"]:
        parts = ", ".join(f"{k} {total[k] / total['compute']:.0%}" for k in TIME_PARTS)
        out += f"<p>All runs: {total['compute']:.1f} s of compute ({parts}).</p>"
    sessions = (sweep or {}).get("sessions") or []
    if sessions:
        srows = [
            (
                s.get("started"),
                s.get("executor"),
                s.get("wall_s"),
                (s.get("counts") or {}).get("done"),
                (s.get("counts") or {}).get("skipped"),
                (s.get("counts") or {}).get("failed"),
            )
            for s in sessions
        ]
        out += "<h3>Sweep sessions</h3>" + _table(
            ["started", "executor", "wall s", "runs done", "skipped (already done)", "failed"],
            srows,
            left=2,
        )
    return out


def render_html(
    *,
    title: str,
    claims: Sequence[Claim],
    conditions: Sequence[ConditionSummary],
    rows: Sequence[dict[str, Any]],
    figures: dict[str, str],
    runs: Sequence[RunRecord],
    sweep: dict[str, Any] | None,
    benchmark: BenchmarkSet,
) -> str:
    parts = [
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{_e(title)}</title>"
        f"<style>{CSS}</style></head><body>",
        f"<h1>{_e(title)}</h1>",
        f"<p>sgim {_e(__version__)}, built {_e(datetime.now(UTC).isoformat(timespec='seconds'))}"
        f" from {len([r for r in runs if r.complete])} complete runs; benchmark: "
        f"{len(benchmark.goals)} goals ({_e(benchmark.provenance)}).</p>",
        "<h2>Claims (algorithms §8)</h2>",
        _claims_html(claims),
        "<details><summary>How the claims are measured (sgim.analysis.claims)</summary><pre>"
        + _e(claims_module.__doc__ or "")
        + "</pre></details>",
        "<h2>Results per condition</h2>",
        _table(
            ["condition", "runs", "final mean error", "95% CI", "final coverage", "95% CI"],
            [
                (
                    f"{c.learner}-{c.task_space}",
                    c.n,
                    c.error_mean,
                    f"[{c.error_ci[0]:.4g}, {c.error_ci[1]:.4g}]",
                    c.coverage_mean,
                    f"[{c.coverage_ci[0]:.3g}, {c.coverage_ci[1]:.3g}]",
                )
                for c in sorted(conditions, key=lambda c: (_order([c.learner]), c.task_space))
            ],
        ),
        "<h2>Figures</h2>",
    ]
    for name, data in figures.items():
        parts.append(
            f'<figure id="{name}"><img alt="{name}" src="data:image/png;base64,{data}">'
            f"<figcaption><b>{name}</b>: {_e(CAPTIONS.get(name, ''))}</figcaption></figure>"
        )
    parts.append("<h2>Where the time went</h2>" + _timing_html(runs, sweep))
    parts.append("<h2>Where the budget went</h2>" + _budget_html(rows))
    bad = [r for r in rows if r.get("status") != "done"]
    if bad:
        parts.append("<h2>Runs not complete</h2>")
        parts.append(
            _table(
                ["run", "status", "error"],
                [
                    (f"{r['condition']}/seed-{r['seed_index']}", r["status"], r.get("error", ""))
                    for r in bad
                ],
                left=3,
            )
        )
    parts.append("<h2>Runs</h2>")
    parts.append(
        _table(
            ["condition", "seed", "status", "final error", "coverage", "compute s"],
            [
                (
                    r["condition"],
                    r["seed_index"],
                    r["status"],
                    r.get("final_mean_error", ""),
                    r.get("final_coverage", ""),
                    r.get("compute_s", ""),
                )
                for r in rows
            ],
            left=3,
        )
    )
    if sweep is not None:
        parts.append(
            "<h2>Preset</h2><pre>" + _e(json.dumps(sweep.get("preset"), indent=2)) + "</pre>"
        )
    if runs:
        parts.append(
            "<h2>A run's configuration</h2><pre>"
            + _e(json.dumps(runs[0].record, indent=2))
            + "</pre>"
        )
    parts.append("</body></html>")
    return "\n".join(parts)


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


__all__ = [
    "Report",
    "build_report",
    "f1_data",
    "f2_data",
    "f3_data",
    "f5_data",
    "make_figures",
    "summary_rows",
    "write_summary_csv",
]
