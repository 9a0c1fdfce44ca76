"""Statistics of the claims (``stats``), figures (``plots``, ``plots_sets``) and the report."""
