"""Shared test settings: figures render off-screen, whatever the machine."""

from __future__ import annotations

import os

# matplotlib reads the backend when it is first imported; tests never open a window
os.environ.setdefault("MPLBACKEND", "Agg")
