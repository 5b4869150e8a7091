"""The safety layer of one control tick in one compiled call (issue 21; the Python side is
:class:`drake_coop.systems.tick_safety.TickSafety`).

Chains, on the plant state x, the kernels the separate safety systems call one by one:
the bushing grasp forces (:func:`~drake_coop.math.fast.bushing.bushing_forces_from_state`),
the sensor validator's step (:func:`~drake_coop.math.fast.guard.validator_step`) and its
pass-through, the run guard (:func:`~drake_coop.math.fast.guard.guard_check`) and a sample of
the consistency monitor (:func:`~drake_coop.math.fast.guard.consistency_tick` on the contact
frames' velocities from :func:`~drake_coop.math.fast.rigid_body.tree_frame_states`). The
numbers are those kernels' own; what a stop or a fault records stays in Python.
"""

from __future__ import annotations

import numpy as np

from drake_coop.math.fast._jit import kernel
from drake_coop.math.fast.bushing import bushing_forces_from_state
from drake_coop.math.fast.guard import V_OK, consistency_tick, guard_check, validator_step
from drake_coop.math.fast.rigid_body import tree_frame_states

__all__ = ["SENSOR_DECLINED", "tick_safety_step"]

#: tick_safety_step's first result when the sensor's compiled model declines the state
#: (near gimbal lock): nothing else ran, the caller evaluates the sensor's port instead.
SENSOR_DECLINED = 1


@kernel
def tick_safety_step(
    x,
    arm_index,
    x_arms,
    nq,
    sensor_ints,
    sensor_floats,
    have_forces,
    sensor_consts,
    sensor_rows,
    f_in,
    validate,
    memory,
    mode_index,
    stale_ticks,
    hold_ticks,
    f_valid,
    check_guard,
    p_des,
    guard_ints,
    guard_floats,
    peaks,
    sample,
    first_rows,
    frame_ints,
    frame_floats,
    q_frames,
    v_frames,
    frame_q_index,
    frame_v_index,
    mass,
    gravity,
    external,
    projector,
    impulse,
    velocity,
    count,
    period,
    window,
    residual,
):
    """One tick's safety checks on the plant state ``x`` (size nx).

    The grasp forces are the sensor's compiled model's (``sensor_*``), or ``f_in`` when
    ``have_forces`` (the caller evaluated the sensor after a :data:`SENSOR_DECLINED`).
    Writes the validated grasp forces into ``f_valid``, the arm state x[arm_index] into
    ``x_arms`` and, when ``sample``, the consistency residual into ``residual`` (3,) [N]; the
    validator's ``memory`` (mode at ``mode_index``), the guard's ``peaks`` and the monitor's
    rings ``impulse`` / ``velocity`` are updated in place, as the separate kernels do.
    ``validate`` / ``check_guard`` / ``sample`` say which checks are due; ``q_frames`` /
    ``v_frames`` are the monitor's plant positions and velocities, whose arm entries
    (``frame_q_index`` / ``frame_v_index``) are set from the arm state.

    Returns:
        (status, v_event, v_kind, v_index, g_code, g_value, g_bound, g_index): status 0, or
        :data:`SENSOR_DECLINED`; the validator's event (a fault stops the chain before the
        guard) and the guard's violation (code 0: none; it stops the chain before the
        monitor).
    """
    if have_forces:
        f = f_in
    else:
        ok, f = bushing_forces_from_state(
            x, nq, sensor_ints, sensor_floats, sensor_consts, sensor_rows
        )
        if not ok:
            return SENSOR_DECLINED, 0, 0, -1, 0, 0.0, 0.0, -1
    n = f.shape[0]
    if validate:
        v_event, v_kind, v_index = validator_step(f, memory, stale_ticks, hold_ticks)
    else:
        v_event, v_kind, v_index = V_OK, 0, -1
    total = 0.0
    for i in range(n):
        total += f[i]
    if memory[mode_index] == 0.0 and np.isfinite(total):
        f_valid[:] = f
    else:
        f_valid[:] = memory[:n]
    for i in range(arm_index.shape[0]):
        x_arms[i] = x[arm_index[i]]
    if v_event != V_OK:
        return 0, v_event, v_kind, v_index, 0, 0.0, 0.0, -1
    if check_guard:
        code, value, bound, index = guard_check(x, f, p_des, guard_ints, guard_floats, peaks)
        if code != 0:
            return 0, V_OK, 0, -1, code, value, bound, index
    if sample:
        na = frame_q_index.shape[0]
        for i in range(na):
            q_frames[frame_q_index[i]] = x_arms[i]
            v_frames[frame_v_index[i]] = x_arms[na + i]
        vf = tree_frame_states(q_frames, v_frames, frame_ints, frame_floats)[2]
        r = consistency_tick(
            f_valid,
            first_rows,
            vf,
            mass,
            gravity,
            external,
            projector,
            impulse,
            velocity,
            count,
            period,
            window,
        )
        residual[:] = r
    return 0, V_OK, 0, -1, 0, 0.0, 0.0, -1
