"""A sweep directory on disk: its layout, the rows of its ``sweep.json`` (:class:`RunState`), and
reading it back (:func:`load_runs`, :func:`read_sweep_file`) for the report.

``<out>/sweep.json`` holds the preset, every run's state and each session's wall time;
``<out>/runs/<condition>/seed-<k>/`` holds one run (``sgim.experiment``'s files);
``benchmark.json`` and ``teaching.json`` are the sets the runs used, kept for the report.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

import numpy as np

from sgim.config import ConfigError
from sgim.experiment.run_config import RunConfig
from sgim.experiment.rundir import CONFIG_FILE, TRACE_FILE, load_run
from sgim.io import load_arrays

SWEEP_FILE = "sweep.json"
RUNS_DIR = "runs"
BENCHMARK_FILE = "benchmark.json"
TEACHING_FILE = "teaching.json"
LOCK_FILE = ".sweep.lock"

RunStatus = Literal["pending", "done", "skipped", "failed", "cancelled"]


@dataclass
class RunState:
    """What the sweep knows of one run (a row of ``sweep.json``)."""

    key: str
    condition: str
    learner: str
    task_space: str
    seed_index: int
    seed: int
    dir: str
    status: RunStatus = "pending"
    error: str | None = None
    traceback: str | None = None
    wall_s: float | None = None
    final: dict[str, Any] | None = None
    timing_s: dict[str, float] | None = None
    host: str | None = None
    attempts: int = 0

    def to_dict(self) -> dict[str, Any]:
        return dict(vars(self))


@dataclass
class RunRecord:
    """A run directory of a sweep, as saved: config, evaluations, result, trace (lazily)."""

    condition: str
    seed_index: int
    path: Path
    record: dict[str, Any]
    evaluations: dict[str, np.ndarray]
    result: dict[str, Any] | None

    @property
    def config(self) -> dict[str, Any]:
        cfg: dict[str, Any] = self.record["config"]
        return cfg

    @property
    def learner(self) -> str:
        return str(self.config["learner"])

    @property
    def label(self) -> str:
        """The condition's learner label: the learner, or a preset variant's name."""
        suffix = f"-{self.task_space}"
        c = self.condition
        return c[: -len(suffix)] if c.endswith(suffix) else self.learner

    @property
    def task_space(self) -> str:
        return str(self.config["task_space"])

    @property
    def seed(self) -> int:
        return int(self.config["seed"])

    #: why the run is not complete and intact (``complete_run_problem``), None if it is
    problem: str | None = None

    @property
    def complete(self) -> bool:
        return self.result is not None and self.problem is None

    @cached_property
    def trace(self) -> dict[str, np.ndarray]:
        """The arrays of ``trace.npz`` (complete runs); ``ConfigError`` naming a damaged one."""
        try:
            return load_arrays(self.path / TRACE_FILE)
        except ValueError as exc:
            raise ConfigError(f"run {self.path}: {exc}; rerun the sweep to repair it") from None

    @property
    def final_error(self) -> float:
        return float(self.evaluations["mean_error"][-1])

    @property
    def final_coverage(self) -> float:
        return float(self.evaluations["coverage"][-1])


def load_runs(out: str | Path, *, complete_only: bool = True) -> list[RunRecord]:
    """Every run under ``out/runs/<condition>/seed-<k>/``, sorted by condition then seed."""
    root = Path(out) / RUNS_DIR
    records = []
    for cfg_path in sorted(root.glob(f"*/seed-*/{CONFIG_FILE}")):
        run_dir = cfg_path.parent
        try:
            k = int(run_dir.name.removeprefix("seed-"))
        except ValueError:
            continue
        try:
            data = load_run(run_dir)
            RunConfig.from_dict(data["record"]["config"])
        except (ValueError, ConfigError) as exc:
            raise ConfigError(f"run {run_dir}: {exc}") from None
        rows = data["evaluations"]
        cols = {c: np.array([r[c] for r in rows], dtype=float) for c in (rows[0] if rows else {})}
        rec = RunRecord(
            run_dir.parent.name,
            k,
            run_dir,
            data["record"],
            cols,
            data["result"],
            data["problem"],
        )
        if rec.complete or not complete_only:
            records.append(rec)
    records.sort(key=lambda r: (r.condition, r.seed_index))
    return records


def group_runs(runs: Sequence[RunRecord]) -> dict[tuple[str, str], list[RunRecord]]:
    """Runs by ``(label, task_space)`` (the label is the learner unless a preset variant)."""
    groups: dict[tuple[str, str], list[RunRecord]] = {}
    for r in runs:
        groups.setdefault((r.label, r.task_space), []).append(r)
    return groups


def read_sweep_file(out: str | Path) -> dict[str, Any] | None:
    path = Path(out) / SWEEP_FILE
    if not path.is_file():
        return None
    try:
        record = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise ConfigError(f"results: {path} is damaged ({exc})") from None
    if not isinstance(record, dict) or not isinstance(record.get("runs", {}), dict):
        raise ConfigError(f"results: {path} is damaged (not an sgim sweep file)")
    fields = ("condition", "learner", "task_space", "seed_index", "seed", "status")
    for key, st in (record.get("runs") or {}).items():
        if not isinstance(st, dict) or any(f not in st for f in fields):
            raise ConfigError(f"results: {path} is damaged (run {key!r} lacks {fields})")
    return dict(record)


__all__ = [
    "BENCHMARK_FILE",
    "LOCK_FILE",
    "RUNS_DIR",
    "SWEEP_FILE",
    "TEACHING_FILE",
    "RunRecord",
    "RunState",
    "RunStatus",
    "group_runs",
    "load_runs",
    "read_sweep_file",
]
