"""Per-contact grasp force sensor: the force sensors the controllers read (Abdallah Eq. 14's f).

Output ``grasp_forces`` stacks, contact by contact in the order of ``WorldHandles.contacts``, the
force (and, for hand contacts, the torque) applied BY the robot ON the object at the contact
point O_i (the object frame's origin), world components, papers' order: (f_i, t_i) for hands
(6 entries), f_i for point contacts (3 entries).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialAcceleration, SpatialForce
from pydrake.systems.framework import LeafSystem, LeafSystem_

from drake_coop.errors import ConfigError
from drake_coop.plant.adapter import spatial_force_to_paper, spatial_velocity_to_paper
from drake_coop.systems._ports import connect
from drake_coop.systems._scalar import plant_for_scalar, scalar_template


@scalar_template("GraspForceSensor_", __name__)
def GraspForceSensor_(T):
    class Impl(LeafSystem_[T]):
        """Reads the bushing grasp forces from the plant state.

        .. pydrake_system::

            name: GraspForceSensor
            input_ports:
            - plant_state
            output_ports:
            - grasp_forces

        Ports:
            plant_state: the plant's full state (q, v), size num_multibody_states.
            grasp_forces: stacked contact forces f [N, N·m], size sum of contact dims.

        Args:
            plant: the world's MultibodyPlant (continuous, bushing grasps).
            contacts: ``WorldHandles.contacts`` (each with a bushing).
        """

        def _construct(self, plant, contacts, converter=None):
            LeafSystem_[T].__init__(self, converter)
            if any(c.bushing is None for c in contacts):
                raise ConfigError(
                    "contacts: GraspForceSensor reads bushing grasps; for rigid grasps use "
                    "RigidGraspForceSensor"
                )
            self._source_plant = plant
            self._contacts = list(contacts)
            self._plant = plant_for_scalar(plant, T)
            self._bushings = [self._plant.get_force_element(c.bushing.index()) for c in contacts]
            self._object_frames = [self._plant.get_frame(c.object_frame.index()) for c in contacts]
            self._dims = [c.dim for c in contacts]
            self._plant_context = self._plant.CreateDefaultContext()
            # float plants: the compiled bushing sensor when it reproduces Drake's bushings
            self._compiled = compiled_bushing_sensor(plant, contacts) if T is float else None
            self._state_port = self.DeclareVectorInputPort(
                "plant_state", plant.num_multibody_states()
            )
            self._force_port = self.DeclareVectorOutputPort(
                "grasp_forces",
                sum(self._dims),
                self._calc,
                prerequisites_of_calc={self.input_port_ticket(self._state_port.get_index())},
            )

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._source_plant, other._contacts, converter=converter)

        def get_input_port_plant_state(self):
            """The ``plant_state`` input port."""
            return self._state_port

        def get_output_port_grasp_forces(self):
            """The ``grasp_forces`` output port."""
            return self._force_port

        @property
        def compiled(self) -> bool:
            """True when the forces come from the compiled bushing model (same numbers)."""
            return self._compiled is not None

        @property
        def forces_from_state(self):
            """The compiled model as a callable x ↦ (ok, forces) (float sensors whose compiled
            model matched Drake's bushings), or None."""
            return self._compiled

        def _calc(self, context, output):
            x = self._state_port.Eval(context)
            if self._compiled is not None:
                ok, f = self._compiled(x)
                if ok:
                    output.SetFromVector(f)
                    return
            self._plant.SetPositionsAndVelocities(self._plant_context, x)
            out = []
            for bushing, frame_C, dim in zip(self._bushings, self._object_frames, self._dims):
                # Drake returns F_C_C (about Co, expressed in C); re-express in the world.
                F_C_C = bushing.CalcBushingSpatialForceOnFrameC(self._plant_context)
                R_WC = frame_C.CalcRotationMatrixInWorld(self._plant_context)
                F = spatial_force_to_paper(F_C_C.Rotate(R_WC))
                out.append(F[:dim])
            output.SetFromVector(np.concatenate(out))

    return Impl


GraspForceSensor = GraspForceSensor_[None]

#: Agreement with Drake's bushings required before the compiled sensor is used.
COMPILED_SENSOR_RTOL = 1e-9


def compiled_bushing_sensor(plant, contacts, *, check_states: int = 8, seed: int = 1):
    """A callable x ↦ (ok, stacked forces) that computes the bushing grasp forces in one compiled
    call, or None (numba unavailable, unsupported joints, or a mismatch with Drake's
    ``CalcBushingSpatialForceOnFrameC`` at random states near the default one). Its
    ``kernel_arrays`` dict holds the other arguments of
    :func:`~drake_coop.math.fast.bushing.bushing_forces_from_state` (``nq``, ``tree_ints``,
    ``tree_floats``, ``consts``, ``rows``)."""
    from drake_coop.math.fast import available

    if not available():
        return None
    from drake_coop.systems.drake_tree import frame_tree

    frames = []
    for c in contacts:
        b = c.bushing
        if (
            b.frameA().index() != c.robot_frame.index()
            or b.frameC().index() != c.object_frame.index()
        ):
            return None
        frames += [c.robot_frame, c.object_frame]
    tree = frame_tree(plant, frames)
    if tree is None:
        return None
    consts = np.array(
        [
            np.concatenate(
                [
                    c.bushing.torque_stiffness_constants(),
                    c.bushing.torque_damping_constants(),
                    c.bushing.force_stiffness_constants(),
                    c.bushing.force_damping_constants(),
                ]
            )
            for c in contacts
        ]
    )
    rows = np.array([c.dim for c in contacts], dtype=np.int64)
    nq = plant.num_positions()

    forces = _CompiledBushingForces(
        {"nq": nq, "tree_ints": tree[0], "tree_floats": tree[1], "consts": consts, "rows": rows}
    )

    ctx = plant.CreateDefaultContext()
    x0 = plant.GetPositionsAndVelocities(ctx)
    from drake_coop.math.fast import _jit

    _jit.warm_up("bushing_forces_from_state", forces, x0)
    rng = np.random.default_rng(seed)
    for trial in range(check_states):
        x = x0 + (0.0 if trial == 0 else 1e-3) * rng.standard_normal(x0.size)
        plant.SetPositionsAndVelocities(ctx, x)
        x = plant.GetPositionsAndVelocities(ctx)
        ok, f = forces(x)
        ref = np.concatenate(
            [
                spatial_force_to_paper(
                    c.bushing.CalcBushingSpatialForceOnFrameC(ctx).Rotate(
                        c.object_frame.CalcRotationMatrixInWorld(ctx)
                    )
                )[: c.dim]
                for c in contacts
            ]
        )
        if not ok or not np.allclose(
            f, ref, rtol=0.0, atol=COMPILED_SENSOR_RTOL * max(1.0, np.abs(ref).max())
        ):
            return None
    return forces


class _CompiledBushingForces:
    """x ↦ (ok, stacked forces) by :func:`~drake_coop.math.fast.bushing.bushing_forces_from_state`;
    ``kernel_arrays`` holds its other arguments (for a caller compiling it into its own call)."""

    def __init__(self, kernel_arrays: dict):
        from drake_coop.math.fast.bushing import bushing_forces_from_state

        self.kernel_arrays = kernel_arrays
        a = kernel_arrays
        self._fn = bushing_forces_from_state
        self._args = (a["nq"], a["tree_ints"], a["tree_floats"], a["consts"], a["rows"])

    def __call__(self, x):
        return self._fn(x, *self._args)


class RigidGraspForceSensor(LeafSystem):
    """Grasp forces of weld/ball constraints on a discrete SAP plant (float only).

    Drake exposes no per-constraint force, so the force of contact i is recovered from the
    Newton–Euler equation of the robot body that carries the grasp frame: the constraint force
    on that body equals its rate of momentum minus the joint reaction and its weight. The force
    on the object is the opposite, shifted to the contact point.

    .. pydrake_system::

        name: RigidGraspForceSensor
        input_ports:
        - plant_state
        - reaction_forces
        - body_spatial_accelerations
        output_ports:
        - grasp_forces

    The ports must be unsampled (``use_sampled_output_ports=False``, as
    :func:`drake_coop.plant.add_abdallah_world` builds rigid plants): sampled ports report the
    previous step's reactions and accelerations, inconsistent with the current state by O(h).
    Float only (``ToAutoDiffXd()`` of a discrete plant drops plant-side PD gains, so discrete
    plants are not linearized here).

    Args:
        plant: the world's discrete MultibodyPlant.
        contacts: ``WorldHandles.contacts`` (rigid; each with its ``constraint_body``).
    """

    def __init__(self, plant, contacts):
        super().__init__()
        if plant.has_sampled_output_ports():
            raise ConfigError(
                "plant: RigidGraspForceSensor needs unsampled output ports "
                "(use_sampled_output_ports=False); got a plant with sampled ports"
            )
        if any(c.constraint_body is None for c in contacts):
            raise ConfigError(
                "contacts: RigidGraspForceSensor needs each contact's constraint_body"
            )
        self._plant = plant
        self._contacts = list(contacts)
        self._context = plant.CreateDefaultContext()
        self._joints = []
        for c in contacts:
            body = c.constraint_body
            joint = next(
                plant.get_joint(j)
                for j in plant.GetJointIndices()
                if plant.get_joint(j).child_body().index() == body.index()
            )
            self._joints.append(joint)
        self._g = plant.gravity_field().gravity_vector()
        self._state_port = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self._reaction_port = self.DeclareAbstractInputPort(
            "reaction_forces", AbstractValue.Make([SpatialForce()] * plant.num_joints())
        )
        self._accel_port = self.DeclareAbstractInputPort(
            "body_spatial_accelerations",
            AbstractValue.Make([SpatialAcceleration()] * plant.num_bodies()),
        )
        self._force_port = self.DeclareVectorOutputPort(
            "grasp_forces", sum(c.dim for c in contacts), self._calc
        )

    def get_input_port_plant_state(self):
        """The ``plant_state`` input port."""
        return self._state_port

    def get_input_port_reaction_forces(self):
        """The ``reaction_forces`` input port."""
        return self._reaction_port

    def get_input_port_body_spatial_accelerations(self):
        """The ``body_spatial_accelerations`` input port."""
        return self._accel_port

    def get_output_port_grasp_forces(self):
        """The ``grasp_forces`` output port."""
        return self._force_port

    def _calc(self, context, output):
        plant, ctx = self._plant, self._context
        plant.SetPositionsAndVelocities(ctx, self._state_port.Eval(context))
        reactions = self._reaction_port.Eval(context)
        accels = self._accel_port.Eval(context)
        out = []
        for c, joint in zip(self._contacts, self._joints):
            body = c.constraint_body
            X_WB = plant.EvalBodyPoseInWorld(ctx, body)
            V_WB = plant.EvalBodySpatialVelocityInWorld(ctx, body)
            A_WB = accels[int(body.index())]
            M_BBo_B = body.CalcSpatialInertiaInBodyFrame(ctx)
            m, p_BoBcm_B = M_BBo_B.get_mass(), M_BBo_B.get_com()
            R = X_WB.rotation().matrix()
            p_cm = X_WB.translation() + R @ p_BoBcm_B
            w = spatial_velocity_to_paper(V_WB)[3:]
            a_Bo, alpha = np.split(spatial_velocity_to_paper(A_WB), 2)
            r = R @ p_BoBcm_B
            a_cm = a_Bo + np.cross(alpha, r) + np.cross(w, np.cross(w, r))
            I_cm = R @ M_BBo_B.Shift(p_BoBcm_B).CalcRotationalInertia().CopyToFullMatrix3() @ R.T
            f_total = m * a_cm
            t_total_cm = I_cm @ alpha + np.cross(w, I_cm @ w)
            # Joint reaction on the body at the joint's child frame Jc, expressed in Jc.
            X_WJc = joint.frame_on_child().CalcPoseInWorld(ctx)
            f_J, t_J = np.split(
                spatial_force_to_paper(reactions[int(joint.index())].Rotate(X_WJc.rotation())), 2
            )
            t_J_cm = t_J + np.cross(X_WJc.translation() - p_cm, f_J)
            # Constraint force on the robot body (about its COM); gravity acts at the COM.
            f_c = f_total - f_J - m * self._g
            t_c_cm = t_total_cm - t_J_cm
            p_i = c.robot_frame.CalcPoseInWorld(ctx).translation()
            f_obj = -f_c
            t_obj = -(t_c_cm + np.cross(p_cm - p_i, f_c))
            out.append(np.concatenate([f_obj, t_obj])[: c.dim])
        output.SetFromVector(np.concatenate(out))


def add_grasp_force_sensor(builder, handles):
    """Adds the sensor matching the handles' grasp model, wired to the plant; returns it.

    The returned system has ``get_output_port_grasp_forces()``.
    """
    plant = handles.plant
    if handles.grasp.model == "bushing":
        sensor = builder.AddSystem(GraspForceSensor(plant, handles.contacts))
        connect(builder, plant.get_state_output_port(), sensor.get_input_port_plant_state())
    else:
        sensor = builder.AddSystem(RigidGraspForceSensor(plant, handles.contacts))
        connect(builder, plant.get_state_output_port(), sensor.get_input_port_plant_state())
        connect(
            builder,
            plant.get_reaction_forces_output_port(),
            sensor.get_input_port_reaction_forces(),
        )
        connect(
            builder,
            plant.get_body_spatial_accelerations_output_port(),
            sensor.get_input_port_body_spatial_accelerations(),
        )
    sensor.set_name("grasp_force_sensor")
    return sensor
