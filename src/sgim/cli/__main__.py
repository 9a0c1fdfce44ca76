"""``python -m sgim.cli``: the ``sgim`` command."""

from sgim.cli.app import main

main()
