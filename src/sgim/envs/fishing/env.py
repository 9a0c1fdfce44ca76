"""``FishingRod``: the paper's fishing experiment (§5) behind the ``Environment`` protocol.

``execute(actions (B, 24), rng)`` decodes each action into Bezier joint trajectories
(``controller``), adds control noise, and rolls the casts out in MuJoCo (``model``) with
``mujoco.rollout`` on ``threads`` threads, in chunks of steps, stopping each cast at its landing:
the first step at which the hook's height ``z`` (its ``framepos`` sensor) becomes ``<= 0``. The
outcome is the hook's ``(x, y)`` at the crossing (linear interpolation between the two steps
around it), normalised by ``y = (xy - NORM_CENTRE) / NORM_HALF_SPAN``. After the crossing the
hook floats on the water (its "float" contact), which only the trace and the pictures show.

Determinism: every cast starts from the same stored state (``mjSTATE_FULLPHYSICS``, the rest
posture settled once at construction) and the constraint solver's warm start is disabled, so
there is no hidden state: a cast's trajectory depends only on its action and noise, not on the
thread that runs it, the batch it is in or the chunking. All noise for a batch is drawn from
``rng`` up front, in row order.

Flags (``Status``); the outcome of a flagged cast is ``rest_outcome``:

- ``INFEASIBLE_START``: the rest posture is infeasible (outside ``POSTURE_LIMITS``, or the rod tip
  or hook within ``CLEARANCE`` of the water once settled), so every cast is flagged; or the hook
  touched the water during the wind-up, before the Bezier stroke began;
- ``DIVERGED``: a non-finite state, a joint speed above ``MAX_SPEED`` or a MuJoCo warning (the
  rollout then stops advancing time) before the landing; if the rest posture itself diverges while
  settling (absurd ``timestep`` or gains), every cast is flagged;
- ``TIMEOUT``: no landing within ``time_limit`` seconds.

MuJoCo's own warning messages (normally printed and appended to ``MUJOCO_LOG.TXT``) are captured
while this module simulates; the last one is kept in ``last_warning``.
"""

from __future__ import annotations

import contextlib
import math
import threading
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, ClassVar

import mujoco
import numpy as np
from mujoco import rollout as mj_rollout
from numpy.typing import ArrayLike, NDArray

from sgim.config import coerce_fields
from sgim.envs.base import Outcomes, Status, check_actions
from sgim.envs.fishing import controller, warnings_capture
from sgim.envs.fishing.model import (
    JOINT_NAMES,
    KP,
    KV,
    LINE_DESIGNS,
    LINE_LENGTH,
    LINE_PARTICLES,
    N_JOINTS,
    TIMESTEP,
    build_xml,
)
from sgim.spaces import Box, FloatArray

N_ACTION = 4 * N_JOINTS

#: affine outcome normalisation ``y = (xy - NORM_CENTRE) / NORM_HALF_SPAN`` (world metres).
#: Derived from 20 000 uniformly random actions without noise (seed 20240, default model): the
#: 0.05 % and 99.95 % quantiles of the landing points were x in [-2.96, 5.06] m and
#: y in [-4.07, 4.11] m; rounded outwards to x in [-3.0, 5.1], y in [-4.2, 4.2] (symmetric, as
#: the arm is). Recompute with ``python benchmarks/fishing_random_casts.py --calibrate`` after
#: changing the model.
NORM_CENTRE = np.array([1.05, 0.0])
NORM_HALF_SPAN = np.array([4.05, 4.2])

#: default control noise: standard deviation of the Gaussian added to each action parameter
#: (action units, then clipped to [-1, 1]). Calibrated (docs/fishing.md) so that the mean over
#: random actions of the outcome standard deviation over 10 repetitions,
#: ``sqrt(mean_d var_d)`` (ddof=1), is 0.073 (paper §5.4): 0.0724 over 600 actions (seed 12345).
NOISE = 0.023

