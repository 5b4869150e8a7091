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

__all__ = ["connect", "names_bad_inputs", "raise_for_bad_inputs"]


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


def connect(builder, output_port, input_port) -> None:
    """``builder.Connect(output_port, input_port)``, refusing what Drake would end the
    interpreter for: an input port that is already connected (a controller added twice to one
    builder, or a second source for the plant's actuation) and vector ports of different
    sizes. Drake checks both with a DRAKE_DEMAND, which pydrake turns into SystemExit, an
    exception ``except Exception`` does not catch.

    Raises:
        WiringError: naming both ports and their systems.
    """
    from pydrake.systems.framework import PortDataType

    from drake_coop.errors import WiringError

    def name(port) -> str:
        return f"'{port.get_name()}' of '{port.get_system().get_name()}'"

    if builder.IsConnectedOrExported(input_port):
        raise WiringError(
            f"input port {name(input_port)} is already connected; cannot connect "
            f"{name(output_port)} to it (was the controller added to this builder twice?)"
        )
    vector = PortDataType.kVectorValued
    if (
        output_port.get_data_type() == vector
        and input_port.get_data_type() == vector
        and output_port.size() != input_port.size()
    ):
        raise WiringError(
            f"output port {name(output_port)} has size {output_port.size()}, input port "
            f"{name(input_port)} expects {input_port.size()}"
        )
    if output_port.get_data_type() != input_port.get_data_type():
        raise WiringError(
            f"output port {name(output_port)} and input port {name(input_port)} carry different "
            "kinds of values (vector / abstract)"
        )
    builder.Connect(output_port, input_port)
