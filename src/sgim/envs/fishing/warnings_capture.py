"""Capture MuJoCo's warning messages instead of letting MuJoCo print and log them.

MuJoCo has one warning callback for the whole process (``mujoco.set_mju_user_warning``), not
one per model or per thread, while several ``FishingRod`` objects may simulate at the same time
(threads of one process). So the callback is installed once, as ``_dispatch``, which passes each
message to every handler registered at that moment; handlers stack: the first ``captured`` to
enter saves the callback it found and installs ``_dispatch``, the last to leave puts the saved
callback back. A lock guards the stack and the swap, since entering and leaving can happen on
different threads at once. A message raised while two captures overlap goes to both handlers (a
warning does not say which model raised it).
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Callable, Iterator
from typing import Any

import mujoco

__all__ = ["captured"]

_LOCK = threading.Lock()
#: handlers of the captures now open, in the order they were opened
_HANDLERS: list[Callable[[str], None]] = []
#: the callback that was installed when the first open capture began (restored by the last)
_SAVED: list[Any] = [None]


def _dispatch(msg: str) -> None:
    for handler in list(_HANDLERS):
        handler(msg)


@contextlib.contextmanager
def captured(handler: Callable[[str], None]) -> Iterator[None]:
    """Send MuJoCo's warning messages to ``handler`` (not to stdout and ``MUJOCO_LOG.TXT``)
    while the block runs."""
    with _LOCK:
        _HANDLERS.append(handler)
        if len(_HANDLERS) == 1:
            _SAVED[:] = [mujoco.get_mju_user_warning()]
            mujoco.set_mju_user_warning(_dispatch)
    try:
        yield
    finally:
        with _LOCK:
            _HANDLERS.remove(handler)
            if not _HANDLERS:
                mujoco.set_mju_user_warning(_SAVED[0])
