"""The optional accelerators of invpose's hot loops (extra ``[fast]``) and the threads they run on.

One place for the volume and mesh moment passes (:mod:`invpose.moments`) and the warps
(:mod:`invpose.imaging`): the numba kernels are found once each (None without numba; ``INVPOSE_NO_NUMBA=1``
forces the pure-numpy paths, which the tests compare), and the kernels that release the GIL run in
bands on one thread pool per caller. A one-shot CLI process does not start numba (~1.5 s) for a call
that it would speed up by less (:func:`set_one_shot`).
"""

from __future__ import annotations

import importlib
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from functools import cache
from typing import Any


#: Seconds numba costs a process on its first use: its import (~0.5 s) and its code generator's set-up
#: when the first cached kernel loads (~0.8-1.0 s), measured on the 2-core development machine.
START_UP_S = 1.5

_ONE_SHOT = {"on": False}


def set_one_shot(on: bool = True) -> bool:
    """Mark this process as one-shot (the CLI's single-object commands; ``invpose batch`` and the Python
    API are not): while numba is not imported yet, :func:`compiled` then hands out a kernel only for a
    call whose saving is worth numba's start-up (:data:`START_UP_S`). Once numba is imported (a large call
    started it), every call uses the kernels. Returns the previous setting."""
    previous, _ONE_SHOT["on"] = _ONE_SHOT["on"], bool(on)
    return previous


def compiled(module: str, name: str, saving_s: float = float("inf")) -> Any:
    """``module.name`` (a module of invpose that imports numba, e.g. ``"invpose.moments._volume_numba"``),
    or None without numba or with ``INVPOSE_NO_NUMBA=1``; also None in a one-shot process
    (:func:`set_one_shot`) when numba is not imported yet and ``saving_s`` (the caller's estimate of what
    the kernel saves on this call, seconds) is below :data:`START_UP_S`."""
    if _ONE_SHOT["on"] and saving_s < START_UP_S and "numba" not in sys.modules:
        return None
    return _kernel(module, name)


@cache
def _kernel(module: str, name: str) -> Any:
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
