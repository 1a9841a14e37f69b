"""The MuJoCo model of the planar two-point-mass quadruped, generated from a Morphology.

The model is built in PHYSICAL units (metres, seconds, kilograms, newtons) from the normalised
morphology: ``l_B`` is ``Morphology.body_length``, the body mass ``m`` is a parameter (1 kg by
default) and ``g = 9.81 m/s^2``.

- Trunk: one body with three joints, ``x`` (fore-aft slide), ``z`` (vertical slide) and
  ``pitch`` (hinge about -y, so a positive angle lifts the shoulder: the paper's theta). Its
  frame origin is the centre of mass; the shoulder is ``m'_H l_B`` ahead and the hip
  ``m'_F l_B`` behind (Eq 2-3). Mass and inertia are given explicitly (``<inertial>``): mass
  ``m`` and pitch inertia ``m'_F m'_H m l_B^2`` about the COM, i.e. exactly two point masses
  ``m'_F m`` and ``m'_H m`` at shoulder and hip (Table 1). The sphere geoms are visual only.
- Legs: massless axial force elements. Each limb is a spatial tendon from its shoulder/hip site
  to a foot anchor site on a mocap body that the environment places on the ground at touchdown;
  an actuator on the tendon applies the axial force. Its activation is the force F [N] and its
  control the force RATE dF/dt [N/s] (``dyntype="integrator"``, activation limited to
  [0, F_max]), so the force is continuous and piecewise linear when the control is held per
  step, exactly integrated by RK4: the force rate is a control, as in the optimiser (Eq 20).
  A positive force lengthens the tendon, i.e. pushes the trunk away from the foot (Eq 5); no
  torque acts at shoulder or hip.
  Left and right limbs sit at y = +-``LATERAL_OFFSET`` l_B for rendering only: tendon and
  anchor share y, so the force stays in the sagittal plane.
- Ground: a visual plane, checkered in squares of l_B / 2 so that the motion shows in a
  tracking view, under a sky (a gradient skybox). All contacts are disabled
  (``<flag contact="disable"/>``); the environment checks "trunk above ground" (Eq 9) in
  Python. With no contacts, joint limits or
  equalities the model has no constraints, so the constraint stage is disabled too
  (``constraint="disable"``): the same motion, about 0.5 us less per step.
- Integrator RK4, timestep ``T / substeps_per_stride``.
- Camera ``TRACKING_CAMERA`` (the one Gymnasium's MuJoCo renderer picks by default): a side
  view of the sagittal plane from ``CAMERA_DISTANCE`` l_B away and ``CAMERA_ELEVATION``
  above, aimed ``CAMERA_DROP`` l_B below the trunk's centre of mass, which it follows
  (``mode="trackcom"``: a constant offset from the COM, a constant orientation). Cameras,
  textures and lights do not enter the dynamics.
"""

from __future__ import annotations

import math

from quadgym.morphology import Condition, Morphology
from quadgym.trajectory import HIND, LIMBS

__all__ = ["GRAVITY", "LATERAL_OFFSET", "TRACKING_CAMERA", "make_xml"]

#: Gravitational acceleration of the model [m/s^2].
GRAVITY = 9.81
#: Half the lateral spacing of left and right limbs, for rendering only [l_B].
LATERAL_OFFSET = 0.15
#: Radius of the visual geoms [l_B].
_RADIUS = 0.03
#: Name of the camera that follows the trunk.
TRACKING_CAMERA = "track"
#: The tracking camera's distance from its aim point [l_B], its elevation above the aim
#: point's level [rad] and how far below the trunk's centre of mass it aims [l_B].
CAMERA_DISTANCE = 3.0
CAMERA_ELEVATION = math.radians(10.0)
CAMERA_DROP = 0.35


def _limb_site(limb: str) -> str:
    return ("hip_" if limb.endswith("H") else "shoulder_") + limb[0]


