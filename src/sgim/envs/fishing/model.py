"""The MJCF model of the fishing experiment (paper §5.1, SPEC §7), built as an XML string.

A 6-DOF arm stands on a pier (base ``BASE_HEIGHT`` above a water plane at ``z = 0``) and holds a
flexible rod: a chain of ``ROD_SEGMENTS`` capsules joined by pairs of hinges (bending both ways)
whose stiffness tapers from butt to tip. The line is ``LINE_PARTICLES`` point masses on world-frame
slide joints joined by spatial tendons; the last particle is the hook. The line is
*length-limited* by dead-band tendon springs (no force while a segment is shorter than its rest
length, a stiff spring beyond). Unlike tendon ``range`` limits these are passive forces, so no
constraint solver runs: a step costs 8 us instead of 15 us with limits. The model has no
constraint at all (contacts and limits disabled), so ``mjSTATE_FULLPHYSICS`` is the whole state
and a cast rolled out in chunks gives the same bits as one rolled out in one go.

Nothing collides: the water plane, the pier and the robot are seen by the renderer only; the
outcome (where the hook first crosses ``z = 0``) is read off the hook's slide joints.

Joints: ``j1`` base yaw (z), ``j2`` shoulder pitch (y), ``j3`` elbow pitch (y), ``j4`` forearm
roll (x), ``j5`` wrist pitch (y), ``j6`` wrist yaw (z). Pitch is positive downwards (a rotation
about +y turns +x towards -z), so with ``j4 = 0`` the rod's elevation is ``-(j2 + j3 + j5)``.
Each joint has a position servo (``kp``) and a velocity servo (``kv``) fed the reference velocity
(velocity feed-forward); joint damping and the velocity servo are integrated implicitly by
``implicitfast``, which keeps the 2 ms step stable.
"""

from __future__ import annotations

import numpy as np

#: height of the arm's base above the water (m)
BASE_HEIGHT = 1.0
#: arm link lengths: shoulder offset, upper arm, forearm, hand (m)
SHOULDER_Z, UPPER_LEN, FORE_LEN, HAND_LEN = 0.12, 0.45, 0.40, 0.08
ROD_SEGMENTS = 10
ROD_LENGTH = 2.0
#: rod radius at butt and tip (m); segment masses are proportional to radius^2
ROD_RADIUS = (0.010, 0.003)
ROD_MASS = 0.15
#: hinge stiffness at the butt (N m / rad), tapering as radius^2 towards the tip
ROD_STIFFNESS = 300.0
#: stiffness-proportional hinge damping: damping_i = ROD_DAMPING_RATIO * stiffness_i (s)
ROD_DAMPING_RATIO = 0.01
ROD_ARMATURE = 2e-4
LINE_PARTICLES = 6
LINE_LENGTH = 2.4
LINE_PARTICLE_MASS = 0.004
HOOK_MASS = 0.010
#: dead-band tendon spring beyond the rest length (N/m) and tendon damping (N s/m)
LINE_STIFFNESS = 300.0
LINE_DAMPING = 0.1
#: linear air drag on each line particle / the hook (N s/m), a world-frame slide-joint damping
LINE_DRAG = 0.004
HOOK_DRAG = 0.004
#: arm joint damping (N m s/rad) and armature (kg m^2)
ARM_DAMPING = 2.0
ARM_ARMATURE = 0.05
#: default servo gains: position (N m/rad), velocity (N m s/rad)
KP = 800.0
KV = 60.0

JOINT_NAMES = ("j1", "j2", "j3", "j4", "j5", "j6")
N_JOINTS = len(JOINT_NAMES)


