"""The optional accelerators of invpose's hot loops (extra ``[fast]``) and the threads they run on.

One place for the volume and mesh moment passes (:mod:`invpose.moments`) and the warps
(:mod:`invpose.imaging`): the numba kernels are found once each (None without numba; ``INVPOSE_NO_NUMBA=1``
forces the pure-numpy paths, which the tests compare), and the kernels that release the GIL run in
bands on one thread pool per caller.
"""

from __future__ import annotations

import importlib
import os
from concurrent.futures import ThreadPoolExecutor
from functools import cache
from typing import Any


@cache
def compiled(module: str, name: str) -> Any:
    """``module.name`` (a module of invpose that imports numba, e.g. ``"invpose.moments._volume_numba"``),
    or None without numba or with ``INVPOSE_NO_NUMBA=1``."""
    if os.environ.get("INVPOSE_NO_NUMBA", "") not in ("", "0"):
        return None
    try:
        return getattr(importlib.import_module(module), name)
    except ImportError:
        return None


def worker_count(cap: int | None = None) -> int:
    """The CPUs this process may run on (its affinity), at most ``cap``; at least 1."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        n = os.cpu_count() or 1
    return max(1, n if cap is None else min(cap, n))


@cache
def worker_pool(prefix: str, cap: int | None = None) -> ThreadPoolExecutor:
    """One pool of :func:`worker_count` ``(cap)`` threads per ``prefix`` (created on first use)."""
    return ThreadPoolExecutor(max_workers=worker_count(cap), thread_name_prefix=prefix)
