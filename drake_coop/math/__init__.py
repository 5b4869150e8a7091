"""Pure-numpy math of the three papers (no Drake import).

Spatial vectors here follow the papers' order, linear first then angular: ẏ = (v, ω) and
wrenches (f, τ). Drake's order (angular, linear) is converted in exactly one adapter at the
plant boundary (:mod:`drake_coop.plant.adapter`). Units are SI, angles in rad.

Modules:
    grasp: grasp matrix, velocity-product terms, interaction forces (Abdallah Sec. III, V).
    closed_chain: task selection, annihilator E, closed-chain Ĵ, Ĝ, ĥ (Abdallah Sec. III-C, IV).
    estimation: quasi-static wrench and object velocity estimates (Abdallah Sec. VI-A).
    control: object/joint impedance, projectors, inverse dynamics, internal-force PI (Abdallah Sec. VI).
    operational_space: tree and closed-chain OSCM, squeeze forces, OSIM (Jain).
    distributed: W, W♯, internal-force basis, desired contact forces, reference filter (Szewczyk Sec. 2).
    stability: hyperstability and stiffness conditions (Szewczyk Sec. 3, 5).
"""

from drake_coop.math._linalg import SpdFactor  # noqa: E402  (shared by the systems layer)

__all__ = ["SpdFactor"]
