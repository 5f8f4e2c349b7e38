"""The threads of the point-set finish (:mod:`invpose.objects3d.icp`): how many small_gicp and the k-d tree
queries use, and the :class:`Pacer` that measures whether two pay on small clouds.

OpenMP's threads wait for each other at the end of every parallel region. On large clouds a region
lasts long enough for two threads to pay on any machine; on the 1000-point clouds of the candidate
search it lasts a fraction of a millisecond, and where other processes hold the cores one thread
waits a time slice for its partner (``docs/clouds.md``, "Threads"). So the choice for small clouds is
measured, in each call of :func:`invpose.align`, by the Pacer.
"""

from __future__ import annotations

import time
from contextvars import ContextVar
from typing import Any

from .._accel import worker_count

__all__ = ["PAYS", "THREADED", "THREADS", "Pacer", "threads"]

#: Threads of small_gicp and of the k-d tree queries on large clouds: the CPUs this process may run on,
#: at most 8. Measured on a quiet 2-core machine (the bunny, 9 cases of ``benchmarks/bench_clouds.py``):
#: ``align`` took a median of 0.29-0.34 s with two threads against 0.39-0.40 s with one (an earlier
#: measurement that found one thread faster was taken with three other jobs on the two cores).
THREADS = worker_count(8)
#: Clouds smaller than this run on one thread, unless a :class:`Pacer` measures that more pay.
THREADED = 5000
#: A :class:`Pacer` takes more threads where they take under this fraction of one thread's time.
PAYS = 0.8

#: What the :class:`Pacer` of the running block chose (None: no choice yet, or no block).
_PACED: ContextVar[int | None] = ContextVar("paced_threads", default=None)


def threads(n: int) -> int:
    """Threads for a cloud of ``n`` points: inside a :class:`Pacer`'s block, once it chose, what it
    measured to pay (one for every cloud where two threads did not pay on the small ones: other
    processes hold the cores); else :data:`THREADS`, one below :data:`THREADED` points."""
    paced = _PACED.get()
    if paced is None:
        return THREADS if n >= THREADED else 1
    return paced


class Pacer:
    """Threads for the small clouds (below :data:`THREADED` points) inside a ``with`` block, chosen by
    timing like calls: the first on one thread, the second on :data:`THREADS`, then whichever took less
    (more threads only where they take under :data:`PAYS` of one thread's time) for every small cloud's
    call of the block (:func:`threads`).

    Below :data:`THREADED` points a parallel region lasts a fraction of a millisecond, and OpenMP's
    threads wait for each other at its end: on an idle machine two threads take 0.39-0.66 of one thread's
    time for the first ICP steps of the candidates (1000 points, 24 pairs of the benchmark), but where
    other processes hold the cores a thread waits a time slice for its partner: beside one busy process
    0.4-35x, beside two mostly 6-49x, and some pairs took 4x as long as on one thread. The timing tells
    the two apart on the spot, in each call of :func:`invpose.align`. Where two threads do not pay, the
    block's large clouds run on one thread too (beside two busy processes: 7.2 s for 18 pairs against
    8.0 s with only the small clouds paced; the same on an idle machine).

    Examples
    --------
    >>> from invpose.objects3d._icp_threads import Pacer, threads
    >>> with Pacer() as pace:
    ...     pace.run(lambda n: n), threads(100)
    (1, 1)
    """

    def __init__(self) -> None:
        self._took: dict[int, float] = {}
        self._token: Any = None

    def __enter__(self) -> Pacer:
        self._token = _PACED.set(None)
        return self

    def __exit__(self, *exc: object) -> None:
        _PACED.reset(self._token)

    def threads(self) -> int:
        """The threads of the next timed call."""
        if THREADS == 1 or 1 not in self._took:
            return 1
        if THREADS not in self._took:
            return THREADS
        return THREADS if self._took[THREADS] < PAYS * self._took[1] else 1

    def run(self, f: Any) -> Any:
        """``f(threads)``, timed while the choice is open; once it is made, the block's small clouds take it."""
        n = self.threads()
        if n in self._took or THREADS == 1:
            return f(n)
        t0 = time.perf_counter()
        out = f(n)
        self._took[n] = time.perf_counter() - t0
        if len(self._took) == 2 and self._token is not None:  # inside the block: its clouds take the choice
            _PACED.set(self.threads())
        return out
