"""Shared test settings: figures render off-screen, whatever the machine."""

from __future__ import annotations

import os

# matplotlib reads the backend when it is first imported; tests never open a window
os.environ.setdefault("MPLBACKEND", "Agg")

# Runs and sweep workers pin BLAS to one thread (sgim.experiment.loop); the tests that call
# models directly do the same, so that a loaded machine does not make them crawl (a 160 x 160
# solve per goal took 150x longer with two BLAS threads on two busy cores)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")
