"""The compiler of the float fast path: numba's ``njit`` with an on-disk cache.

Kernels in :mod:`drake_coop.math.fast` are plain Python functions on float64 arrays decorated
with :func:`kernel`. numba compiles them on first use and caches the machine code (``cache=True``:
next to the module in ``__pycache__`` when that is writable, else in numba's per-user cache
folder, ``NUMBA_CACHE_DIR`` if set), so later processes load it in well under a second.

The fast path is optional: :func:`available` is False when numba cannot be imported or when the
environment sets ``DRAKE_COOP_FAST=0``; the systems then use the numpy reference laws.
"""

from __future__ import annotations

import functools
import importlib.util
import os
import time

__all__ = ["available", "cache_report", "kernel", "warm_up"]


@functools.cache
def available() -> bool:
    """True when compiled kernels are used: numba is installed and ``DRAKE_COOP_FAST`` is not 0.

    Checked without importing numba (its import costs ~0.5 s; only the fast systems pay it).
    """
    if os.environ.get("DRAKE_COOP_FAST", "1").lower() in ("0", "false", "no"):
        return False
    return importlib.util.find_spec("numba") is not None


_DISPATCHERS: list = []


def kernel(fn):
    """``numba.njit(cache=True)`` when the fast path is available, else the plain function."""
    if not available():
        return fn
    import numba

    dispatcher = numba.njit(cache=True, nogil=True)(fn)
    _DISPATCHERS.append(dispatcher)
    return dispatcher


#: Seconds spent compiling or loading kernels in this process, by kernel name.
LOAD_TIMES: dict[str, float] = {}


def warm_up(name: str, fn, *args) -> float:
    """Calls ``fn(*args)`` once (compiling or loading it from the cache); records the time [s]."""
    t0 = time.perf_counter()
    fn(*args)
    dt = time.perf_counter() - t0
    LOAD_TIMES[name] = LOAD_TIMES.get(name, 0.0) + dt
    return dt


def cache_report() -> dict:
    """Kernels compiled in this process (cache misses), loaded from the cache (hits), the seconds
    spent on it (:data:`LOAD_TIMES`) and where the cache is."""
    misses = sum(sum(d.stats.cache_misses.values()) for d in _DISPATCHERS)
    hits = sum(sum(d.stats.cache_hits.values()) for d in _DISPATCHERS)
    path = _DISPATCHERS[0].stats.cache_path if _DISPATCHERS else None
    return {
        "enabled": available(),
        "compiled_kernels": int(misses),
        "cached_kernels": int(hits),
        "compile_or_load_s": float(sum(LOAD_TIMES.values())),
        "cache_path": path,
    }