def make_xml(
    morphology: Morphology,
    condition: Condition,
    mass: float = 1.0,
    max_force: float = 3.0,
    substeps_per_stride: int = 50,
) -> str:
    """The MJCF text of the quadruped.

    Args:
        morphology: body proportions; ``body_length`` sets the metre scale.
        condition: the task; sets the stride period T and so the timestep.
        mass: body mass m [kg], > 0.
        max_force: F'_max, largest axial leg force [m g], > 0 (the actuator's activation range).
        substeps_per_stride: MuJoCo steps per stride period T, >= 10.
    """
    if not mass > 0:
        raise ValueError(f"mass must be > 0 kg, got {mass}")
    if not max_force > 0:
        raise ValueError(f"max_force must be > 0 m g, got {max_force}")
    if int(substeps_per_stride) < 10:
        raise ValueError(f"substeps_per_stride must be >= 10, got {substeps_per_stride}")
    lb = morphology.body_length
    dt = condition.period_seconds(morphology, GRAVITY) / int(substeps_per_stride)
    inertia = morphology.pitch_inertia * mass * lb**2
    r_f = morphology.shoulder_offset * lb
    r_h = morphology.hip_offset * lb
    w = LATERAL_OFFSET * lb
    rad = _RADIUS * lb
    f_max = max_force * mass * GRAVITY
    cos_e, sin_e = math.cos(CAMERA_ELEVATION), math.sin(CAMERA_ELEVATION)
    camera_y = -CAMERA_DISTANCE * cos_e * lb
    camera_z = (CAMERA_DISTANCE * sin_e - CAMERA_DROP) * lb
    sites, feet, tendons, motors = [], [], [], []
    for limb, hind in zip(LIMBS, HIND, strict=True):
        y = w if limb[0] == "L" else -w
        x = -r_h if hind else r_f
        sites.append(f'<site name="{_limb_site(limb)}" pos="{x:.9g} {y:.9g} 0" size="{rad}"/>')
        rgba = "0.8 0.3 0.2 1" if hind else "0.2 0.4 0.8 1"
        feet.append(
            f'<body name="foot_{limb}" mocap="true" pos="{x:.9g} {y:.9g} 0">'
            f'<site name="foot_{limb}" size="{rad}" rgba="{rgba}"/></body>'
        )
        tendons.append(
            f'<spatial name="leg_{limb}" width="{rad / 2:.9g}" rgba="{rgba}">'
            f'<site site="{_limb_site(limb)}"/><site site="foot_{limb}"/></spatial>'
        )
        motors.append(
            f'<general name="leg_{limb}" tendon="leg_{limb}" dyntype="integrator" '
            f'gainprm="1" actlimited="true" actrange="0 {f_max:.9g}"/>'
        )
    nl = "\n      "
    return f"""<mujoco model="quadgym_quadruped">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{dt:.9g}" gravity="0 0 {-GRAVITY}" integrator="RK4">
    <flag contact="disable" constraint="disable"/>
  </option>
  <visual><global offwidth="640" offheight="480"/></visual>
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" width="64" height="384"
             rgb1="0.45 0.65 0.9" rgb2="0.9 0.95 1"/>
    <texture name="grid" type="2d" builtin="checker" width="128" height="128"
             rgb1="0.75 0.72 0.62" rgb2="0.5 0.47 0.4" mark="edge" markrgb="0.3 0.3 0.3"/>
    <material name="grid" texture="grid" texrepeat="{1 / lb:.9g} {1 / lb:.9g}"
              texuniform="true"/>
  </asset>
  <worldbody>
    <light pos="0 0 {10 * lb:.9g}" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 {lb:.9g}" material="grid"
          contype="0" conaffinity="0"/>
    <body name="trunk" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <joint name="pitch" type="hinge" axis="0 -1 0"/>
      <camera name="{TRACKING_CAMERA}" mode="trackcom" pos="0 {camera_y:.9g} {camera_z:.9g}"
              xyaxes="1 0 0 0 {sin_e:.9g} {cos_e:.9g}"/>
      <inertial pos="0 0 0" mass="{mass:.9g}"
                diaginertia="{inertia:.9g} {inertia:.9g} {inertia:.9g}"/>
      <geom name="spine" type="capsule" fromto="{-r_h:.9g} 0 0 {r_f:.9g} 0 0" size="{rad}"
            mass="0" contype="0" conaffinity="0" rgba="0.5 0.5 0.5 1"/>
      <geom name="shoulder_mass" type="sphere" pos="{r_f:.9g} 0 0" size="{2 * rad:.9g}"
            mass="0" contype="0" conaffinity="0" rgba="0.2 0.4 0.8 1"/>
      <geom name="hip_mass" type="sphere" pos="{-r_h:.9g} 0 0" size="{2 * rad:.9g}"
            mass="0" contype="0" conaffinity="0" rgba="0.8 0.3 0.2 1"/>
      {nl.join(sites)}
    </body>
    {(nl[:-2]).join(feet)}
  </worldbody>
  <tendon>
    {(nl[:-2]).join(tendons)}
  </tendon>
  <actuator>
    {(nl[:-2]).join(motors)}
  </actuator>
</mujoco>
"""
