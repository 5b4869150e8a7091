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
from pydrake.multibody.tree import JacobianWrtVariable

from drake_coop.errors import UnknownNameError
from drake_coop.math import SpdFactor
from drake_coop.math.grasp import ContactKind
from drake_coop.plant.adapter import spatial_to_paper, spatial_velocity_to_paper
from drake_coop.plant.world import frame_by_name
from drake_coop.systems._scalar import plant_for_scalar
from drake_coop.systems.drake_tree import TREE_ARGS, tree_arrays

__all__ = ["ArmModel", "ArmState", "CompiledArmModel", "effort_limits"]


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


def effort_limits(plant) -> np.ndarray:
    """The actuators' effort limits per generalized velocity [N·m], shape (nv,) (inf where a
    velocity has no actuator or its actuator no limit)."""
    out = np.full(plant.num_velocities(), np.inf)
    for i in plant.GetJointActuatorIndices():
        act = plant.get_joint_actuator(i)
        out[act.joint().velocity_start()] = act.effort_limit()
    return out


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
            self.frames = [frame_by_name(plant, n) for n in frame_names]
        except RuntimeError as err:
            raise UnknownNameError(f"frame_names: {err}") from None
        self.frame_names = list(frame_names)
        self.kinds = [ContactKind.parse(k) for k in kinds]
        self.dims = [k.rows for k in self.kinds]
        self.context = plant.CreateDefaultContext()
        self.n = plant.num_velocities()
        #: actuator effort limits per joint [N·m] (inf: unlimited), the model's actuators
        self.effort_limits = effort_limits(plant)

        self._world = plant.world_frame()
        self._zero = np.zeros(3)

    def to_scalar(self, T):
        """The same model with scalar type T (float or AutoDiffXd)."""
        return ArmModel(plant_for_scalar(self.plant, T), self.frame_names, self.kinds)

    def fast(self):
        """The compiled model of this float model (same numbers, one call), or ``self`` when
        it cannot be compiled (see :meth:`CompiledArmModel.from_plant`)."""
        compiled = CompiledArmModel.from_plant(self.plant, self.frame_names, self.kinds)
        return compiled if compiled is not None else self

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

    def evaluate_at_points(self, q, v, points) -> ArmState:
        """:meth:`evaluate` for point contacts taken at the given world points on their frames'
        bodies instead of at the frames' origins (a rolling fingertip contact, sensed each
        tick); R is each body's orientation.

        Args:
            points: world contact points [m], shape (k, 3).

        Raises:
            UnknownNameError: a contact is not a point contact.
        """
        plant, ctx, world = self.plant, self.context, self._world
        plant.SetPositionsAndVelocities(ctx, np.concatenate([q, v]))
        M = plant.CalcMassMatrix(ctx)
        c = plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx)
        ps, Rs, Js, As = [], [], [], []
        for i, (frame, dim) in enumerate(zip(self.frames, self.dims)):
            if dim != ContactKind.POINT.rows:
                raise UnknownNameError(
                    f"frame_names: evaluate_at_points takes point contacts only, got the "
                    f"{self.kinds[i].value} contact {self.frame_names[i]!r}"
                )
            body = frame.body().body_frame()
            X = body.CalcPoseInWorld(ctx)
            offset = X.inverse() @ np.asarray(points[i], float)
            ps.append(points[i])
            Rs.append(X.rotation().matrix())
            Js.append(
                plant.CalcJacobianTranslationalVelocity(
                    ctx, JacobianWrtVariable.kV, body, offset, world, world
                )
            )
            As.append(
                plant.CalcBiasTranslationalAcceleration(
                    ctx, JacobianWrtVariable.kV, body, offset, world, world
                ).reshape(3)
            )
        return ArmState(
            q=q,
            v=v,
            M=M,
            c=c,
            p=np.array(ps, float),
            R=np.array(Rs),
            J=np.vstack(Js),
            Jdot_qdot=np.concatenate(As),
        )


