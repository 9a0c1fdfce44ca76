"""Per-call cost of the memory and the inverse model as the memory grows (algorithms §2).

For each action dimension (PlanarArm with 24 and 50 joints, 2-D outcomes) the memory is filled
with random actions and their noisy outcomes to each size, then a learner-like loop is timed:
per movement one ``nearest_outcomes(goal, 1)``, one ``InverseModel.infer`` for the goal and one
``add`` of the executed pair (the action: the inferred one, or a random one with probability
``min(1, D(y_c, y_g) / D(y_g, y_org))`` as in algorithms §2). Also timed: ``infer`` on a batch
of 129 goals (the evaluation), and the fill (inserting the random points). Goals are uniform in the
outcome box ``[-1, 1]^2``. Times are CPU time of this process (``time.process_time``; robust to
other load on a shared machine) and wall time, in microseconds per call.

    OPENBLAS_NUM_THREADS=1 python benchmarks/memory_cost.py            # full table
    python benchmarks/memory_cost.py --sizes 1000 10000 --movements 200  # quicker

Writes ``benchmarks/results/memory_cost.json``.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")  # before numpy: one BLAS thread (see sgim.memory)

import argparse  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
from scipy.spatial import cKDTree  # noqa: E402

from sgim.envs.arm import PlanarArm  # noqa: E402
from sgim.inverse import InverseModel  # noqa: E402
from sgim.io import atomic_write_json  # noqa: E402
from sgim.memory import action_sq_distances  # noqa: E402

RESULTS = Path(__file__).parent / "results" / "memory_cost.json"
OPS = ("add", "nearest", "infer", "movement", "infer_batch129")


def _clock() -> tuple[float, float]:
    return time.process_time(), time.perf_counter()


def measure(n_a: int, sizes: list[int], movements: int, seed: int) -> list[dict[str, Any]]:
    """Rows ``{n_a, size, fill_us, <op>_us, <op>_wall_us}`` for one action dimension."""
    root = np.random.SeedSequence([seed, n_a])
    fill_rng, loop_rng, env_rng = (np.random.default_rng(s) for s in root.spawn(3))
    env = PlanarArm(joints=n_a, joint_range=float(np.pi / 3), length_ratio=0.9)
    motor, y_org = env.motor_space, env.rest_outcome
    model = InverseModel()
    memory = model.new_memory(n_a, 2)  # the default model's indexing (on-demand neighbourhoods)
    rows: list[dict[str, Any]] = []
    for size in sizes:
        todo = size - len(memory)
        acts = motor.sample(fill_rng, todo)
        outs = env.execute(acts, env_rng).outcomes
        c0, w0 = _clock()
        memory.add(acts, outs)
        c1, w1 = _clock()
        row: dict[str, Any] = {"n_a": n_a, "size": size, "fill_us": (c1 - c0) / todo * 1e6}
        cpu = dict.fromkeys(OPS, 0.0)
        wall = dict.fromkeys(OPS, 0.0)
        goals = loop_rng.uniform(-1.0, 1.0, size=(movements, 2))
        explore = loop_rng.random(movements)
        randoms = motor.sample(loop_rng, movements)
        for i in range(movements):
            g = goals[i]
            c0, w0 = _clock()
            dist, _ = memory.nearest_outcomes(g, 1)
            c1, w1 = _clock()
            a = model.infer(memory, g, motor)
            c2, w2 = _clock()
            ref = float(np.linalg.norm(g - y_org))
            if explore[i] < (min(1.0, float(dist[0]) / ref) if ref > 0 else 1.0):
                a = randoms[i]
            y = env.execute(a[None, :], env_rng).outcomes[0]
            c3, w3 = _clock()
            memory.add(a, y)
            c4, w4 = _clock()
            for op, c, w in (("nearest", c1 - c0, w1 - w0), ("infer", c2 - c1, w2 - w1)):
                cpu[op] += c
                wall[op] += w
            cpu["add"] += c4 - c3
            wall["add"] += w4 - w3
            cpu["movement"] += (c2 - c0) + (c4 - c3)
            wall["movement"] += (w2 - w0) + (w4 - w3)
        batch = loop_rng.uniform(-1.0, 1.0, size=(129, 2))
        reps = 5
        c0, w0 = _clock()
        for _ in range(reps):
            model.infer(memory, batch, motor)
        c1, w1 = _clock()
        cpu["infer_batch129"] = (c1 - c0) / reps * movements  # per call after / movements
        wall["infer_batch129"] = (w1 - w0) / reps * movements
        # the floor of a kept-list insert or an on-demand query: the float32 sgemv over all
        # stored actions (see sgim.memory)
        x = randoms[0]
        xx = float(x @ x)
        band = memory._band(xx)
        c0, w0 = _clock()
        for _ in range(reps * 10):
            memory._scan(x, xx, len(memory), band)
        c1, w1 = _clock()
        row["scan_us"] = (c1 - c0) / (reps * 10) * 1e6
        # the alternative design: a kd-tree over the actions, 10 queries for K_l (k = 5)
        tree = cKDTree(memory.actions)
        probe = memory.actions[loop_rng.integers(0, len(memory), 10)]
        c0, w0 = _clock()
        tree.query(probe, k=5)
        c1, w1 = _clock()
        row["kdtree10_us"] = (c1 - c0) * 1e6
        # why trees cannot prune here: the 5th neighbour is not much nearer than a typical point
        d2 = np.stack([action_sq_distances(memory.actions, p) for p in probe[:3]])
        row["nn5_over_median_d2"] = float(np.mean(np.sort(d2, 1)[:, 5] / np.median(d2, 1)))
        for op in OPS:
            row[f"{op}_us"] = cpu[op] / movements * 1e6
            row[f"{op}_wall_us"] = wall[op] / movements * 1e6
        rows.append(row)
        print(
            f"  n_a={n_a:3d} size={size:7d} fill {row['fill_us']:7.1f} scan {row['scan_us']:6.1f} "
            f"kdtree10 {row['kdtree10_us']:8.0f} nn5/med {row['nn5_over_median_d2']:.2f}  "
            + "  ".join(f"{op} {row[f'{op}_us']:8.1f}" for op in OPS),
            flush=True,
        )
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 100000])
    parser.add_argument("--dims", type=int, nargs="+", default=[24, 50])
    parser.add_argument("--movements", type=int, default=500)
    parser.add_argument("--seed", type=int, default=2011)
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    sizes = sorted(args.sizes)
    rows = []
    for n_a in args.dims:
        rows.extend(measure(n_a, sizes, args.movements, args.seed))
    ratios = {}
    for n_a in args.dims:
        mine = {r["size"]: r for r in rows if r["n_a"] == n_a}
        lo, hi = mine[sizes[0]], mine[sizes[-1]]
        ratios[str(n_a)] = {op: hi[f"{op}_us"] / lo[f"{op}_us"] for op in OPS}
    header = f"{'n_a':>4} {'size':>7} {'fill':>8} {'scan':>8} " + " ".join(
        f"{op:>15}" for op in OPS
    )
    print("\nCPU us per call (wall in parentheses for movement)")
    print(header)
    for r in rows:
        print(
            f"{r['n_a']:>4} {r['size']:>7} {r['fill_us']:>8.1f} {r['scan_us']:>8.1f} "
            + " ".join(f"{r[f'{op}_us']:>15.1f}" for op in OPS)
            + f"   ({r['movement_wall_us']:.1f})"
        )
    for n_a, rat in ratios.items():
        print(
            f"ratio {sizes[-1]}/{sizes[0]}, n_a={n_a}: "
            + "  ".join(f"{op} {v:.2f}" for op, v in rat.items())
        )
    atomic_write_json(
        args.out,
        {
            "command": "python benchmarks/memory_cost.py "
            + " ".join(
                f"--{k} {' '.join(map(str, v)) if isinstance(v, list) else v}"
                for k, v in (("sizes", sizes), ("dims", args.dims), ("movements", args.movements))
            ),
            "unit": "microseconds per call, CPU time (process_time); *_wall_us: wall time",
            "movement": "nearest_outcomes(goal, 1) + infer(goal) + add(a, y)",
            "infer_batch129": "one infer call on 129 goals",
            "scan": "the bare float32 sgemv over all stored actions (an insert's floor)",
            "kdtree10": "10 action-space 5-NN queries with a cKDTree over the actions (CPU)",
            "nn5_over_median_d2": "5th-neighbour over median squared action distance",
            "machine": {
                "python": platform.python_version(),
                "cpu": platform.processor(),
                "cores": os.cpu_count(),
                "numpy": np.__version__,
            },
            "rows": rows,
            "ratios": ratios,
        },
    )
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
