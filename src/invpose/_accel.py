"""The threads of invpose's hot loops and the one-shot rule of its compiled kernels (:mod:`invpose._kernels`).

The kernels that release the GIL run in bands on one thread pool per caller (:func:`worker_pool`);
:mod:`invpose._kernels` picks the compiled kernel or its numpy twin. A one-shot CLI process does
not start numba (~1.5 s) for a call that it would speed up by less (:func:`set_one_shot`).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from functools import cache
from typing import Any

import numpy as np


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


@cache
def _blas_controller() -> Any:
    """threadpoolctl's view of the BLAS libraries loaded (numpy's and scipy's OpenBLAS), made once: a
    :func:`threadpoolctl.threadpool_limits` call scans every loaded library again (1-4 ms a call,
    measured beside small_gicp and open3d), a limit through the controller costs 0.01 ms."""
    import scipy.linalg  # noqa: F401  (loads scipy's own OpenBLAS, to be seen by the controller)
    from threadpoolctl import ThreadpoolController

    return ThreadpoolController()


@contextmanager
def blas_threads(limit: int | None) -> Iterator[None]:
    """The BLAS libraries (OpenBLAS, MKL) on at most ``limit`` threads inside the block (None: as they are).

    The point-set path of :func:`invpose.align` runs on one BLAS thread: it interleaves numpy products
    (the moments' ``(25, n) @ (n, 5)`` is threaded by OpenBLAS) with small_gicp's OpenMP loops, and an
    OpenBLAS thread spins for about 0.1 s after each threaded product (its ``THREAD_TIMEOUT``), on a core
    the OpenMP threads need. Measured on the 2-core machine (bunny, rabbit and pial pairs of
    ``benchmarks/bench_clouds.py``): ``align`` took 158-206 ms a pair with numpy's two OpenBLAS threads
    and 104-148 ms with one, the products themselves no slower. The BLAS libraries are those loaded at
    the first call (numpy's and scipy's; one loaded later is left as it is), the limit is lifted on
    leaving the block.
    """
    if limit is None:
        yield
        return
    with _blas_controller().limit(limits=limit, user_api="blas"):
        yield


def column_bounds(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The smallest and largest value (d,) of each column of ``x`` (n, d), a column at a time.

    numpy's ``x.min(axis=0)`` on a C-ordered (20000, 3) array runs its inner loop over the 3 columns:
    0.47 ms against 0.02 ms for the three column reductions (numpy 2.4, this machine); the point-cloud
    path takes a dozen such reductions per :func:`invpose.align`.
    """
    cols = [x[:, j] for j in range(x.shape[1])]
    return np.array([c.min() for c in cols]), np.array([c.max() for c in cols])


def column_mean(x: np.ndarray) -> np.ndarray:
    """The mean (d,) of each column of ``x`` (n, d), a column at a time (:func:`column_bounds`: 0.22 ms for
    ``x.mean(axis=0)`` of (20000, 3) against 0.02 ms)."""
    return np.array([x[:, j].mean() for j in range(x.shape[1])])


def smallest_eigen(S: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The smallest eigenvalue (m,) and a unit eigenvector (m, 3) of each symmetric 3x3 matrix of ``S``
    (m, 3, 3), in closed form (the trigonometric solution of the characteristic cubic, then the largest
    cross product of two rows of ``S - l I``): the same to 1e-15 as :func:`numpy.linalg.eigh`, 2.5x faster."""
    d0, d1, d2, e01, e02, e12 = S[:, 0, 0], S[:, 1, 1], S[:, 2, 2], S[:, 0, 1], S[:, 0, 2], S[:, 1, 2]
    q = (d0 + d1 + d2) / 3
    p = np.sqrt(((d0 - q) ** 2 + (d1 - q) ** 2 + (d2 - q) ** 2 + 2 * (e01**2 + e02**2 + e12**2)) / 6)
    ps = np.where(p > 0, p, 1.0)
    b0, b1, b2, b01, b02, b12 = (d0 - q) / ps, (d1 - q) / ps, (d2 - q) / ps, e01 / ps, e02 / ps, e12 / ps
    det = b0 * (b1 * b2 - b12**2) - b01 * (b01 * b2 - b12 * b02) + b02 * (b01 * b12 - b1 * b02)
    low = q + 2 * p * np.cos(np.arccos(np.clip(det / 2, -1.0, 1.0)) / 3 + 2 * np.pi / 3)
    M = S - low[:, None, None] * np.eye(3)
    c = np.stack([np.cross(M[:, 0], M[:, 1]), np.cross(M[:, 0], M[:, 2]), np.cross(M[:, 1], M[:, 2])], axis=1)
    best = c[np.arange(len(c)), np.argmax(np.einsum("mci,mci->mc", c, c), axis=1)]
    size = np.linalg.norm(best, axis=1, keepdims=True)
    return low, np.where(size > 0, best / np.where(size > 0, size, 1.0), [0.0, 0.0, 1.0])


def neighbourhood_scatter(points: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """The scatter matrix (n, 3, 3) of each neighbourhood ``points[idx[i]]`` about its own mean, ``idx``
    (n, k): one coordinate at a time on (n, k) arrays. Gathering (n, k, 3) and ``matmul`` took 5x as long
    (19 against 4 ms for 20k neighbourhoods of 7 points here)."""
    cols = []
    for c in range(3):
        x = np.ascontiguousarray(points[:, c])[idx]
        cols.append(x - x.mean(axis=1, keepdims=True))
    S = np.empty((len(idx), 3, 3))
    for i in range(3):
        for j in range(i, 3):
            S[:, i, j] = S[:, j, i] = np.einsum("nk,nk->n", cols[i], cols[j])
    return S
