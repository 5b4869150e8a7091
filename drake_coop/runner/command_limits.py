"""The command side's own limits over LCM (``drake-coop control``), applied to every tick
before its command is published, and by :func:`~drake_coop.runner.lcm_record.replay_controller`
the same way:

* a **torque-rate limit**: each joint's torque changes by at most
  ``safety.command_torque_rate_max`` [N·m/s] × the control period per tick (Franka's documented
  torque-rate limit is 1000 N·m/s: libfranka clips a faster change or stops). The first command is
  not limited (the robot holds zero torque until it comes). A limited tick is counted in the
  controller's metrics (``lcm.torque_rate_limited_ticks``), not a stop. Off by default: measured
  over memq, abdallah_position_only changes a torque by up to 32.7 N·m in one 1 ms tick at the
  start (23 of its first 50 ticks above 1000 N·m/s; 330 N·m/s at most after), abdallah_full_pose
  17.1 N·m, panda_position_only 26.8 N·m, while the distributed szewczyk_humanoid_transport stays
  under 10 N·m/s; limited to 1000 N·m/s the first two and panda_position_only end in a run-guard
  stop (internal force error > 40 N) within 35 ms.
* a **joint-limit margin**: a measured joint position within
  ``safety.command_joint_limit_margin_deg`` of the joint's position limit (the world model's,
  finite limits only) stops the controller before its tick (:class:`JointLimitStop`, one
  line naming the joint); nothing is published from that status, and the robot's command
  watchdog brakes.

Both are off at 0.
"""

from __future__ import annotations

import math

import numpy as np

from drake_coop.errors import SafetyStop

__all__ = ["CommandLimits", "JointLimitStop"]


class JointLimitStop(SafetyStop):
    """A measured joint is within the command side's margin of its position limit."""


class CommandLimits:
    """The limits of one controller side (module docstring).

    Args:
        handles: the controller side's world (joint names and position limits).
        rows: the arm-joint rows (papers' order) this side commands.
        safety: the scenario's SafetyConfig (``command_torque_rate_max``,
            ``command_joint_limit_margin_deg``).
        period: the control period [s].
    """

    def __init__(self, handles, rows, safety, period: float):
        plant = handles.plant
        idx = handles.arm_position_indices[rows]
        self.names = [handles.arm_joints[int(i)].name() for i in rows]
        self.lower = plant.GetPositionLowerLimits()[idx]
        self.upper = plant.GetPositionUpperLimits()[idx]
        self.margin = math.radians(float(safety.command_joint_limit_margin_deg))
        rate = float(safety.command_torque_rate_max)
        self.rate = rate
        self.step = rate * float(period) if rate > 0.0 else math.inf
        self.previous: np.ndarray | None = None
        self.limited_ticks = 0

    def check_positions(self, t: float, q, where: str) -> None:
        """Raises :class:`JointLimitStop` when a joint of ``q`` [rad] is within the margin of
        a finite position limit (``where``: the status channels, for the message)."""
        if self.margin <= 0.0:
            return
        q = np.asarray(q, float)
        low = np.isfinite(self.lower) & (q < self.lower + self.margin)
        high = np.isfinite(self.upper) & (q > self.upper - self.margin)
        bad = np.nonzero(low | high)[0]
        if bad.size == 0:
            return
        i = int(bad[0])
        limit = self.lower[i] if low[i] else self.upper[i]
        raise JointLimitStop(
            f"controller: joint {self.names[i]} at {math.degrees(q[i]):.2f} deg is within "
            f"{math.degrees(self.margin):g} deg of its limit {math.degrees(limit):.2f} deg at "
            f"t = {t:.4f} s: stopped, nothing published from this status",
            quantity="joint_limit_distance_deg",
            value=abs(math.degrees(q[i] - limit)),
            bound=math.degrees(self.margin),
            time_s=t,
            where=where,
        )

    def limit_rate(self, tau) -> np.ndarray:
        """``tau`` [N·m] with each joint's change from the previous command clipped to the
        rate limit; remembers it as the previous command."""
        tau = np.asarray(tau, float)
        if self.previous is not None and math.isfinite(self.step):
            change = tau - self.previous
            clipped = np.clip(change, -self.step, self.step)
            if np.any(clipped != change):
                self.limited_ticks += 1
                tau = self.previous + clipped
        self.previous = tau
        return tau
