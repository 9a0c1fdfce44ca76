"""The HTML of ``report.html``: captions, tables of conditions, claims, budget and timing, with
the figures embedded as base64 PNG."""

from __future__ import annotations

import html
import json
import math
from collections.abc import Sequence
from datetime import UTC, datetime
from typing import TYPE_CHECKING, Any

import numpy as np

from sgim import __version__
from sgim.analysis import claims as claims_module
from sgim.analysis.claims import (
    Claim,
    ConditionSummary,
)
from sgim.analysis.summary import (
    BUDGET_COLUMNS,
    TIME_PARTS,
    learner_rank,
    run_time,
)
from sgim.sets.data import BenchmarkSet
from sgim.sweep.records import (
    RunRecord,
    group_runs,
)
from sgim.types import STRATEGY_NAMES

if TYPE_CHECKING:
    pass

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
                for c in sorted(conditions, key=lambda c: (learner_rank(c.learner), c.task_space))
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
