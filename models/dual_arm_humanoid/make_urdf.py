"""Writes dual_arm_humanoid.urdf (Abdallah et al., Table I robot) from the layout below.

Run from this folder: ``python make_urdf.py``. A test checks that the committed URDF equals this
script's output, so edit the layout here, never the URDF by hand. See README.md for the
conventions and the source of every number.
"""

from __future__ import annotations

import pathlib

# Abdallah Table I (inertias printed in g·m², converted to kg·m²).
SHOULDER_OFFSET = 0.2  # [m] origin (centre between the shoulders) to each shoulder
SHOULDER_INERTIA = 0.200  # [kg·m²] about the q1 axis (the shoulder link's long axis, x)
SHOULDER_MASS = 1.0  # [kg] not in Table I ("-"): COM on the q1 axis, so it has no effect
UPPER_ARM = dict(length=0.4, mass=7.0, inertia=(0.100, 0.100, 0.001))
LOWER_ARM = dict(length=0.4, mass=7.0, inertia=(0.100, 0.100, 0.001))
HAND = dict(length=0.1, mass=2.0, inertia=(0.008, 0.008, 0.008))
LIMIT = 6.2831853  # [rad] wide limits: never reached in the scenarios
# Actuator effort limits [N·m] per arm joint (q1..q7; the left arm q8..q14 the same). Table I
# gives none. These are a 7-DOF torque-controlled arm of this size and mass (0.4 m + 0.4 m links
# of 7 kg, reach 0.9 m): the KUKA LBR iiwa 14 R820 joint limits (320, 320, 176, 176, 110, 40,
# 40 N·m). The shipped scenarios' peaks stay below them (README.md).
EFFORT_LIMITS = (320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0)

# Joint axes of the RIGHT arm in the parent frame at the zero configuration (arms hanging
# straight down, all frames aligned with the world: x right, y forward, z up). The left arm is
# the mirror image through the x = 0 plane: an axis a maps to (a_x, -a_y, -a_z), so symmetric
# postures have equal joint angles on both arms. Abdallah's Fig. 2 is missing from the text;
# this is the standard spherical-shoulder / spherical-wrist (S-R-S) humanoid arm, chosen because
# it matches every fact the text gives (see README.md for the alternatives we tried):
#   q1: shoulder flexion about x at the origin; it turns the 0.2 m shoulder link about its own
#       axis (Table I: only that inertia, 200 g·m², is given) and swings the arm forward (q1 > 0)
#   q2: shoulder abduction about y at the shoulder point (q2 > 0 moves the elbow in)
#   q3: humeral rotation about the upper arm
#   q4: elbow flexion about x (q4 = 90 deg points the lower arm forward)
#   q5: forearm rotation about the lower arm
#   q6, q7: wrist flexion (x) and deviation (y)
RIGHT_AXES = {
    1: (1, 0, 0),
    2: (0, 1, 0),
    3: (0, 0, 1),
    4: (1, 0, 0),
    5: (0, 0, 1),
    6: (1, 0, 0),
    7: (0, 1, 0),
}


def _mirror(a):
    return (a[0], -a[1], -a[2])


def _fmt(v):
    return " ".join(f"{x:g}" for x in v)


def _inertial(mass, com, inertia):
    ixx, iyy, izz = inertia
    return (
        f'    <inertial>\n      <origin xyz="{_fmt(com)}" rpy="0 0 0"/>\n'
        f'      <mass value="{mass:g}"/>\n'
        f'      <inertia ixx="{ixx:g}" iyy="{iyy:g}" izz="{izz:g}" ixy="0" ixz="0" iyz="0"/>\n'
        f"    </inertial>\n"
    )


def _cylinder_visual(length, radius, rgba, side):
    return (
        f'    <visual>\n      <origin xyz="0 0 {-length / 2:g}" rpy="0 0 0"/>\n'
        f'      <geometry><cylinder length="{length:g}" radius="{radius:g}"/></geometry>\n'
        f'      <material name="{side}_arm"><color rgba="{rgba}"/></material>\n    </visual>\n'
    )


def _joint(name, parent, child, xyz, axis, effort):
    return (
        f'  <joint name="{name}" type="revolute">\n    <parent link="{parent}"/>\n'
        f'    <child link="{child}"/>\n    <origin xyz="{_fmt(xyz)}" rpy="0 0 0"/>\n'
        f'    <axis xyz="{_fmt(axis)}"/>\n'
        f'    <limit lower="{-LIMIT}" upper="{LIMIT}" effort="{effort:g}" velocity="100"/>\n'
        "  </joint>\n"
    )


def _transmission(joint):
    # Drake's URDF parser adds a JointActuator per transmission, its effort limit the joint's
    return (
        f'  <transmission name="{joint}_transmission">\n'
        "    <type>transmission_interface/SimpleTransmission</type>\n"
        f'    <joint name="{joint}">\n'
        "      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>\n"
        "    </joint>\n"
        f'    <actuator name="{joint}_actuator"><mechanicalReduction>1</mechanicalReduction>'
        "</actuator>\n  </transmission>\n"
    )


