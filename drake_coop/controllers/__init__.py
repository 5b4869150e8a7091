"""Controllers as units: one module per controller type, found by the registry.

* :mod:`~drake_coop.controllers.spec` — the :class:`ControllerSpec` interface and
  :class:`ControllerSetup` (what an added controller tells the runner and the analysis).
* :mod:`~drake_coop.controllers.registry` — ``controller.type`` → spec.
* one module per type: ``joint_pd`` (the joint-space baseline), ``object_impedance``
  (Abdallah), ``finger_impedance`` (Abdallah's object impedance on frictional finger contacts),
  ``distributed_impedance`` (Szewczyk, planar) and ``distributed_impedance_3d`` (Szewczyk in
  3-D, the humanoid hands). Each holds its ``SPEC``; the config dataclass is in the module, or
  in ``systems/<type>_config.py`` where the LeafSystems need it too (object_impedance,
  distributed_impedance, distributed_impedance_3d).
"""

from drake_coop.controllers.spec import AddRequest, ControllerSetup, ControllerSpec

__all__ = ["AddRequest", "ControllerSetup", "ControllerSpec"]
