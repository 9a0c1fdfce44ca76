"""The MJCF model of the fishing experiment (paper §5.1, algorithms §7), built as an XML string.

A 6-DOF arm stands on a pier (base ``BASE_HEIGHT`` above a water plane at ``z = 0``) and holds a
flexible rod: a chain of ``ROD_SEGMENTS`` capsules joined by pairs of hinges (bending both ways)
whose stiffness tapers from butt to tip. The line runs ``LINE_LENGTH`` from the rod tip to the
hook through ``LINE_PARTICLES`` points (the last is the hook). Its design (``line``,
docs/fishing.md "The line"):

- ``"limit"`` (default): point masses on world-frame slide joints (damping = linear air drag)
  joined by spatial tendons whose length is limited to the rest length by a stiff unilateral
  constraint (``limited``/``range``, reference ``LIMIT_*``): slack when shorter, at most a few
  per cent longer;
- ``"spring"``: the same particles, with dead-band tendon springs beyond the rest length (no
  constraint; stretches like a rubber band);
- ``"chain"``: rigid links with two hinges each (exactly inextensible; about half the casts
  diverge at the default step unless the hinges get an armature comparable to the links'
  inertia).

Contacts (explicit ``<pair>``s, nothing else collides): every line point (and each chain link)
against the pier, the arm's base and links, and the rod's segments (``CONTACT_MARGIN``); the
line particles and the hook's "float" against the water. The warm start of the constraint solver
is disabled, so the solver has no memory between steps: ``mjSTATE_FULLPHYSICS`` is the whole
state and a cast rolled out in chunks gives the same bits as one rolled out in one go.

Sensors: ``framepos`` of the rod tip and of every line point (hook last), ``framelinvel`` of the
hook: the environment reads the landing off them.

Joints: ``j1`` base yaw (z), ``j2`` shoulder pitch (y), ``j3`` elbow pitch (y), ``j4`` forearm
roll (x), ``j5`` wrist pitch (y), ``j6`` wrist yaw (z). Pitch is positive downwards (a rotation
about +y turns +x towards -z), so with ``j4 = 0`` the rod's elevation is ``-(j2 + j3 + j5)``.
Each joint has a position servo (``kp``) and a velocity servo (``kv``) fed the reference velocity
(velocity feed-forward): the servo's ``-kv qdot`` is joint damping, its ``kv v_ref`` a ``general``
actuator, so that ``Euler``'s implicit joint damping integrates it (as ``implicitfast`` did,
without its derivative pass). The constraint solver is PGS (about 5 rows: the taut line's limits
and the odd contact; it converges in 1 to 2 sweeps, as Newton did in 1 to 2 iterations, at less
cost). Why these settings and the 2.5 ms step: docs/fishing.md "Speed".
"""

from __future__ import annotations

import numpy as np

