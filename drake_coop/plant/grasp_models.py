"""Grasp models: how a robot frame holds an object frame, and the plant that supports it.

* ``"bushing"`` (default): compliant spring-damper grasps on a continuous plant
  (``time_step = 0``), as in Abdallah Sec. VII-A ("contact constraints ... enforced through
  spring-damper forces"). A hand grasp is a 6-DOF ``LinearBushingRollPitchYaw``; a point
  contact (finger) is the same element with zero torque stiffness and damping, so it holds
  translation only. Continuous plants can be linearized (drake_coop.analysis).
* ``"rigid"``: weld (hand) or ball (point) constraints on a discrete SAP plant.

Contact forces are read by :class:`drake_coop.systems.grasp_sensor.GraspForceSensor`, the
force sensors of the controllers. The measured trade-offs are in docs/guide/design.md.
"""

# No ``from __future__ import annotations``: Drake's yaml_load_typed reads the dataclass field
# types.

import dataclasses as dc
import math

from pydrake.multibody.plant import (
    AddMultibodyPlant,
    AddMultibodyPlantSceneGraph,
    MultibodyPlantConfig,
)
from pydrake.multibody.tree import LinearBushingRollPitchYaw

from drake_coop._schema import check_types
from drake_coop.errors import ConfigError, UnknownNameError, check_finite
from drake_coop.math.grasp import ContactKind

__all__ = [
    "GRASP_MODELS",
    "Contact",
    "FingerContactConfig",
    "GraspConfig",
    "attach_contact",
    "new_plant",
]

GRASP_MODELS = ("bushing", "rigid")


@dc.dataclass
class GraspConfig:
    """Grasp attachment model and its parameters.

    Attributes:
        model: "bushing" (spring-damper, continuous plant) or "rigid" (SAP constraints).
        translational_stiffness: bushing force stiffness per axis [N/m].
        translational_damping: bushing force damping per axis [N·s/m].
        rotational_stiffness: bushing torque stiffness per axis [N·m/rad] (hand grasps only).
        rotational_damping: bushing torque damping per axis [N·m·s/rad] (hand grasps only).
        time_step: discrete plant period for "rigid" [s] (ignored for "bushing").
    """

    model: str = "bushing"
    translational_stiffness: float = 1.0e5
    translational_damping: float = 400.0
    rotational_stiffness: float = 500.0
    rotational_damping: float = 5.0
    time_step: float = 1.0e-3

    def __post_init__(self):
        self.validate()

    def validate(self, where: str = "grasp") -> None:
        """Raises ConfigError naming the field when a value is out of range."""
        check_types(self, where)  # a str or bool set from Python: refused by name
        if self.model not in GRASP_MODELS:
            raise UnknownNameError(
                f"{where}.model: expected one of {list(GRASP_MODELS)}, got '{self.model}'"
            )
        for name in (
            "translational_stiffness",
            "translational_damping",
            "rotational_stiffness",
            "rotational_damping",
        ):
            check_finite(f"{where}.{name}", getattr(self, name))
        if self.model == "bushing" and self.translational_stiffness <= 0.0:
            raise ConfigError(
                f"{where}.translational_stiffness: expected > 0 for a bushing grasp, got "
                f"{self.translational_stiffness}"
            )
        if self.model == "rigid" and not (math.isfinite(self.time_step) and self.time_step > 0.0):
            raise ConfigError(
                f"{where}.time_step: expected > 0 for a rigid grasp (discrete SAP plant), got "
                f"{self.time_step}"
            )


@dc.dataclass(frozen=True)
class Contact:
    """One grasp contact between a robot frame and an object frame.

    Attributes:
        name: contact name ("right", "left", "arm1", ...), also the arm it belongs to.
        kind: :class:`~drake_coop.math.grasp.ContactKind` — HAND (transmits force and torque) or
            POINT (force only).
        robot_frame: frame on the robot (hand tip or fingertip).
        object_frame: frame on the object (its origin is the contact point O_i).
        bushing: the spring-damper element (None for rigid grasps).
        constraint_body: the robot body whose joint reaction measures a rigid grasp's force.
    """

    name: str
    kind: ContactKind
    robot_frame: object
    object_frame: object
    bushing: object = None
    constraint_body: object = None

    @property
    def dim(self) -> int:
        """Components of this contact in the stacked force vector f: 6 (f, τ) or 3 (f)."""
        return self.kind.rows


