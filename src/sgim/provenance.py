"""What produced a result: package versions and the git revision of the code."""

from __future__ import annotations

import platform
import subprocess
from pathlib import Path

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


def git_revision() -> str | None:
    """The commit of the checkout sgim runs from, or None outside a git checkout."""
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=Path(__file__).parent,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None
