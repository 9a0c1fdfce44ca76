"""Pieces two or more benchmark scripts share (imported as a sibling module: the scripts run as
``python benchmarks/NAME.py``, which puts this folder on ``sys.path``)."""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from sgim.envs.base import Status
from sgim.experiment import TRACE_FILE, RunConfig, run
from sgim.io import atomic_write_json
from sgim.memory import FloatArray


def default_run(
    env: str, seed: int, movements: int, learner_params: dict[str, Any] | None = None
) -> tuple[dict[str, Any], FloatArray, FloatArray]:
    """One real run of SAGG-RIAC (default parameters but ``learner_params``; small task space,
    evaluated at its end): its record and the actions and outcomes its memory holds (the OK
    movements of ``trace.npz``)."""
    config = RunConfig(
        env=env,
        movements=movements,
        eval_every=movements,
        seed=seed,
        learner_params=learner_params or {},
    )
    with tempfile.TemporaryDirectory() as tmp:
        record = run(config, Path(tmp) / "run")
        with np.load(Path(tmp) / "run" / TRACE_FILE) as trace:
            ok = trace["status"] == Status.OK
            return record, trace["actions"][ok], trace["outcomes"][ok]


def finish(
    table: Table, script: str, args: argparse.Namespace, t0: float, results: list[dict[str, Any]]
) -> None:
    """Print the table, write ``{command, wall_s, results}`` to ``args.out`` atomically (the
    command line rebuilt from every option in ``args``), say so."""
    wall = time.perf_counter() - t0
    options = (
        f"--{name.replace('_', '-')} {' '.join(map(str, v)) if isinstance(v, list) else v}"
        for name, v in vars(args).items()
        if v is not None  # an option left at its "all" default
    )
    command = f"python benchmarks/{script} {' '.join(options)}"
    out = args.out
    Console().print(table)
    atomic_write_json(out, {"command": command, "wall_s": wall, "results": results})
    print(f"wrote {out} ({wall:.0f} s)")
