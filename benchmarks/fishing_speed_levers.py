"""Fishing-rod speed levers one at a time: casts/s, stretch, flags (docs/fishing.md "Speed").

    python benchmarks/fishing_speed_levers.py                    # every lever, 200 casts each
    python benchmarks/fishing_speed_levers.py --n 1000 --only default "previous model"

Each variant is the default model with MJCF options, module constants (``model``) or
``FishingRod`` parameters changed; "previous model" rebuilds the model before issue 9's speed
work (10 rod segments, ``implicitfast`` with velocity servos, Newton, 2 ms, no contact margin)
and the "old: ..." rows change one thing on it. The same ``--n`` uniformly random actions (seed
0) are cast with the default noise on one thread (casts/s from CPU time, best of 2); the line
stretch (``FishingRod.line_stretch``) of the noise-free casts: median, 99th percentile, maximum.
Writes ``benchmarks/results/fishing_speed_levers.json``.
"""

from __future__ import annotations

import argparse
import contextlib
import re
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from sgim.envs import Status
from sgim.envs.fishing import env as fishing_env
from sgim.envs.fishing import model
from sgim.io import atomic_write_json

Xml = Callable[[str], str]


def option(**attrs: str) -> Xml:
    """Add ``<option>`` attributes (replacing the default model's solver if given)."""

    def edit(xml: str) -> str:
        if "solver" in attrs:
            xml = re.sub(r' solver="\w+"', "", xml, count=1)
        extra = " ".join(f'{k}="{v}"' for k, v in attrs.items())
        return xml.replace("<option ", f"<option {extra} ", 1)

    return edit


def replace(old: str, new: str) -> Xml:
    return lambda xml: xml.replace(old, new)


def implicitfast(xml: str) -> str:
    """Back to ``implicitfast`` with velocity servos (the previous model's integration)."""
    xml = xml.replace('integrator="Euler"', 'integrator="implicitfast"')
    xml = re.sub(
        r'<general name="(v_j\d)" joint="(j\d)" gainprm="([^"]+)"/>',
        r'<velocity name="\1" joint="\2" kv="\3"/>',
        xml,
    )
    return re.sub(
        r'(<joint name="j\d" axis="[^"]+" damping=")([^"]+)"',
        lambda m: f'{m.group(1)}{float(m.group(2)) - model.KV:g}"',
        xml,
    )


NO_MARGIN = replace(f'margin="{model.CONTACT_MARGIN:g}" gap="{model.CONTACT_MARGIN:g}" ', "")
ROD10 = {"ROD_SEGMENTS": 10, "ROD_STIFFNESS": 300.0}
OLD: tuple[list[Xml], dict[str, Any], dict[str, Any]] = (
    [implicitfast, option(solver="Newton"), NO_MARGIN],
    ROD10,
    {"timestep": 0.002},
)

#: label -> (MJCF edits, model constants, FishingRod parameters)
VARIANTS: dict[str, tuple[list[Xml], dict[str, Any], dict[str, Any]]] = {
    "default": ([], {}, {}),
    "previous model": OLD,
    "old: jacobian sparse": ([*OLD[0], option(jacobian="sparse")], ROD10, OLD[2]),
    "old: solver CG": ([*OLD[0], option(solver="CG")], ROD10, OLD[2]),
    "old: solver PGS": ([*OLD[0], option(solver="PGS")], ROD10, OLD[2]),
    "old: tolerance 1e-6": ([*OLD[0], option(tolerance="1e-6")], ROD10, OLD[2]),
    "old: cone elliptic": ([*OLD[0], option(cone="elliptic")], ROD10, OLD[2]),
    "old: contacts disabled": (
        [*OLD[0], replace('warmstart="disable"', 'warmstart="disable" contact="disable"')],
        ROD10,
        OLD[2],
    ),
    "old: Euler, velocity servo as damping": ([option(solver="Newton"), NO_MARGIN], ROD10, OLD[2]),
    "old: 5 rod segments": (OLD[0], {}, OLD[2]),
    "old: 5 line particles": (OLD[0], {**ROD10, "LINE_PARTICLES": 5}, OLD[2]),
    "old: 4 line particles": (OLD[0], {**ROD10, "LINE_PARTICLES": 4}, OLD[2]),
    "old: timestep 2.5 ms": (OLD[0], ROD10, {}),
    "old: timestep 3 ms": (OLD[0], ROD10, {"timestep": 0.003}),
    "old: timestep 4 ms": (OLD[0], ROD10, {"timestep": 0.004}),
    "old: wind-up 0.2 s": (OLD[0], ROD10, {**OLD[2], "windup": 0.2}),
    "default at 2 ms": ([], {}, {"timestep": 0.002}),
    "default, 4 rod segments": ([], {"ROD_SEGMENTS": 4, "ROD_STIFFNESS": 750.0}, {}),
    "default, 5 line particles": ([], {"LINE_PARTICLES": 5}, {}),
    "default, no contact margin": ([NO_MARGIN], {}, {}),
}


