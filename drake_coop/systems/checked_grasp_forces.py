"""The grasp forces a sampled controller reads, checked in one compiled call per tick: the
runner's safety layer as one system in front of any controller (issue 21), where the
controller does not run it in its own tick.

The separate systems (the grasp-force sensor read by the
:class:`~drake_coop.systems.sensor_validator.SensorValidator`, the
:class:`~drake_coop.systems.run_guard.RunGuard` and the
:class:`~drake_coop.systems.consistency_monitor.ForceConsistencyMonitor` run from the simulator's
monitor) cost several Python calls per tick; :class:`CheckedGraspForces` runs the same checks
through a :class:`~drake_coop.systems.tick_safety.TickSafety` when its output is first read at a
tick time — by its own periodic publish at the end of the step that reaches the tick, before the
controller's update reads the same (cached) value. Same numbers, same stops at the same times
(``tests/reliability/test_fused_tick.py``).
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import EventStatus, LeafSystem

__all__ = ["CheckedGraspForces"]


class CheckedGraspForces(LeafSystem):
    """The validated grasp forces, checked at each tick (float, sampled).

    .. pydrake_system::

        name: CheckedGraspForces
        input_ports:
        - plant_state
        - grasp_forces
        - external_force
        output_ports:
        - validated

    Ports:
        plant_state: the plant's state (q, v), size num_multibody_states.
        grasp_forces: the grasp-force sensor's output, read only when its compiled model
            declines a state [N, N·m].
        external_force: the known external force on the object for the consistency monitor
            [N], size 3 (zero when unconnected).
        validated: the grasp forces while valid, else the last valid sample (the validator's
            output) [N, N·m].

    A stop (the validator's, the guard's or the monitor's) is kept on the check that made it
    and ends the simulation at that tick (the periodic publish returns ReachedTermination).

    Args:
        safety: the :class:`~drake_coop.systems.tick_safety.TickSafety` to run (its guard and
            monitor may be set until :meth:`~drake_coop.systems.tick_safety.TickSafety.prepare`).
        size: the grasp forces' size.
    """

    def __init__(self, safety, size: int):
        super().__init__()
        self._safety = safety
        self._period = safety.period
        self._plant_state = self.DeclareVectorInputPort("plant_state", safety.num_states)
        self._forces = self.DeclareVectorInputPort("grasp_forces", size)
        self._external = self.DeclareVectorInputPort("external_force", 3)
        safety.bind(self, self._plant_state, self._forces, self._external)
        self._out = self.DeclareVectorOutputPort("validated", size, self._calc)
        self.DeclareInitializationPublishEvent(self._reset)
        self.DeclarePeriodicPublishEvent(self._period, 0.0, self._publish_tick)
        self._t_last = -np.inf
        self._status = None

    @property
    def safety(self):
        """The :class:`~drake_coop.systems.tick_safety.TickSafety` this system runs."""
        return self._safety

    def get_input_port_plant_state(self):
        """The ``plant_state`` input port."""
        return self._plant_state

    def get_input_port_grasp_forces(self):
        """The ``grasp_forces`` input port."""
        return self._forces

    def get_input_port_external_force(self):
        """The ``external_force`` input port."""
        return self._external

    def get_output_port_validated(self):
        """The ``validated`` output port."""
        return self._out

    def finish_safety(self, root_context):
        """Nothing: the periodic publish checks a run's last tick time itself (the interface
        of :attr:`drake_coop.runner.build.Safety.tick`)."""
        return None

    def _reset(self, context):
        self._t_last, self._status = -np.inf, None
        return self._safety.reset(context)

    def _calc(self, context, output):
        t = context.get_time()
        tick = t >= self._t_last + self._period * (1.0 - 1e-6) or self._t_last == -np.inf
        if tick:
            self._t_last = t
        status, f, _ = self._safety.step(context, tick=tick)
        if status is not None and self._status is None:
            self._status = status
        output.SetFromVector(f)

    def _publish_tick(self, context):
        self._out.Eval(context)
        if self._status is not None:
            return self._status
        return EventStatus.Succeeded()
