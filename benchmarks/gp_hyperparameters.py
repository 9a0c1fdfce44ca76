"""Which kernel width and noise the ``gp`` model's likelihood picks, environment by environment.

After a real ``sgim run`` of SAGG-RIAC with the local-linear inverse model (the library's default;
on the rod it is not the default any more, since this benchmark's answer made the ``gp`` the
rod's: the evidence must not depend on its conclusion; ``--movements`` movements, small task space),
its memory is rebuilt from ``trace.npz`` and ``InverseModel(kind="gp", gp_hyper="likelihood")``
reports, for every benchmark goal, the grid point ``(length scale in median neighbour distances,
noise sd)`` its neighbourhood's marginal likelihood chose (``InverseModel.gp_hyperparameters``;
``docs/inverse_model.md``). The share of goals per grid point says whether one fixed setting
can suit an environment. Run:

    python benchmarks/gp_hyperparameters.py                 # arm7, arm50, the rod; ~1 min
    python benchmarks/gp_hyperparameters.py --envs arm7-classic --seeds 2

It prints the table and writes ``benchmarks/results/gp_hyperparameters.json``.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import time
from collections import Counter
from pathlib import Path
from typing import Any

from rich.table import Table

from _shared import default_run, finish
from sgim.envs import make_env
from sgim.inverse import InverseModel
from sgim.sets import default_benchmark

ENVS = ("arm7-classic", "arm50-classic", "fishing")
#: the inverse model of the runs whose memories are asked
LOCAL_LINEAR = {"kind": "local-linear"}
#: grid points listed per environment, most chosen first
TOP = 4


def choices(env_name: str, seed: int, movements: int) -> Counter[tuple[float, float]]:
    """How often each grid point is chosen over the benchmark goals, after one default run."""
    env = make_env(env_name)
    # local-linear, the library's default: the rod's own default (the ``gp`` this benchmark's
    # answer chose) would make the evidence depend on its conclusion
    _, actions, outcomes = default_run(env_name, seed, movements, {"inverse": LOCAL_LINEAR})
    goals = default_benchmark(env).goals
    model = InverseModel(kind="gp", gp_hyper="likelihood")
    memory = model.new_memory(env.motor_space.dim, goals.shape[1])
    memory.add(actions, outcomes)
    picked = (model.gp_hyperparameters(memory, g) for g in goals)
    return Counter((round(scale, 6), round(sd, 6)) for scale, sd in picked)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--movements", type=int, default=5000)
    ap.add_argument("--envs", nargs="+", default=list(ENVS))
    ap.add_argument("--out", type=Path, default=Path("benchmarks/results/gp_hyperparameters.json"))
    args = ap.parse_args()
    t0 = time.perf_counter()
    table = Table(title=f"grid points chosen by the likelihood, after {args.movements} movements")
    for col in ("env", "goals", *(f"choice {i + 1}: (scale, sd) share" for i in range(TOP))):
        table.add_column(col)
    results: list[dict[str, Any]] = []
    for env_name in args.envs:
        counts: Counter[tuple[float, float]] = Counter()
        for s in range(args.seeds):
            counts += choices(env_name, s, args.movements)
        total = sum(counts.values())
        ranked = counts.most_common()
        cells = [f"({sc:g}, {sd:g}) {n / total:.2f}" for (sc, sd), n in ranked[:TOP]]
        table.add_row(env_name, str(total), *cells, *([""] * (TOP - len(cells))))
        results.append(
            {
                "env": env_name,
                "goals": total,
                "choices": [
                    {"length_scale": sc, "noise": sd, "count": n} for (sc, sd), n in ranked
                ],
            }
        )
    finish(table, "gp_hyperparameters.py", args, t0, results)


if __name__ == "__main__":
    main()