def new_plant(builder, grasp: GraspConfig):
    """Adds the MultibodyPlant and SceneGraph a grasp model needs to ``builder``: continuous for
    the bushing grasp; for ``rigid``, a discrete SAP plant with unsampled output ports (see the
    comment in the body); returns (plant, scene_graph)."""
    if grasp.model != "rigid":
        return AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    # Unsampled output ports: the reaction forces and body accelerations the rigid grasp sensor
    # reads are then those of the step taken FROM the current state, consistent with the
    # state's kinematics. Drake's default (sampled ports) reports the previous step's values,
    # which leaves the sensor's Newton–Euler balance off by O(h) (0.3 N of 13 N at h = 1 ms in
    # tests/plant/test_sensor_newton_euler.py); it is also what Linearize needs.
    config = MultibodyPlantConfig(
        time_step=grasp.time_step,
        discrete_contact_approximation="sap",
        use_sampled_output_ports=False,
    )
    return AddMultibodyPlant(config, builder)


def attach_contact(
    plant,
    grasp: GraspConfig,
    name: str,
    kind: ContactKind,
    robot_frame,
    object_frame,
    constraint_body,
):
    """Attaches one grasp between ``robot_frame`` and ``object_frame``: a linear bushing
    (translational, and rotational for a HAND contact) of the grasp's stiffness and damping, or
    a weld constraint (``rigid``), and returns its :class:`Contact`."""
    if grasp.model == "bushing":
        kt, ct = grasp.translational_stiffness, grasp.translational_damping
        kr, cr = (
            (grasp.rotational_stiffness, grasp.rotational_damping)
            if kind is ContactKind.HAND
            else (0.0, 0.0)
        )
        bushing = plant.AddForceElement(
            LinearBushingRollPitchYaw(
                robot_frame, object_frame, [kr] * 3, [cr] * 3, [kt] * 3, [ct] * 3
            )
        )
        return Contact(
            name, kind, robot_frame, object_frame, bushing=bushing, constraint_body=constraint_body
        )
    X_A = robot_frame.GetFixedPoseInBodyFrame()
    X_B = object_frame.GetFixedPoseInBodyFrame()
    if kind is ContactKind.HAND:
        plant.AddWeldConstraint(robot_frame.body(), X_A, object_frame.body(), X_B)
    else:
        plant.AddBallConstraint(
            robot_frame.body(), X_A.translation(), object_frame.body(), X_B.translation()
        )
    return Contact(name, kind, robot_frame, object_frame, constraint_body=constraint_body)


@dc.dataclass
class FingerContactConfig:
    """The fingertip–object contact (Drake compliant point contact on a SAP plant).

    Attributes:
        friction: Coulomb μ (static = dynamic) of the fingertip–object pair.
        stiffness: the pair's point-contact stiffness [N/m] (each geometry gets twice it: Drake
            combines the two in series).
        relaxation_time: SAP's linear dissipation time scale τ_d [s] (damping k τ_d).
        time_step: the discrete plant's period [s].
    """

    friction: float = 0.8
    stiffness: float = 1.0e4
    relaxation_time: float = 0.005
    time_step: float = 1.0e-3

    def validate(self, where: str = "world.contact") -> None:
        """Raises ConfigError naming ``where`` and the key: friction and relaxation_time
        finite and >= 0, stiffness and time_step finite and > 0."""
        check_types(self, where)  # a str or bool set from Python: refused by name
        for name, low, strict in (
            ("friction", 0.0, False),
            ("stiffness", 0.0, True),
            ("relaxation_time", 0.0, False),
            ("time_step", 0.0, True),
        ):
            check_finite(f"{where}.{name}", getattr(self, name), low, strict=strict)