def arm(side: str, first_index: int) -> str:
    sign = 1.0 if side == "right" else -1.0
    axes = RIGHT_AXES if side == "right" else {k: _mirror(a) for k, a in RIGHT_AXES.items()}
    q = {k: f"q{first_index + k - 1}" for k in range(1, 8)}
    color = "0.85 0.35 0.2 1" if side == "right" else "0.2 0.45 0.85 1"
    p = side
    out = [f"  <!-- {side} arm: joints {q[1]}..{q[7]} -->\n"]
    # q1 turns the shoulder link (the 0.2 m "shoulders" link of Table I) about its own axis.
    out.append(
        f'  <link name="{p}_shoulder">\n'
        + _inertial(
            SHOULDER_MASS, (0, 0, 0), (SHOULDER_INERTIA, SHOULDER_INERTIA / 2, SHOULDER_INERTIA / 2)
        )
        + f'    <visual>\n      <origin xyz="{sign * SHOULDER_OFFSET / 2:g} 0 0" rpy="0 1.5707963 0"/>\n'
        f'      <geometry><cylinder length="{SHOULDER_OFFSET:g}" radius="0.03"/></geometry>\n'
        f'      <material name="{side}_arm"><color rgba="{color}"/></material>\n    </visual>\n  </link>\n'
    )
    out.append(_joint(q[1], "torso", f"{p}_shoulder", (0, 0, 0), axes[1], EFFORT_LIMITS[0]))
    out.append(f'  <link name="{p}_shoulder_abduction"/>\n')
    out.append(
        _joint(
            q[2],
            f"{p}_shoulder",
            f"{p}_shoulder_abduction",
            (sign * SHOULDER_OFFSET, 0, 0),
            axes[2],
            EFFORT_LIMITS[1],
        )
    )
    for link, spec, parent, joint_index, offset in (
        ("upper_arm", UPPER_ARM, f"{p}_shoulder_abduction", 3, 0.0),
        ("lower_arm", LOWER_ARM, f"{p}_upper_arm", 4, UPPER_ARM["length"]),
    ):
        out.append(
            f'  <link name="{p}_{link}">\n'
            + _inertial(spec["mass"], (0, 0, -spec["length"] / 2), spec["inertia"])
            + _cylinder_visual(spec["length"], 0.035, color, side)
            + "  </link>\n"
        )
        out.append(
            _joint(
                q[joint_index],
                parent,
                f"{p}_{link}",
                (0, 0, -offset),
                axes[joint_index],
                EFFORT_LIMITS[joint_index - 1],
            )
        )
    out.append(f'  <link name="{p}_forearm_rotation"/>\n')
    out.append(
        _joint(
            q[5],
            f"{p}_lower_arm",
            f"{p}_forearm_rotation",
            (0, 0, -LOWER_ARM["length"]),
            axes[5],
            EFFORT_LIMITS[4],
        )
    )
    out.append(f'  <link name="{p}_wrist_flexion"/>\n')
    out.append(
        _joint(
            q[6],
            f"{p}_forearm_rotation",
            f"{p}_wrist_flexion",
            (0, 0, 0),
            axes[6],
            EFFORT_LIMITS[5],
        )
    )
    out.append(
        f'  <link name="{p}_hand">\n'
        + _inertial(HAND["mass"], (0, 0, -HAND["length"] / 2), HAND["inertia"])
        + _cylinder_visual(HAND["length"], 0.03, color, side)
        + "  </link>\n"
    )
    out.append(
        _joint(q[7], f"{p}_wrist_flexion", f"{p}_hand", (0, 0, 0), axes[7], EFFORT_LIMITS[6])
    )
    # The grasp frame: the hand tip, with the hand's orientation.
    out.append(f'  <link name="{p}_grasp"/>\n')
    out.append(
        f'  <joint name="{p}_grasp_fixed" type="fixed">\n    <parent link="{p}_hand"/>\n'
        f'    <child link="{p}_grasp"/>\n    <origin xyz="0 0 {-HAND["length"]:g}" rpy="0 0 0"/>\n  </joint>\n'
    )
    return "".join(out)


def urdf() -> str:
    return (
        '<?xml version="1.0"?>\n'
        "<!-- Generated by make_urdf.py; do not edit by hand. Abdallah et al., Table I. -->\n"
        '<robot name="dual_arm_humanoid">\n'
        '  <link name="torso">\n    <visual>\n      <origin xyz="0 -0.08 0.25" rpy="0 0 0"/>\n'
        '      <geometry><box size="0.3 0.12 0.5"/></geometry>\n'
        '      <material name="torso"><color rgba="0.6 0.6 0.62 1"/></material>\n    </visual>\n  </link>\n'
        + arm("right", 1)
        + arm("left", 8)
        + "".join(_transmission(f"q{i}") for i in range(1, 15))
        + "</robot>\n"
    )


if __name__ == "__main__":
    path = pathlib.Path(__file__).with_name("dual_arm_humanoid.urdf")
    path.write_text(urdf())
    print(f"wrote {path}")
