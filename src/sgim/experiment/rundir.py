"""A run directory on disk: its files, their records, and whether a run in it is complete.

The run directory holds

- ``config.json``: the resolved configuration, seed, package versions and git revision;
- ``evaluation.csv``: one row per evaluation (every ``eval_every`` movements, and at 0);
- ``trace.npz``: per movement the action, outcome, goal, competence, strategy, goal mode and
  status, plus the demonstrations received (movement, action or NaN for an outcome-only
  teacher, outcome, source, teacher index and requested goal or NaN; written at the end);
- ``checkpoint.npz``: the whole state after the last evaluation; ``run(..., resume=True)``
  continues from it and ends byte-identical to an uninterrupted run;
- ``result.json``: written last (final evaluation, timing, inputs, and ``budget``: the share of
  movements per strategy and of exact replays, ``sgim.budget``); its presence (with a readable
  ``trace.npz`` of the right length) marks the run complete.

One process at a time works in a run directory: ``run`` holds an exclusive lock on
``.run.lock`` inside it (``sgim.io.hold_lock``). ``config.json``, the checkpoint and
``result.json`` record the run's *inputs* (the resolved configuration, the SHA-256 of every file
it names, the sgim version; ``sgim.experiment.inputs``); a resume whose inputs differ is
refused, naming the input.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

from sgim.config import ConfigError
from sgim.experiment.evaluation import EVALUATION_COLUMNS, Evaluation
from sgim.experiment.run_config import RunConfig
from sgim.experiment.trace import MOVEMENT_ARRAYS
from sgim.io import npz_shapes
from sgim.provenance import git_revision, git_source_changed, machine, versions

CONFIG_FILE = "config.json"
EVALUATION_FILE = "evaluation.csv"
TRACE_FILE = "trace.npz"
CHECKPOINT_FILE = "checkpoint.npz"
RESULT_FILE = "result.json"
RUN_LOCK_FILE = ".run.lock"


def make_run_dir(out_dir: Path) -> bool:
    """Create ``out_dir`` (and its parents); True if this call created it."""
    try:
        out_dir.parent.mkdir(parents=True, exist_ok=True)
        out_dir.mkdir()
    except FileExistsError:
        if not out_dir.is_dir():
            raise ConfigError(f"out: {out_dir} is a file, not a directory") from None
        return False
    except OSError as exc:
        raise ConfigError(f"out: cannot create {out_dir} ({exc.strerror or exc})") from None
    return True


def remove_if_empty(path: Path) -> None:
    try:
        path.rmdir()
    except OSError:
        pass


def evaluation_csv(evaluations: list[Evaluation]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=list(EVALUATION_COLUMNS), lineterminator="\n")
    writer.writeheader()
    for ev in evaluations:
        writer.writerow(
            {k: (f"{v:.10g}" if isinstance(v, float) else v) for k, v in ev.row().items()}
        )
    return buf.getvalue()


def config_record(config: RunConfig, inputs: dict[str, Any]) -> dict[str, Any]:
    return {
        "config": config.to_dict(),
        "inputs": inputs,
        "versions": versions(),
        "machine": machine(),
        "git_revision": git_revision(),
        "git_source_changed": git_source_changed(),
    }


def read_config_record(out_dir: Path) -> dict[str, Any] | None:
    """The parsed ``config.json`` of ``out_dir`` (None if absent); ``ConfigError`` if damaged."""
    path = out_dir / CONFIG_FILE
    if not path.exists():
        return None
    try:
        record = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise ConfigError(f"out: {path} is not a valid sgim run config ({exc})") from None
    if not isinstance(record, dict) or not isinstance(record.get("config"), dict):
        raise ConfigError(f"out: {path} is not a valid sgim run config (no 'config' table)")
    return record


def record_config(out_dir: Path, record: dict[str, Any]) -> RunConfig:
    try:
        return RunConfig.from_dict(record["config"])
    except ConfigError as exc:
        raise ConfigError(
            f"out: {out_dir / CONFIG_FILE} is not a valid sgim run config ({exc})"
        ) from None


def complete_run_problem(out_dir: str | Path) -> str | None:
    """Why the run in ``out_dir`` is not complete and intact, or None if it is.

    Complete: ``result.json`` parses, and ``trace.npz`` is a readable npz whose per-movement
    arrays (``outcomes`` at least) have ``config.movements`` rows (headers only; cheap).
    """
    d = Path(out_dir)
    try:
        record = read_config_record(d)
        if record is None:
            return f"no {CONFIG_FILE}"
        movements = int(record["config"]["movements"])
    except (ConfigError, KeyError, TypeError, ValueError) as exc:
        return str(exc)
    try:
        json.loads((d / RESULT_FILE).read_text())
    except FileNotFoundError:
        return f"no {RESULT_FILE}"
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
        return f"{d / RESULT_FILE} is damaged ({type(exc).__name__}: {exc})"
    if not (d / TRACE_FILE).is_file():
        return f"{d / TRACE_FILE} is missing"
    try:
        shapes = npz_shapes(d / TRACE_FILE)
    except ValueError as exc:
        return str(exc)
    if "outcomes" not in shapes:
        return f"{d / TRACE_FILE} is damaged (no 'outcomes' array)"
    for key in MOVEMENT_ARRAYS:
        shape = shapes.get(key)
        if shape is not None and (not shape or shape[0] != movements):
            return f"{d / TRACE_FILE} is damaged ({key!r} has shape {shape}, not {movements} rows)"
    return None


def load_run(out: str | Path) -> dict[str, Any]:
    """Config, evaluations and (if complete) result of a run directory.

    ``problem`` is None for an intact complete run, else why it is not (``complete_run_problem``).
    A damaged ``config.json``, ``evaluation.csv`` or ``result.json`` raises ``ValueError`` naming
    the file.
    """
    out_dir = Path(out)
    record = read_config_record(out_dir)
    if record is None:
        raise ValueError(f"{out_dir} is not an sgim run directory (no {CONFIG_FILE})")
    rows: list[dict[str, Any]] = []
    ev_path = out_dir / EVALUATION_FILE
    if ev_path.is_file():
        rows = _read_evaluations(ev_path)
    result_path = out_dir / RESULT_FILE
    result = None
    if result_path.is_file():
        try:
            result = json.loads(result_path.read_text())
        except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
            raise ValueError(f"{result_path} is damaged ({exc})") from None
        if not isinstance(result, dict):
            raise ValueError(f"{result_path} is damaged (not a JSON object)")
    problem = complete_run_problem(out_dir) if result is not None else "no result.json"
    return {"record": record, "evaluations": rows, "result": result, "problem": problem}


def _read_evaluations(path: Path) -> list[dict[str, float]]:
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            header = reader.fieldnames or []
            missing = [c for c in EVALUATION_COLUMNS if c not in header]
            if missing or len(set(header)) != len(header):
                raise ValueError(f"header {header} (expected {list(EVALUATION_COLUMNS)})")
            rows = []
            for r in reader:
                if None in r or any(v is None for v in r.values()):
                    raise ValueError(f"line {reader.line_num} has the wrong number of fields")
                rows.append({k: float(v) for k, v in r.items()})
            return rows
    except (OSError, UnicodeDecodeError, ValueError, csv.Error) as exc:
        raise ValueError(f"{path} is damaged ({exc})") from None
