"""Learner cost per movement (ask + tell, environment excluded) against memory size.

SAGG-RIAC's memory and goal tree are pre-filled to 1k, 10k and 100k movements (random actions
and their outcomes in memory; goals with their competences in the tree), then ``--moves``
ask/tell cycles are timed with the environment's execution outside the timer. Variants, all
timed in the same run so that their ratios are meaningful on a loaded machine:

- ``default``: the default learner (``local`` low level, local-linear inverse model, action
  neighbourhoods computed on demand: ``docs/performance.md``);
- ``kept-lists``: the same learner on a memory that keeps every point's neighbourhood up to date
  on insert (the design before issue 12: one float32 scan over all actions per insert);
- ``paper``: the paper's low level and reliability-weighted model (``PAPER_LOW_LEVEL``);
- ``rod-gp``: the default low level with the inverse model the fishing rod gives its goal
  learners (``FishingRod.inverse_defaults``: the ``gp`` at width 0.5, noise 0.04);
- ``50-goals``: the default learner drawing 50 goals per ask (``goals_per_ask = 50``, the run's
  ``batch``): one stacked inverse-model pass and one neighbour search per batch.

Every variant is asked for up to 50 movements per ask, as a run asks (``RunConfig.batch``).

Random actions are the worst case for any index (nothing clusters). Run:

    python benchmarks/learner_cost.py            # table + benchmarks/results/learner_cost.json
"""

from __future__ import annotations

import os

# one BLAS thread, as in a sweep worker: the memory's scans are memory-bound and threads only
# contend on this 2-core machine (set before numpy is imported)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
from rich.console import Console  # noqa: E402
from rich.table import Table  # noqa: E402

from sgim.competence import competence  # noqa: E402
from sgim.config import build_dataclass  # noqa: E402
from sgim.envs import PlanarArm  # noqa: E402
from sgim.envs.fishing import FishingRod  # noqa: E402
from sgim.io import atomic_write_json  # noqa: E402
from sgim.learners import SaggRiac  # noqa: E402
from sgim.learners.sagg_riac import PAPER_LOW_LEVEL, SaggRiacParams  # noqa: E402
from sgim.memory import Memory  # noqa: E402

SIZES = (1_000, 10_000, 100_000)
VARIANTS = ("default", "kept-lists", "paper", "rod-gp", "50-goals")
#: movements a run lets a learner propose per ask (``RunConfig.batch``)
BATCH = 50
#: ``learner_params`` of each variant (``kept-lists`` changes the memory, below)
VARIANT_PARAMS: dict[str, dict[str, Any]] = {
    "paper": PAPER_LOW_LEVEL,
    "rod-gp": {"inverse": dict(FishingRod.inverse_defaults)},
    "50-goals": {"goals_per_ask": BATCH},
}


def make_learner(joints: int, variant: str, seed: int) -> tuple[SaggRiac, PlanarArm]:
    env = PlanarArm(joints=joints, joint_range=np.pi / 3, length_ratio=1.0, noise=0.005)
    params = build_dataclass(SaggRiacParams, VARIANT_PARAMS.get(variant, {}), "learner_params")
    learner = SaggRiac(
        motor_space=env.motor_space,
        task_space=env.outcome_space,
        rest_outcome=env.rest_outcome,
        rng=np.random.default_rng(seed + 1),
        params=params,
    )
    if variant == "kept-lists":
        learner.memory = Memory(joints, 2, neighbourhood_k=params.inverse.k_local)
    return learner, env


def prefill(learner: SaggRiac, env: PlanarArm, n: int, rng: np.random.Generator) -> None:
    actions = env.motor_space.sample(rng, n)
    outcomes = env.execute(actions, rng).outcomes
    learner.memory.add(actions, outcomes)
    goals = learner.task_space.sample(rng, n)
    gammas = competence(goals, outcomes, env.rest_outcome)
    for g, c in zip(goals, gammas, strict=True):
        learner.interest.update(g, float(c))


def time_learner(joints: int, size: int, moves: int, seed: int, variant: str) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    learner, env = make_learner(joints, variant, seed)
    prefill(learner, env, size, rng)
    spent, done = 0.0, 0
    while done < moves:
        t0 = time.perf_counter()
        proposal = learner.ask(min(BATCH, moves - done))
        done += len(proposal)
        t1 = time.perf_counter()
        result = env.execute(proposal.actions, rng)
        t2 = time.perf_counter()
        learner.tell(proposal, result)
        t3 = time.perf_counter()
        spent += (t1 - t0) + (t3 - t2)
    return {"ms_per_movement": 1e3 * spent / moves}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--moves", type=int, default=1000)
    parser.add_argument("--joints", type=int, nargs="+", default=[24, 50])
    parser.add_argument("--sizes", type=int, nargs="+", default=list(SIZES))
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=VARIANTS)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--out", type=Path, default=Path(__file__).parent / "results" / "learner_cost.json"
    )
    args = parser.parse_args()
    sizes = sorted(args.sizes)
    rows: list[dict[str, Any]] = []
    # untimed warm-up: the first timed row otherwise pays for first calls (imports, caches)
    time_learner(args.joints[0], sizes[0], 200, args.seed, args.variants[0])
    for joints in args.joints:
        for size in sizes:
            for variant in args.variants:  # interleaved: the variants see the same load
                r = time_learner(joints, size, args.moves, args.seed, variant)
                rows.append({"n_a": joints, "memory": size, "variant": variant, **r})
                print(f"  {joints} {size} {variant}: {r['ms_per_movement']:.3f} ms", flush=True)
    table = Table(title="SAGG-RIAC learner time per movement (ask+tell, env excluded)")
    for col in ("n_a", "memory", "variant", "ms/movement", f"ratio to {sizes[0]:,}", "vs default"):
        table.add_column(col, justify="right")
    for r in rows:
        same = [q for q in rows if q["n_a"] == r["n_a"] and q["variant"] == r["variant"]]
        base = next(q for q in same if q["memory"] == sizes[0])
        default = next(
            (q for q in rows if q["n_a"] == r["n_a"] and q["memory"] == r["memory"])
            if "default" not in args.variants
            else (
                q
                for q in rows
                if q["n_a"] == r["n_a"] and q["memory"] == r["memory"] and q["variant"] == "default"
            )
        )
        r["ratio_to_smallest"] = r["ms_per_movement"] / base["ms_per_movement"]
        r["ratio_to_default"] = r["ms_per_movement"] / default["ms_per_movement"]
        table.add_row(
            str(r["n_a"]),
            f"{r['memory']:,}",
            r["variant"],
            f"{r['ms_per_movement']:.3f}",
            f"{r['ratio_to_smallest']:.2f}",
            f"{r['ratio_to_default']:.2f}",
        )
    Console().print(table)
    command = "python benchmarks/learner_cost.py " + " ".join(
        f"--{k} {' '.join(map(str, v)) if isinstance(v, list) else v}"
        for k, v in (
            ("moves", args.moves),
            ("joints", args.joints),
            ("sizes", sizes),
            ("variants", args.variants),
            ("out", args.out),
        )
    )
    atomic_write_json(args.out, {"command": command, "moves": args.moves, "rows": rows})


if __name__ == "__main__":
    main()
