"""The threads of invpose's hot loops and the one-shot rule of its compiled kernels (:mod:`invpose._kernels`).

The kernels that release the GIL run in bands on one thread pool per caller (:func:`worker_pool`);
:mod:`invpose._kernels` picks the compiled kernel or its numpy twin. A one-shot CLI process does
not start numba (~1.5 s) for a call that it would speed up by less (:func:`set_one_shot`).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from functools import cache


#: Seconds numba costs a process on its first use: its import (~0.5 s) and its code generator's set-up
#: when the first cached kernel loads (~0.8-1.0 s), measured on the 2-core development machine.
START_UP_S = 1.5

_ONE_SHOT = {"on": False}


def set_one_shot(on: bool = True) -> bool:
    """Mark this process as one-shot (the CLI's single-object commands; ``invpose batch`` and the Python
    API are not): while numba is not imported yet, :func:`invpose._kernels.kernel` then hands out a
    kernel only for a call whose saving is worth numba's start-up (:data:`START_UP_S`). Once numba is
    imported (a large call started it), every call uses the kernels. Returns the previous setting."""
    previous, _ONE_SHOT["on"] = _ONE_SHOT["on"], bool(on)
    return previous


def one_shot() -> bool:
    """Whether this process is marked one-shot (:func:`set_one_shot`)."""
    return _ONE_SHOT["on"]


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
