"""Where the benchmark error of the default learner comes from, on the analytic environments.

After a real ``sgim run`` (the default SAGG-RIAC, ``--movements`` movements), its memory is
rebuilt from ``trace.npz`` and its inverse model asked for every benchmark goal ``y_g``. Means
over the goals, in outcome units:

- ``error``: the run's final mean benchmark error (one noisy execution per goal);
- ``noise_free``: ``D(f(a_inv(y_g)), y_g)`` with ``f`` the noise-free forward map: the model's bias;
- ``best_in_memory``: ``min_i D(f(a_i), y_g)`` over the stored actions: how close the data are;
- ``clean_memory``: ``noise_free`` of the same model on the same actions stored with their
  noise-free outcomes, and ``clean_memory_noisy`` its expected error with outcome noise;
- ``noise_floor``: the expected error of a perfect action, ``E |n|``.

``clean_memory`` far below ``noise_free`` with ``best_in_memory`` small says that the data are
there and the model's estimate from noisy outcomes is the limit; ``best_in_memory`` large says
that exploration has not covered the goals. Run:

    python benchmarks/error_sources.py                      # 3 seeds, both classic arms
    python benchmarks/error_sources.py --seeds 1 --envs arm7-classic

It prints the table and writes ``benchmarks/results/error_sources.json``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np
from rich.table import Table

from _shared import default_run, finish
from sgim.envs import make_env
from sgim.inverse import InverseModel
from sgim.memory import Memory
from sgim.sets import default_benchmark

ENVS = ("arm7-classic", "arm50-classic")
MEASURES = (
    "error",
    "noise_free",
    "best_in_memory",
    "clean_memory",
    "clean_memory_noisy",
    "noise_floor",
)
#: noisy executions per goal for the expected errors
DRAWS = 30


def sources(env_name: str, seed: int, movements: int) -> dict[str, float]:
    """The measures of the module docstring for one run."""
    env = make_env(env_name)
    forward = getattr(env, "forward", None)
    noise = float(getattr(env, "noise", 0.0))
    if forward is None:
        raise SystemExit(f"--envs: {env_name} has no noise-free forward map")
    record, actions, outcomes = default_run(env_name, seed, movements)
    goals = default_benchmark(env).goals
    model, space = InverseModel(), env.motor_space
    noisy = model.new_memory(space.dim, goals.shape[1])
    noisy.add(actions, outcomes)
    true_outcomes = forward(actions)
    clean = model.new_memory(space.dim, goals.shape[1])
    clean.add(actions, true_outcomes)
    rng = np.random.default_rng(seed)

    def bias(memory: Memory) -> tuple[float, float]:
        reached = forward(model.infer(memory, goals, space))
        draws = reached[None] + rng.normal(0.0, noise, (DRAWS, *goals.shape))
        return (
            float(np.linalg.norm(reached - goals, axis=1).mean()),
            float(np.linalg.norm(draws - goals, axis=2).mean()),
        )

    nearest_true = np.linalg.norm(true_outcomes[None] - goals[:, None], axis=2).min(axis=1)
    clean_free, clean_noisy = bias(clean)
    floor = np.linalg.norm(rng.normal(0.0, noise, (DRAWS, *goals.shape)), axis=2).mean()
    return {
        "error": float(record["final"]["mean_error"]),
        "noise_free": bias(noisy)[0],
        "best_in_memory": float(nearest_true.mean()),
        "clean_memory": clean_free,
        "clean_memory_noisy": clean_noisy,
        "noise_floor": float(floor),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--movements", type=int, default=5000)
    ap.add_argument("--envs", nargs="+", default=list(ENVS))
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results/error_sources.json"))
    args = ap.parse_args()
    t0 = time.perf_counter()
    table = Table(title=f"error sources at {args.movements} movements, mean +- sd over seeds")
    for col in ("env", *MEASURES):
        table.add_column(col)
    results: list[dict[str, Any]] = []
    for env_name in args.envs:
        rows = [sources(env_name, s, args.movements) for s in range(args.seeds)]
        arr = np.array([[r[m] for m in MEASURES] for r in rows])
        mean = arr.mean(axis=0)
        sd = arr.std(axis=0, ddof=1) if args.seeds > 1 else np.zeros_like(mean)
        table.add_row(env_name, *(f"{m:.4f} +- {d:.4f}" for m, d in zip(mean, sd, strict=True)))
        results.append(
            {
                "env": env_name,
                "mean": dict(zip(MEASURES, mean.tolist(), strict=True)),
                "sd": dict(zip(MEASURES, sd.tolist(), strict=True)),
                "per_seed": rows,
            }
        )
    finish(table, "error_sources.py", args, t0, results)


if __name__ == "__main__":
    main()
