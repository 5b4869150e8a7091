"""Writes three_finger_hand.sdf, sphere.sdf and box.sdf: a palm with three 3-DOF fingers, and the two
objects it holds by frictional point contact (Abdallah Sec. IV cases C and D).

Run from this folder: ``python make_sdf.py``; a test checks the committed files equal the output.
The paper gives no finger geometry; the values below are ours (README.md gives every number and
its reason).

Frames: the palm's origin is the hand's centre, z up, welded by the world builder at
``PALM_HEIGHT`` above the object's centre. Finger i (1, 2, 3) sits on the palm's rim at azimuth
``AZIMUTHS_DEG[i-1]``; its base frame's x axis points toward the palm's centre. Joints, in the
papers' order q1..q9 (finger 1: q1 q2 q3, ...): q(3i-2) about the base's x axis (abduction: the
finger swings sideways), q(3i-1) and q(3i) about the finger's y axis (flexion; negative curls the
tip inward). At q = 0
every finger hangs straight down. Each fingertip is a sphere of ``TIP_RADIUS``; the frame
``tip{i}`` is its centre: the finger's contact point for the controller (README.md).
"""

from __future__ import annotations

import math
import pathlib

PALM_RADIUS = 0.06  # [m] finger bases on this circle
PALM_HEIGHT = 0.10  # [m] palm above the object's centre (used by the world builder)
AZIMUTHS_DEG = (0.0, 120.0, 240.0)
KNUCKLE_LENGTH = 0.01  # [m] abduction link (a short yoke)
PROXIMAL_LENGTH = 0.07  # [m]
DISTAL_LENGTH = 0.055  # [m] to the fingertip sphere's centre
TIP_RADIUS = 0.01  # [m]
LINK_RADIUS = 0.008  # [m] visual and inertia radius of the finger links
MASSES = {"knuckle": 0.02, "proximal": 0.05, "distal": 0.04}  # [kg]
PALM_MASS = 0.5  # [kg] welded; only for completeness
EFFORT_LIMIT = 2.0  # [N·m] every joint
JOINT_DAMPING = 0.0  # [N·m·s/rad] none: the controllers' model has none either (README.md)
JOINT_LIMIT = 2.6  # [rad] symmetric range of every joint
COLORS = ("0.85 0.35 0.2 1", "0.2 0.45 0.85 1", "0.3 0.7 0.35 1")

#: translucent, so that the replay's grasp-force arrows and friction cones (inside the object)
#: show through
OBJECT_RGBA = "0.9 0.8 0.2 0.45"
SPHERE_RADIUS = 0.035  # [m]
SPHERE_MASS = 0.1  # [kg]
BOX_SIZE = (0.05, 0.10, 0.05)  # [m]
BOX_MASS = 0.1  # [kg]


def _rod_inertia(mass, length):
    """Uniform rod along z: (Ixx, Iyy, Izz) about its centre."""
    ixx = mass * (3.0 * LINK_RADIUS**2 + length**2) / 12.0
    return ixx, ixx, mass * LINK_RADIUS**2 / 2.0


def _link(name, frame, length, mass, color, tip=False):
    ixx, iyy, izz = _rod_inertia(mass, length)
    extra = ""
    if tip:
        extra = f"""      <visual name="{name}_tip_visual">
        <pose>0 0 {-length:g} 0 0 0</pose>
        <geometry><sphere><radius>{TIP_RADIUS:g}</radius></sphere></geometry>
        <material><diffuse>0.15 0.15 0.15 1</diffuse></material>
      </visual>
      <collision name="{name}_tip_collision">
        <pose>0 0 {-length:g} 0 0 0</pose>
        <geometry><sphere><radius>{TIP_RADIUS:g}</radius></sphere></geometry>
      </collision>
"""
    return f"""    <link name="{name}">
      <pose relative_to="{frame}">0 0 0 0 0 0</pose>
      <inertial>
        <pose>0 0 {-length / 2:g} 0 0 0</pose>
        <mass>{mass:g}</mass>
        <inertia><ixx>{ixx:.6g}</ixx><iyy>{iyy:.6g}</iyy><izz>{izz:.6g}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <visual name="{name}_visual">
        <pose>0 0 {-length / 2:g} 0 0 0</pose>
        <geometry><cylinder><radius>{LINK_RADIUS:g}</radius><length>{length:g}</length></cylinder></geometry>
        <material><diffuse>{color}</diffuse></material>
      </visual>
{extra}    </link>
"""


def _joint(name, parent, child, axis):
    return f"""    <joint name="{name}" type="revolute">
      <pose relative_to="{child}">0 0 0 0 0 0</pose>
      <parent>{parent}</parent>
      <child>{child}</child>
      <axis>
        <xyz>{axis}</xyz>
        <limit><lower>{-JOINT_LIMIT:g}</lower><upper>{JOINT_LIMIT:g}</upper><effort>{EFFORT_LIMIT:g}</effort></limit>
        <dynamics><damping>{JOINT_DAMPING:g}</damping></dynamics>
      </axis>
    </joint>
"""


