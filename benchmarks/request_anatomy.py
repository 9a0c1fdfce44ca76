"""Where SGIM-ACTS's requests went: per specialist region, per teacher, per goal mode and kind.

Reads a sweep folder's ``sgim-acts`` runs (``sgim reproduce --preset teachers...``) and, for the
requests made after movement ``--after`` (1000, as claim C8) with their goal in a specialist's
region, counts them by the teacher asked, the goal mode that chose them (the random share, or
"interest": any other mode, including the tree's low-competence goals under ``choice =
"region"``) and the kind (mimicry: an imitated action; emulation: a shown outcome only), with the
mean distance between the goal asked about and the outcome the teacher showed. It shows whether
the learner could have seen which teacher answers well where (docs/sgim_acts.md §4.4). Run:

    python benchmarks/request_anatomy.py results-teachers-fishing
    python benchmarks/request_anatomy.py DIR --out benchmarks/results/request_anatomy.json
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any, NoReturn

import numpy as np
from rich.console import Console
from rich.table import Table

from sgim.analysis.measures import in_boxes, specialist_regions
from sgim.interest import GoalMode
from sgim.io import atomic_write_json
from sgim.sweep.records import load_runs
from sgim.types import SGIM_ACTS, Strategy


def anatomy(out: Path, after: int) -> list[dict[str, Any]]:
    """One row per (task space, region, teacher): requests by mode and kind, answer distance."""
    counts: dict[tuple[str, str, str], dict[str, Any]] = {}
    gaps: dict[tuple[str, str, str], list[float]] = defaultdict(list)
    for run in load_runs(out):
        if run.learner != SGIM_ACTS:
            continue
        names = list((run.config.get("teacher") or {}).keys())
        t = run.trace
        moved = np.asarray(t["demo_movement"])
        request = np.asarray(t["demo_request"], dtype=float)
        shown = np.asarray(t["demo_outcomes"], dtype=float)
        teacher = np.asarray(t["demo_teacher"])
        for _, region, boxes in specialist_regions(run):
            inside = (moved >= after) & in_boxes(request, boxes)
            for k in np.flatnonzero(inside):
                key = (run.task_space, region, names[int(teacher[k])])
                row = counts.setdefault(key, defaultdict(int))
                m = int(moved[k])
                mode = "random" if t["goal_mode"][m] == GoalMode.RANDOM else "interest"
                kind = "mimicry" if t["strategy"][m] == Strategy.IMITATE else "emulation"
                row[f"{mode} {kind}"] += 1
                row["requests"] += 1
                gaps[key].append(float(np.linalg.norm(request[k] - shown[k])))
    rows = []
    for (space, region, name), row in sorted(counts.items()):
        total = sum(v["requests"] for (s, r, _), v in counts.items() if (s, r) == (space, region))
        rows.append(
            {
                "task_space": space,
                "region": region,
                "teacher": name,
                **dict(row),
                "share": row["requests"] / total,
                "mean_answer_distance": float(np.mean(gaps[(space, region, name)])),
            }
        )
    return rows


def _bad_input(message: str) -> NoReturn:
    print(f"error: {message}", file=sys.stderr)
    raise SystemExit(2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep", type=Path)
    parser.add_argument("--after", type=int, default=1000)
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    if not (args.sweep / "runs").is_dir():
        _bad_input(f"sweep: {args.sweep} holds no sweep (no runs/ folder)")
    rows = anatomy(args.sweep, args.after)
    if not rows:
        _bad_input(
            f"sweep: no {SGIM_ACTS} requests in a specialist's region after movement "
            f"{args.after} in {args.sweep}"
        )
    cols = ("interest mimicry", "interest emulation", "random mimicry", "random emulation")
    table = Table(title=f"sgim-acts requests after movement {args.after}, by specialist region")
    for c in ("space", "region of", "asked", "requests", "share", *cols, "answer distance"):
        table.add_column(c, justify="right")
    for r in rows:
        table.add_row(
            r["task_space"],
            r["region"],
            r["teacher"],
            str(r["requests"]),
            f"{r['share']:.3f}",
            *(str(r.get(c, 0)) for c in cols),
            f"{r['mean_answer_distance']:.3f}",
        )
    Console(width=150).print(table)
    if args.out is not None:
        command = f"python benchmarks/request_anatomy.py {args.sweep} --after {args.after}"
        atomic_write_json(args.out, {"command": command, "rows": rows})


if __name__ == "__main__":
    main()
