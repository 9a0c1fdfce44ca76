"""The ``sgim`` command line (typer): ``run``, ``show``, ``render`` (``app``), ``sets`` and
``reproduce``/``report`` (``sets``, ``sweep``)."""

from sgim.cli.app import app, main

__all__ = ["app", "main"]
