"""``python -m sgim.envs.fishing OUT.png|OUT.gif``: render one random cast (see ``render.main``)."""

from sgim.envs.fishing.render import main

main()
