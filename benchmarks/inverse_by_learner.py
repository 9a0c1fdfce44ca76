"""Each learner's memory evaluated with each inverse model: which model serves which data.

For the finished runs of a sweep (``--sweep DIR``, e.g. the output of ``sgim reproduce --preset
paper``), the memory a run ended with is rebuilt from its ``trace.npz`` (the demonstrations at
the movement they arrived before, then the movements whose status is OK) and the sweep's
benchmark is evaluated with each inverse model of ``MODELS``: the mean over goals of
``D(y_g, y_f)``, one noisy execution per goal. Every model of one run sees the same noise (a
generator seeded by the run's seed index), so the comparison is paired. The data are fixed:
this asks which model reads a given memory best, not how a learner would explore with it.

    python benchmarks/inverse_by_learner.py --sweep results-paper --seeds 3
    python benchmarks/inverse_by_learner.py --sweep results-paper --conditions random-small

It prints the table and writes ``benchmarks/results/inverse_by_learner.json``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import json
import time
from pathlib import Path
from typing import Any

import numpy as np
from rich.table import Table

from _shared import finish
from sgim.envs import make_env
from sgim.envs.base import Status
from sgim.inverse import InverseModel
from sgim.memory import FloatArray
from sgim.sets.data import BenchmarkSet

#: name -> the inverse model evaluated
MODELS: dict[str, InverseModel] = {
    "local-linear": InverseModel(),
    "gp, width 0.5, noise 0.04": InverseModel(kind="gp", length_scale=0.5, noise=0.04),
}


def final_memory(trace: Any) -> tuple[FloatArray, FloatArray]:
    """The actions and outcomes of a run's final memory, in the order the run stored them."""
    ok = trace["status"] == Status.OK
    n = len(ok)
    demo_at = np.asarray(trace["demo_movement"], dtype=float) - 0.5  # before its movement
    demo_a = np.asarray(trace["demo_actions"], dtype=float)  # (demonstrations, n_a)
    has_action = ~np.isnan(demo_a).any(axis=1)  # outcome-only demonstrations have none
    when = np.concatenate([demo_at[has_action], np.arange(n, dtype=float)[ok]])
    actions = np.concatenate([demo_a[has_action], trace["actions"][ok]])
    outcomes = np.concatenate([trace["demo_outcomes"][has_action], trace["outcomes"][ok]])
    order = np.argsort(when, kind="stable")
    return actions[order], outcomes[order]


def errors(run_dir: Path, seed_index: int, env: Any, goals: FloatArray) -> dict[str, float]:
    """Mean benchmark error of each model on the run's final memory."""
    with np.load(run_dir / "trace.npz") as trace:
        actions, outcomes = final_memory(trace)
    out = {}
    for name, model in MODELS.items():
        memory = model.new_memory(env.motor_space.dim, goals.shape[1])
        memory.add(actions, outcomes)
        inferred = model.infer(memory, goals, env.motor_space)
        res = env.execute(inferred, np.random.default_rng(seed_index))
        out[name] = float(np.mean(np.linalg.norm(res.outcomes - goals, axis=1)))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep", type=Path, required=True, help="a finished sweep's --out folder")
    ap.add_argument("--seeds", type=int, default=3, help="runs per condition (seed-0 ...)")
    ap.add_argument("--conditions", nargs="+", default=None, help="default: all of the sweep's")
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results/inverse_by_learner.json"))
    args = ap.parse_args()
    t0 = time.perf_counter()
    record = json.loads((args.sweep / "sweep.json").read_text())
    preset = record["preset"]
    env = make_env(preset["env"], **preset["env_params"])
    goals = BenchmarkSet.load(args.sweep / "benchmark.json").goals
    conditions = args.conditions or sorted(p.name for p in (args.sweep / "runs").iterdir())
    table = Table(title=f"mean benchmark error on each run's final memory ({args.sweep})")
    table.add_column("condition")
    for name in MODELS:
        table.add_column(name, justify="right")
    table.add_column("better with the gp", justify="right")
    results: list[dict[str, Any]] = []
    for condition in conditions:
        per_run = []
        for k in range(args.seeds):
            run_dir = args.sweep / "runs" / condition / f"seed-{k}"
            if (run_dir / "result.json").is_file():
                per_run.append(errors(run_dir, k, env, goals))
        if not per_run:
            continue
        cells = {
            name: (float(np.mean(v)), float(np.std(v, ddof=1)) if len(v) > 1 else 0.0)
            for name in MODELS
            for v in [[r[name] for r in per_run]]
        }
        names = list(MODELS)
        wins = sum(r[names[1]] < r[names[0]] for r in per_run)
        results.append({"condition": condition, "runs": per_run, "mean_sd": cells})
        table.add_row(
            condition,
            *(f"{m:.4f} ± {s:.4f}" for m, s in cells.values()),
            f"{wins} of {len(per_run)}",
        )
    finish(table, "inverse_by_learner.py", args, t0, results)


if __name__ == "__main__":
    main()
