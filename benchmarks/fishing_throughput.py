"""Fishing-rod throughput: casts per second on 1 and 2 threads against raw MuJoCo stepping.

Runs ``--casts`` (1000) random casts (default noise) as one batch on 1 thread, then on 2
threads, then as ``B = 1`` calls (the sequential learner's case). The baseline is a plain Python
loop of ``mujoco.mj_step`` over the same model for the same number of physics steps as the
1-thread batch simulated (``FishingRod.steps_simulated``, which includes the few steps past each
landing), and the same loop on 2 Python threads with one ``MjData`` each (how much parallelism
the machine gave during the run). On a shared machine wall-clock numbers are bounded by the free
cores, so the table adds what does not depend on them: ratios of CPU time (process time of all
threads), CPU time per cast on 1 and 2 threads, and the share of wall time spent outside
``mujoco.rollout`` (the serial part, which gives an Amdahl bound for 2 free cores). Each
measurement is repeated ``--repeats`` times, interleaved, keeping the fastest. It also prints
the share of DIVERGED and TIMEOUT casts and the line stretch (``FishingRod.line_stretch``, the
noise-free casts of the same actions: median, 99th percentile and maximum). Run:

    python benchmarks/fishing_throughput.py   # table + benchmarks/results/fishing_throughput.json
"""

from __future__ import annotations

import argparse
import os
import platform
import threading
import time
from pathlib import Path

import mujoco
import numpy as np
from rich.console import Console
from rich.table import Table

from sgim.envs.fishing import FishingRod
from sgim.io import atomic_write_json

#: the paper protocol's number of casts (algorithms §8: 4 algorithms x 2 task spaces x >= 10 seeds x
#: 5000 movements = 400k, plus evaluation casts, reachable-space and teaching-set construction)
PROTOCOL_CASTS = 600_000