#: admissible rest postures (rad), per joint
POSTURE_LIMITS = np.array(
    [[-np.pi, np.pi], [-1.6, 1.2], [-1.5, 2.0], [-np.pi, np.pi], [-2.0, 2.0], [-1.5, 1.5]]
)
#: minimum height (m) of the rod tip and of the hook above the water at rest
CLEARANCE = 0.05
#: any joint speed above this (rad/s or m/s) counts as a diverged simulation
MAX_SPEED = 1e3
#: settling of the rest posture at construction: duration (s) and extra line drag factor for
#: its first half
SETTLE_TIME, SETTLE_DRAG = 3.0, 30.0
#: bounds of the adaptive rollout chunk (steps); the chunk is the soonest predicted landing among
#: the active casts, assuming the hook falls with at most FALL_ACCEL (m/s^2) from its current
#: height and vertical speed. The chunking changes the speed only, never the results.
CHUNK_MIN, CHUNK_MAX = 8, 256
FALL_ACCEL = 20.0


@dataclass(frozen=True)
class CastTrace:
    """One recorded cast: per-step ``times`` (s), ``qpos`` and ``hook`` position (world, m)."""

    times: FloatArray
    qpos: FloatArray
    hook: FloatArray
    #: per step, the rod tip and the line's points (hook last), ``(n, 1 + LINE_PARTICLES, 3)``
    points: FloatArray
    status: Status
    #: time (s) of the hook's first crossing of the water (NaN if it did not land)
    landing_time: float
    #: normalised outcome (``rest_outcome`` if the cast was flagged)
    outcome: FloatArray


