"""The MuJoCo fishing-rod experiment (paper §5, algorithms §7): ``FishingRod`` and its parts.

``model`` builds the MJCF scene, ``controller`` maps 24 action parameters to Bezier joint
trajectories, ``env`` executes batches of casts, ``render`` draws a cast (optional, needs an
OpenGL backend). See docs/fishing.md.
"""

from sgim.envs.fishing.env import FishingRod, denormalise, normalise
from sgim.envs.fishing.render import RenderError, render_cast

__all__ = ["FishingRod", "RenderError", "denormalise", "normalise", "render_cast"]