def raw_steps(env: FishingRod, n_steps: int, threads: int) -> tuple[float, float]:
    """Wall and CPU seconds of ``threads`` Python threads running ``n_steps`` ``mj_step`` in all."""
    model = env.model
    per = n_steps // threads
    datas = []
    for _ in range(threads):
        d = mujoco.MjData(model)
        mujoco.mj_setState(model, d, env._state0, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        d.ctrl[:6] = env._rest_q
        datas.append(d)

    def loop(d: mujoco.MjData) -> None:
        for _ in range(per):
            mujoco.mj_step(model, d)

    workers = [threading.Thread(target=loop, args=(d,)) for d in datas]
    t0, c0 = time.perf_counter(), time.process_time()
    for w in workers:
        w.start()
    for w in workers:
        w.join()
    scale = n_steps / (per * threads)
    return (time.perf_counter() - t0) * scale, (time.process_time() - c0) * scale


class RolloutTimer:
    """Wraps an env's rollout pool to add up the wall time spent inside ``rollout`` calls."""

    def __init__(self, env: FishingRod) -> None:
        self.inner = env._pool
        self.seconds = 0.0
        env._pool = self

    def rollout(self, *args: object, **kwargs: object) -> object:
        t0 = time.perf_counter()
        try:
            return self.inner.rollout(*args, **kwargs)
        finally:
            self.seconds += time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--casts", type=int, default=1000)
    parser.add_argument("--single", type=int, default=200, help="casts for the B = 1 timing")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--out", type=Path, default=Path(__file__).parent / "results" / "fishing_throughput.json"
    )
    args = parser.parse_args()

    actions = np.random.default_rng(args.seed).uniform(-1.0, 1.0, (args.casts, 24))
    env1, env2 = FishingRod(threads=1), FishingRod(threads=2)
    timer = RolloutTimer(env1)
    best: dict[str, float] = {}
    steps = 0
    identical = True
    for _ in range(args.repeats):
        env1.steps_simulated = 0
        timer.seconds = 0.0
        t0, c0 = time.perf_counter(), time.process_time()
        out1 = env1.execute(actions, np.random.default_rng(1))
        wall = time.perf_counter() - t0
        if wall < best.get("batch_1", np.inf):
            best["batch_1"], best["cpu_1"] = wall, time.process_time() - c0
            best["python_fraction"] = 1.0 - timer.seconds / wall
        steps = env1.steps_simulated
        t0, c0 = time.perf_counter(), time.process_time()
        out2 = env2.execute(actions, np.random.default_rng(1))
        wall = time.perf_counter() - t0
        if wall < best.get("batch_2", np.inf):
            best["batch_2"], best["cpu_2"] = wall, time.process_time() - c0
        identical &= bool(np.array_equal(out1.outcomes, out2.outcomes))
        rng = np.random.default_rng(1)
        t0 = time.perf_counter()
        for a in actions[: args.single]:
            env1.execute(a[None, :], rng)
        best["single"] = min(best.get("single", np.inf), time.perf_counter() - t0)
        wall, cpu = raw_steps(env1, steps, 1)
        if wall < best.get("raw_1", np.inf):
            best["raw_1"], best["raw_cpu_1"] = wall, cpu
        best["raw_2"] = min(best.get("raw_2", np.inf), raw_steps(env1, steps, 2)[0])

    n = args.casts
    stretch = env1.line_stretch(actions)  # noise-free casts of the same actions
    stretch = stretch[np.all(np.isfinite(stretch), axis=1)]
    counts = np.bincount(out1.status, minlength=4)
    rate1, rate2 = n / best["batch_1"], n / best["batch_2"]
    rate_single = args.single / best["single"]
    raw_rate1 = n / best["raw_1"]  # casts/s if casts cost exactly their steps in a Python loop
    result = {
        "casts": n,
        "timestep": env1.timestep,
        "steps_per_cast": steps / n,
        "status_counts": counts.tolist(),
        "diverged_share": float(counts[3] / n),
        "timeout_share": float(counts[1] / n),
        "stretch_median": float(np.median(stretch[:, 0])),
        "stretch_p99": float(np.quantile(stretch[:, 0], 0.99)),
        "stretch_max": float(stretch[:, 0].max()),
        "segment_stretch_p99": float(np.quantile(stretch[:, 1], 0.99)),
        "casts_per_s_1_thread": rate1,
        "casts_per_s_2_threads": rate2,
        "casts_per_s_single_calls": rate_single,
        "raw_step_casts_per_s_1_thread": raw_rate1,
        "raw_step_us": 1e6 * best["raw_1"] / steps,
        "cast_step_us": 1e6 * best["batch_1"] / steps,
        "ratio_to_raw_stepping": rate1 / raw_rate1,
        "ratio_to_raw_stepping_cpu_time": best["raw_cpu_1"] / best["cpu_1"],
        "speedup_2_threads": rate2 / rate1,
        "raw_speedup_2_threads": best["raw_1"] / best["raw_2"],
        "single_call_overhead_us": 1e6 * (1 / rate_single - 1 / rate1),
        "python_fraction_1_thread": best["python_fraction"],
        "amdahl_bound_2_threads": 1.0
        / (best["python_fraction"] + (1 - best["python_fraction"]) / 2),
        "cpu_s_per_cast_1_thread": best["cpu_1"] / n,
        "cpu_s_per_cast_2_threads": best["cpu_2"] / n,
        "threads_bit_identical": identical,
        "protocol_minutes_2_cores": PROTOCOL_CASTS / rate2 / 60.0,
        "repeats": args.repeats,
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs",
        "mujoco": mujoco.__version__,
    }
    table = Table(title=f"fishing throughput ({n} random casts, best of {args.repeats})")
    table.add_column("measure")
    table.add_column("value", justify="right")
    rows = [
        (f"steps per cast ({1e3 * env1.timestep:g} ms)", f"{result['steps_per_cast']:.0f}"),
        ("DIVERGED share (target <= 0.5 %)", f"{result['diverged_share']:.2%}"),
        ("TIMEOUT share (target <= 10 %)", f"{result['timeout_share']:.2%}"),
        ("line stretch, median", f"{result['stretch_median']:.2%}"),
        ("line stretch, 99th percentile (target <= 3 %)", f"{result['stretch_p99']:.2%}"),
        ("line stretch, max", f"{result['stretch_max']:.2%}"),
        ("casts/s, 1 thread (batch; target >= 150)", f"{rate1:.0f}"),
        ("casts/s, 2 threads (batch)", f"{rate2:.0f}"),
        ("casts/s, B = 1 calls", f"{rate_single:.0f}"),
        ("raw mj_step loop, us/step", f"{result['raw_step_us']:.2f}"),
        ("casts, us/step (1 thread)", f"{result['cast_step_us']:.2f}"),
        ("ratio to raw stepping, wall (target >= 0.90)", f"{result['ratio_to_raw_stepping']:.2f}"),
        ("ratio to raw stepping, CPU time", f"{result['ratio_to_raw_stepping_cpu_time']:.2f}"),
        ("speedup 1 -> 2 threads (target >= 1.8)", f"{result['speedup_2_threads']:.2f}"),
        ("raw mj_step speedup on 2 threads (machine)", f"{result['raw_speedup_2_threads']:.2f}"),
        ("B = 1 per-call overhead (us)", f"{result['single_call_overhead_us']:.0f}"),
        ("time outside mj rollout, 1 thread", f"{result['python_fraction_1_thread']:.1%}"),
        ("Amdahl bound for 2 free cores", f"{result['amdahl_bound_2_threads']:.2f}"),
        ("CPU ms per cast, 1 thread", f"{1e3 * result['cpu_s_per_cast_1_thread']:.2f}"),
        ("CPU ms per cast, 2 threads", f"{1e3 * result['cpu_s_per_cast_2_threads']:.2f}"),
        ("1 and 2 threads bit-identical", str(identical)),
        (
            f"{PROTOCOL_CASTS:,} casts on 2 threads (min)",
            f"{result['protocol_minutes_2_cores']:.1f}",
        ),
    ]
    for row in rows:
        table.add_row(*row)
    Console().print(table)
    atomic_write_json(args.out, result)


if __name__ == "__main__":
    main()