def hand_sdf() -> str:
    parts = [
        f"""    <link name="palm">
      <inertial>
        <mass>{PALM_MASS:g}</mass>
        <inertia><ixx>5e-4</ixx><iyy>5e-4</iyy><izz>9e-4</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <visual name="palm_visual">
        <pose>0 0 0.01 0 0 0</pose>
        <geometry><cylinder><radius>{PALM_RADIUS + 0.015:g}</radius><length>0.02</length></cylinder></geometry>
        <material><diffuse>0.6 0.6 0.6 1</diffuse></material>
      </visual>
    </link>
"""
    ]
    for i, az in enumerate(AZIMUTHS_DEG, start=1):
        a = math.radians(az)
        x, y = PALM_RADIUS * math.cos(a), PALM_RADIUS * math.sin(a)
        yaw = a + math.pi  # base x axis toward the palm's centre
        q = [f"q{3 * (i - 1) + k}" for k in (1, 2, 3)]
        color = COLORS[i - 1]
        parts.append(
            f"""    <frame name="finger{i}_base" attached_to="palm">
      <pose>{x:.12g} {y:.12g} 0 0 0 {yaw:.16g}</pose>
    </frame>
    <frame name="finger{i}_proximal_joint" attached_to="finger{i}_knuckle">
      <pose>0 0 {-KNUCKLE_LENGTH:g} 0 0 0</pose>
    </frame>
    <frame name="finger{i}_distal_joint" attached_to="finger{i}_proximal">
      <pose>0 0 {-PROXIMAL_LENGTH:g} 0 0 0</pose>
    </frame>
    <frame name="tip{i}" attached_to="finger{i}_distal">
      <pose>0 0 {-DISTAL_LENGTH:g} 0 0 0</pose>
    </frame>
"""
        )
        parts.append(
            _link(f"finger{i}_knuckle", f"finger{i}_base", KNUCKLE_LENGTH, MASSES["knuckle"], color)
        )
        parts.append(
            _link(
                f"finger{i}_proximal",
                f"finger{i}_proximal_joint",
                PROXIMAL_LENGTH,
                MASSES["proximal"],
                color,
            )
        )
        parts.append(
            _link(
                f"finger{i}_distal",
                f"finger{i}_distal_joint",
                DISTAL_LENGTH,
                MASSES["distal"],
                color,
                tip=True,
            )
        )
        parts.append(_joint(q[0], "palm", f"finger{i}_knuckle", "1 0 0"))
        parts.append(_joint(q[1], f"finger{i}_knuckle", f"finger{i}_proximal", "0 1 0"))
        parts.append(_joint(q[2], f"finger{i}_proximal", f"finger{i}_distal", "0 1 0"))
    body = "".join(parts)
    return f"""<?xml version="1.0"?>
<!-- Generated by make_sdf.py: a palm with three 3-DOF fingers (README.md). -->
<sdf version="1.9">
  <model name="three_finger_hand">
{body}  </model>
</sdf>
"""


def _object_sdf(name, geometry, mass, inertia, color):
    ixx, iyy, izz = inertia
    return f"""<?xml version="1.0"?>
<!-- Generated by make_sdf.py: an object for the three-finger hand (README.md). Its friction
     coefficient and contact stiffness are set by the world builder from the scenario. -->
<sdf version="1.9">
  <model name="{name}">
    <link name="{name}">
      <inertial>
        <mass>{mass:g}</mass>
        <inertia><ixx>{ixx:.6g}</ixx><iyy>{iyy:.6g}</iyy><izz>{izz:.6g}</izz><ixy>0</ixy><ixz>0</ixz><iyz>0</iyz></inertia>
      </inertial>
      <visual name="{name}_visual">
        <geometry>{geometry}</geometry>
        <material><diffuse>{color}</diffuse></material>
      </visual>
      <collision name="{name}_collision">
        <geometry>{geometry}</geometry>
      </collision>
    </link>
  </model>
</sdf>
"""


def sphere_sdf() -> str:
    i = 2.0 / 5.0 * SPHERE_MASS * SPHERE_RADIUS**2
    return _object_sdf(
        "sphere",
        f"<sphere><radius>{SPHERE_RADIUS:g}</radius></sphere>",
        SPHERE_MASS,
        (i, i, i),
        OBJECT_RGBA,
    )


def box_sdf() -> str:
    a, b, c = BOX_SIZE
    m = BOX_MASS
    inertia = (m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0)
    return _object_sdf("box", f"<box><size>{a:g} {b:g} {c:g}</size></box>", m, inertia, OBJECT_RGBA)


FILES = {"three_finger_hand.sdf": hand_sdf, "sphere.sdf": sphere_sdf, "box.sdf": box_sdf}


def main() -> None:
    here = pathlib.Path(__file__).parent
    for name, make in FILES.items():
        (here / name).write_text(make())


if __name__ == "__main__":
    main()
