"""Rest-to-rest fifth-order polynomial trajectories (Szewczyk Sec. 5.3) and the task profiles.

A :class:`PiecewiseQuintic` joins waypoints with segments s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero
velocity and acceleration at both ends of every segment) and holds the first/last waypoint
outside its time span.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from drake_coop.errors import ConfigError
from drake_coop.math._validate import as_array, as_scalar


def quintic(tau: float):
    """s, ds/dτ, d²s/dτ² of the rest-to-rest quintic 10τ³ − 15τ⁴ + 6τ⁵ on τ ∈ [0, 1]."""
    t = min(max(tau, 0.0), 1.0)
    return (
        t**3 * (10 - 15 * t + 6 * t * t),
        30 * t * t * (1 - t) ** 2,
        60 * t * (1 - 3 * t + 2 * t * t),
    )


class PiecewiseQuintic:
    """Waypoints q_k at times t_k joined by rest-to-rest quintics.

    Args:
        times: strictly increasing knot times [s], shape (K,).
        waypoints: values at the knots, shape (K, d).
    """

    def __init__(self, times: Sequence[float], waypoints):
        self.t = as_array("times", times, (None,)).astype(float)
        self.q = as_array("waypoints", waypoints, (self.t.shape[0], None)).astype(float)
        if self.t.shape[0] < 1 or np.any(np.diff(self.t) <= 0):
            raise ConfigError(
                f"times: expected strictly increasing knot times, got {self.t.tolist()}"
            )
        # per segment (what value() needs every call): its duration and its change of q
        self._T = [float(b - a) for a, b in zip(self.t[:-1], self.t[1:])]
        self._dq = [self.q[k + 1] - self.q[k] for k in range(self.t.shape[0] - 1)]

    @property
    def dim(self) -> int:
        return self.q.shape[1]

    @property
    def end_time(self) -> float:
        return float(self.t[-1])

    def value(self, t: float):
        """(q, q̇, q̈) at time t [s], each shape (d,)."""
        t = float(t)
        if t <= self.t[0]:
            return self.q[0].copy(), np.zeros(self.dim), np.zeros(self.dim)
        if t >= self.t[-1]:
            return self.q[-1].copy(), np.zeros(self.dim), np.zeros(self.dim)
        k = int(np.searchsorted(self.t, t, side="right")) - 1
        T, dq = self._T[k], self._dq[k]
        s, ds, dds = quintic((t - self.t[k]) / T)
        return self.q[k] + s * dq, ds / T * dq, dds / (T * T) * dq


def square_path(
    *,
    center=(0.0, 0.0),
    theta0: float = 0.0,
    side: float = 0.1,
    segment_duration: float = 1.5,
    angle_deg: float = 20.0,
    pause: float = 0.5,
) -> PiecewiseQuintic:
    """The transport task of Szewczyk Sec. 5.3: the object's centre follows a horizontal square
    (fifth-order segments) while its orientation swings alternately by +angle and −angle.

    The path starts at a corner (the initial pose), runs two sides, stops for ``pause`` (the
    paper's "beginning, middle, and end" stops), runs the other two sides back to the start and
    stops. The orientation at the four corners after the start is θ0 + (+a, 0, −a, 0).

    Returns:
        PiecewiseQuintic of (x [m], y [m], θ [rad]).
    """
    side = as_scalar("side", side, low=0.0, low_open=True)
    T = as_scalar("segment_duration", segment_duration, low=0.0, low_open=True)
    pause = as_scalar("pause", pause, low=0.0)
    a = math.radians(as_scalar("angle_deg", angle_deg))
    cx, cy = (float(v) for v in center)
    corners = [(cx, cy), (cx + side, cy), (cx + side, cy + side), (cx, cy + side), (cx, cy)]
    angles = [theta0, theta0 + a, theta0, theta0 - a, theta0]
    times, points = [0.0], [(*corners[0], angles[0])]
    t = pause
    times.append(t)
    points.append(points[-1])
    for k in range(1, 5):
        t += T
        times.append(t)
        points.append((*corners[k], angles[k]))
        if k == 2:
            t += pause
            times.append(t)
            points.append(points[-1])
    times.append(t + pause)
    points.append(points[-1])
    return PiecewiseQuintic(times, points)


def contact_task_profile(
    *,
    start=(0.0, 0.0, 0.0),
    touch_x: float,
    approach_duration: float = 1.0,
    wall_forces: Sequence[float] = (0.5, 7.5, 3.0, 7.5, 0.5),
    ramp_duration: float = 0.5,
    hold_duration: float = 1.0,
    pause: float = 0.3,
):
    """The contact task of Szewczyk Sec. 6: move the object until it touches the wall, then
    press it with a desired contact force that steps between levels (0.5 N to 7.5 N).

    Returns:
        (object path: PiecewiseQuintic of (x, y, θ), wall force: PiecewiseQuintic of F [N],
        hold windows: list of (t_start, t_end, F) of the hold phases).
    """
    x0, y0, th0 = (float(v) for v in start)
    T_a = as_scalar("approach_duration", approach_duration, low=0.0, low_open=True)
    ramp = as_scalar("ramp_duration", ramp_duration, low=0.0, low_open=True)
    hold = as_scalar("hold_duration", hold_duration, low=0.0, low_open=True)
    pause = as_scalar("pause", pause, low=0.0, low_open=True)
    path = PiecewiseQuintic(
        [0.0, pause, pause + T_a], [(x0, y0, th0), (x0, y0, th0), (touch_x, y0, th0)]
    )
    t = pause + T_a + pause
    times, forces, holds = [0.0, t], [0.0, 0.0], []
    for F in wall_forces:
        t += ramp
        times.append(t)
        forces.append(float(F))
        holds.append((t, t + hold, float(F)))
        t += hold
        times.append(t)
        forces.append(float(F))
    return path, PiecewiseQuintic(times, np.array(forces)[:, None]), holds
