"""A float plant's kinematic tree read into the packed arrays of the compiled kernels
(:mod:`drake_coop.math.fast.rigid_body`): for the arm model and for frame states."""

from __future__ import annotations

import numpy as np

from drake_coop.math.grasp import ContactKind
from drake_coop.plant.world import frame_by_name

__all__ = ["TREE_ARGS", "frame_tree", "tree_arrays"]

#: The arrays of :func:`tree_arrays`, in the argument order of
#: :func:`~drake_coop.math.fast.rigid_body.pack_tree`.
TREE_ARGS = (
    "parent",
    "R_PF",
    "p_PF",
    "R_MB",
    "p_MB",
    "revolute",
    "axis",
    "index",
    "mass",
    "com",
    "I_cm",
    "frame_body",
    "R_BFr",
    "p_BFr",
    "frame_rows",
    "gravity",
)


def tree_arrays(plant, frame_names, kinds) -> dict | None:
    """The arrays of :func:`~drake_coop.math.fast.rigid_body.tree_dynamics` for a float plant
    of revolute and weld joints rooted at the world, or None for any other structure."""
    from pydrake.multibody.tree import RevoluteJoint, WeldJoint

    ctx = plant.CreateDefaultContext()
    world = plant.world_body().index()
    joints = {}
    for j in plant.GetJointIndices():
        joint = plant.get_joint(j)
        if not isinstance(joint, (RevoluteJoint, WeldJoint)):
            return None
        # joint damping (the Panda URDF's 0.003 N·m·s/rad) is a force element of the plant: it is
        # not part of M, c = C q̇ − τ_g, J or J̇q̇ (Drake's CalcBiasTerm leaves it out), so the
        # model's quantities do not depend on it
        joints[joint.child_body().index()] = joint
    for a in plant.GetJointActuatorIndices():
        act = plant.get_joint_actuator(a)
        if act.default_rotor_inertia() != 0.0 or act.default_gear_ratio() != 1.0:
            return None
    # topological order from the world
    order, seen = [], {world}
    pending = dict(joints)
    while pending:
        ready = [b for b, jt in pending.items() if jt.parent_body().index() in seen]
        if not ready:
            return None
        for b in sorted(ready):
            order.append(b)
            seen.add(b)
            del pending[b]
    pos = {b: i for i, b in enumerate(order)}
    nb = len(order)
    # the per-body arrays: TREE_ARGS up to the contact frames' ones
    out: dict[str, list] = {k: [] for k in TREE_ARGS[: TREE_ARGS.index("frame_body")]}
    for b in order:
        jt = joints[b]
        par = jt.parent_body().index()
        out["parent"].append(-1 if par == world else pos[par])
        X_PF = jt.frame_on_parent().GetFixedPoseInBodyFrame()
        if isinstance(jt, WeldJoint):
            # a weld's own pose X_FM (e.g. WeldFrames(world, palm, X) puts X here, not in the
            # frames): fold it into the parent side
            X_PF = X_PF @ jt.X_FM()
        X_MB = jt.frame_on_child().GetFixedPoseInBodyFrame().inverse()
        out["R_PF"].append(X_PF.rotation().matrix())
        out["p_PF"].append(X_PF.translation())
        out["R_MB"].append(X_MB.rotation().matrix())
        out["p_MB"].append(X_MB.translation())
        rev = isinstance(jt, RevoluteJoint)
        out["revolute"].append(1 if rev else 0)
        out["axis"].append(jt.revolute_axis() if rev else np.zeros(3))
        out["index"].append(jt.velocity_start() if rev else -1)
        body = plant.get_body(b)
        M_BBo_B = body.CalcSpatialInertiaInBodyFrame(ctx)
        com = M_BBo_B.get_com()
        out["mass"].append(M_BBo_B.get_mass())
        out["com"].append(com)
        out["I_cm"].append(M_BBo_B.Shift(com).CalcRotationalInertia().CopyToFullMatrix3())
    arrays = {
        k: np.ascontiguousarray(
            np.array(v, dtype=np.int64 if k in ("parent", "revolute", "index") else float)
        )
        for k, v in out.items()
    }
    fb, R_BFr, p_BFr = [], [], []
    for name in frame_names:
        frame = frame_by_name(plant, name)
        if frame.body().index() not in pos:
            return None
        fb.append(pos[frame.body().index()])
        X = frame.GetFixedPoseInBodyFrame()
        R_BFr.append(X.rotation().matrix())
        p_BFr.append(X.translation())
    arrays["frame_body"] = np.array(fb, dtype=np.int64)
    arrays["R_BFr"] = np.ascontiguousarray(np.array(R_BFr, dtype=float))
    arrays["p_BFr"] = np.ascontiguousarray(np.array(p_BFr, dtype=float))
    arrays["frame_rows"] = np.array([ContactKind.parse(k).rows for k in kinds], dtype=np.int64)
    arrays["gravity"] = np.array(plant.gravity_field().gravity_vector(), dtype=float)
    if nb == 0:
        return None
    return arrays


