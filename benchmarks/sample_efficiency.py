"""Sample efficiency of the learners and low levels: mean benchmark error after 1000, 2000 and
5000 movements, mean +- sd over seeds, on the classic arms and ``rare``.

Variants: random motor babbling; goal-random and SAGG-RIAC with the default ``local`` low level;
SAGG-RIAC with the ``paper`` low level (the paper read literally); and SAGG-RIAC's ``local`` low
level with each inverse model (``docs/inverse_model.md``). Every run is a real ``sgim run``
(``sgim.experiment.run``) in a temporary directory. Run:

    python benchmarks/sample_efficiency.py                 # 5 seeds x 5000, ~15 min on 2 cores
    python benchmarks/sample_efficiency.py --seeds 2 --envs arm7-classic
    python benchmarks/sample_efficiency.py --variants "sagg-riac local + gp" \
        --out benchmarks/results/sample_efficiency_gp.json

It prints the table and writes ``benchmarks/results/sample_efficiency.json`` (``--out``).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import csv
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from sgim.experiment import EVALUATION_FILE, RunConfig, run
from sgim.io import atomic_write_json
from sgim.learners.sagg_riac import PAPER_INVERSE, PAPER_LOW_LEVEL

CHECKPOINTS = (1000, 2000, 5000)
#: variant name -> (learner, learner_params)
VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    "random": ("random", {}),
    "random (paper inverse)": ("random", {"inverse": PAPER_INVERSE}),
    "goal-random": ("goal-random", {}),
    "sagg-riac": ("sagg-riac", {}),
    "sagg-riac paper low level": ("sagg-riac", PAPER_LOW_LEVEL),
    "sagg-riac local + nearest": ("sagg-riac", {"inverse": {"kind": "nearest"}}),
    "sagg-riac local + reliability": ("sagg-riac", {"inverse": {"kind": "reliability"}}),
    "sagg-riac local + gp": ("sagg-riac", {"inverse": {"kind": "gp"}}),
    "sagg-riac 10 goals per ask": ("sagg-riac", {"goals_per_ask": 10}),
    "sagg-riac 50 goals per ask": ("sagg-riac", {"goals_per_ask": 50}),
    "sagg-riac local + gp linear mean": (
        "sagg-riac",
        {"inverse": {"kind": "gp", "gp_mean": "linear"}},
    ),
    # a model to perform, another to explore: the gp reads the memory, local-linear learns
    "sagg-riac, gp evaluation": ("sagg-riac", {"evaluation_inverse": {"kind": "gp"}}),
    "goal-random, gp evaluation": ("goal-random", {"evaluation_inverse": {"kind": "gp"}}),
    "random, gp evaluation": ("random", {"inverse": {"kind": "gp"}}),
    "sagg-riac local + gp likelihood": (
        "sagg-riac",
        {"inverse": {"kind": "gp", "gp_hyper": "likelihood"}},
    ),
}
ENVS = ("arm50-classic", "arm7-classic", "rare")


def one(env: str, variant: str, seed: int, movements: int) -> list[float]:
    learner, params = VARIANTS[variant]
    config = RunConfig.from_dict(
        {
            "env": env,
            "learner": learner,
            "learner_params": params,
            "movements": movements,
            "eval_every": 1000,
            "seed": seed,
        }
    )
    with tempfile.TemporaryDirectory() as tmp:
        run(config, Path(tmp) / "run")
        with (Path(tmp) / "run" / EVALUATION_FILE).open() as fh:
            rows = {int(r["movement"]): float(r["mean_error"]) for r in csv.DictReader(fh)}
    return [rows[m] for m in CHECKPOINTS if m <= movements]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--movements", type=int, default=5000)
    ap.add_argument("--envs", nargs="+", default=list(ENVS))
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results/sample_efficiency.json"))
    args = ap.parse_args()
    jobs = [(e, v, s) for e in args.envs for v in args.variants for s in range(args.seeds)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        futures = {j: pool.submit(one, *j, args.movements) for j in jobs}
        errors = {j: f.result() for j, f in futures.items()}
    wall = time.perf_counter() - t0
    marks = [m for m in CHECKPOINTS if m <= args.movements]
    table = Table(title=f"mean benchmark error, mean +- sd over {args.seeds} seeds")
    for col in ("env", "variant", *(f"{m}" for m in marks)):
        table.add_column(col)
    results: list[dict[str, Any]] = []
    for e in args.envs:
        for v in args.variants:
            arr = np.array([errors[(e, v, s)] for s in range(args.seeds)])
            mean, sd = arr.mean(axis=0), arr.std(axis=0, ddof=1) if args.seeds > 1 else 0 * arr[0]
            table.add_row(e, v, *(f"{m:.4f} +- {d:.4f}" for m, d in zip(mean, sd, strict=True)))
            results.append(
                {
                    "env": e,
                    "variant": v,
                    "movements": marks,
                    "mean": mean.tolist(),
                    "sd": sd.tolist(),
                    "per_seed": arr.tolist(),
                }
            )
    Console().print(table)
    atomic_write_json(
        args.out,
        {
            "command": "python benchmarks/sample_efficiency.py "
            f"--seeds {args.seeds} --movements {args.movements} --envs {' '.join(args.envs)}"
            + (
                ""
                if args.variants == list(VARIANTS)
                else " --variants " + " ".join(f'"{v}"' for v in args.variants)
            )
            + f" --out {args.out}",
            "wall_s": wall,
            "results": results,
        },
    )
    print(f"wrote {args.out} ({wall:.0f} s)")


if __name__ == "__main__":
    main()
