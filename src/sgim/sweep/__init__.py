"""Sweeps over conditions x seeds: presets as data, executors (process pool, Dask), records.

``preset`` (the protocol and its runs), ``executors`` (where they run), ``records`` (the sweep
directory on disk, read back) and ``runner`` (``run_sweep``); this package re-exports their
public names.
"""

from sgim.sweep.executors import dask_executor, local_executor, pin_threads
from sgim.sweep.preset import ALL_LEARNERS, PRESETS, Preset, RunSpec, as_written, run_seed
from sgim.sweep.records import RunRecord, RunState, group_runs, load_runs, read_sweep_file
from sgim.sweep.runner import SweepResult, run_one, run_sweep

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
