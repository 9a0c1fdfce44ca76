"""One run: its configuration (``run_config``: validated when built), the loop (``loop``), its
record on disk (``trace``, ``rundir``, ``inputs``: files, completeness, resume checks) and the
evaluation on a benchmark set (``evaluation``).

``run(config, out)`` runs a ``RunConfig`` into a directory; ``evaluate`` scores a learner.
"""

from sgim.experiment.evaluation import EVALUATION_COLUMNS, Evaluation, benchmark_errors, evaluate
from sgim.experiment.loop import run
from sgim.experiment.run_config import RunConfig, build
from sgim.experiment.rundir import (
    CHECKPOINT_FILE,
    CONFIG_FILE,
    EVALUATION_FILE,
    RESULT_FILE,
    TRACE_FILE,
    load_run,
)

__all__ = [
    "CHECKPOINT_FILE",
    "CONFIG_FILE",
    "EVALUATION_COLUMNS",
    "EVALUATION_FILE",
    "RESULT_FILE",
    "TRACE_FILE",
    "Evaluation",
    "RunConfig",
    "benchmark_errors",
    "build",
    "evaluate",
    "load_run",
    "run",
]
