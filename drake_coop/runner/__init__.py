"""Builds a scenario's diagram, simulates it and writes its outputs (metrics, signals, plots,
replay).

``drake-coop run`` is a thin wrapper over :func:`run`. Controllers are added through their
:class:`~drake_coop.controllers.spec.ControllerSpec` (found by ``controller.type``).

Modules: :mod:`~drake_coop.runner.build` (the diagram), :mod:`~drake_coop.runner.simulate`
(integrator, simulation, signals), :mod:`~drake_coop.runner.report` (metrics, plots, run).
"""

from drake_coop.controllers.spec import ControllerSetup
from drake_coop.runner.build import Built, build
from drake_coop.runner.report import metrics, run, write_plots
from drake_coop.runner.simulate import configure_integrator, make_simulator, signals, simulate

__all__ = [
    "Built",
    "ControllerSetup",
    "build",
    "configure_integrator",
    "make_simulator",
    "metrics",
    "run",
    "signals",
    "simulate",
    "write_plots",
]
