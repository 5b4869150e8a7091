"""The 3-D transport task shared by the centralized and the distributed controller (not a
controller type), on any world (the humanoid, two Pandas, a user's arms): Szewczyk's square path
(Sec. 5.3) lifted to the object's horizontal plane, and the metrics both controllers report on
it, computed the same way.

The object keeps its height, roll and pitch; its centre runs the square of ``task.side`` in the
horizontal x-y plane while its yaw swings by ±``task.angle_deg`` (the planar path's (x, y, θ)
becomes (x, y, z₀, roll₀, pitch₀, yaw₀ + θ)). The internal force is compared as Abdallah's
interaction force f₁₂ = (f₁ − f₂)·u₁₂ (Eq. 15) for both controllers, so "20 N" is the same
squeeze (Szewczyk's η̃ = f₁₂/2 per hand).
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RollPitchYaw

from drake_coop.math.pose import rpy_to_rotation
from drake_coop.math.trajectories import PiecewiseQuintic, square_path

__all__ = ["transport_path", "transport_metrics"]


def transport_path(world, task) -> PiecewiseQuintic:
    """The desired object pose (x, y, z, roll, pitch, yaw) of the transport task, starting at
    the object's default pose in ``world``; ``task`` is the scenario's transport block."""
    plant = world.plant
    X = plant.EvalBodyPoseInWorld(plant.CreateDefaultContext(), world.object_body)
    p0 = X.translation()
    rpy0 = RollPitchYaw(X.rotation()).vector()
    planar = square_path(
        center=(p0[0], p0[1]),
        theta0=rpy0[2],
        side=task.side,
        segment_duration=task.segment_duration,
        angle_deg=task.angle_deg,
        pause=task.pause,
    )
    q = np.column_stack(
        [
            planar.q[:, 0],
            planar.q[:, 1],
            np.full(len(planar.t), p0[2]),
            np.full(len(planar.t), rpy0[0]),
            np.full(len(planar.t), rpy0[1]),
            planar.q[:, 2],
        ]
    )
    return PiecewiseQuintic(planar.t, q)


def transport_metrics(sig, path: PiecewiseQuintic, task, reference: float) -> dict:
    """Tracking and internal-force metrics of the humanoid transport.

    Position and orientation errors are over the whole run. The internal-force error excludes
    ``task.transient_window`` after every start and stop of the path (the paper's "outside start
    and stop"), and everything before the first motion.

    Returns:
        object_orientation_error_max_rad / _rms_rad / _final_rad (geodesic angle between R and
        R_des), internal_force_error_max_N (outside transients),
        internal_force_error_max_including_transients_N, internal_force_final_N (f₁₂).
    """
    t = sig["t"]
    des = np.array([path.value(ti)[0] for ti in t])
    R = sig["object_rotation"]
    ang = np.empty(len(t))
    for k in range(len(t)):
        c = (np.trace(rpy_to_rotation(des[k, 3:]).T @ R[k]) - 1.0) / 2.0
        ang[k] = np.arccos(np.clip(c, -1.0, 1.0))
    f12 = sig["interaction_force"]  # the runner's f12 of the two grasps (Abdallah Eq. 15)
    err = np.abs(f12 - reference)
    mask = np.ones(len(t), bool)
    for tk in path.t:
        mask &= ~((t >= tk) & (t < tk + task.transient_window))
    mask &= t >= path.t[1]
    out: dict = {
        "object_orientation_error_max_rad": float(ang.max()),
        "object_orientation_error_rms_rad": float(np.sqrt(np.mean(ang**2))),
        "object_orientation_error_final_rad": float(ang[-1]),
        "internal_force_error_max_N": float(err[mask].max()) if mask.any() else None,
        "internal_force_error_max_including_transients_N": float(err.max()),
        "internal_force_final_N": float(f12[-1]),
        "internal_force_definition": "f12 = (f1 - f2) . u12 (Abdallah Eq. 15)",
    }
    if not mask.any():
        out["metrics_notes"] = {
            "internal_force_error_max_N": "no sample outside the start/stop transients: the run "
            f"ended before t = {path.t[1] + task.transient_window:g} s"
        }
    return out
