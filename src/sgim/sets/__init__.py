"""Benchmark and teaching sets: the set types and shipped defaults (``sgim.sets.data``).

Building new sets from pooled learner runs is ``sgim.sets.building`` (it runs learners, so it
is not imported here: the set types sit below the learners and teachers that use them).
"""

from sgim.sets.data import (
    BENCHMARK_FILE,
    BENCHMARK_GRID,
    DEFAULT_SET_SEED,
    PROVENANCE_FILE,
    REACHABLE_FILE,
    TEACHING_FILE,
    TEACHING_GRID,
    BenchmarkSet,
    GridCells,
    TeachingSet,
    build_benchmark,
    build_teaching,
    default_benchmark,
    default_teaching,
    explore_reachable,
    random_amplitude_babbling,
    shipped_set_path,
)

__all__ = [
    "BENCHMARK_FILE",
    "BENCHMARK_GRID",
    "DEFAULT_SET_SEED",
    "PROVENANCE_FILE",
    "REACHABLE_FILE",
    "TEACHING_FILE",
    "TEACHING_GRID",
    "BenchmarkSet",
    "GridCells",
    "TeachingSet",
    "build_benchmark",
    "build_teaching",
    "default_benchmark",
    "default_teaching",
    "explore_reachable",
    "random_amplitude_babbling",
    "shipped_set_path",
]