#: height of the arm's base above the water (m)
BASE_HEIGHT = 1.0
#: arm link lengths: shoulder offset, upper arm, forearm, hand (m)
SHOULDER_Z, UPPER_LEN, FORE_LEN, HAND_LEN = 0.12, 0.45, 0.40, 0.08
ROD_SEGMENTS = 5
ROD_LENGTH = 2.0
#: rod radius at butt and tip (m); segment masses are proportional to radius^2
ROD_RADIUS = (0.010, 0.003)
ROD_MASS = 0.15
#: hinge stiffness at the butt (N m / rad), tapering as radius^2 towards the tip; a hinge's
#: stiffness is the bending stiffness over the segment length (k = EI / l): 600 for the 0.4 m
#: segments is the same rod as the earlier 10 segments of 0.2 m with 300
ROD_STIFFNESS = 600.0
#: stiffness-proportional hinge damping: damping_i = ROD_DAMPING_RATIO * stiffness_i (s)
ROD_DAMPING_RATIO = 0.01
ROD_ARMATURE = 2e-4
LINE_PARTICLES = 6
LINE_LENGTH = 2.4
LINE_PARTICLE_MASS = 0.004
HOOK_MASS = 0.010
#: line designs (``build_xml(line=...)``, docs/fishing.md "The line"): ``"limit"`` (default),
#: tendon length limits solved as constraints; ``"spring"``, dead-band tendon springs (no
#: constraint, the line stretches like a rubber band)
LINE_DESIGNS = ("limit", "spring", "chain")
#: ``"spring"`` design: dead-band tendon spring beyond the rest length (N/m)
LINE_STIFFNESS = 300.0
#: tendon damping along each line segment (N s/m), both designs
LINE_DAMPING = 0.1
#: ``"limit"`` design: the limits' reference acceleration, in MuJoCo's direct form
#: ``a_ref = -b v - k r`` (``solreflimit="-k -b"``), with ``k = LIMIT_STIFFNESS_STEPS / dt^2``
#: and ``b = LIMIT_DAMPING_STEPS / dt`` (per unit mass; ``dt`` the timestep), and their impedance
#: (d0, dwidth, width m, midpoint, power). MuJoCo's default form (time constant >= 2 dt,
#: damping ratio 1) means k = 0.25 / dt^2, b = 1 / dt and let the line stretch 1.7x more.
LIMIT_STIFFNESS_STEPS = 0.75
LIMIT_DAMPING_STEPS = 1.25
LIMIT_SOLIMP = (0.99, 0.999, 0.001, 0.5, 2.0)
#: ``"chain"`` design: damping (N m s/rad) and armature (kg m^2) of the link hinges
CHAIN_DAMPING = 1e-4
CHAIN_ARMATURE = 1e-5
#: radius (m) of the line particles and of the hook (their collision spheres)
LINE_RADIUS, HOOK_RADIUS = 0.008, 0.03
#: sliding friction of the line and hook on the pier, the arm and the rod
CONTACT_FRICTION = 0.5
#: ``margin`` = ``gap`` (m) of those contacts: they enter the solver from this distance on but
#: push only when the stiff reference ``a_ref = -b v - k r`` (``LIMIT_*``) asks for it, i.e. when
#: an approaching point is within about 1.7 steps of travel (``b / k = 1.67 dt``): a fast hook
#: (tens of m/s, about 10 cm a step) stops at the surface instead of a step's travel inside it
CONTACT_MARGIN = 0.05
#: linear air drag on each line particle / the hook (N s/m), a world-frame slide-joint damping
LINE_DRAG = 0.004
HOOK_DRAG = 0.004
#: arm joint damping (N m s/rad) and armature (kg m^2)
ARM_DAMPING = 2.0
ARM_ARMATURE = 0.05
#: default servo gains: position (N m/rad), velocity (N m s/rad)
KP = 800.0
KV = 60.0
#: default physics step (s); the line limits' and contacts' stiffness follows it (``LIMIT_*``)
TIMESTEP = 0.0025

JOINT_NAMES = ("j1", "j2", "j3", "j4", "j5", "j6")
N_JOINTS = len(JOINT_NAMES)


