"""A user's own robot, written by the test: a 7-joint arm's URDF (its own numbers, no
transmissions: actuators come from ``<limit effort>``) and a world file placing two or three of
them around a box. Nothing in the package is edited for it."""

import pathlib
import textwrap

#: (joint axis, offset of the joint from its parent link [m], child mass [kg], inertia [kg m^2])
LINKS = [
    ("0 0 1", 0.15, 2.5, 0.012),
    ("0 1 0", 0.10, 2.5, 0.012),
    ("0 0 1", 0.25, 2.0, 0.010),
    ("0 1 0", 0.15, 2.0, 0.008),
    ("0 0 1", 0.20, 1.5, 0.006),
    ("0 1 0", 0.10, 1.0, 0.004),
    ("0 0 1", 0.08, 0.8, 0.004),
]
EFFORT = [120.0, 120.0, 80.0, 80.0, 40.0, 20.0, 20.0]  # [N m]


def arm_urdf() -> str:
    links = [
        '<link name="base"><inertial><mass value="3.0"/>'
        '<inertia ixx="0.02" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial>'
        '<visual><geometry><cylinder radius="0.06" length="0.15"/></geometry></visual></link>'
    ]
    parent = "base"
    for k, (axis, dz, m, inertia) in enumerate(LINKS, start=1):
        links.append(
            f'<link name="link{k}"><inertial><origin xyz="0 0 0.04"/><mass value="{m}"/>'
            f'<inertia ixx="{inertia}" iyy="{inertia}" izz="{inertia}" ixy="0" ixz="0" iyz="0"/>'
            f'</inertial><visual><origin xyz="0 0 0.04"/><geometry><box size="0.06 0.06 0.08"/>'
            f"</geometry></visual></link>"
        )
        links.append(
            f'<joint name="j{k}" type="revolute"><parent link="{parent}"/><child link="link{k}"/>'
            f'<origin xyz="0 0 {dz}"/><axis xyz="{axis}"/>'
            f'<limit lower="-3.5" upper="3.5" effort="{EFFORT[k - 1]}" velocity="2.0"/></joint>'
        )
        parent = f"link{k}"
    links.append('<link name="tool"/>')
    links.append(
        '<joint name="tool_fixed" type="fixed"><parent link="link7"/><child link="tool"/>'
        '<origin xyz="0 0 0.1"/></joint>'
    )
    return '<?xml version="1.0"?>\n<robot name="own_arm">' + "".join(links) + "</robot>\n"


def write_world(folder: pathlib.Path, n_arms: int = 2) -> pathlib.Path:
    """Writes own_arm.urdf and own_world.yaml (two arms at y = +-0.4 m, or three around the box)
    into ``folder``; returns the world file."""
    (folder / "own_arm.urdf").write_text(arm_urdf())
    if n_arms == 2:
        bases = [("a", 0.0, 0.40, 0.0), ("b", 0.0, -0.40, 0.0)]
        grasps = [("a", 0.0, 0.17), ("b", 0.0, -0.17)]
    else:
        bases = [("a", 0.0, 0.40, 0.0), ("b", 0.0, -0.40, 0.0), ("c", 1.0, 0.0, 180.0)]
        grasps = [("a", 0.0, 0.17), ("b", 0.0, -0.17), ("c", 0.04, 0.0)]
    directives, arms, frames, contacts = [], [], [], []
    for name, x, y, yaw in bases:
        yaw_to_box = round(-0.43 * (1 if y > 0 else -1 if y < 0 else 0), 2)
        directives.append(
            f"""\
            - add_model:
                name: {name}
                file: own_arm.urdf
                default_joint_positions: {{j1: [{yaw_to_box}], j2: [0.6], j4: [1.3], j6: [1.24]}}
            - add_weld:
                parent: world
                child: {name}::base
                X_PC: {{translation: [{x}, {y}, 0.0], rotation: !Rpy {{deg: [0, 0, {yaw}]}}}}"""
        )
        arms.append(f"- {{name: {name}, frame: tool}}")
    for name, x, y in grasps:
        frames.append(
            f"  - {{name: {name}_grasp, translation: [{x}, {y}, 0.05], rpy_deg: [180, 0, 0]}}"
        )
        contacts.append(f"- {{arm: {name}, object_frame: {name}_grasp}}")
    text = (
        "description: the test's own 7-joint arms around a box\n"
        "directives:\n"
        + textwrap.indent("\n".join(textwrap.dedent(d) for d in directives), "")
        + "\narms:\n"
        + "\n".join(arms)
        + "\nobject:\n  name: box\n  shape: box\n  size: [0.1, 0.4, 0.1]\n  mass: 2.0\n"
        + "  position: [0.4, 0.0, 0.3]\n  frames:\n"
        + "\n".join(frames)
        + "\ncontacts:\n"
        + "\n".join(contacts)
        + "\n"
    )
    path = folder / "own_world.yaml"
    path.write_text(text)
    return path


GRASP = """\
  grasp:
    model: bushing
    translational_stiffness: 2.0e+4
    translational_damping: 150.0
    rotational_stiffness: 500.0
    rotational_damping: 0.8
"""

SIMULATION = """\
simulation:
  duration: {duration}
  integrator: semi_explicit_euler
  max_step: 0.001
"""


def object_impedance_scenario(
    world: pathlib.Path, joint_refs_deg: dict, duration=2.5, f_ref: float = 20.0
) -> str:
    """Abdallah's position-only object impedance on the world, joint tasks in the null space."""
    stiff = ", ".join(f"{k}: 300.0" for k in joint_refs_deg)
    refs = ", ".join(f"{k}: {v}" for k, v in joint_refs_deg.items())
    return (
        f"description: own arms, object impedance\nworld:\n  file: {world}\n{GRASP}"
        "controller:\n  type: object_impedance\n  object_impedance:\n"
        "    task: position\n    annihilator: numeric\n"
        "    object_damping: [30, 30, 30, 3, 3, 3]\n"
        "    object_stiffness: [200, 200, 200, 5, 5, 5]\n"
        "    joint_damping: 5.0\n"
        f"    joint_stiffness: {{{stiff}}}\n    joint_reference_deg: {{{refs}}}\n"
        f"    interaction_force_reference: {f_ref}\n    control_period: 0.001\n"
        + SIMULATION.format(duration=duration)
    )


def distributed_scenario(world: pathlib.Path, duration=5.0) -> str:
    """Szewczyk's 3-D distributed impedance on the transport path, scaled to the arms."""
    return (
        f"description: own arms, distributed impedance\nworld:\n  file: {world}\n{GRASP}"
        "initial:\n  contact_preload: 20.0\n"
        "controller:\n  type: distributed_impedance_3d\n  distributed_impedance_3d:\n"
        "    hands:\n      a: {y: {mass: 10.0, stiffness: 4000.0, damping: 400.0, "
        "force_gain: 2.0e-3}}\n"
        "    internal_force: 10.0\n    control_period: 0.001\n"
        "task:\n  kind: transport\n  side: 0.05\n  segment_duration: 1.0\n  angle_deg: 10.0\n"
        "  pause: 0.3\n" + SIMULATION.format(duration=duration)
    )
