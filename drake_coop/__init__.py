"""drake_coop: cooperative manipulation control on Drake.

Layers (one direction only):

* :mod:`drake_coop.math` -- pure numpy implementations of the papers (no Drake import).
* :mod:`drake_coop.systems` -- thin Drake LeafSystems over the math layer.
* :mod:`drake_coop.plant`, :mod:`drake_coop.scenario`, :mod:`drake_coop.cli`, plots and Meshcat --
  builders that compose the layers.
"""

from drake_coop.errors import DrakeCoopError

__version__ = "0.1.0"

__all__ = ["DrakeCoopError", "__version__"]
