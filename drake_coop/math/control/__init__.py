"""Object/joint impedance control law, Abdallah Sec. II and VI (Eqs. 1, 2, 15, 17, 20–22).

Submodules by concept: :mod:`.orientation` (pose error), :mod:`.impedance` (gains, Eq. 22 laws),
:mod:`.projectors` (Eq. 21), :mod:`.inverse_dynamics` (Eqs. 17, 20), :mod:`.internal_force` (Eq.
15).

Per tick a controller evaluates

    Δy = pose_error(...)                                   Eq. (1), angle-axis orientation part
    ÿ*   = M_o⁻¹ (F − F* − B_o ẏ − K_o Δy)                  Eq. (22), object_impedance_acceleration
    q̈*ns = M_j⁻¹ (τ_f − B_j q̇ − K_j Δq)                     Eq. (22), joint_impedance_acceleration
    q̈*   = Ĵ⁺ (Ĝ ÿ* + ĥ − Ĵ̇q̇) + N q̈*ns                    Eq. (21), commanded_joint_acceleration
    τ    = M q̈* + c − τ_f,  τ_f = −Jᵀ f                     Eqs. (20), (17)

and closes the internal-force loop of Eq. (15) through the relative accelerations a_rel that
enter h (:func:`drake_coop.math.grasp.velocity_product`).

Gains are validated once in :class:`ObjectImpedanceGains` / :class:`JointImpedanceGains`; the
per-tick functions only check shapes and finiteness. Per-tick functions accept float arrays and
numpy object arrays of Drake's ``AutoDiffXd``.
"""

from drake_coop.math.control.impedance import (
    GainValue,
    JointImpedanceGains,
    ObjectImpedanceGains,
    joint_impedance_acceleration,
    object_impedance_acceleration,
    trajectory_feedforward_wrench,
)
from drake_coop.math.control.internal_force import (
    InteractionForcePI,
    InternalWrenchCommand,
    interaction_force_pi,
    internal_wrench_command,
    relative_acceleration_command,
)
from drake_coop.math.control.inverse_dynamics import contact_joint_torques, inverse_dynamics_torque
from drake_coop.math.control.orientation import (
    ROTATION_ATOL,
    SMALL_ANGLE_SIN2,
    orientation_error,
    pose_error,
    rotation_log,
)
from drake_coop.math.control.projectors import (
    GRAM_PIVOT_RTOL,
    JointAccelerationCommand,
    Projector,
    commanded_joint_acceleration,
    null_space_projector,
    solve_gram,
)
from drake_coop.math.control.saturation import saturate

__all__ = [
    "saturate",
    "ROTATION_ATOL",
    "SMALL_ANGLE_SIN2",
    "GRAM_PIVOT_RTOL",
    "GainValue",
    "orientation_error",
    "pose_error",
    "rotation_log",
    "ObjectImpedanceGains",
    "JointImpedanceGains",
    "object_impedance_acceleration",
    "trajectory_feedforward_wrench",
    "joint_impedance_acceleration",
    "Projector",
    "null_space_projector",
    "solve_gram",
    "JointAccelerationCommand",
    "commanded_joint_acceleration",
    "inverse_dynamics_torque",
    "contact_joint_torques",
    "InteractionForcePI",
    "interaction_force_pi",
    "relative_acceleration_command",
    "InternalWrenchCommand",
    "internal_wrench_command",
]
