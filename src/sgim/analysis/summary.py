"""``summary.csv``: one row per run of a sweep (condition, seed, status, final errors, coverage,
where the time went, the budget per strategy)."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sgim.io import atomic_write_text
from sgim.sweep.preset import ALL_LEARNERS
from sgim.sweep.records import (
    RunRecord,
)
from sgim.types import STRATEGY_NAMES

if TYPE_CHECKING:
    pass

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
    def key(k: str) -> tuple[tuple[int, str], int, int]:
        r = rows[k]
        space = 0 if r["task_space"] == "small" else 1
        return (learner_rank(r["learner"]), space, int(r["seed_index"]))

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


def learner_rank(name: str) -> tuple[int, str]:
    """Sort key of a learner: the presets' order (``ALL_LEARNERS``), then others by name."""
    known = name in ALL_LEARNERS
    return (ALL_LEARNERS.index(name) if known else len(ALL_LEARNERS), "" if known else name)


def ordered_learners(names: Sequence[str]) -> list[str]:
    """The distinct learners of ``names`` in the order of :func:`learner_rank`."""
    return sorted(set(names), key=learner_rank)