def rod_profile() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-segment radius, mass and hinge stiffness of the tapered rod (butt first)."""
    f = np.linspace(0.0, 1.0, ROD_SEGMENTS)
    radius = ROD_RADIUS[0] * (1.0 - f) + ROD_RADIUS[1] * f
    mass = ROD_MASS * radius**2 / np.sum(radius**2)
    stiffness = ROD_STIFFNESS * (radius / ROD_RADIUS[0]) ** 2
    return radius, mass, stiffness


def build_xml(
    *, timestep: float = TIMESTEP, kp: float = KP, kv: float = KV, line: str = "limit"
) -> str:
    """The MJCF text of the fishing scene (see the module docstring); ``line`` in LINE_DESIGNS."""
    if line not in LINE_DESIGNS:
        raise ValueError(f"line must be one of {LINE_DESIGNS}, got {line!r}")
    seg = ROD_LENGTH / ROD_SEGMENTS
    radius, mass, stiffness = rod_profile()
    rod_open: list[str] = []
    for i in range(ROD_SEGMENTS):
        pos = f"{HAND_LEN} 0 0" if i == 0 else f"{seg} 0 0"
        k, d = stiffness[i], ROD_DAMPING_RATIO * stiffness[i]
        hinge = f'stiffness="{k:.6g}" damping="{d:.6g}" armature="{ROD_ARMATURE}"'
        rod_open.append(
            f'<body name="rod{i}" pos="{pos}">'
            f'<joint name="rod{i}_y" axis="0 1 0" {hinge}/>'
            f'<joint name="rod{i}_z" axis="0 0 1" {hinge}/>'
            f'<geom name="rod{i}" type="capsule" fromto="0 0 0 {seg} 0 0" '
            f'size="{radius[i]:.5g}" mass="{mass[i]:.6g}" material="rod"/>'
        )
    rod = "".join(rod_open) + f'<site name="tip" pos="{seg} 0 0" size="0.01"/>'
    if line == "chain":
        rod += _chain_line(seg)
    rod += "</body>" * ROD_SEGMENTS
    particles, tendons = ("", "") if line == "chain" else _particle_line(line, timestep)
    points = ["tip", *POINT_NAMES]
    sensors = "".join(f'<framepos name="{p}" objtype="site" objname="{p}"/>' for p in points)
    sensors += '<framelinvel name="hook_vel" objtype="site" objname="hook"/>'

    def arm_joint(name: str, axis: str) -> str:
        # the velocity servo's -kv qdot is joint damping (integrated implicitly by Euler)
        return (
            f'<joint name="{name}" axis="{axis}" damping="{ARM_DAMPING + kv:g}" '
            f'armature="{ARM_ARMATURE}"/>'
        )

    def capsule(name: str, length: float, radius: float, mass: float) -> str:
        return (
            f'<geom name="{name}" type="capsule" fromto="0 0 0 {length} 0 0" size="{radius}" '
            f'mass="{mass}" material="arm"/>'
        )

    actuators = "".join(f'<position name="p_{j}" joint="{j}" kp="{kp}"/>' for j in JOINT_NAMES)
    # the velocity servo's feed-forward part, kv * reference velocity (its -kv qdot part is in
    # the joint damping)
    actuators += "".join(
        f'<general name="v_{j}" joint="{j}" gainprm="{kv:g}"/>' for j in JOINT_NAMES
    )
    half = BASE_HEIGHT / 2
    return f"""<mujoco model="sgim_fishing">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep}" integrator="Euler" solver="PGS">
    <flag warmstart="disable" autoreset="disable"/>
  </option>
  <default>
    <geom contype="0" conaffinity="0"/>
  </default>
  <visual>
    <global offwidth="1920" offheight="1440"/>
    <quality shadowsize="2048"/>
  </visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1=".6 .8 1" rgb2=".95 .97 1"
      width="64" height="64"/>
    <texture name="water" type="2d" builtin="checker" rgb1=".16 .38 .62" rgb2=".2 .44 .68"
      width="64" height="64"/>
    <material name="water" texture="water" texrepeat="20 20" reflectance="0.15"/>
    <material name="pier" rgba=".45 .33 .2 1"/>
    <material name="arm" rgba=".75 .75 .78 1"/>
    <material name="joint" rgba=".25 .25 .3 1"/>
    <material name="rod" rgba=".15 .15 .15 1"/>
    <material name="line" rgba=".95 .9 .2 1"/>
    <material name="hook" rgba=".9 .2 .1 1"/>
  </asset>
  <worldbody>
    <light pos="0 -3 8" dir="0 0.3 -1" directional="true"/>
    <geom name="water" type="plane" size="12 12 0.1" material="water"/>
    <geom name="pier" type="box" pos="-0.25 0 {half}" size="0.35 0.3 {half}" material="pier"/>
    <body name="base" pos="0 0 {BASE_HEIGHT}">
      {arm_joint("j1", "0 0 1")}
      <geom name="base" type="cylinder" size="0.09 0.06" pos="0 0 0.06" mass="3"
        material="joint"/>
      <body name="upper" pos="0 0 {SHOULDER_Z}">
        {arm_joint("j2", "0 1 0")}
        {capsule("upper", UPPER_LEN, 0.045, 2.0)}
        <body name="fore" pos="{UPPER_LEN} 0 0">
          {arm_joint("j3", "0 1 0")}
          {arm_joint("j4", "1 0 0")}
          {capsule("fore", FORE_LEN, 0.035, 1.2)}
          <body name="wrist" pos="{FORE_LEN} 0 0">
            {arm_joint("j5", "0 1 0")}
            {arm_joint("j6", "0 0 1")}
            <geom type="sphere" size="0.035" mass="0.3" material="joint"/>
            {capsule("hand", HAND_LEN, 0.022, 0.2)}
            {rod}
          </body>
        </body>
      </body>
    </body>
    {particles}
  </worldbody>
  <tendon>{tendons}</tendon>
  <contact>{contact_pairs(line, timestep)}</contact>
  <actuator>{actuators}</actuator>
  <sensor>{sensors}</sensor>
