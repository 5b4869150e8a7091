"""The estimated object pose as a port vector: position (3) and the rotation matrix R_WO row
by row (9), and the model value of the controllers' abstract ``arm_kinematics`` input."""

import numpy as np
from pydrake.common.value import AbstractValue

from drake_coop.systems.arm_model import ArmState

__all__ = ["POSE_SIZE", "arm_kinematics_value", "pose_to_vector", "vector_to_pose"]


#: Size of the estimated-pose vector: position (3) and the rotation matrix R_WO row by row (9).
POSE_SIZE = 12


def pose_to_vector(p, R) -> np.ndarray:
    """(p, R) → the 12-vector of the ``estimated_object_pose`` port."""
    return np.concatenate([np.asarray(p).reshape(3), np.asarray(R).reshape(9)])


def vector_to_pose(x):
    """The 12-vector of ``estimated_object_pose`` → (p (3,), R (3, 3))."""
    return x[:3], x[3:12].reshape(3, 3)


def arm_kinematics_value(law):
    """Model value of the abstract ``arm_kinematics`` input port (an ArmState of the law's
    shapes)."""
    return AbstractValue.Make(ArmState.placeholder(law.n, [law.rows] * law.k))
