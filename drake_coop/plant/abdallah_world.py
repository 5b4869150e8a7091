"""Abdallah's simulation world: the Table I two-arm humanoid holding the bar with two hands.

The world is the file ``models/worlds/abdallah_humanoid.yaml`` (Drake model directives, arms,
object, contacts); :func:`add_abdallah_world` builds it with
:func:`~drake_coop.plant.directives_world.add_directives_world`.
"""

from __future__ import annotations

from drake_coop.plant.directives_world import add_directives_world
from drake_coop.plant.grasp_models import GraspConfig
from drake_coop.plant.start_pose import PRELOAD_IK_TOL, preload_grasps
from drake_coop.plant.world import WorldHandles
from drake_coop.plant.world_description import load_world_file

__all__ = [
    "ABDALLAH_Q0_DEG",
    "ABDALLAH_WORLD_URL",
    "BAR_URL",
    "HUMANOID_URL",
    "PRELOAD_IK_TOL",
    "add_abdallah_world",
    "preload_grasps",
]

#: The world file of Abdallah's humanoid and bar.
ABDALLAH_WORLD_URL = "package://drake_coop/worlds/abdallah_humanoid.yaml"

#: Drake ``package://`` URLs of the shipped models.
HUMANOID_URL = "package://drake_coop/dual_arm_humanoid/dual_arm_humanoid.urdf"
BAR_URL = "package://drake_coop/bar_object/bar_object.sdf"

#: Abdallah Sec. VII-B start: upper arms hanging, lower arms forward (q4 = q11 = 90 deg).
ABDALLAH_Q0_DEG = (0, 0, 0, 90, 0, 0, 0, 0, 0, 0, 90, 0, 0, 0)


def add_abdallah_world(
    builder,
    *,
    grasp: GraspConfig | None = None,
    object_joint: str = "quaternion",
    q0=None,
    object_offset=(0.0, 0.0, 0.0),
    effort_limits: bool = True,
    object_mass: float | None = None,
    object_inertia=None,
    grasp_preload: float = 0.0,
) -> WorldHandles:
    """Abdallah's simulation world: the Table I two-arm humanoid holding the bar with two hands.

    The torso is welded to the world (origin at the centre between the shoulders, x right,
    y forward, z up; gravity −z). The bar's pose is set from the right hand's kinematics at
    ``q0`` (so the grasps start unstretched), plus ``object_offset``.

    Args:
        builder: a DiagramBuilder.
        grasp: grasp model (default: bushings, :class:`GraspConfig`).
        object_joint: "quaternion" (free body) or "rpy" (RpyFloatingJoint, for linearization).
        q0: initial arm angles q1..q14 [rad], shape (14,); default Sec. VII-B (q4 = q11 = 90°).
        object_offset: world offset of the object's initial position [m] (e.g. a pre-sag).
        effort_limits: keep the model's actuator effort limits (False: unlimited, for linear
            analysis).
        object_mass, object_inertia: the bar's mass [kg] and principal inertia (Ixx, Iyy, Izz)
            [kg·m²] instead of Table I's (see :func:`~drake_coop.plant.world.add_object_model`).
        grasp_preload: 0 (Sec. VII-B: the grasps start unstretched) or the interaction force
            f₁₂ [N] the grasps start with: the bar stays at its default pose and the arms start
            where the bushings carry its weight and this squeeze (:func:`preload_grasps`).

    Returns:
        WorldHandles with contacts [right hand (1), left hand (2)]; the plant is finalized.
    """
    return add_directives_world(
        builder,
        load_world_file(ABDALLAH_WORLD_URL),
        grasp=grasp,
        object_joint=object_joint,
        q0=q0,
        object_offset=object_offset,
        effort_limits=effort_limits,
        object_mass=object_mass,
        object_inertia=object_inertia,
        grasp_preload=grasp_preload,
        name="abdallah",
    )
