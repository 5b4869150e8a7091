"""SIGINT and SIGTERM as a status: :func:`interruptible` turns either signal into one
:class:`~drake_coop.errors.Interrupted` raised in the main thread.

Python raises a signal handler's exception at the next bytecode of the main thread; inside
``Simulator.AdvanceTo`` that is the next Python callback (a LeafSystem, the run monitor), and
pybind11 carries it back out through Drake's C++ as the same exception. Only the first signal
raises: a second one while the run writes its outputs is ignored, so the cleanup (status file,
temporary folder, Dask workers) is never cut short. The previous handlers are restored on exit.
"""

from __future__ import annotations

import contextlib
import signal
import threading

from drake_coop.errors import Interrupted

__all__ = ["interruptible"]

_NAMES = {signal.SIGINT: "SIGINT", signal.SIGTERM: "SIGTERM"}


@contextlib.contextmanager
def interruptible():
    """Within the block, SIGINT and SIGTERM raise :class:`Interrupted` once (see the module
    docstring). Outside the main thread it does nothing (Python delivers signals there only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    fired = []

    def handler(signum, frame):
        if fired:
            return
        fired.append(signum)
        raise Interrupted(f"interrupted by {_NAMES.get(signum, signum)}", signum=signum)

    previous = {s: signal.signal(s, handler) for s in _NAMES}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
