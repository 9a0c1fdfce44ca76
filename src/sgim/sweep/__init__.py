"""Sweeps over conditions x seeds: presets as data, executors (process pool, Dask), records.

Everything is in ``sgim.sweep.runner``; this package re-exports its public names.
"""

from sgim.sweep.runner import (
    ALL_LEARNERS,
    PRESETS,
    Preset,
    RunRecord,
    RunSpec,
    RunState,
    SweepResult,
    as_written,
    dask_executor,
    group_runs,
    load_runs,
    local_executor,
    pin_threads,
    read_sweep_file,
    run_one,
    run_seed,
    run_sweep,
)

__all__ = [
    "ALL_LEARNERS",
    "PRESETS",
    "Preset",
    "RunRecord",
    "RunSpec",
    "RunState",
    "SweepResult",
    "as_written",
    "dask_executor",
    "group_runs",
    "load_runs",
    "local_executor",
    "pin_threads",
    "read_sweep_file",
    "run_one",
    "run_seed",
    "run_sweep",
]
