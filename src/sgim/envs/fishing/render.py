"""Pictures of a cast through MuJoCo's offscreen renderer (optional; docs/fishing.md).

``render_cast(action, "cast.gif")`` writes an animation of one cast, ``"cast.png"`` a still of the
landing moment with the hook's path drawn as a trail of dots. Rendering needs an OpenGL backend:
EGL (Debian ``libegl1 libegl-mesa0 libgl1-mesa-dri``; tried first) or OSMesa (``libosmesa6``),
chosen by ``MUJOCO_GL=egl|osmesa`` or, if unset, the first that works. GIFs are written with
Pillow (installed with matplotlib). Without a backend, ``RenderError`` says what to install.
"""

from __future__ import annotations

import importlib
import io
import os
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray
from PIL import Image

from sgim.envs.base import Status
from sgim.envs.fishing.model import ROD_SEGMENTS
from sgim.io import atomic_write_bytes

INSTALL_HINT = (
    "install an OpenGL backend: `apt-get install -y libegl1 libegl-mesa0 libgl1-mesa-dri` (EGL) or "
    "`apt-get install -y libosmesa6` (OSMesa), then set MUJOCO_GL=egl or MUJOCO_GL=osmesa "
    "before Python starts"
)
#: seconds of animation kept after the landing
AFTER_LANDING = 0.25


class RenderError(RuntimeError):
    """No OpenGL backend could be created, or the output cannot be written."""


def _gl_context(width: int, height: int) -> Any:
    """An OpenGL context from ``MUJOCO_GL`` or, if unset, the first of EGL, OSMesa that works."""
    wanted = os.environ.get("MUJOCO_GL", "").strip().lower()
    backends = [wanted] if wanted in ("egl", "osmesa", "glfw") else ["egl", "osmesa"]
    errors: list[str] = []
    for backend in backends:
        try:
            module = importlib.import_module(f"mujoco.{backend}")
            ctx = module.GLContext(width, height)
            ctx.make_current()
            return ctx
        except Exception as exc:  # each backend fails in its own way (ImportError, OSError, ...)
            errors.append(f"{backend}: {type(exc).__name__}: {exc}")
    raise RenderError(
        "no OpenGL backend for MuJoCo's offscreen renderer ("
        + "; ".join(errors)
        + f"); {INSTALL_HINT}"
    )


