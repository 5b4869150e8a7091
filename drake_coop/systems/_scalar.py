"""Scalar-type helpers for drake_coop's templated LeafSystems (float and AutoDiffXd)."""

from __future__ import annotations

import weakref

from pydrake.autodiffutils import AutoDiffXd

from drake_coop.errors import ArgumentTypeError

_converted: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def plant_for_scalar(plant, T):
    """``plant`` converted to scalar type ``T`` (cached; ``plant`` itself when T is float).

    Systems that hold a model (a MultibodyPlant used for kinematics) call this in
    ``_construct`` so that ``System.ToAutoDiffXd()`` of a diagram gives them a model of the
    matching scalar type.
    """
    if T is float:
        return plant
    if T is not AutoDiffXd:
        raise ArgumentTypeError(f"T: expected float or AutoDiffXd, got {T}")
    try:
        return _converted[plant]
    except KeyError:
        converted = plant.ToAutoDiffXd()
        _converted[plant] = converted
        return converted
    except TypeError:  # plant not weak-referenceable: convert without caching
        return plant.ToAutoDiffXd()


def scalar_template(name: str, module_name: str):
    """``TemplateSystem.define(name, T_list=[float, AutoDiffXd])`` in module ``module_name``.

    Passing the module (``scope``) spares pydrake's ``inspect.stack()`` walk, which costs
    ~0.1 s per template at import (and so at every ``drake-coop`` start).
    """
    import sys

    from pydrake.systems.scalar_conversion import TemplateSystem

    return TemplateSystem.define(name, T_list=[float, AutoDiffXd], scope=sys.modules[module_name])
