"""What every key of a run's ``metrics.json`` means, with its unit: the table the generated
reference page (``docs/reference/metrics.rst``, :func:`drake_coop.reference.metrics_rst`) is
written from and ``tests/test_metrics_keys.py`` holds every shipped scenario's metrics to (a
key a run writes and this table lacks fails the suite).

Keys are top-level unless dotted; ``<name>`` stands for a joint, contact, quantity or criterion
name. Units are in the key's suffix as everywhere in drake_coop (``_m``, ``_deg``, ``_rad``,
``_N``, ``_Nm``, ``_s``, ``_mps``); ``None`` (JSON ``null``) is a value that could not be
computed, and ``metrics_notes`` says why.
"""

from __future__ import annotations

__all__ = ["BLOCKS", "METRICS"]

#: {key: meaning} of the top-level keys.
METRICS: dict[str, str] = {
    # the run
    "scenario": "the scenario's name (its file stem or ``name:``)",
    "status": "completed, safety_stop, diverged, timed_out, interrupted or failed "
    "(docs/guide/failure_behaviour.md)",
    "stop": "null, or the stop: kind, quantity, value, bound, time_s, where, message",
    "error": "a failed run's one-line error (status failed)",
    "sim_time_s": "the simulated time reached [s]",
    "wall_time_s": "the wall time of the simulation [s]",
    "real_time_factor": "sim_time_s / wall_time_s",
    "metrics_notes": "{key: why it is null or how to read it}",
    "files": "the files the run wrote",
    "fast_path": "the compiled kernels: how many were compiled or loaded from the cache and "
    "how long that took (fast_path.compiled, .loaded, .compile_s)",
    "criteria": "the scenario's ``criteria:``, each {value, at_least, at_most, passed}",
    "criteria_met": "every criterion passed (null when the scenario has none)",
    # the arms and the object
    "q_final_deg": "the arm joints at the end, papers' order [deg]",
    "object_position_final_m": "the object's position at the end, world frame [m]",
    "object_position_error_max_m": "the largest distance between the object's position and "
    "its desired position [m]",
    "object_position_error_final_m": "that distance at the end [m]",
    "object_position_error_rms_m": "its root mean square over the run [m]",
    "object_rotation_change_deg": "the angle between the object's start and end orientations [deg]",
    "object_orientation_error_max_deg": "the largest angle between the object's orientation "
    "and its desired one [deg] (null when the task leaves the orientation free)",
    "object_orientation_error_final_deg": "that angle at the end [deg]",
    "object_orientation_error_max_rad": "the transport task's largest orientation error [rad] "
    "(Szewczyk Sec. 5.3: 0.03 rad)",
    "object_orientation_error_final_rad": "that error at the end [rad]",
    "object_orientation_error_rms_rad": "its root mean square [rad]",
    "commanded_joint_errors_final_deg": "{joint: reference - angle at the end} of the joints "
    "with a joint task [deg]",
    "commanded_joints_within_0p5deg_time_s": "when every commanded joint came within 0.5 deg "
    "of its reference for good [s] (Abdallah Sec. VII-B)",
    "closed_chain_null_space_dimension": "dim null(J^) of the grasp at the start: the joint "
    "motions that keep every grasp (Abdallah Sec. IV)",
    # contact and internal forces
    "contact_forces_final_N": "{contact: its force on the object at the end, world [N]}",
    "grasp_force_sum_final_N": "the sum of the contacts' forces on the object at the end [N]",
    "interaction_force_final_N": "f12 at the end [N] (Abdallah Eq. 15)",
    "interaction_force_peak_N": "the largest f12 [N]",
    "interaction_force_overshoot_N": "f12's largest excess over its reference [N]",
    "interaction_force_settle_time_s": "when f12 came within 1 N of its reference for good [s]",
    "interaction_force_error_max_after_settle_N": "f12's largest error after it settled [N]",
    "interaction_forces_final_N": "the finger world's pairwise interaction forces at the end [N]",
    "internal_force_definition": "how the internal force is measured for this controller",
    "internal_force_final_N": "the internal force at the end [N] (f12, or Szewczyk's eta)",
    "internal_force_error_max_N": "the internal force's largest error outside the start/stop "
    "transients [N] (Szewczyk Sec. 5.3: 1 N)",
    "internal_force_error_max_including_transients_N": "the same over the whole run [N]",
    "internal_force_error_final_N": "the contact task's internal force error at the last hold [N]",
    "internal_force_errors_per_hold_N": "that error at each hold of the contact task [N]",
    "contact_force_error_final_N": "the contact task's wall force error at the last hold [N]",
    "contact_force_errors_per_hold_N": "that error at each hold [N]",
    "wall_force_final_N": "the wall's push on the object at the end [N]",
    "quasi_static_balance_error_max_N": "the largest force imbalance of the object during the "
    "contact task's holds [N]",
    "disturbance_displacement_m": "the object's displacement under the step disturbance, per "
    "axis [m]",
    "disturbance_expected_displacement_m": "the displacement the object impedance predicts, "
    "wrench / stiffness per axis [m] (null where not stiffened)",
    # fingers
    "friction_margin_min_N": "the smallest friction margin mu f_n - |f_t| over the contacts "
    "and the run [N] (negative: outside the cone)",
    "friction_margins_min_N": "that margin per contact [N]",
    "slip_detected": "a fingertip slipped (the controller's slip detector)",
    "slip_onset_s": "when the detector first saw slip [s] (null: none)",
    "slip_onset_plant_s": "when a contact first moved in the plant [s] (null: none)",
    "slip_speed_max_mps": "the largest fingertip slip speed [m/s]",
    "contact_lost": "a fingertip lost contact",
    "contact_lost_s": "when [s] (null: never)",
    # torques
    "effort_limits_Nm": "each arm joint's effort limit [N*m]",
    "torque_max_abs_Nm": "each arm joint's largest |torque| applied [N*m]",
    "torque_peak_Nm": "the largest of them [N*m]",
    "torque_rms_Nm": "the root mean square of the applied torques [N*m]",
    "torque_saturation_fraction": "{joint: fraction of the controller's ticks it was clipped "
    "at its effort limit}",
    "torque_saturated_ticks_fraction": "fraction of the ticks with any joint clipped",
    # the controller
    "controller": "its type, control_period_s and type-specific settings",
    "stability_conditions": "the papers' analytic conditions on the gains, each {ok, margin} "
    "(Szewczyk Eqs. 21, 24-25, 44)",
    # the safety layer
    "guard": "the run guard: {quantity: {peak, bound}} (contact_force_N, contact_torque_Nm, "
    "contact_tension_N, object_excursion_m, internal_force_error_N)",
    "faults_detected": "the validators' detections, each {kind, signal, index, time_s, ...}",
    "grasp_force_residual_max_N": "the consistency monitor's largest residual [N]",
    # sessions
    "lcm": "an LCM session's side (robot or controller) and its telemetry, see lcm.*",
    "live": "a live session's events, stops, resets, pushes and wall times",
}