@contextlib.contextmanager
def patched(edits: list[Xml], consts: dict[str, Any]) -> Iterator[None]:
    """Build the model with ``edits`` applied and ``consts`` set in ``model`` (and ``env``)."""
    saved = {k: getattr(model, k) for k in consts}
    derived = ("OBSTACLES", "POINT_NAMES")
    saved.update({k: getattr(model, k) for k in derived})
    saved_env = {"LINE_PARTICLES": fishing_env.LINE_PARTICLES, "build_xml": fishing_env.build_xml}
    build = model.build_xml

    def build_edited(**kw: Any) -> str:
        xml = build(**kw)
        for edit in edits:
            xml = edit(xml)
        return xml

    try:
        for k, v in consts.items():
            setattr(model, k, v)
        rods = int(model.ROD_SEGMENTS)
        parts = int(model.LINE_PARTICLES)
        model.OBSTACLES = (
            "pier",
            "base",
            "upper",
            "fore",
            "hand",
            *(f"rod{i}" for i in range(rods)),
        )
        model.POINT_NAMES = tuple(f"line{i}" for i in range(parts - 1)) + ("hook",)
        fishing_env.LINE_PARTICLES = parts
        fishing_env.build_xml = build_edited
        yield
    finally:
        for k, v in saved.items():
            setattr(model, k, v)
        for k, v in saved_env.items():
            setattr(fishing_env, k, v)


def measure(label: str, actions: np.ndarray, repeats: int) -> dict[str, object]:
    edits, consts, params = VARIANTS[label]
    with patched(edits, consts):
        env = fishing_env.FishingRod(**params)
        row: dict[str, object] = {"variant": label, "nv": int(env.model.nv)}
        if env.start_status != Status.OK:
            return {**row, "start": env.start_problem}
        best, steps = np.inf, 0
        for _ in range(repeats):
            env.steps_simulated = 0
            c0 = time.process_time()
            out = env.execute(actions, np.random.default_rng(1))
            best = min(best, time.process_time() - c0)
            steps = env.steps_simulated
        stretch = env.line_stretch(actions)[:, 0]
    stretch = stretch[np.isfinite(stretch)]
    n = len(actions)
    counts = np.bincount(out.status, minlength=4)
    return {
        **row,
        "casts_per_s_cpu": n / best,
        "step_us_cpu": 1e6 * best / steps,
        "steps_per_cast": steps / n,
        "stretch_median": float(np.median(stretch)),
        "stretch_p99": float(np.quantile(stretch, 0.99)),
        "stretch_max": float(stretch.max()),
        "diverged_share": float(counts[Status.DIVERGED] / n),
        "timeout_share": float(counts[Status.TIMEOUT] / n),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--only", nargs="*", help="variant labels (default: all)")
    parser.add_argument(
        "--out", type=Path, default=Path(__file__).parent / "results" / "fishing_speed_levers.json"
    )
    args = parser.parse_args()
    actions = np.random.default_rng(0).uniform(-1.0, 1.0, (args.n, 24))
    rows = [measure(label, actions, args.repeats) for label in args.only or VARIANTS]
    table = Table(title=f"fishing speed levers ({args.n} random casts, CPU time, 1 thread)")
    for col in ("variant", "nv", "casts/s", "us/step", "steps", "stretch p50 / p99 / max", "DIV"):
        table.add_column(col)
    for r in rows:
        if "start" in r:
            table.add_row(str(r["variant"]), str(r["nv"]), f"rest posture: {r['start']}")
            continue
        table.add_row(
            str(r["variant"]),
            str(r["nv"]),
            f"{r['casts_per_s_cpu']:.0f}",
            f"{r['step_us_cpu']:.1f}",
            f"{r['steps_per_cast']:.0f}",
            f"{r['stretch_median']:.2%} / {r['stretch_p99']:.2%} / {r['stretch_max']:.2%}",
            f"{r['diverged_share']:.1%}",
        )
    Console().print(table)
    atomic_write_json(args.out, {"casts": args.n, "seed": 0, "rows": rows})


if __name__ == "__main__":
    main()
