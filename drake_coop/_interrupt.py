"""SIGINT and SIGTERM as a status: :func:`interruptible` turns either signal into one
:class:`~drake_coop.errors.Interrupted` raised in the main thread.

Python raises a signal handler's exception at the next bytecode of the main thread. Inside a
simulation that may be in the middle of a compiled (numba) kernel called from a LeafSystem,
which then fails with "SystemError: ... returned a result with an exception set" instead of
the interruption. So within :func:`deferred` (the simulator loop) the handler only records the
signal, and the run monitor polls :func:`pending` after every step and ends the simulation
there; elsewhere (building, a sweep's driver waiting on its workers) it raises at once. Only
the first signal counts: a second one while the outputs are written is ignored, so the cleanup
(status file, temporary folder, Dask workers) is never cut short. The previous handlers are
restored on exit.
"""

from __future__ import annotations

import contextlib
import signal
import threading

from drake_coop.errors import Interrupted

__all__ = ["deferred", "interruptible", "pending"]

_SIGNALS = (signal.SIGINT, signal.SIGTERM)
#: the signal received while deferred (at most one), and the depth of :func:`deferred` blocks
_pending: list[int] = []
_defer = [0]


def _name(signum: int) -> str:
    try:
        return signal.Signals(signum).name
    except ValueError:
        return str(signum)


def pending() -> Interrupted | None:
    """The interruption received within :func:`deferred` blocks, if any (not cleared)."""
    if not _pending:
        return None
    signum = _pending[0]
    return Interrupted(f"interrupted by {_name(signum)}", signum=signum)


@contextlib.contextmanager
def deferred():
    """Within the block a SIGINT/SIGTERM under :func:`interruptible` is only recorded
    (:func:`pending`); the code in the block polls it."""
    _defer[0] += 1
    try:
        yield
    finally:
        _defer[0] -= 1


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
        if _defer[0] > 0:
            _pending.append(signum)
            return
        raise Interrupted(f"interrupted by {_name(signum)}", signum=signum)

    previous = {s: signal.signal(s, handler) for s in _SIGNALS}
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
        _pending.clear()
