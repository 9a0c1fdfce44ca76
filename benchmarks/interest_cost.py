"""Cost of the SAGG-RIAC interest model: time per (sample + update) at 1k, 10k, 100k goals.

One model is driven for ``max(checkpoints)`` movements on a synthetic competence landscape (a
reachable disk whose competence improves with visits, at a speed that depends on position;
``γ = -1`` outside). For each checkpoint ``N`` we time the ``W = min(N/2, 5000)`` movements that
end at ``N`` goals; only the model's ``sample`` and ``update`` calls are timed. Repeated over
seeds; the table shows medians. Writes ``benchmarks/results/interest_cost.json``.

    /work/venv/bin/python benchmarks/interest_cost.py [--repeats 3] [--dim 2]
"""

from __future__ import annotations

import argparse
import math
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from sgim.interest import InterestModel, InterestParams, _best_cut
from sgim.io import atomic_write_json
from sgim.spaces import Box

RESULTS = Path(__file__).resolve().parent / "results" / "interest_cost.json"


class Landscape:
    """Competence of an attempt at a goal: improves with visits to a 32^d grid cell."""

    def __init__(self, dim: int, rng: np.random.Generator) -> None:
        self.dim = dim
        self.rng = rng
        self.centre = np.full(dim, 0.2)
        self.visits: dict[tuple[int, ...], int] = {}

    def __call__(self, goal: np.ndarray) -> float:
        r = float(np.linalg.norm(goal - self.centre))
        if r > 0.6:
            return -1.0
        cell = tuple(int(v) for v in np.floor((goal + 1.0) * 16.0))
        k = self.visits.get(cell, 0)
        self.visits[cell] = k + 1
        tau = 5.0 + 100.0 * r  # easy near the centre, slow at the rim
        sim = -min(1.0, math.exp(-k / tau) + 0.05 * self.rng.random())
        return sim if sim <= -0.05 else 0.0


def run_once(seed: int, dim: int, checkpoints: list[int]) -> list[dict[str, Any]]:
    rng = np.random.default_rng(seed)
    model = InterestModel(Box.cube(dim), InterestParams())
    land = Landscape(dim, np.random.default_rng(seed + 1))
    rows = []
    windows = {n: min(n // 2, 5000) for n in checkpoints}
    t_sample = t_update = 0.0
    steps = max(checkpoints)
    clock = time.perf_counter
    for t in range(1, steps + 1):
        starts = [n for n in checkpoints if t == n - windows[n] + 1]
        if starts:
            t_sample = t_update = 0.0
        t0 = clock()
        goal, _ = model.sample(rng)
        t1 = clock()
        gamma = land(goal)
        t2 = clock()
        model.update(goal, gamma)
        t3 = clock()
        t_sample += t1 - t0
        t_update += t3 - t2
        if t in windows:
            w = windows[t]
            leaves = model.leaves()
            rows.append(
                {
                    "goals": t,
                    "window": w,
                    "sample_us": 1e6 * t_sample / w,
                    "update_us": 1e6 * t_update / w,
                    "total_us": 1e6 * (t_sample + t_update) / w,
                    "leaves": len(leaves),
                    "max_depth": max(r.depth for r in leaves),
                }
            )
    return rows


def split_search_cost(dim: int, sizes: tuple[int, ...] = (101, 1001, 10001)) -> dict[int, float]:
    """Median time of one ``_best_cut`` over ``n`` distinct random goals (a leaf to split)."""
    rng = np.random.default_rng(0)
    out = {}
    low, high = np.full(dim, -1.0), np.full(dim, 1.0)
    for n in sizes:
        x = rng.uniform(-1, 1, size=(n, dim))
        gam = -rng.uniform(0, 1, size=n)
        times = []
        for _ in range(max(3, 2000 // n)):
            t0 = time.perf_counter()
            _best_cut(x, gam, 50, low, high)
            times.append(time.perf_counter() - t0)
        out[n] = 1e6 * statistics.median(times)
    return out


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--dim", type=int, default=2)
    ap.add_argument("--checkpoints", type=int, nargs="+", default=[1000, 10_000, 100_000])
    ap.add_argument("--out", type=Path, default=RESULTS)
    raw_args = sys.argv[1:] if argv is None else argv
    args = ap.parse_args(raw_args)
    checkpoints = sorted(args.checkpoints)
    t0 = time.perf_counter()
    runs = [run_once(seed, args.dim, checkpoints) for seed in range(args.repeats)]
    wall = time.perf_counter() - t0
    table = []
    for i, n in enumerate(checkpoints):
        per = [r[i] for r in runs]
        row: dict[str, Any] = {"goals": n, "window": per[0]["window"]}
        for key in ("sample_us", "update_us", "total_us", "leaves", "max_depth"):
            row[key] = statistics.median(p[key] for p in per)
        row["total_us_all"] = [p["total_us"] for p in per]
        table.append(row)
    ratio = table[-1]["total_us"] / table[0]["total_us"]
    splits = split_search_cost(args.dim)
    print(f"interest model cost, task space [-1,1]^{args.dim}, defaults {InterestParams()}")
    print(f"median over {args.repeats} seeds; W = timed movements ending at N goals")
    head = f"{'goals N':>9} {'W':>6} {'sample us':>10} {'update us':>10} {'total us':>9}"
    print(head + f" {'leaves':>7} {'depth':>6}")
    for r in table:
        print(
            f"{r['goals']:>9} {r['window']:>6} {r['sample_us']:>10.2f} {r['update_us']:>10.2f}"
            f" {r['total_us']:>9.2f} {r['leaves']:>7.0f} {r['max_depth']:>6.0f}"
        )
    print(f"ratio total({checkpoints[-1]}) / total({checkpoints[0]}) = {ratio:.2f}")
    print(
        "one split search (distinct random goals): "
        + ", ".join(f"n={n}: {us:.0f} us" for n, us in splits.items())
    )
    print(f"wall time {wall:.1f} s for {args.repeats} x {max(checkpoints)} movements")
    result = {
        "command": " ".join(["python benchmarks/interest_cost.py", *raw_args]),
        "dim": args.dim,
        "repeats": args.repeats,
        "params": InterestParams().to_json(),
        "rows": table,
        "ratio_last_first": ratio,
        "split_search_us": {str(n): us for n, us in splits.items()},
        "wall_s": wall,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "machine": platform.machine(),
        "processor": platform.processor(),
    }
    atomic_write_json(args.out, result)
    print(f"wrote {args.out}")
    return result


if __name__ == "__main__":
    main()