</mujoco>
"""


#: the line's points after the rod tip, hook last (site names)
POINT_NAMES = tuple(f"line{i}" for i in range(LINE_PARTICLES - 1)) + ("hook",)


def _point_geoms(i: int, pos: str = "0 0 0") -> str:
    """Collision spheres of line point ``i`` (the hook last), named like ``POINT_NAMES``.

    The hook's sphere meets the obstacles; a 2 mm "float" whose bottom is 1 mm above the hook's
    centre meets the water, so the centre crosses ``z = 0`` (the landing) before the hook floats.
    """
    name = POINT_NAMES[i]
    if name == "hook":
        x, y, z = (float(v) for v in pos.split())
        return (
            f'<geom name="hook" type="sphere" pos="{pos}" size="{HOOK_RADIUS}" mass="{HOOK_MASS}" '
            'material="hook"/>'
            f'<geom name="float" type="sphere" size="0.002" pos="{x:g} {y:g} {z + 0.003:g}" '
            'mass="0" group="3"/>'
        )
    return (
        f'<geom name="{name}" type="sphere" pos="{pos}" size="{LINE_RADIUS}" '
        f'mass="{LINE_PARTICLE_MASS}" material="line"/>'
    )


#: geoms the line and hook collide with: the pier, the arm and the rod
OBSTACLES = ("pier", "base", "upper", "fore", "hand", *(f"rod{i}" for i in range(ROD_SEGMENTS)))


def contact_pairs(line: str, timestep: float) -> str:
    """The ``<pair>`` elements: line points (and chain links) x ``OBSTACLES`` with friction
    ``CONTACT_FRICTION`` (``condim`` 3), line particles and the hook's float x water
    (frictionless, ``condim`` 1)."""
    movers = list(POINT_NAMES)
    stiff = _limit_solref(timestep)
    if line == "chain":
        movers += [f"link{i}" for i in range(LINE_PARTICLES)]
    mu = f"{CONTACT_FRICTION:g} {CONTACT_FRICTION:g} 0.005 0.0001 0.0001"
    pairs = [
        f'<pair geom1="{g}" geom2="{o}" condim="3" friction="{mu}" margin="{CONTACT_MARGIN:g}" '
        f'gap="{CONTACT_MARGIN:g}" {stiff}/>'
        for g in movers
        for o in OBSTACLES
    ]
    floats = [*POINT_NAMES[:-1], "float"]
    pairs += [f'<pair geom1="{g}" geom2="water" condim="1" {stiff}/>' for g in floats]
    return "".join(pairs)


def _limit_solref(timestep: float, suffix: str = "") -> str:
    """``solref``/``solimp`` attributes (``solreflimit``... with ``suffix="limit"``) of the stiff
    constraints: the line's length limits and the contacts (``LIMIT_*``)."""
    k = LIMIT_STIFFNESS_STEPS / timestep**2
    b = LIMIT_DAMPING_STEPS / timestep
    solimp = " ".join(f"{v:g}" for v in LIMIT_SOLIMP)
    return f'solref{suffix}="{-k:.6g} {-b:.6g}" solimp{suffix}="{solimp}"'


def _particle_line(line: str, timestep: float) -> tuple[str, str]:
    """Bodies and tendons of the ``"limit"`` and ``"spring"`` lines: free point masses on
    world-frame slide joints (damping = linear air drag) joined by spatial tendons."""
    line_seg = LINE_LENGTH / LINE_PARTICLES
    if line == "limit":
        segment = f'limited="true" range="0 {line_seg:.6g}" ' + _limit_solref(timestep, "limit")
    else:
        segment = f'springlength="0 {line_seg:.6g}" stiffness="{LINE_STIFFNESS}"'
    bodies, tendons = [], []
    for i, name in enumerate(POINT_NAMES):
        drag = HOOK_DRAG if name == "hook" else LINE_DRAG
        slides = "".join(
            f'<joint name="{name}_{ax}" type="slide" axis="{v}" damping="{drag}"/>'
            for ax, v in (("x", "1 0 0"), ("y", "0 1 0"), ("z", "0 0 1"))
        )
        bodies.append(f'<body name="{name}">{slides}{_point_geoms(i)}<site name="{name}"/></body>')
        prev = "tip" if i == 0 else POINT_NAMES[i - 1]
        tendons.append(
            f'<spatial name="segment{i}" {segment} damping="{LINE_DAMPING}" width="0.006" '
            f'material="line"><site site="{prev}"/><site site="{name}"/></spatial>'
        )
    return "".join(bodies), "".join(tendons)


def _chain_line(rod_seg: float) -> str:
    """The ``"chain"`` line: rigid massless links of fixed length (a capsule each, so the whole
    line collides), two hinges at each joint (swing, no twist), a point mass at each link's end;
    nested in the rod's last segment at the tip."""
    line_seg = LINE_LENGTH / LINE_PARTICLES
    hinge = f'damping="{CHAIN_DAMPING}" armature="{CHAIN_ARMATURE}"'
    out = []
    for i, name in enumerate(POINT_NAMES):
        pos = f"{rod_seg} 0 0" if i == 0 else f"{line_seg:.6g} 0 0"
        out.append(
            f'<body name="link{i}" pos="{pos}">'
            f'<joint name="link{i}_y" axis="0 1 0" {hinge}/>'
            f'<joint name="link{i}_z" axis="0 0 1" {hinge}/>'
            f'<geom name="link{i}" type="capsule" fromto="0 0 0 {line_seg:.6g} 0 0" '
            f'size="{LINE_RADIUS / 2:g}" mass="0" material="line"/>'
            + _point_geoms(i, f"{line_seg:.6g} 0 0")
            + f'<site name="{name}" pos="{line_seg:.6g} 0 0"/>'
        )
    return "".join(out) + "</body>" * len(POINT_NAMES)
