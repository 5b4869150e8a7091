"""Controllers as units: one module per controller type, found by the registry.

* :mod:`~drake_coop.controllers.spec` — the :class:`ControllerSpec` interface and
  :class:`ControllerSetup` (what an added controller tells the runner and the analysis).
* :mod:`~drake_coop.controllers.registry` — ``controller.type`` → spec.
* ``joint_pd`` (baseline), ``object_impedance`` (Abdallah), ``distributed_impedance`` (Szewczyk).
"""

from drake_coop.controllers.spec import AddRequest, ControllerSetup, ControllerSpec

__all__ = ["AddRequest", "ControllerSetup", "ControllerSpec"]
