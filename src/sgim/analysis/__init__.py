"""The claims and their tests (``claims``, ``measures``, ``statistics``), figures (``plots``,
``plots_sets``) and the report."""
