"""Arm kinematics and dynamics from a controller's own model, in the papers' vector order.

A controller holds a model of the arms only (no object), like Drake's InverseDynamicsController.
:class:`ArmModel` evaluates, at the arm state (q, q̇), everything the control laws need: the
joint-space inertia M, the bias c (Coriolis, centripetal and gravity: M q̈ + c = τ + τ_ext,
Abdallah Eq. 16), and per contact frame its position, orientation, spatial Jacobian and bias
acceleration J̇q̇ — converted to the papers' (linear, angular) order by the one adapter.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.autodiffutils import AutoDiffXd
from pydrake.common.value import AbstractValue
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import LeafSystem_
from pydrake.systems.scalar_conversion import TemplateSystem

from drake_coop.errors import UnknownNameError
from drake_coop.math import SpdFactor
from drake_coop.math.grasp import ContactKind
from drake_coop.plant.adapter import spatial_to_paper, spatial_velocity_to_paper
from drake_coop.systems._scalar import plant_for_scalar


@dc.dataclass
class ArmState:
    """Kinematic and dynamic quantities of the arms at one (q, q̇), papers' order.

    Attributes:
        q, v: joint angles [rad] and rates [rad/s], shape (n,).
        M: joint-space inertia [kg·m²], shape (n, n).
        c: bias forces (Coriolis, centripetal, gravity) [N·m], shape (n,); M q̈ + c = τ + τ_ext.
        p: contact frame origins in the world [m], shape (k, 3).
        R: contact frame orientations R_WC, shape (k, 3, 3).
        J: stacked contact Jacobians, rows (v_1, ω_1, v_2, ω_2, ...) for 6-D contacts or
            (v_1, v_2, ...) for points, shape (Σ dims, n).
        Jdot_qdot: stacked bias accelerations in the same layout, shape (Σ dims,).
    """

    q: np.ndarray
    v: np.ndarray
    M: np.ndarray
    c: np.ndarray
    p: np.ndarray
    R: np.ndarray
    J: np.ndarray
    Jdot_qdot: np.ndarray
    _M_factor: object = None

    @classmethod
    def placeholder(cls, n: int, dims) -> ArmState:
        """A zero state of the right shapes: the model value of abstract ``arm_kinematics``
        ports."""
        k, m = len(dims), int(sum(dims))
        z = np.zeros(n)
        return cls(
            q=z,
            v=z,
            M=np.eye(n),
            c=z,
            p=np.zeros((k, 3)),
            R=np.tile(np.eye(3), (k, 1, 1)),
            J=np.zeros((m, n)),
            Jdot_qdot=np.zeros(m),
        )

    @property
    def M_factor(self):
        """Cholesky (or LDLᵀ for AutoDiffXd) factor of M, computed once and shared by the
        controller elements that solve with M in the same tick."""
        if self._M_factor is None:
            self._M_factor = SpdFactor(self.M, name="M")
        return self._M_factor


class ArmModel:
    """A controller's model of the arms: Drake calls for M, c, J, J̇q̇ of named frames.

    The model is given its plant: build one with
    :func:`drake_coop.plant.make_arms_model_plant` (and :meth:`from_arms_plant`).

    Args:
        plant: a finalized MultibodyPlant of the arms only, with plant q equal to the papers'
            joint order; float or AutoDiffXd.
        frame_names: contact frame names on the arms (e.g. ["right_grasp", "left_grasp"]).
        kinds: per frame, a :class:`~drake_coop.math.grasp.ContactKind` (or its name): HAND
            (linear and angular rows) or POINT (linear rows).
    """

    def __init__(self, plant, frame_names, kinds):
        self.plant = plant
        try:
            self.frames = [plant.GetFrameByName(n) for n in frame_names]
        except RuntimeError as err:
            raise UnknownNameError(f"frame_names: {err}") from None
        self.frame_names = list(frame_names)
        self.kinds = [ContactKind.parse(k) for k in kinds]
        self.dims = [k.rows for k in self.kinds]
        self.context = plant.CreateDefaultContext()
        self.n = plant.num_velocities()

        self._world = plant.world_frame()
        self._zero = np.zeros(3)

    def to_scalar(self, T):
        """The same model with scalar type T (float or AutoDiffXd)."""
        return ArmModel(plant_for_scalar(self.plant, T), self.frame_names, self.kinds)

    @classmethod
    def from_arms_plant(cls, arms) -> ArmModel:
        """The model of an :class:`~drake_coop.plant.ArmsPlant` (plant, frames, kinds)."""
        return cls(arms.plant, arms.frame_names, arms.kinds)

    def evaluate(self, q, v) -> ArmState:
        """All quantities at (q, q̇); ``q``, ``v`` shape (n,)."""
        plant, ctx = self.plant, self.context
        plant.SetPositionsAndVelocities(ctx, np.concatenate([q, v]))
        M = plant.CalcMassMatrix(ctx)
        c = plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx)
        ps, Rs, Js, As = [], [], [], []
        for frame, dim in zip(self.frames, self.dims):
            X = frame.CalcPoseInWorld(ctx)
            ps.append(X.translation())
            Rs.append(X.rotation().matrix())
            if dim == ContactKind.POINT.rows:
                # point contacts: translational rows only (already in the papers' order)
                Js.append(
                    plant.CalcJacobianTranslationalVelocity(
                        ctx, JacobianWrtVariable.kV, frame, self._zero, self._world, self._world
                    )
                )
                As.append(
                    plant.CalcBiasTranslationalAcceleration(
                        ctx, JacobianWrtVariable.kV, frame, self._zero, self._world, self._world
                    ).reshape(3)
                )
                continue
            J = spatial_to_paper(
                plant.CalcJacobianSpatialVelocity(
                    ctx, JacobianWrtVariable.kV, frame, self._zero, self._world, self._world
                )
            )
            a = spatial_velocity_to_paper(
                plant.CalcBiasSpatialAcceleration(
                    ctx, JacobianWrtVariable.kV, frame, self._zero, self._world, self._world
                )
            )
            Js.append(J[:dim])
            As.append(a[:dim])
        return ArmState(
            q=q,
            v=v,
            M=M,
            c=c,
            p=np.array(ps),
            R=np.array(Rs),
            J=np.vstack(Js),
            Jdot_qdot=np.concatenate(As),
        )


@TemplateSystem.define("ArmKinematics_", T_list=[float, AutoDiffXd])
def ArmKinematics_(T):
    class Impl(LeafSystem_[T]):
        """Evaluates the controller's arm model once per tick and shares it (abstract port).

        Every controller element reads ``arm_kinematics`` instead of calling Drake itself, so
        M, c, J and J̇q̇ are computed once per evaluation of the controller stack.

        .. pydrake_system::

            name: ArmKinematics
            input_ports:
            - arm_state
            output_ports:
            - arm_kinematics

        Ports:
            arm_state: (q [rad], q̇ [rad/s]) of the arms, papers' joint order, size 2n.
            arm_kinematics: an :class:`ArmState` (abstract value).

        Args:
            arm_model: the controller's :class:`ArmModel`.
        """

        def _construct(self, arm_model, converter=None):
            LeafSystem_[T].__init__(self, converter)
            self._source_model = arm_model
            self._model = arm_model.to_scalar(T)
            n = arm_model.n
            self._n = n
            self._state = self.DeclareVectorInputPort("arm_state", 2 * n)
            model_value = ArmState.placeholder(n, arm_model.dims)
            self._kinematics = self.DeclareAbstractOutputPort(
                "arm_kinematics",
                lambda: AbstractValue.Make(model_value),
                self._calc,
                prerequisites_of_calc={self.input_port_ticket(self._state.get_index())},
            )

        def get_input_port_arm_state(self):
            """(q, q̇) of the arms, size 2n."""
            return self._state

        def get_output_port_arm_kinematics(self):
            """The :class:`ArmState` (abstract)."""
            return self._kinematics

        def _construct_copy(self, other, converter=None):
            Impl._construct(self, other._source_model, converter=converter)

        @property
        def model(self):
            return self._model

        def _calc(self, context, output):
            x = self._state.Eval(context)
            output.set_value(self._model.evaluate(x[: self._n], x[self._n :]))

    return Impl


ArmKinematics = ArmKinematics_[None]