class CompiledArmModel:
    """The float fast path of :class:`ArmModel`: the same quantities from one compiled call
    (:func:`drake_coop.math.fast.rigid_body.tree_dynamics`) instead of ten Drake calls.

    The tree (joint frames, axes, inertias, contact frames) is read from the plant once.
    :meth:`from_plant` checks the kernel against the plant at random states and returns None
    when the plant has joints it does not model (anything but revolute and weld joints, joint
    actuators with reflected inertia) or when the check fails, so callers keep the Drake path.

    Args: see :meth:`from_plant`.
    """

    #: Agreement with Drake required at the check [relative to each quantity's largest entry].
    CHECK_RTOL = 1e-10

    def __init__(self, arrays: dict, frame_names, kinds, n: int, plant):
        from drake_coop.math.fast.rigid_body import pack_tree

        self._a = arrays
        self._args = pack_tree(*(arrays[k] for k in TREE_ARGS))
        # where the contact frames' offsets p_BFr start in the packed floats (the layout of
        # rigid_body.tree_dynamics: 40 floats per body, then R_BFr, 9 per frame)
        nb = len(arrays["parent"])
        self._p_BF_start = 40 * nb + 9 * len(frame_names)
        self.frame_names = list(frame_names)
        self.kinds = [ContactKind.parse(k) for k in kinds]
        self.dims = [k.rows for k in self.kinds]
        self.n = n
        self.plant = plant
        self.effort_limits = effort_limits(plant)

    @classmethod
    def from_plant(cls, plant, frame_names, kinds, *, check_states: int = 5, seed: int = 0):
        """The compiled model of a float arms plant, or None (see the class docstring)."""
        from drake_coop.math.fast import available

        if not available() or plant.num_positions() != plant.num_velocities():
            return None
        arrays = tree_arrays(plant, frame_names, kinds)
        if arrays is None:
            return None
        model = cls(arrays, frame_names, kinds, plant.num_velocities(), plant)
        from drake_coop.math.fast import _jit

        _jit.warm_up("tree_dynamics", model.evaluate, np.zeros(model.n), np.zeros(model.n))
        reference = ArmModel(plant, frame_names, kinds)
        rng = np.random.default_rng(seed)
        for _ in range(check_states):
            q, v = rng.uniform(-np.pi, np.pi, model.n), rng.uniform(-3.0, 3.0, model.n)
            a, b = model.evaluate(q, v), reference.evaluate(q, v)
            for name in ("M", "c", "p", "R", "J", "Jdot_qdot"):
                x, y = getattr(a, name), getattr(b, name)
                if not np.allclose(x, y, rtol=0.0, atol=cls.CHECK_RTOL * max(1.0, np.abs(y).max())):
                    return None
        return model

    @property
    def packed(self):
        """(ints, floats): the packed tree of :func:`~drake_coop.math.fast.rigid_body.pack_tree`."""
        return self._args

    def point_frames(self):
        """(R_BF (k, 3, 3), p_BF (k, 3) [m], start): the contact frames in their bodies and where
        p_BF starts in the packed floats (what :meth:`evaluate_at_points` moves)."""
        k = len(self.frame_names)
        R_BF = np.ascontiguousarray(np.asarray(self._a["R_BFr"], float).reshape(k, 3, 3))
        p_BF = np.ascontiguousarray(np.asarray(self._a["p_BFr"], float).reshape(k, 3))
        return R_BF, p_BF, self._p_BF_start

    def evaluate(self, q, v) -> ArmState:
        """All quantities at (q, q̇), as :meth:`ArmModel.evaluate`."""
        from drake_coop.math.fast.rigid_body import tree_dynamics

        M, c, p, R, J, Jdv = tree_dynamics(q, v, *self._args)
        return ArmState(q=q, v=v, M=M, c=c, p=p, R=R, J=J, Jdot_qdot=Jdv)

    def evaluate_at_points(self, q, v, points) -> ArmState:
        """As :meth:`ArmModel.evaluate_at_points`: two compiled calls. The first gives the
        bodies' poses, which turn the world points into body offsets; the second is evaluated
        with the contact frames moved to those offsets. Only the translational rows are used
        (point contacts); R is each body's orientation.

        Raises:
            UnknownNameError: a contact is not a point contact.
        """
        from drake_coop.math.fast.rigid_body import tree_dynamics

        if any(d != ContactKind.POINT.rows for d in self.dims):
            raise UnknownNameError(
                "frame_names: evaluate_at_points takes point contacts only, got "
                f"{[k.value for k in self.kinds]}"
            )
        ints, floats = self._args
        R_BF, p_BF, start = self.point_frames()
        _, _, p, R, _, _ = tree_dynamics(q, v, ints, floats)
        R_WB = R @ np.transpose(R_BF, (0, 2, 1))
        p_WB = p - np.einsum("kij,kj->ki", R_WB, p_BF)
        offsets = np.einsum("kji,kj->ki", R_WB, np.asarray(points, float) - p_WB)
        moved = floats.copy()
        moved[start : start + offsets.size] = offsets.reshape(-1)
        M, c, p2, R2, J, Jdv = tree_dynamics(q, v, ints, moved)
        return ArmState(q=q, v=v, M=M, c=c, p=p2, R=R_WB, J=J, Jdot_qdot=Jdv)