class _Renderer:
    """Minimal offscreen renderer: one context, one scene, a free camera."""

    def __init__(self, model: Any, width: int, height: int) -> None:
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise RenderError(
                f"width x height = {width} x {height} exceeds the model's offscreen buffer "
                f"{model.vis.global_.offwidth} x {model.vis.global_.offheight}"
            )
        self.model, self.width, self.height = model, width, height
        self.ctx = _gl_context(width, height)
        self.scene = mujoco.MjvScene(model, maxgeom=2000)
        self.con = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_100)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.con)
        self.opt = mujoco.MjvOption()
        self.opt.flags[mujoco.mjtVisFlag.mjVIS_TENDON] = True
        self.cam = mujoco.MjvCamera()
        self.cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        self.cam.lookat[:] = (2.2, 0.0, 0.9)
        self.cam.distance = 9.0
        self.cam.azimuth = 75.0
        self.cam.elevation = -20.0
        self.rod_geoms = {int(model.geom(f"rod{i}").id) for i in range(ROD_SEGMENTS)}
        #: set by ``fit``; until then each frame with markers frames them (and the robot)
        self.fixed = False
        self.rect = mujoco.MjrRect(0, 0, width, height)
        self.pixels = np.empty((height, width, 3), dtype=np.uint8)

    def fit(self, points: NDArray[np.float64]) -> None:
        """Aim the camera so that all ``points`` ``(n, 3)`` (and the water line) are in view.

        The camera looks at the centre of their bounding box from ``distance = 0.95 r /
        sin(fovy / 2)``, ``r`` the box's half-diagonal (the sphere around the box fills the view).
        """
        self.fixed = True
        self._aim(points)

    def _aim(self, points: Any) -> None:
        pts = np.asarray(points, dtype=float).reshape(-1, 3)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if not len(pts):
            return
        lo = np.minimum(pts.min(axis=0), [np.inf, np.inf, 0.0])
        hi = pts.max(axis=0)
        self.cam.lookat[:] = (lo + hi) / 2
        r = max(0.5 * float(np.linalg.norm(hi - lo)), 1.0)
        self.cam.distance = 0.95 * r / np.sin(np.radians(self.model.vis.global_.fovy) / 2)

    def frame(
        self,
        data: Any,
        markers: NDArray[np.float64] | None = None,
        landing: NDArray[np.float64] | None = None,
    ) -> NDArray[np.uint8]:
        """One RGB frame of ``data``: the rod drawn 2.5x thicker (orange, to stand out against
        the water), ``markers`` (the hook's path, small orange dots) and ``landing`` (a red disc
        on the water with a red ball). Before any ``fit``, the camera frames ``markers``, the rod
        tip and the robot's base for this frame."""
        if not self.fixed and markers is not None and len(markers):
            self._aim(np.vstack([markers, [data.site("tip").xpos, [0.0, 0.0, 0.0]]]))
        mujoco.mjv_updateScene(
            self.model, data, self.opt, None, self.cam, mujoco.mjtCatBit.mjCAT_ALL, self.scene
        )
        for g in self.scene.geoms[: self.scene.ngeom]:
            if g.objtype == mujoco.mjtObj.mjOBJ_GEOM and g.objid in self.rod_geoms:
                g.size[:2] *= 2.5
                g.rgba[:] = (0.85, 0.45, 0.1, 1.0)
        for p in [] if markers is None else markers:
            self._add(mujoco.mjtGeom.mjGEOM_SPHERE, (0.025, 0, 0), p, (1.0, 0.55, 0.1, 0.9))
        if landing is not None and np.all(np.isfinite(landing)):
            spot = np.array([landing[0], landing[1], 0.002])
            self._add(mujoco.mjtGeom.mjGEOM_CYLINDER, (0.25, 0.002, 0), spot, (1, 0.1, 0.1, 0.6))
            self._add(mujoco.mjtGeom.mjGEOM_SPHERE, (0.07, 0, 0), spot, (1.0, 0.1, 0.1, 1.0))
        mujoco.mjr_render(self.rect, self.scene, self.con)
        mujoco.mjr_readPixels(self.pixels, None, self.rect, self.con)
        return np.flipud(self.pixels).copy()

    def _add(self, kind: int, size: tuple[float, float, float], pos: Any, rgba: Any) -> None:
        if self.scene.ngeom >= self.scene.maxgeom:
            return
        mujoco.mjv_initGeom(
            self.scene.geoms[self.scene.ngeom],
            kind,
            np.asarray(size, dtype=float),
            np.asarray(pos, dtype=float),
            np.eye(3).reshape(-1),
            np.asarray(rgba, dtype=np.float32),
        )
        self.scene.ngeom += 1

    def close(self) -> None:
        self.con.free()
        self.ctx.free()


