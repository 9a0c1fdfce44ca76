"""Compare the fishing line's designs: stretch, stability and speed (docs/fishing.md "The line").

    python benchmarks/fishing_line_designs.py            # 200 random casts per design
    python benchmarks/fishing_line_designs.py --n 1000

For each design of ``sgim.envs.fishing.model.LINE_DESIGNS``, and for variants of the default one
(``VARIANTS``: MuJoCo's default constraint reference, a stiffer one, the previous model's 0.25 s
shortest stroke), the same ``--n`` uniformly random actions (seed ``--seed``, no control noise)
are cast on one thread: the share of each status, the line stretch (``FishingRod.line_stretch``:
line length / rest length - 1, and the largest segment's, maximised over the cast up to the
landing; median and 99th percentile over the casts that landed), and casts per second (wall
clock and CPU time of ``execute``, best of ``--repeats``). Designs are timed interleaved so that
a busy machine slows them alike. Writes ``benchmarks/results/fishing_line_designs.json``.
"""

from __future__ import annotations

import argparse
import contextlib
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from rich.console import Console
from rich.table import Table

from sgim.envs import Status
from sgim.envs.fishing import FishingRod, controller, model
from sgim.io import atomic_write_json

#: label -> (line design, module constants to override while building and casting)
VARIANTS: dict[str, tuple[str, dict[str, object]]] = {
    "limit (default)": ("limit", {}),
    "limit, MuJoCo default reference (k = 0.25/dt^2, b = 1/dt)": (
        "limit",
        {"LIMIT_STIFFNESS_STEPS": 0.25, "LIMIT_DAMPING_STEPS": 1.0},
    ),
    "limit, k = 1/dt^2": ("limit", {"LIMIT_STIFFNESS_STEPS": 1.0}),
    "limit, strokes from 0.25 s (previous model)": ("limit", {"DURATION": (0.25, 1.0)}),
    "spring (previous model's line)": ("spring", {}),
    "chain": ("chain", {}),
}


@contextlib.contextmanager
def overridden(values: dict[str, object]) -> Iterator[None]:
    """Temporarily set constants of ``model`` / ``controller`` (whichever defines each)."""
    saved = []
    for key, val in values.items():
        module = model if hasattr(model, key) else controller
        saved.append((module, key, getattr(module, key)))
        setattr(module, key, val)
    try:
        yield
    finally:
        for module, key, val in saved:
            setattr(module, key, val)


def pct(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.1f} %"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument(
        "--out", type=Path, default=Path(__file__).parent / "results" / "fishing_line_designs.json"
    )
    args = parser.parse_args()
    actions = np.random.default_rng(args.seed).uniform(-1.0, 1.0, (args.n, 24))
    envs = {}
    for label, (line, values) in VARIANTS.items():
        with overridden(values):
            envs[label] = FishingRod(noise=0.0, line=line)
    wall = dict.fromkeys(envs, np.inf)
    cpu = dict.fromkeys(envs, np.inf)
    status: dict[str, np.ndarray] = {}
    for _ in range(args.repeats):
        for label, env in envs.items():
            with overridden(VARIANTS[label][1]):
                t0, c0 = time.perf_counter(), time.process_time()
                status[label] = env.execute_noiseless(actions).status
                wall[label] = min(wall[label], time.perf_counter() - t0)
                cpu[label] = min(cpu[label], time.process_time() - c0)
    result: dict[str, object] = {"casts": args.n, "seed": args.seed, "designs": {}}
    table = Table(title=f"fishing line designs ({args.n} random casts, 1 thread)")
    for col in (
        "design",
        "OK",
        "DIVERGED",
        "TIMEOUT",
        "stretch median",
        "stretch p99",
        "segment p99",
        "casts/s wall",
        "casts/s CPU",
    ):
        table.add_column(col, justify="right")
    for label, env in envs.items():
        st = status[label]
        with overridden(VARIANTS[label][1]):
            stretch = env.line_stretch(actions)[st == Status.OK]
        row = {
            "ok": float(np.mean(st == Status.OK)),
            "diverged": float(np.mean(st == Status.DIVERGED)),
            "timeout": float(np.mean(st == Status.TIMEOUT)),
            "stretch_median": float(np.median(stretch[:, 0])) if len(stretch) else None,
            "stretch_p99": float(np.quantile(stretch[:, 0], 0.99)) if len(stretch) else None,
            "segment_stretch_p99": float(np.quantile(stretch[:, 1], 0.99))
            if len(stretch)
            else None,
            "casts_per_s_wall": args.n / wall[label],
            "casts_per_s_cpu": args.n / cpu[label],
        }
        result["designs"][label] = row  # type: ignore[index]
        table.add_row(
            label,
            pct(row["ok"]),
            pct(row["diverged"]),
            pct(row["timeout"]),
            pct(row["stretch_median"]),
            pct(row["stretch_p99"]),
            pct(row["segment_stretch_p99"]),
            f"{row['casts_per_s_wall']:.0f}",
            f"{row['casts_per_s_cpu']:.0f}",
        )
    Console().print(table)
    atomic_write_json(args.out, result)


if __name__ == "__main__":
    main()