def rod_profile() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-segment radius, mass and hinge stiffness of the tapered rod (butt first)."""
    f = np.linspace(0.0, 1.0, ROD_SEGMENTS)
    radius = ROD_RADIUS[0] * (1.0 - f) + ROD_RADIUS[1] * f
    mass = ROD_MASS * radius**2 / np.sum(radius**2)
    stiffness = ROD_STIFFNESS * (radius / ROD_RADIUS[0]) ** 2
    return radius, mass, stiffness


def build_xml(*, timestep: float = 0.002, kp: float = KP, kv: float = KV) -> str:
    """The MJCF text of the fishing scene (see the module docstring)."""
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
            f'<geom type="capsule" fromto="0 0 0 {seg} 0 0" size="{radius[i]:.5g}" '
            f'mass="{mass[i]:.6g}" material="rod"/>'
        )
    rod = "".join(rod_open) + f'<site name="tip" pos="{seg} 0 0" size="0.01"/>'
    rod += "</body>" * ROD_SEGMENTS

    line_seg = LINE_LENGTH / LINE_PARTICLES
    particles: list[str] = []
    tendons: list[str] = []
    for i in range(LINE_PARTICLES):
        hook = i == LINE_PARTICLES - 1
        name = "hook" if hook else f"line{i}"
        drag = HOOK_DRAG if hook else LINE_DRAG
        m = HOOK_MASS if hook else LINE_PARTICLE_MASS
        geom = (
            f'<geom type="sphere" size="0.05" mass="{m}" material="hook"/>'
            if hook
            else f'<geom type="sphere" size="0.008" mass="{m}" material="line"/>'
        )
        slides = "".join(
            f'<joint name="{name}_{ax}" type="slide" axis="{v}" damping="{drag}"/>'
            for ax, v in (("x", "1 0 0"), ("y", "0 1 0"), ("z", "0 0 1"))
        )
        particles.append(f'<body name="{name}">{slides}{geom}<site name="{name}"/></body>')
        prev = "tip" if i == 0 else f"line{i - 1}"
        tendons.append(
            f'<spatial springlength="0 {line_seg:.6g}" stiffness="{LINE_STIFFNESS}" '
            f'damping="{LINE_DAMPING}" width="0.006" material="line">'
            f'<site site="{prev}"/><site site="{name}"/></spatial>'
        )

    def arm_joint(name: str, axis: str) -> str:
        return (
            f'<joint name="{name}" axis="{axis}" damping="{ARM_DAMPING}" '
            f'armature="{ARM_ARMATURE}"/>'
        )

    def capsule(length: float, radius: float, mass: float) -> str:
        return (
            f'<geom type="capsule" fromto="0 0 0 {length} 0 0" size="{radius}" mass="{mass}" '
            'material="arm"/>'
        )

    actuators = "".join(f'<position name="p_{j}" joint="{j}" kp="{kp}"/>' for j in JOINT_NAMES)
    actuators += "".join(f'<velocity name="v_{j}" joint="{j}" kv="{kv}"/>' for j in JOINT_NAMES)
    half = BASE_HEIGHT / 2
    return f"""<mujoco model="sgim_fishing">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{timestep}" integrator="implicitfast">
    <flag contact="disable" constraint="disable" autoreset="disable"/>
  </option>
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
      <geom type="cylinder" size="0.09 0.06" pos="0 0 0.06" mass="3" material="joint"/>
      <body name="upper" pos="0 0 {SHOULDER_Z}">
        {arm_joint("j2", "0 1 0")}
        {capsule(UPPER_LEN, 0.045, 2.0)}
        <body name="fore" pos="{UPPER_LEN} 0 0">
          {arm_joint("j3", "0 1 0")}
          {arm_joint("j4", "1 0 0")}
          {capsule(FORE_LEN, 0.035, 1.2)}
          <body name="wrist" pos="{FORE_LEN} 0 0">
            {arm_joint("j5", "0 1 0")}
            {arm_joint("j6", "0 0 1")}
            <geom type="sphere" size="0.035" mass="0.3" material="joint"/>
            {capsule(HAND_LEN, 0.022, 0.2)}
            {rod}
          </body>
        </body>
      </body>
    </body>
    {"".join(particles)}
  </worldbody>
  <tendon>{"".join(tendons)}</tendon>
  <actuator>{actuators}</actuator>
</mujoco>
"""
