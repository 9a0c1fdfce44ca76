"""What produced a result: package versions and the git revision of the code."""

from __future__ import annotations

import platform
import subprocess
from pathlib import Path
from typing import Any

import numpy as np


def versions() -> dict[str, str]:
    """Versions of sgim, Python and the numerical packages a result depends on."""
    import mujoco
    import scipy

    from sgim import __version__

    return {
        "sgim": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "mujoco": mujoco.__version__,
    }


#: the numpy SIMD levels whose kernels (``exp``, sums) round differently in the last bits
_SIMD_LEVELS = (
    "X86_V2",
    "X86_V3",
    "X86_V4",
    "AVX512_SKX",
    "AVX512_ICL",
    "AVX512_SPR",
    "ASIMD",
    "SVE",
)


def machine() -> dict[str, Any]:
    """What a run's floating-point bits depend on beyond the package versions: the CPU
    architecture, the SIMD levels numpy dispatches its kernels to on it (after any
    ``NPY_DISABLE_CPU_FEATURES``) and the BLAS library's kernel: the ``gp`` learners and
    SGIM-ACTS were measured to give other bits on another CPU (docs/reproduce.md, "The CPU")."""
    # scipy's BLAS loaded first: the record must not depend on which modules the process
    # happened to import before, or config.json's bytes would differ between executors
    import scipy.linalg  # noqa: F401
    from threadpoolctl import threadpool_info

    try:  # private to numpy; its absence only loses this record
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:
        features = {}
    return {
        "arch": platform.machine(),
        "numpy_simd": [level for level in _SIMD_LEVELS if features.get(level)],
        "blas": [
            dict(zip(("internal_api", "architecture", "version"), key, strict=True))
            for key in sorted(
                {
                    tuple(str(lib.get(k)) for k in ("internal_api", "architecture", "version"))
                    for lib in threadpool_info()
                    if lib.get("user_api") == "blas"
                }
            )
        ],
    }


_PACKAGE = Path(__file__).parent


def _git(*args: str, cwd: Path = _PACKAGE) -> str | None:
    """stdout of ``git ARGS`` run in ``cwd``; None outside a git checkout (or without git)."""
    try:
        out = subprocess.run(
            ["git", *args],
            cwd=cwd,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout


def git_revision() -> str | None:
    """The commit of the checkout sgim runs from, or None outside a git checkout."""
    out = _git("rev-parse", "HEAD")
    return (out or "").strip() or None


def git_source_changed(folder: Path = _PACKAGE) -> bool | None:
    """Whether the files under ``folder`` (default: the package's own sources) differ from the
    checkout's commit: uncommitted edits or new files make a result's recorded revision an
    incomplete account of the code that produced it. None outside a git checkout."""
    out = _git("status", "--porcelain", "--", ".", cwd=folder)
    return None if out is None else bool(out.strip())
