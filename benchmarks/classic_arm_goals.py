"""Write the shipped test goals of the classic arm presets (``sgim/data/<preset>/benchmark.json``).

100 goals uniform in the reachable part of each preset's task space
(``sgim.envs.arm.reachable_goals``, seed 2011); the benchmark grid is the usual 26 x 16 over the
goals' bounding box (it only serves the coverage statistic). About 20 s for ``arm7-classic`` and
several minutes for ``arm50-classic`` (bounded least squares in 50-D).

    python benchmarks/classic_arm_goals.py [--preset arm7-classic] [--out src/sgim/data]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from sgim.envs import PlanarArm, make_env
from sgim.envs.arm import reachable_goals
from sgim.io import atomic_write_json
from sgim.sets import BENCHMARK_GRID, BenchmarkSet, GridCells
from sgim.spaces import Box

SEED = 2011
N_GOALS = 100


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", action="append", choices=["arm50-classic", "arm7-classic"])
    ap.add_argument("--out", type=Path, default=Path("src/sgim/data"))
    args = ap.parse_args()
    for name in args.preset or ["arm7-classic", "arm50-classic"]:
        env = make_env(name)
        assert isinstance(env, PlanarArm)
        goals = reachable_goals(env, env.outcome_space, N_GOALS, np.random.default_rng(SEED))
        grid = GridCells(Box(goals.min(axis=0), goals.max(axis=0)), BENCHMARK_GRID)
        prov = (
            f"python benchmarks/classic_arm_goals.py --preset {name}: {N_GOALS} goals uniform in "
            f"the reachable part of the task space, seed {SEED}"
        )
        bench = BenchmarkSet(goals, grid, prov)
        path = args.out / name / "benchmark.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_json(path, bench.to_json())
        print(f"{name}: {len(goals)} goals -> {path}")
        print(json.dumps({"min_radius": float(np.linalg.norm(goals, axis=1).min())}))


if __name__ == "__main__":
    main()
