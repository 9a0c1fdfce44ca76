"""One run: the configuration (validated when built), the loop, evaluation, files and resume.

``run(config, out)`` runs a ``RunConfig`` into a directory (``sgim.experiment.loop``);
``evaluate`` scores a learner on a benchmark set (``sgim.experiment.evaluation``).
"""

from sgim.experiment.evaluation import EVALUATION_COLUMNS, Evaluation, benchmark_errors, evaluate
from sgim.experiment.loop import (
    CHECKPOINT_FILE,
    CONFIG_FILE,
    EVALUATION_FILE,
    RESULT_FILE,
    TRACE_FILE,
    RunConfig,
    build,
    load_run,
    run,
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
