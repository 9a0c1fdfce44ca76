"""A sweep (learners x seeds) on a Dask LocalCluster, then its report.

The same ``run_sweep`` takes any ``concurrent.futures.Executor``: a process pool, a Dask
``LocalCluster`` (here) or a cluster's scheduler (``dask_executor("tcp://host:8786")``). Run:
``python examples/03_dask_sweep.py``; SGIM_EXAMPLE_BUDGET sets the movements per run (default
2000), SGIM_EXAMPLE_OUT the output folder. Writes ``sweep/`` with ``report.html``,
``summary.csv``, ``claims.json`` and ``figures/F2.png``, and prints the final errors.
"""

import os
from pathlib import Path

from sgim.report import build_report
from sgim.sweep import Preset, dask_executor, run_sweep

if __name__ == "__main__":  # Dask starts worker processes that import this file
    budget = int(os.environ.get("SGIM_EXAMPLE_BUDGET", "2000"))
    out = Path(os.environ.get("SGIM_EXAMPLE_OUT", ".")) / "sweep"
    preset = Preset(
        name="example",
        env="arm",  # the 7-joint planar arm: fast, no physics engine
        learners=("random", "sagg-riac", "sgim-d"),
        task_spaces=("small",),
        seeds=2,
        movements=budget,
        eval_every=max(1, budget // 4),
        demo_every=max(1, budget // 10),
    )
    with dask_executor(local_cluster=True, workers=2) as (executor, label):
        result = run_sweep(preset, out, executor, executor_label=label)
    print(f"{result.count('done')} runs done, {result.count('failed')} failed on {label}")
    report = build_report(out)
    print("condition         runs  final mean error [95% interval]  coverage")
    for c in report.conditions:
        lo, hi = c.error_ci
        print(
            f"{c.learner + '-' + c.task_space:17s} {c.n:4d}  {c.error_mean:.4f} "
            f"[{lo:.4f}, {hi:.4f}]{'':8s}{c.coverage_mean:.3f}"
        )
    print(f"report: {report.html_path}")
