"""Pure-numpy math of the three papers (no Drake import).

Spatial vectors here follow the papers' order, linear first then angular: ẏ = (v, ω) and
wrenches (f, τ). Drake's order (angular, linear) is converted in exactly one adapter at the
plant boundary (:mod:`drake_coop.plant.adapter`). Units are SI, angles in rad.

Modules:
    grasp: grasp matrix, velocity-product terms, interaction forces (Abdallah Sec. III, V).
    closed_chain: task selection, annihilator E, closed-chain Ĵ, Ĝ, ĥ (Abdallah Sec. III-C, IV).
    estimation: quasi-static wrench and object velocity estimates (Abdallah Sec. VI-A).
    control: pose error, gains, projectors, inverse dynamics, internal-force loop (Abdallah
    Sec. VI).
    operational_space: tree and closed-chain OSCM, closed-chain dynamics (Jain).
    oscm_existence: squeeze forces and existence of the OSIM (Jain Lemma 4).
    distributed: W, W♯, internal-force basis, desired contact forces, reference filter
    (Szewczyk Sec. 2).
    stability: hyperstability and stiffness conditions (Szewczyk Sec. 3, 5).
    distributed_planner: the per-arm law and the shared reference planner, per tick (Szewczyk).
    object_impedance_law: Abdallah's whole controller per tick, validated once.
    trajectories: rest-to-rest quintic task profiles (Szewczyk Secs. 5.3, 6).
    pose: rotation helpers (roll-pitch-yaw, quaternions, mean rotation).
    finger_contact: point-contact grasps with friction: rigid fit of contact points,
    friction-cone margins, the smallest squeeze inside the cones (Abdallah Secs. III-B, V).
"""

# Kernels the other layers use (systems, analysis).
from drake_coop.math._linalg import SpdFactor, null_space, numerical_rank
from drake_coop.math._validate import as_gain_vector

__all__ = ["SpdFactor", "as_gain_vector", "null_space", "numerical_rank"]
