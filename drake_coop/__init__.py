"""drake_coop: cooperative manipulation control on Drake.

Layers (one direction only):

* :mod:`drake_coop.math` -- pure numpy implementations of the papers (no Drake import).
* :mod:`drake_coop.systems` -- thin Drake LeafSystems over the math layer.
* :mod:`drake_coop.plant`, :mod:`drake_coop.scenario`, :mod:`drake_coop.cli`, plots and Meshcat --
  builders that compose the layers.
"""

from drake_coop.errors import DrakeCoopError

__version__ = "0.1.0"

__all__ = ["DrakeCoopError", "__version__", "live"]


def live(scenario, meshcat=None, **kwargs):
    """A live Meshcat session of ``scenario`` (a Scenario, a scenario file or a name in
    diagrams/): :func:`drake_coop.runner.live.live` (keyword arguments ``realtime_rate``,
    ``progress``); the notebook entry point of ``drake-coop live``."""
    from drake_coop.runner.live import live as _live

    return _live(scenario, meshcat, **kwargs)