def render_cast(
    action: ArrayLike,
    out_path: str | os.PathLike[str],
    *,
    env: Any = None,
    rng: np.random.Generator | None = None,
    fps: int = 30,
    width: int = 640,
    height: int = 480,
    moment: float | None = None,
) -> Path:
    """Render one cast of ``action`` (24 numbers in ``[-1, 1]``) to ``out_path``.

    ``.gif``: animation at ``fps`` frames per simulated second until shortly after the landing;
    ``.png``: a still at time ``moment`` (s; default: the landing) with the hook's path up to the
    landing (small dots) and the landing point (red disc). The camera frames the whole cast.
    ``env`` defaults to a fresh ``FishingRod()``; with ``rng`` the cast gets the env's control
    noise, else none.
    Raises ``ValueError`` for a bad action, suffix or size and ``RenderError`` without a backend.
    """
    from sgim.envs.fishing.env import FishingRod

    path = Path(out_path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".png"):
        raise ValueError(f"out_path must end in .gif or .png, got {str(path)!r}")
    if moment is not None and not (np.isfinite(moment) and moment >= 0):
        raise ValueError(f"moment must be a time >= 0 s, got {moment}")
    if int(fps) != fps or fps < 1:
        raise ValueError(f"fps must be a positive integer, got {fps}")
    for key, val in (("width", width), ("height", height)):
        if int(val) != val or val < 16:
            raise ValueError(f"{key} must be an integer >= 16, got {val}")
    rod = FishingRod() if env is None else env
    trace = rod.trace(action, rng)
    model = rod.model
    data = mujoco.MjData(model)
    renderer = _Renderer(model, int(width), int(height))
    try:
        times = trace.times
        if trace.status == Status.OK:
            stop = trace.landing_time + AFTER_LANDING
        else:
            stop = float(times[-1])
        hook = trace.hook
        ok = trace.status == Status.OK
        landing = _landing_point(trace) if ok else None
        # frame everything the cast shows: the robot, the rod and line, the hook's path
        renderer.fit(np.concatenate([trace.points.reshape(-1, 3), [[0.0, 0.0, 0.0]]]))
        frames: list[NDArray[np.uint8]] = []
        if suffix == ".png":
            at = (trace.landing_time if ok else stop) if moment is None else float(moment)
            k = min(int(np.searchsorted(times, at)), len(times) - 1)
            k_land = min(int(np.searchsorted(times, trace.landing_time)), len(times) - 1)
            _set(model, data, trace.qpos[k])
            frames.append(renderer.frame(data, hook[: (k_land if ok else k) + 1 : 10], landing))
        else:
            for t in np.arange(0.0, stop + 1e-9, 1.0 / fps):
                k = min(int(np.searchsorted(times, t)), len(times) - 1)
                _set(model, data, trace.qpos[k])
                landed = ok and t >= trace.landing_time
                frames.append(renderer.frame(data, hook[: k + 1 : 10], landing if landed else None))
    finally:
        renderer.close()
    _write(frames, path, fps)
    return path


def _landing_point(trace: Any) -> NDArray[np.float64]:
    """World ``(x, y)`` of the landing (``trace.outcome`` de-normalised)."""
    from sgim.envs.fishing.env import denormalise

    return np.asarray(denormalise(trace.outcome), dtype=float)


def _set(model: Any, data: Any, qpos: NDArray[np.float64]) -> None:
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)


def _write(frames: list[NDArray[np.uint8]], path: Path, fps: int) -> None:
    images = [Image.fromarray(f) for f in frames]
    buf = io.BytesIO()
    if path.suffix.lower() == ".png":
        images[0].save(buf, format="PNG")
    else:
        images[0].save(
            buf,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=int(1000 / fps),
            loop=0,
        )
    atomic_write_bytes(path, buf.getvalue())  # a reader never sees half an image


def main(argv: list[str] | None = None) -> None:
    """``python -m sgim.envs.fishing OUT.(png|gif) [--seed S] [--moment T] ...``."""
    import argparse

    parser = argparse.ArgumentParser(description="Render one random cast of the fishing rod.")
    parser.add_argument("out", type=Path)
    parser.add_argument("--seed", type=int, default=0, help="seed of the random action")
    parser.add_argument("--moment", type=float, default=None, help="still: time (s) shown")
    parser.add_argument("--fps", type=int, default=30)
    parser.add_argument("--width", type=int, default=640)
    parser.add_argument("--height", type=int, default=480)
    args = parser.parse_args(argv)
    action = np.random.default_rng(args.seed).uniform(-1.0, 1.0, 24)
    try:
        path = render_cast(
            action,
            args.out,
            fps=args.fps,
            width=args.width,
            height=args.height,
            moment=args.moment,
        )
    except (ValueError, RenderError) as exc:  # a bad option or no backend: a message, exit 2
        parser.exit(2, f"{parser.prog}: error: {exc}\n")
    print(path)
