"""Random casts of the fishing rod: the outcome histogram (paper Fig. 4, row 1) and calibrations.

    python benchmarks/fishing_random_casts.py                 # docs/figures/random_casts.png
    python benchmarks/fishing_random_casts.py --calibrate     # + normalisation constants
    python benchmarks/fishing_random_casts.py --noise-stat    # + the paper's noise statistic

The default run executes ``--n`` (10 000) uniformly random actions with the default control
noise on 2 threads, draws the cumulative histograms after 1/8, 1/4, 1/2 and all of the casts,
and writes a summary (status counts, quantiles, natural zone, rare region) to
``benchmarks/results/fishing_random_casts.json``. ``--calibrate`` reruns 20 000 noise-free casts
and prints the 0.05 % / 99.95 % quantiles from which ``NORM_CENTRE`` and ``NORM_HALF_SPAN`` in
``sgim/envs/fishing/env.py`` were derived. ``--noise-stat`` computes the paper's noise statistic
(mean over 20 random actions of the outcome standard deviation ``sqrt(mean_d var_d)`` over 10
repetitions, ddof=1) for 10 seeds, and once over 600 actions.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

from sgim.envs.fishing import FishingRod, denormalise  # noqa: E402
from sgim.envs.fishing.env import NORM_CENTRE, NORM_HALF_SPAN  # noqa: E402
from sgim.io import atomic_write_json  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
#: the back edge of the pier (world x, m): landings behind it form the rare region
PIER_BACK = -0.6


def noise_statistic(env: FishingRod, seed: int, n_actions: int = 20, reps: int = 10) -> float:
    """Mean over ``n_actions`` random actions of ``sqrt(mean_d var_d)`` over ``reps`` casts."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1.0, 1.0, (n_actions, 24))
    y = env.execute(np.repeat(a, reps, axis=0), rng).outcomes.reshape(n_actions, reps, 2)
    return float(np.sqrt(y.var(axis=1, ddof=1).mean(axis=1)).mean())


def grid_occupancy(y: np.ndarray, shape: tuple[int, int] = (26, 16)) -> tuple[int, int]:
    """Occupied cells of a ``shape`` grid over the bounding box of ``y`` (as the benchmark set's
    grid, paper §5.3: 129 of 416 cells), and the number of cells."""
    h, _, _ = np.histogram2d(
        y[:, 0], y[:, 1], bins=list(shape), range=list(zip(y.min(0), y.max(0), strict=True))
    )
    return int(np.count_nonzero(h)), int(h.size)


def histogram_figure(y: np.ndarray, rest: np.ndarray, path: Path) -> None:
    n = len(y)
    counts = [n // 8, n // 4, n // 2, n]
    fig, axes = plt.subplots(1, 4, figsize=(16, 4.4), constrained_layout=True)
    bins = np.linspace(-1.2, 1.2, 49)
    image = None
    for ax, k in zip(axes, counts, strict=True):
        h, _, _ = np.histogram2d(y[:k, 0], y[:k, 1], bins=[bins, bins])
        image = ax.pcolormesh(
            bins, bins, np.where(h > 0, h, np.nan).T, norm=LogNorm(1, max(2.0, h.max()))
        )
        ax.plot(*rest, "r+", ms=10, mew=2, label="rest outcome $y_{org}$")
        ax.add_patch(plt.Rectangle((-1, -1), 2, 2, fill=False, ls="--", color="0.5"))
        ax.set_title(f"{k} random casts")
        ax.set_xlabel("$y^1$ (forward)")
        ax.set_aspect("equal")
    axes[0].set_ylabel("$y^2$ (left)")
    axes[0].legend(loc="lower left", fontsize=8)
    assert image is not None
    fig.colorbar(image, ax=axes, shrink=0.8, label="casts per bin")
    fig.suptitle("Fishing rod: landing points of uniformly random actions (normalised units)")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=int, default=10_000)
    parser.add_argument("--seed", type=int, default=2011)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument(
        "--figure", type=Path, default=ROOT / "docs" / "figures" / "random_casts.png"
    )
    parser.add_argument(
        "--out", type=Path, default=ROOT / "benchmarks" / "results" / "fishing_random_casts.json"
    )
    parser.add_argument("--calibrate", action="store_true")
    parser.add_argument("--env-params", default="{}", help="JSON FishingRod parameters")
    parser.add_argument("--noise-stat", action="store_true")
    args = parser.parse_args()

    env = FishingRod(threads=args.threads, **json.loads(args.env_params))
    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    out = env.execute(rng.uniform(-1.0, 1.0, (args.n, 24)), rng)
    seconds = time.perf_counter() - t0
    y = out.outcomes[out.ok]
    histogram_figure(y, env.rest_outcome, args.figure)
    h, ex, ey = np.histogram2d(y[:, 0], y[:, 1], bins=24, range=[[-1.2, 1.2], [-1.2, 1.2]])
    i, j = np.unravel_index(np.argmax(h), h.shape)
    behind = (PIER_BACK - NORM_CENTRE[0]) / NORM_HALF_SPAN[0]
    rare = y[y[:, 0] < behind]
    summary: dict[str, object] = {
        "casts": args.n,
        "seed": args.seed,
        "seconds": seconds,
        "status_counts": np.bincount(out.status, minlength=4).tolist(),
        "quantiles_0.1_50_99.9": np.quantile(y, [0.001, 0.5, 0.999], axis=0).tolist(),
        "inside_unit_box": float(np.mean(np.all(np.abs(y) <= 1.0, axis=1))),
        "natural_zone_mode": [float((ex[i] + ex[i + 1]) / 2), float((ey[j] + ey[j + 1]) / 2)],
        "within_0.25_of_mode": float(
            np.mean(
                np.hypot(y[:, 0] - (ex[i] + ex[i + 1]) / 2, y[:, 1] - (ey[j] + ey[j + 1]) / 2)
                < 0.25
            )
        ),
        "rare_region_x_below": float(behind),
        "rare_region_fraction": float(len(rare) / len(y)),
        "rare_region_mean": rare.mean(axis=0).tolist() if len(rare) else None,
        "gap_fraction": float(np.mean((y[:, 0] >= behind) & (y[:, 0] < behind + 0.25))),
        "grid_26x16_occupied_cells": grid_occupancy(y)[0],
        "within_0.25_of_paper_natural_0.5_0": float(
            np.mean(np.hypot(y[:, 0] - 0.5, y[:, 1]) < 0.25)
        ),
        "rest_outcome": env.rest_outcome.tolist(),
        "figure": str(
            args.figure.relative_to(ROOT) if args.figure.is_relative_to(ROOT) else args.figure
        ),
    }
    if args.calibrate:
        quiet = FishingRod(**{**env.params(), "noise": 0.0})
        crng = np.random.default_rng(20240)
        xy, status = quiet.simulate(crng.uniform(-1.0, 1.0, (20_000, 24)))
        q = np.quantile(xy[status == 0], [0.0005, 0.9995], axis=0)
        summary["calibration_world_quantiles_0.05_99.95"] = q.tolist()
        summary["calibration_current_box_world"] = denormalise([[-1, -1], [1, 1]]).tolist()
    if args.noise_stat:
        stats = [noise_statistic(env, seed) for seed in range(10)]
        summary["noise_stat_20x10_per_seed"] = stats
        summary["noise_stat_20x10_mean_sd"] = [float(np.mean(stats)), float(np.std(stats))]
        summary["noise_stat_600x10"] = noise_statistic(env, 12345, n_actions=600)
    atomic_write_json(args.out, summary)
    for key, val in summary.items():
        print(f"{key}: {val}")


if __name__ == "__main__":
    main()