def frame_tree(plant, frames):
    """(ints, floats) of :func:`drake_coop.math.fast.rigid_body.tree_frame_states` for the
    frames of a float plant whose joints are welds, revolute, planar or floating joints; None for
    any other joint type."""
    from pydrake.multibody.tree import (
        PlanarJoint,
        QuaternionFloatingJoint,
        RevoluteJoint,
        RpyFloatingJoint,
        WeldJoint,
    )

    from drake_coop.math.fast import rigid_body as rb

    kinds = {
        WeldJoint: rb.WELD,
        RevoluteJoint: rb.REVOLUTE,
        PlanarJoint: rb.PLANAR,
        QuaternionFloatingJoint: rb.QUATERNION_FLOATING,
        RpyFloatingJoint: rb.RPY_FLOATING,
    }
    world = plant.world_body().index()
    joints = {}
    for j in plant.GetJointIndices():
        joint = plant.get_joint(j)
        if type(joint) not in kinds:
            return None
        joints[joint.child_body().index()] = joint
    order, seen, pending = [], {world}, dict(joints)
    while pending:
        ready = sorted(b for b, jt in pending.items() if jt.parent_body().index() in seen)
        if not ready:
            return None
        for b in ready:
            order.append(b)
            seen.add(b)
            del pending[b]
    pos = {b: i for i, b in enumerate(order)}
    cols: dict[str, list] = {
        k: []
        for k in ("parent", "kind", "qstart", "vstart", "R_PF", "p_PF", "R_MB", "p_MB", "axis")
    }
    for b in order:
        jt = joints[b]
        par = jt.parent_body().index()
        cols["parent"].append(-1 if par == world else pos[par])
        cols["kind"].append(kinds[type(jt)])
        cols["qstart"].append(jt.position_start())
        cols["vstart"].append(jt.velocity_start())
        X_PF = jt.frame_on_parent().GetFixedPoseInBodyFrame()
        if isinstance(jt, WeldJoint):
            # a weld's own pose X_FM (e.g. WeldFrames(world, palm, X) puts X here, not in the
            # frames): fold it into the parent side
            X_PF = X_PF @ jt.X_FM()
        X_MB = jt.frame_on_child().GetFixedPoseInBodyFrame().inverse()
        cols["R_PF"].append(X_PF.rotation().matrix())
        cols["p_PF"].append(X_PF.translation())
        cols["R_MB"].append(X_MB.rotation().matrix())
        cols["p_MB"].append(X_MB.translation())
        cols["axis"].append(jt.revolute_axis() if isinstance(jt, RevoluteJoint) else np.zeros(3))
    fb, R_BFr, p_BFr = [], [], []
    for frame in frames:
        if frame.body().index() not in pos:
            return None
        fb.append(pos[frame.body().index()])
        X = frame.GetFixedPoseInBodyFrame()
        R_BFr.append(X.rotation().matrix())
        p_BFr.append(X.translation())
    return rb.pack_frame_tree(
        cols["parent"],
        cols["kind"],
        cols["qstart"],
        cols["vstart"],
        cols["R_PF"],
        cols["p_PF"],
        cols["R_MB"],
        cols["p_MB"],
        cols["axis"],
        fb,
        R_BFr,
        p_BFr,
    )
