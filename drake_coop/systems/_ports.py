"""Naming bad input values: which port, which entry, at what time.

A control law that meets a non-finite number raises :class:`~drake_coop.errors.NonFiniteError`
naming its own internal quantity (``tau``, ``qdd_ns``, ...). The systems wrap their per-tick
calculations with :func:`names_bad_inputs`: on such an error they look at their input ports
first and, when an input is not finite, raise an error naming the system, the port, the entry
and the simulated time; otherwise they re-raise with the system's name and the time. Nothing is
checked on the normal path (no per-tick cost).
"""

from __future__ import annotations

import functools

import numpy as np

from drake_coop.errors import NonFiniteError

__all__ = ["names_bad_inputs", "raise_for_bad_inputs"]


def _time(context) -> float:
    t = context.get_time()
    return float(t.value()) if hasattr(t, "value") else float(t)


def raise_for_bad_inputs(system, context) -> None:
    """Raises NonFiniteError naming the first vector input port of ``system`` holding a
    non-finite entry in ``context`` (ports without a value are skipped); returns if none."""
    from pydrake.systems.framework import PortDataType

    for i in range(system.num_input_ports()):
        port = system.get_input_port(i)
        if port.get_data_type() != PortDataType.kVectorValued or not port.HasValue(context):
            continue
        value = np.asarray(port.Eval(context))
        if value.dtype == object:
            value = np.array([float(getattr(v, "value", lambda v=v: v)()) for v in value.ravel()])
        if value.dtype.kind != "f":
            continue
        bad = np.nonzero(~np.isfinite(value.ravel()))[0]
        if bad.size:
            k = int(bad[0])
            raise NonFiniteError(
                f"{system.get_name()}: input port '{port.get_name()}' entry {k} is "
                f"{value.ravel()[k]} at t = {_time(context):.4f} s (expected finite values)"
            )


def names_bad_inputs(method):
    """Decorates a system's ``(self, context, ...)`` calculation (see the module docstring)."""

    @functools.wraps(method)
    def wrapper(self, context, *args, **kwargs):
        try:
            return method(self, context, *args, **kwargs)
        except NonFiniteError as err:
            raise_for_bad_inputs(self, context)
            if str(err).startswith(self.get_name() + ":"):
                raise
            raise NonFiniteError(
                f"{self.get_name()}: {err} at t = {_time(context):.4f} s"
            ) from None

    return wrapper
