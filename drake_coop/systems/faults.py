"""Sensor faults: injection, detection and the safe reaction (float systems).

The runner places them between the grasp force sensor and the controller::

    sensor ─► FaultInjector ─► SensorValidator ─► controller ─► [SafeBrake] ─► plant
                 (faults:)       (non-finite, stale)               (hold policy)
    ForceConsistencyMonitor reads the validated forces and the arm state (bias, drift)

* :class:`FaultInjector` corrupts chosen components over a time window: ``bias`` (+value),
  ``noise`` (Gaussian, σ = ``sigma``, a seeded sequence sampled every ``noise_period_s``),
  ``nan``, ``inf``, ``stale`` (the component frozen at its value at ``start_s``), ``dropout``
  (0), ``spike`` (+value for one ``spike_duration_s``).
* :class:`SensorValidator` passes valid samples through unchanged and never lets a non-finite
  one reach the controller: on a non-finite sample, or one bit-identical to the previous tick's
  for ``stale_ticks`` ticks, it records a fault and, per policy, stops the run (``stop``: a
  :class:`~drake_coop.errors.SensorFault` naming the port, component and time) or holds the
  last valid value (``hold``) for up to ``hold_ticks`` ticks, then latches the brake mode.
* :class:`ForceConsistencyMonitor` checks the measured grasp forces against the object's
  dynamics (see its docstring): a bias shows as a residual that a noise-free, fault-free run
  does not have.
* :class:`SafeBrake` passes the controller's torque until the validator latches the brake, then
  applies gravity compensation and joint damping only (no force feedback), within the limits.
"""

from drake_coop._moved import moved_names

#: The old names of this module and the modules that hold them now.
_MOVED = {
    "FAULT_KINDS": "drake_coop.systems.fault_injector",
    "FAULT_SIGNALS": "drake_coop.systems.fault_injector",
    "FaultConfig": "drake_coop.systems.fault_injector",
    "FaultInjector": "drake_coop.systems.fault_injector",
    "SensorValidator": "drake_coop.systems.sensor_validator",
    "MODE_OK": "drake_coop.systems.sensor_validator",
    "MODE_HOLD": "drake_coop.systems.sensor_validator",
    "MODE_BRAKE": "drake_coop.systems.sensor_validator",
    "MODE_STOPPED": "drake_coop.systems.sensor_validator",
    "ForceConsistencyMonitor": "drake_coop.systems.consistency_monitor",
    "SafeBrake": "drake_coop.systems.safe_brake",
}

__all__: list[str] = []  # nothing new is imported from here


__getattr__ = moved_names(__name__, _MOVED)