#: {dotted key: meaning} inside the blocks.
BLOCKS: dict[str, str] = {
    "stop.status": "the run's status the stop gives (safety_stop, diverged, ...)",
    "stop.message": "the one line the terminal printed",
    "stop.kind": "the exception class of the stop (SafetyStop, SensorFault, CommandExpired, ...)",
    "stop.quantity": "what crossed its bound",
    "stop.value": "its value, in the quantity's unit",
    "stop.bound": "the bound it crossed",
    "stop.time_s": "when, simulated time [s]",
    "stop.where": "the contact, joint, port or LCM channel",
    "lcm.url": "the LCM URL",
    "lcm.side": "robot or controller",
    "lcm.loop_period_s": "time between the side's ticks, {p50, p99, max, count} [s of wall time]",
    "lcm.loop_busy_s": "the robot's own work per tick: publish, apply, step [s of wall time]",
    "lcm.overruns": "the robot's ticks that ended after the next tick's start",
    "lcm.status_to_command_latency_s": "from a status sent to its commands received [s]",
    "lcm.missed_ticks": "ticks whose commands came after 0.9 of a period (the robot applied the "
    "previous ones)",
    "lcm.ticks": "ticks run",
    "lcm.command_expire_s": "the robot's command watchdog [s]",
    "lcm.realtime_rate": "the robot's pace, simulated per wall second",
    "lcm.status_timeout_s": "the controller's status watchdog [s]",
    "lcm.tick_compute_s": "the controller's tick, status in to command out [s of wall time]",
    "lcm.arms": "the arms the controller drives (one with --arm)",
    "lcm.consistency_monitor": "the controller ran the consistency monitor",
    "lcm.torque_rate_max_Nm_per_s": "the command side's torque-rate limit [N*m/s] (0: off)",
    "lcm.torque_rate_limited_ticks": "ticks whose commands it clipped",
    "lcm.joint_limit_margin_deg": "its joint-limit margin [deg]",
}