@dataclass(eq=False)
class FishingRod:
    """The fishing-rod environment (module docstring; docs/fishing.md).

    ``noise``: std of the Gaussian control noise on each action parameter (action units);
    ``threads``: rollout threads; ``time_limit``: simulated seconds before ``TIMEOUT``;
    ``timestep``: MuJoCo step (s); ``kp``/``kv``: servo gains; ``windup``: seconds from the rest
    posture to the initial Bezier points; ``rest``: rest posture (6 joint angles, rad; ``None``
    = ``controller.REST``).
    """

    noise: float = NOISE
    threads: int = 1
    time_limit: float = 6.0
    timestep: float = TIMESTEP
    kp: float = KP
    kv: float = KV
    windup: float = controller.WINDUP
    rest: list[float] | None = None
    line: str = "limit"
    name: str = "fishing"
    #: the inverse model the goal learners start from on the rod (``Environment`` protocol): the
    #: ``gp`` at the kernel width and noise sd that its marginal likelihood picks for 96 % of the
    #: rod's neighbourhoods (``benchmarks/gp_hyperparameters.py``); it lowers SAGG-RIAC's error in
    #: both task spaces against the local-linear model (docs/inverse_model.md)
    inverse_defaults: ClassVar[Mapping[str, Any]] = MappingProxyType(
        {"kind": "gp", "length_scale": 0.5, "noise": 0.04}
    )
    #: the physics engine, a package whose release a run records in its inputs (``Environment``
    #: protocol): another MuJoCo release changes where casts land (docs/reproduce.md)
    engine: ClassVar[str] = "mujoco"
    #: the last MuJoCo warning message captured while simulating ("" if none)
    last_warning: str = field(default="", init=False, repr=False)
    #: physics steps rolled out so far (all casts, including the few past each landing)
    steps_simulated: int = field(default=0, init=False, repr=False)
    _model: Any = field(init=False, repr=False)
    _datas: list[Any] = field(init=False, repr=False)
    _pool: Any = field(init=False, repr=False)
    _lock: threading.Lock = field(init=False, repr=False)
    _state0: FloatArray = field(init=False, repr=False)
    _rest_q: FloatArray = field(init=False, repr=False)
    _start_status: Status = field(init=False, repr=False)
    _start_problem: str = field(init=False, repr=False)
    _rest_xy: FloatArray = field(init=False, repr=False)
    _out_buf: FloatArray = field(init=False, repr=False)
    _ctrl_buf: FloatArray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        coerce_fields(self)  # types, from the annotations; the ranges below
        if self.noise < 0:
            raise ValueError(f"noise must be >= 0, got {self.noise}")
        if self.threads < 1:
            raise ValueError(f"threads must be a positive integer, got {self.threads}")
        if self.time_limit <= 0:
            raise ValueError(f"time_limit must be > 0 s, got {self.time_limit}")
        if not 0 < self.timestep <= 0.1:
            raise ValueError(f"timestep must be in (0, 0.1] s, got {self.timestep}")
        if self.kp < 0 or self.kv < 0:
            raise ValueError(f"kp and kv must be >= 0, got kp={self.kp}, kv={self.kv}")
        if self.windup <= 0:
            raise ValueError(f"windup must be > 0 s, got {self.windup}")
        if self.line not in LINE_DESIGNS:
            raise ValueError(f"line must be one of {LINE_DESIGNS}, got {self.line!r}")
        if self.rest is not None and len(self.rest) != N_JOINTS:
            raise ValueError(f"rest must be {N_JOINTS} joint angles, got {self.rest!r}")
        self._rest_q = (
            controller.REST.copy() if self.rest is None else np.array(self.rest, dtype=float)
        )
        self._build()

    # -- construction -------------------------------------------------------------------------

    def _build(self) -> None:
        xml = build_xml(timestep=self.timestep, kp=self.kp, kv=self.kv, line=self.line)
        self._model = mujoco.MjModel.from_xml_string(xml)
        self._datas = [mujoco.MjData(self._model) for _ in range(self.threads)]
        self._pool = mj_rollout.Rollout(nthread=self.threads if self.threads > 1 else 0)
        self._lock = threading.Lock()
        self._out_buf = self._ctrl_buf = self._sens_buf = np.empty(0)
        m = self._model
        self._hook_s = int(m.sensor("hook").adr[0])  # hook (x, y, z) in the sensor data
        self._hook_vs = int(m.sensor("hook_vel").adr[0])
        self._nsens = int(m.nsensordata)
        self._nstate = int(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS))
        self._qvel_slice = slice(1 + m.nq, 1 + m.nq + m.nv)
        with self._captured_warnings():
            self._settle()

    def _settle(self) -> None:
        """Settle the rest posture (servos holding ``rest``, extra line drag) into ``_state0``."""
        m = self._model
        d = mujoco.MjData(m)
        q = self._rest_q
        for j, name in enumerate(JOINT_NAMES):
            d.qpos[m.jnt_qposadr[m.joint(name).id]] = q[j]
        mujoco.mj_kinematics(m, d)
        _hang_line(m, d)
        d.ctrl[:N_JOINTS] = q
        damping = m.dof_damping.copy()
        line_dofs = _line_dofs(m)
        n_settle = int(round(SETTLE_TIME / self.timestep))
        m.dof_damping[line_dofs] *= SETTLE_DRAG
        try:
            for k in range(n_settle):
                if k == n_settle // 2:
                    m.dof_damping[:] = damping
                mujoco.mj_step(m, d)
        finally:
            m.dof_damping[:] = damping
        diverged = any(d.warning[i].number for i in range(len(d.warning)))
        d.time = 0.0
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        state = np.empty(self._nstate)
        mujoco.mj_getState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        self._sens0 = d.sensordata.copy()
        hook = d.site("hook").xpos.copy()
        lo, hi = POSTURE_LIMITS[:, 0], POSTURE_LIMITS[:, 1]
        outside = (q < lo) | (q > hi)
        status, problem = Status.OK, ""
        if np.any(outside):
            j = int(np.argmax(outside))
            status = Status.INFEASIBLE_START
            problem = (
                f"rest[{j}] ({JOINT_NAMES[j]}) = {q[j]:.4g} outside {POSTURE_LIMITS[j].tolist()}"
            )
        elif diverged or not np.all(np.isfinite(state)):
            status, problem = Status.DIVERGED, "the rest posture diverged while settling"
        elif min(float(d.site("tip").xpos[2]), float(hook[2])) < CLEARANCE:
            status = Status.INFEASIBLE_START
            problem = f"the rod tip or hook is within {CLEARANCE} m of the water at rest"
        self._state0 = state
        self._start_status, self._start_problem = status, problem
        self._rest_xy = normalise(hook[:2] if np.all(np.isfinite(hook)) else NORM_CENTRE)

    def _captured_warnings(self) -> contextlib.AbstractContextManager[None]:
        """Route MuJoCo's warning messages to ``last_warning`` instead of stdout and a log file
        (``warnings_capture``: the callback is process-wide)."""

        def keep(msg: str) -> None:
            self.last_warning = str(msg)

        return warnings_capture.captured(keep)

    # -- Environment protocol -----------------------------------------------------------------

    @property
    def motor_space(self) -> Box:
        return Box.cube(N_ACTION)

    @property
    def outcome_space(self) -> Box:
        return Box.cube(2)

    @property
    def rest_outcome(self) -> FloatArray:
        """``y_org``: the normalised ``(x, y)`` of the hook hanging at rest, projected on the water.

        ``(0, 0)`` if the rest posture diverged while settling.
        """
        return self._rest_xy.copy()

    @property
    def start_status(self) -> Status:
        """``OK``, or the flag every cast gets because of the rest posture."""
        return self._start_status

    @property
    def start_problem(self) -> str:
        """Why the rest posture is not ``OK`` ("" if it is)."""
        return self._start_problem

    @property
    def model(self) -> Any:
        """The ``mujoco.MjModel`` (shared by every cast; do not modify)."""
        return self._model

    def params(self) -> dict[str, object]:
        return {
            "noise": self.noise,
            "threads": self.threads,
            "time_limit": self.time_limit,
            "timestep": self.timestep,
            "kp": self.kp,
            "kv": self.kv,
            "windup": self.windup,
            "rest": None if self.rest is None else list(self.rest),
            "line": self.line,
        }

    def __getstate__(self) -> dict[str, object]:
        return {"params": self.params(), "name": self.name}

    def __setstate__(self, state: dict[str, Any]) -> None:
        for key, val in state["params"].items():
            setattr(self, key, val)
        self.name = state["name"]
        self.last_warning = ""
        self.steps_simulated = 0
        self.__post_init__()

    def noisy_actions(self, actions: ArrayLike, rng: np.random.Generator) -> FloatArray:
        """Validated ``(B, 24)`` actions plus control noise: ``clip(a + noise N(0, I), -1, 1)``.

        The ``(B, 24)`` normal draws are taken from ``rng`` in one call (row order), none if
        ``noise == 0``.
        """
        a = check_actions(actions, self.motor_space)
        if self.noise > 0:
            a = np.clip(a + self.noise * rng.standard_normal(a.shape), -1.0, 1.0)
        return a

    def execute(self, actions: ArrayLike, rng: np.random.Generator) -> Outcomes:
        """Execute ``(B, 24)`` actions with control noise from ``rng`` (module docstring).

        Equal to ``execute_noiseless(noisy_actions(actions, rng))``.
        """
        return self.execute_noiseless(self.noisy_actions(actions, rng))

    def execute_noiseless(self, actions: ArrayLike) -> Outcomes:
        """Execute ``(B, 24)`` actions exactly as given (no control noise)."""
        xy, status = self.simulate(actions)
        ok = (status == Status.OK)[:, None]
        out = np.where(ok, normalise(np.where(ok, xy, 0.0)), self._rest_xy[None, :])
        return Outcomes(np.ascontiguousarray(out, dtype=float), status)

    # -- simulation ---------------------------------------------------------------------------

    def simulate(self, actions: ArrayLike) -> tuple[FloatArray, NDArray[np.int8]]:
        """Noise-free casts of ``(B, 24)`` actions: world landing ``(x, y)`` (m) and status.

        Rows whose status is not ``OK`` hold NaN.
        """
        a = check_actions(actions, self.motor_space)
        B = a.shape[0]
        xy = np.full((B, 2), np.nan)
        status = np.full(B, Status.OK, dtype=np.int8)
        if self._start_status != Status.OK:
            status[:] = self._start_status
            return xy, status
        if B:
            p0, p1, p2, dur = controller.decode(a)
            with self._lock, self._captured_warnings():
                self._run(p0, p1, p2, dur, xy, status, np.full(B, np.nan))
        return xy, status

    def line_stretch(self, actions: ArrayLike) -> FloatArray:
        """Largest line stretch of noise-free casts up to their landing, ``(B, 2)``: the line's
        length (sum of its segments) / ``LINE_LENGTH`` - 1, and the largest segment's
        stretch (segment length / rest length - 1). NaN for casts flagged at the start."""
        a = check_actions(actions, self.motor_space)
        B = a.shape[0]
        out = np.full((B, 2), np.nan)
        if self._start_status != Status.OK or not B:
            return out
        out[:] = -np.inf
        p0, p1, p2, dur = controller.decode(a)
        status = np.full(B, Status.OK, dtype=np.int8)
        with self._lock, self._captured_warnings():
            self._run(
                p0, p1, p2, dur, np.full((B, 2), np.nan), status, np.full(B, np.nan), stretch=out
            )
        return out

    def trace(
        self, action: ArrayLike, rng: np.random.Generator | None = None, *, extra: float = 0.25
    ) -> CastTrace:
        """Record one cast (control noise from ``rng`` if given) until ``extra`` s after landing."""
        a = check_actions(action, self.motor_space)
        if a.shape[0] != 1:
            raise ValueError(f"action: trace takes one action, got {a.shape[0]}")
        if not (math.isfinite(extra) and extra >= 0):
            raise ValueError(f"extra must be finite and >= 0, got {extra}")
        if rng is not None:
            a = self.noisy_actions(a, rng)
        xy = np.full((1, 2), np.nan)
        status = np.full(1, self._start_status, dtype=np.int8)
        t_land = np.full(1, np.nan)
        record: list[FloatArray] = [self._state0[None, :]]
        if self._start_status == Status.OK:
            p0, p1, p2, dur = controller.decode(a)
            with self._lock, self._captured_warnings():
                self._run(p0, p1, p2, dur, xy, status, t_land, record)
                last = record[-1][-1]
                until = t_land[0] + extra if status[0] == Status.OK else last[0]
                n_extra = int(math.ceil((until - last[0]) / self.timestep - 1e-9))
                if n_extra > 0:
                    step = int(round(last[0] / self.timestep))
                    out, _ = self._rollout(last[None, :], p0, p1, p2, dur, step, n_extra)
                    record.append(out[0].copy())
        states = np.concatenate(record, axis=0)
        if status[0] == Status.OK:
            states = states[states[:, 0] <= t_land[0] + extra + 0.5 * self.timestep]
        nq = self._model.nq
        ok = status[0] == Status.OK
        qpos = states[:, 1 : 1 + nq].copy()
        points = self.line_points(qpos)
        return CastTrace(
            times=states[:, 0].copy(),
            qpos=qpos,
            hook=points[:, -1].copy(),
            points=points,
            status=Status(int(status[0])),
            landing_time=float(t_land[0]),
            outcome=normalise(xy[0]) if ok else self._rest_xy.copy(),
        )

    def line_points(self, qpos: ArrayLike) -> FloatArray:
        """World positions ``(n, 1 + LINE_PARTICLES, 3)`` of the rod tip and the line's points
        (hook last) for ``(n, nq)`` joint positions (forward kinematics)."""
        q = np.atleast_2d(np.asarray(qpos, dtype=float))
        m = self._model
        d = mujoco.MjData(m)
        out = np.empty((q.shape[0], self._hook_s // 3 + 1, 3))
        for k, row in enumerate(q):
            d.qpos[:] = row
            mujoco.mj_kinematics(m, d)
            mujoco.mj_sensorPos(m, d)
            out[k] = d.sensordata[: self._hook_s + 3].reshape(-1, 3)
        return out

    def _rollout(
        self,
        s0: FloatArray,
        p0: FloatArray,
        p1: FloatArray,
        p2: FloatArray,
        dur: FloatArray,
        step: int,
        n: int,
    ) -> tuple[FloatArray, FloatArray]:
        """``n`` steps from states ``s0`` (at step index ``step``) under the Bezier references.

        Returns views into reused buffers, valid until the next call: the states after each
        step ``(B, n, nstate)`` and the sensor data ``(B, n, nsensordata)`` computed *before* each
        step (``[:, k]`` describes the state at step ``step + k``).
        """
        b = s0.shape[0]
        size = b * n * self._nstate
        if self._out_buf.size < size:
            self._out_buf = np.empty(size)
            self._ctrl_buf = np.empty(b * n * 2 * N_JOINTS)
            self._sens_buf = np.empty(b * n * self._nsens)
        out = self._out_buf[:size].reshape(b, n, self._nstate)
        sens = self._sens_buf[: b * n * self._nsens].reshape(b, n, self._nsens)
        ctrl = self._ctrl_buf[: b * n * 2 * N_JOINTS].reshape(b, n, 2 * N_JOINTS)
        t = (step + np.arange(n, dtype=float)) * self.timestep  # ctrl held over [t, t + dt)
        controller.references(self._rest_q, p0, p1, p2, dur, t, self.windup, out=ctrl)
        self._pool.rollout(
            [self._model] * b,
            self._datas,
            np.ascontiguousarray(s0),
            ctrl,
            nstep=n,
            state=out,
            sensordata=sens,
            skip_checks=True,
        )
        return out, sens

    def _bad(self, states: FloatArray, first_step: int) -> NDArray[np.bool_]:
        """Diverged states ``(..., nstate)``: a speed above ``MAX_SPEED``, NaN, or time stalled.

        ``states[..., k, :]`` is the state after step ``first_step + k``. Written so that NaN is
        bad; a non-finite ``qpos`` needs a non-finite ``qvel`` at the same step or before
        (``qpos += dt * qvel``), so ``qvel`` and time are enough.
        """
        qvel = states[..., self._qvel_slice]
        n = states.shape[-2]
        expected = (first_step + 1 + np.arange(n)) * self.timestep
        return ~(
            (np.max(qvel, axis=-1) <= MAX_SPEED)
            & (np.min(qvel, axis=-1) >= -MAX_SPEED)
            & (np.abs(states[..., 0] - expected) <= 0.5 * self.timestep)
        )

    def _run(
        self,
        p0: FloatArray,
        p1: FloatArray,
        p2: FloatArray,
        dur: FloatArray,
        xy: FloatArray,
        status: NDArray[np.int8],
        t_land: FloatArray,
        record: list[FloatArray] | None = None,
        stretch: FloatArray | None = None,
    ) -> None:
        """Roll the casts out in chunks until each lands, diverges or times out (in place).

        The hook's height comes from the sensor data, one step behind the states: sensors
        ``[:, k]`` describe the state at step ``step + k``, so a landing found at ``k`` is
        between the states at steps ``step + k - 1`` and ``step + k``. Divergence is checked on
        the last state of every chunk (NaN and a stalled clock persist) and on every state up to
        a landing. ``stretch`` ``(B, 2)``, if given, receives the largest line stretch up to the
        landing: total length of the line's segments / ``LINE_LENGTH`` - 1, and the largest
        single segment's stretch.
        """
        dt = self.timestep
        hs = self._hook_s  # index of the hook's x in the sensor data
        n_max = int(math.ceil(self.time_limit / dt - 1e-9))
        windup_steps = self.windup / dt
        B = p0.shape[0]
        active = np.arange(B)
        state = np.tile(self._state0, (B, 1))
        last = np.tile(self._sens0, (B, 1))  # sensors of the state at `step`
        step = 0
        while active.size and step < n_max:
            n = min(self._chunk(last[active]), n_max - step)
            s0 = state[active]
            out, sens = self._rollout(s0, p0[active], p1[active], p2[active], dur[active], step, n)
            self.steps_simulated += n * int(active.size)
            if record is not None:
                record.append(out[0].copy())
            landed = sens[:, :, hs + 2] <= 0.0
            first_land = np.where(landed.any(axis=1), np.argmax(landed, axis=1), n)
            if stretch is not None:
                self._stretch(sens, first_land, stretch, active)
            done = self._bad(out[:, -1:], step + n - 1)[:, 0] | (first_land < n)
            for r in np.flatnonzero(done):
                row, k = int(active[r]), int(first_land[r])
                if k == n or self._bad(out[r, :k], step).any():
                    status[row] = Status.DIVERGED
                    continue
                prev = sens[r, k - 1] if k > 0 else last[active[r]]
                h0, h1 = prev[hs : hs + 3], sens[r, k, hs : hs + 3]
                lam = h0[2] / (h0[2] - h1[2]) if h0[2] > h1[2] else 1.0
                xy[row] = h0[:2] + lam * (h1[:2] - h0[:2])
                t_land[row] = (step + k - 1 + lam) * dt
                if step + k - 1 + lam < windup_steps:
                    status[row] = Status.INFEASIBLE_START
                    xy[row] = np.nan
            keep = ~done
            state[active[keep]] = out[keep, -1]
            last[active[keep]] = sens[keep, -1]
            active = active[keep]
            step += n
        status[active] = Status.TIMEOUT

    def _stretch(
        self,
        sens: FloatArray,
        first_land: NDArray[np.int_],
        acc: FloatArray,
        rows: NDArray[np.int_],
    ) -> None:
        """Fold the chunk's line stretch (steps up to each landing) into ``acc[rows]``."""
        b, n = sens.shape[:2]
        pts = sens[:, :, : self._hook_s + 3].reshape(b, n, -1, 3)
        seg = np.linalg.norm(np.diff(pts, axis=2), axis=-1)
        rest = LINE_LENGTH / LINE_PARTICLES
        per_step = np.stack([seg.sum(-1) / LINE_LENGTH - 1.0, seg.max(-1) / rest - 1.0], axis=-1)
        valid = np.arange(n)[None, :] <= first_land[:, None]
        worst = np.where(valid[..., None], per_step, -np.inf).max(axis=1)
        acc[rows] = np.fmax(acc[rows], worst)

    def _chunk(self, sens: FloatArray) -> int:
        """Steps until the soonest possible landing among casts whose latest sensor data are
        ``sens`` (see ``FALL_ACCEL``; the chunk length changes the speed, never the results)."""
        z = sens[:, self._hook_s + 2]
        vz = sens[:, self._hook_vs + 2]
        t = (vz + np.sqrt(vz * vz + 2.0 * FALL_ACCEL * np.maximum(z, 0.0))) / FALL_ACCEL
        return int(np.clip(np.min(t) / self.timestep, CHUNK_MIN, CHUNK_MAX))


def _line_dofs(m: Any) -> list[int]:
    """DOF indices of the line: the particles' slides or the chain links' hinges."""
    names = ("link", "line", "hook")
    return [int(m.jnt_dofadr[i]) for i in range(m.njnt) if m.joint(i).name.startswith(names)]


def _hang_line(m: Any, d: Any) -> None:
    """Pose the line hanging straight down from the rod tip (``d`` has its kinematics done).

    Particle lines: each particle one segment length below the previous; chain: the first link's
    two hinges ``(a, b)`` about y then z of the rod's last segment point it down,
    ``R_y(a) R_z(b) e_x = u`` with ``u`` the downward direction in that frame:
    ``b = asin(u_y)``, ``a = atan2(-u_z, u_x)``; the other links continue straight.
    """
    seg = LINE_LENGTH / LINE_PARTICLES
    tip = d.site("tip").xpos.copy()
    names = [m.joint(i).name for i in range(m.njnt)]
    if "link0_y" in names:
        u = d.site("tip").xmat.reshape(3, 3).T @ np.array([0.0, 0.0, -1.0])
        d.qpos[m.jnt_qposadr[m.joint("link0_y").id]] = math.atan2(-u[2], u[0])
        d.qpos[m.jnt_qposadr[m.joint("link0_z").id]] = math.asin(float(np.clip(u[1], -1, 1)))
    else:
        for i, name in enumerate(n for n in names if n.endswith("_x")):
            adr = int(m.jnt_qposadr[m.joint(name).id])
            d.qpos[adr : adr + 3] = tip - np.array([0.0, 0.0, seg * (i + 1)])
    mujoco.mj_kinematics(m, d)


def normalise(xy: ArrayLike) -> FloatArray:
    """World landing ``(x, y)`` (m) to outcomes: ``(xy - NORM_CENTRE) / NORM_HALF_SPAN``."""
    return (np.asarray(xy, dtype=float) - NORM_CENTRE) / NORM_HALF_SPAN


def denormalise(y: ArrayLike) -> FloatArray:
    """Inverse of ``normalise``: normalised outcomes to world ``(x, y)`` (m)."""
    return np.asarray(y, dtype=float) * NORM_HALF_SPAN + NORM_CENTRE
