"""Learner cost per movement (ask + tell, environment excluded) against memory size.

SAGG-RIAC's memory and goal tree are pre-filled to 1k, 10k and 100k movements (random actions
and their outcomes in memory; goals with their competences in the tree), then ``--moves``
ask/tell cycles are timed with the environment's execution outside the timer. Run:

    python benchmarks/learner_cost.py            # table + benchmarks/results/learner_cost.json
"""

from __future__ import annotations

import os

# one BLAS thread, as in a sweep worker: the memory's scans are memory-bound and threads only
# contend on this 2-core machine (set before numpy is imported)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse
import time
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from sgim.competence import competence
from sgim.envs import PlanarArm
from sgim.io import atomic_write_json
from sgim.learners import SaggRiac

SIZES = (1_000, 10_000, 100_000)


def prefill(learner: SaggRiac, env: PlanarArm, n: int, rng: np.random.Generator) -> None:
    actions = env.motor_space.sample(rng, n)
    outcomes = env.execute(actions, rng).outcomes
    learner.memory.add(actions, outcomes)
    goals = learner.task_space.sample(rng, n)
    gammas = competence(goals, outcomes, env.rest_outcome)
    for g, c in zip(goals, gammas, strict=True):
        learner.interest.update(g, float(c))


def time_learner(joints: int, size: int, moves: int, seed: int) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    env = PlanarArm(joints=joints, joint_range=np.pi / 3, length_ratio=1.0, noise=0.005)
    learner = SaggRiac(
        motor_space=env.motor_space,
        task_space=env.outcome_space,
        rest_outcome=env.rest_outcome,
        rng=np.random.default_rng(seed + 1),
    )
    prefill(learner, env, size, rng)
    spent = 0.0
    exploits = 0
    for _ in range(moves):
        t0 = time.perf_counter()
        proposal = learner.ask()
        t1 = time.perf_counter()
        result = env.execute(proposal.actions, rng)
        t2 = time.perf_counter()
        learner.tell(proposal, result)
        t3 = time.perf_counter()
        spent += (t1 - t0) + (t3 - t2)
        exploits += int(proposal.strategy[0] == 2)
    return {"ms_per_movement": 1e3 * spent / moves, "exploit_fraction": exploits / moves}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moves", type=int, default=2000)
    parser.add_argument("--joints", type=int, nargs="+", default=[24, 50])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--out", type=Path, default=Path(__file__).parent / "results" / "learner_cost.json"
    )
    args = parser.parse_args()
    rows = []
    for joints in args.joints:
        for size in SIZES:
            r = time_learner(joints, size, args.moves, args.seed)
            rows.append({"n_a": joints, "memory": size, **r})
    table = Table(title="SAGG-RIAC learner time per movement (ask+tell, env excluded)")
    for col in ("n_a", "memory", "ms/movement", "exploit share", f"ratio to {SIZES[0]}"):
        table.add_column(col, justify="right")
    result = {"moves": args.moves, "rows": rows, "ratios": {}}
    for joints in args.joints:
        base = next(r for r in rows if r["n_a"] == joints and r["memory"] == SIZES[0])
        for r in (r for r in rows if r["n_a"] == joints):
            ratio = r["ms_per_movement"] / base["ms_per_movement"]
            r["ratio_to_1k"] = ratio
            table.add_row(
                str(joints),
                f"{r['memory']:,}",
                f"{r['ms_per_movement']:.3f}",
                f"{r['exploit_fraction']:.2f}",
                f"{ratio:.2f}",
            )
    Console().print(table)
    atomic_write_json(args.out, result)


if __name__ == "__main__":
    main()
