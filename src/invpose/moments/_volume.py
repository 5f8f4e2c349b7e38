"""Index-space moments of voxel volumes, block by block (private helper of ``geometric``).

Coordinates here are voxel indices relative to the *centre of the whole volume*,
``u_a = i_a - (n_a - 1) / 2`` (conditioning: the largest |u| is half the size, not the size), and each
voxel has unit volume. :func:`block_index_moments` returns the moments of one block (any 3-D sub-array
with its index offset in the whole volume); blocks are summable, so a later out-of-core path (dask
chunks) can call it chunk by chunk and add the results. ``geometric`` maps the sum to world
coordinates through the affine exactly.

The contraction is separable (as ``skimage.measure.moments``): the last axis is contracted with a
Vandermonde matrix by BLAS matrix products over chunks of about 64 K voxels, in the block's own
floating type (float32 stays float32: no float64 copy of the volume), and the two remaining, small,
contractions are done in float64 (with numba installed, a compiled kernel does the first two
contractions row by row and the value checks in the same read: :mod:`._volume_numba`). The
Vandermonde matrices use coordinates scaled to [-1, 1]; the scale is undone exactly per block (a
diagonal factor), so summing blocks is in plain voxel units.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import lru_cache
from math import comb
from typing import Any

import numpy as np

from .. import _kernels
from .._accel import worker_count, worker_pool

#: elements per BLAS call: measured fastest for 256^3 float32 on the development machine (about 256 KB)
_BLOCK_ELEMENTS = 1 << 16
#: blocks from this many elements are contracted by one thread per core (runs of rows)
_THREADED_ELEMENTS = 1 << 21
#: elements per slab when a volume is not one contiguous ndarray (bounds the extra memory)
_SLAB_ELEMENTS = 1 << 22
#: dtypes the numba kernel contracts as they are (one compilation each; bool is viewed as uint8)
_KERNEL_DTYPES = frozenset(np.dtype(t) for t in (np.float32, np.float64, np.uint8, np.uint16, np.int16, bool))


#: Most threads a moment pass uses.
_MAX_THREADS = 8


def _pool() -> ThreadPoolExecutor:
    return worker_pool("invpose-moments", _MAX_THREADS)


def _threads() -> int:
    return worker_count(_MAX_THREADS)


def _half_width(n: int) -> float:
    return max((n - 1) / 2.0, 1.0)


def axis_weights(start: int, stop: int, n: int, order: int, exact: bool, dtype: Any) -> np.ndarray:
    """Per-axis weights ``W[i, p]`` for voxel indices ``start..stop-1`` of an axis of length ``n``.

    With ``s = u / h`` (``u`` the centred index, ``h`` = :func:`_half_width`): centre sampling gives
    ``W = s^p``; ``exact`` gives the mean of ``t^p`` over the voxel ``t in [s - 1/(2h), s + 1/(2h)]``,
    ``sum_{k even <= p} C(p, k) s^(p-k) (1/(2h))^k / (k + 1)`` (a sum of same-sign terms: no
    cancellation, unlike ``((s+d)^(p+1) - (s-d)^(p+1)) / (2d(p+1))``).

    Returns
    -------
    ndarray of shape (stop - start, order + 1), of ``dtype`` (read-only: a view of a cached array)
    """
    return _full_axis_weights(n, order, exact, np.dtype(dtype))[start:stop]


@lru_cache(maxsize=64)
def _full_axis_weights(n: int, order: int, exact: bool, dtype: np.dtype) -> np.ndarray:
    h = _half_width(n)
    s = (np.arange(n, dtype=float) - (n - 1) / 2.0) / h
    V = s[:, None] ** np.arange(order + 1)
    if exact:
        d = 0.5 / h
        E = np.zeros_like(V)
        for p in range(order + 1):
            for k in range(0, p + 1, 2):
                E[:, p] += comb(p, k) * d**k / (k + 1) * V[:, p - k]
        V = E
    V = V.astype(dtype, copy=False)
    V.setflags(write=False)
    return V


def _work_dtype(dtype: np.dtype) -> np.dtype:
    """float32 for float32 and exactly representable small types, float64 otherwise."""
    if dtype in (np.dtype(np.float32), np.dtype(np.float16), np.dtype(bool)):
        return np.dtype(np.float32)
    if np.issubdtype(dtype, np.integer) and dtype.itemsize <= 2:
        return np.dtype(np.float32)
    return np.dtype(np.float64)


@dataclass(frozen=True)
class ValueRange:
    """What the moment pass saw of the raw values: bounds ``vmin <= min``, ``vmax >= max``, exact where
    the value checks look (NaN if any value is NaN; ``vmin < 0`` iff a value is negative; both 0 iff
    all values are 0).

    The BLAS path finds the exact min and max chunk by chunk while each chunk is in cache; the numba
    kernel gives ``(0, sum)`` for a volume with no sign bit set and finite sums, and re-reads a block
    for its exact min and max otherwise (no pass of its own for the common, valid volume).
    """

    vmin: float
    vmax: float

    @property
    def empty(self) -> bool:
        """No voxel was seen (a block wholly outside its mask)."""
        return bool(self.vmin > self.vmax)

    def merge(self, other: ValueRange) -> ValueRange:
        return ValueRange(_nanmin(self.vmin, other.vmin), _nanmax(self.vmax, other.vmax))


def _nanmin(a: float, b: float) -> float:
    return float(np.minimum(a, b))  # NaN propagates (Python's min would not)


def _nanmax(a: float, b: float) -> float:
    return float(np.maximum(a, b))


EMPTY_RANGE = ValueRange(np.inf, -np.inf)


def block_index_moments(
    block: np.ndarray, offset: tuple[int, int, int], shape: tuple[int, int, int], order: int,
    exact: bool = False, *, level: float | None = None, mask: np.ndarray | None = None,
) -> np.ndarray:
    """Moments of one block of a volume, in centred voxel-index coordinates of the whole volume.

    Parameters
    ----------
    block : ndarray of shape (b0, b1, b2)
        Voxel values (any numeric or bool dtype; float32 is contracted in float32 by BLAS, the
        partial sums accumulated in float64).
    offset : tuple of 3 int
        Index of ``block[0, 0, 0]`` in the whole volume.
    shape : tuple of 3 int
        Shape of the whole volume (fixes the centre and the scale).
    order : int
    exact : bool
        Integrate each voxel as a unit cube of constant density instead of sampling its centre.
    level : float, optional
        Background level: the density is ``max(block - level, 0)``, formed chunk by chunk in cache.
    mask : ndarray of bool, shape (b0, b1, b2), optional
        Voxels outside have density 0 (whatever their value, NaN included).

    Returns
    -------
    ndarray of shape (order + 1,) * 3, float64
        ``m[p, q, r] = sum (or integral) f u_0^p u_1^q u_2^r`` (all p, q, r <= order; entries with
        p + q + r > order are left as computed, the caller zeroes them).
    """
    return checked_block_moments(block, offset, shape, order, exact, level=level, mask=mask)[0]


def checked_block_moments(
    block: np.ndarray, offset: tuple[int, int, int], shape: tuple[int, int, int], order: int,
    exact: bool = False, *, level: float | None = None, mask: np.ndarray | None = None,
    value_range: bool = False, work: Any = None,
) -> tuple[np.ndarray, ValueRange]:
    """:func:`block_index_moments` and, with ``value_range``, the block's raw value range (in the mask).

    One pass over the block. With numba (extra ``[fast]``; with a level but not with a mask, nor for dtypes
    outside :data:`_KERNEL_DTYPES`), the kernel of :mod:`._volume_numba` contracts axes 2 and 1 row
    by row and gathers the sign bits for the checks. Otherwise (the pure-numpy path, or
    ``INVPOSE_NO_NUMBA=1``) each chunk of about :data:`_BLOCK_ELEMENTS` voxels is reduced (min,
    max) and weighted (level, mask, conversion to the work type) while it is in cache, then
    contracted by one BLAS product. ``work`` forces the work dtype (the dask path contracts in float64).

    Returns
    -------
    moments : ndarray of shape (order + 1,) * 3, float64
    range : ValueRange
        :data:`EMPTY_RANGE` unless ``value_range``.
    """
    block = np.asarray(block)
    if not block.flags.c_contiguous:
        if block.flags.f_contiguous and mask is None:
            m, rng = checked_block_moments(block.T, offset[::-1], shape[::-1], order, exact, level=level,
                                           value_range=value_range, work=work)
            return m.transpose(2, 1, 0), rng
        block = np.ascontiguousarray(block)  # a strided view: one block-sized copy
    wd = np.dtype(work) if work is not None else _work_dtype(block.dtype)
    b0, b1, b2 = block.shape
    W = [axis_weights(offset[a], offset[a] + block.shape[a], shape[a], order, exact, float)
         for a in range(2)]
    Wz = axis_weights(offset[2], offset[2] + b2, shape[2], order, exact, wd)
    n1 = order + 1
    # the kernel's checks read raw sign bits and the row sums of the density: with a level, the raw range
    # it cannot give is left to the numpy path
    use_kernel = mask is None and block.dtype in _KERNEL_DTYPES and not (value_range and level is not None)
    kernel = _compiled_kernel(block.size) if use_kernel else None
    if kernel is not None and block.size:
        h, lo, hi = _kernel_planes(kernel, block, Wz, W[1], value_range, level)
        m = _last_stage(W[0], h[:, :n1, :n1], shape)
    else:
        g, lo, hi = _blas_rows(block, Wz, wd, level, mask, value_range)
        m = _second_stage(g, W, shape, (b0, b1, n1))
    return m, (ValueRange(lo, hi) if value_range else EMPTY_RANGE)


#: What the row kernel saves over the numpy path, seconds per voxel (about 25 ms on a 256^3 float32
#: volume, 1.5 ns a voxel, up to twice that where the numpy path also reads the values for its checks).
KERNEL_SAVING_S = 3e-9


def _compiled_kernel(voxels: float = float("inf")) -> Any:
    """The numba row kernel (:mod:`._volume_numba`), or None without numba or with ``INVPOSE_NO_NUMBA=1``
    (or in a one-shot process, for a block too small to pay for numba's start-up: ``_kernels.kernel``)."""
    return _kernels.kernel("volume", "rows_moments", KERNEL_SAVING_S * voxels)


def _row_parts(nrows: int, size: int, rows: int = 1) -> list[tuple[int, int]]:
    """Contiguous runs of rows, one per thread for large blocks (multiples of ``rows``)."""
    nt = _threads() if size >= _THREADED_ELEMENTS else 1
    edges = [round(k * nrows / nt / rows) * rows for k in range(nt)] + [nrows]
    return list(zip(edges[:-1], edges[1:]))


def _run_parts(fn: Any, parts: list[tuple[int, int]]) -> list[Any]:
    return [fn(*parts[0])] if len(parts) == 1 else list(_pool().map(lambda e: fn(*e), parts))


def _kernel_planes(kernel: Any, block: np.ndarray, Wz: np.ndarray, W1: np.ndarray,
                   value_range: bool, level: float | None = None) -> tuple[np.ndarray, float, float]:
    """The axis-2 and axis-1 contractions by the numba kernel; the value bounds from its row sums and
    sign bits.

    Returns ``h`` of shape (b0, m, m), float64 (``h[i, q, r]``, m >= order + 1: zero padding), and
    (lo, hi): bounds of the values, exact where the checks look (:class:`ValueRange`).
    """
    b0, b1, b2 = block.shape
    flat = (block.view(np.uint8) if block.dtype == bool else block).reshape(b0 * b1, b2)
    n1 = Wz.shape[1]
    m = -(-n1 // 4) * 4
    wT = np.zeros((m, b2), dtype=Wz.dtype)
    wT[:n1] = Wz.T
    w1 = np.zeros((b1, m))
    w1[:, :n1] = W1
    bits = flat.view(f"i{flat.dtype.itemsize}")  # the same memory: its sign bits
    check = value_range and flat.dtype.kind in "fi"
    h = np.empty((b0, m, m))
    if level is None:
        ors = _run_parts(lambda r0, r1: kernel(flat, bits, check, wT, w1, h, r0, r1),
                         _row_parts(b0 * b1, block.size, b1))
    else:  # the background model: max(f - level, 0), level in the weights' type as _weighted does
        leveled = _kernels.kernel("volume", "rows_moments_level")  # numba is running
        lev = Wz.dtype.type(level)
        ors = _run_parts(lambda r0, r1: leveled(flat, lev, wT, w1, h, r0, r1), _row_parts(b0 * b1, block.size, b1))
    if not value_range:
        return h, np.inf, -np.inf
    total = float(h[:, 0, 0].sum())  # the weights of order 0 are 1
    if not np.isfinite(total) or min(ors) < 0:  # NaN/inf, or a sign bit: the exact range (a second read)
        return h, float(block.min()), float(block.max())
    return h, 0.0, total  # no value below 0; all zero iff the sum is 0


def _blas_rows(block: np.ndarray, Wz: np.ndarray, wd: np.dtype, level: float | None, mask: np.ndarray | None,
               value_range: bool) -> tuple[np.ndarray, float, float]:
    """The last-axis contraction by BLAS, chunk by chunk, with each chunk's min/max (pure numpy path)."""
    b0, b1, b2 = block.shape
    n1 = Wz.shape[1]
    rows = max(1, _BLOCK_ELEMENTS // max(b2, 1))
    flat = block.reshape(b0 * b1, b2)
    fmask = None if mask is None else np.ascontiguousarray(mask, dtype=bool).reshape(b0 * b1, b2)
    g = np.empty((b0 * b1, n1), dtype=wd)

    def rows_pass(start: int, stop: int) -> tuple[float, float]:
        lo, hi = np.inf, -np.inf
        for r0 in range(start, stop, rows):
            r1 = min(r0 + rows, stop)
            chunk = flat[r0:r1]
            if value_range:  # the chunk is in cache now: its range costs no memory traffic
                vals = chunk if fmask is None else chunk[fmask[r0:r1]]
                if vals.size:
                    lo, hi = np.minimum(lo, vals.min()), np.maximum(hi, vals.max())
            chunk = _weighted(chunk, wd, level, None if fmask is None else fmask[r0:r1])
            with np.errstate(invalid="ignore", over="ignore"):  # NaN/inf are reported by the range
                np.matmul(chunk, Wz, out=g[r0:r1])
        return lo, hi

    # contiguous runs of rows, one per thread (numpy releases the GIL in reductions and matmul)
    found = _run_parts(rows_pass, _row_parts(b0 * b1, block.size, rows))
    lo, hi = min(f[0] for f in found), max(f[1] for f in found)
    if any(np.isnan(f[0]) or np.isnan(f[1]) for f in found):
        lo = hi = np.nan
    return g, float(lo), float(hi)


def _second_stage(g: np.ndarray, W: list[np.ndarray], shape: tuple[int, ...], dims: tuple[int, int, int]) -> np.ndarray:
    """The two small contractions (axes 1 and 0) of ``g`` (b0 * b1, n1) and the undoing of the scale."""
    b0, b1, n1 = dims
    # small per-plane products (batched, below BLAS's threading threshold: steadier on a busy machine)
    with np.errstate(invalid="ignore", over="ignore"):
        h = np.matmul(W[1].T, g.astype(float, copy=False).reshape(b0, b1, n1))  # (i, q, r)
        m = np.tensordot(W[0], h, axes=(0, 0))  # (p, q, r)
    return _unscale(m, shape)


def _last_stage(W0: np.ndarray, h: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """The axis-0 contraction of ``h`` (b0, n1, n1) by the weights ``W0`` (b0, n1), and the scale undone."""
    with np.errstate(invalid="ignore", over="ignore"):
        m = np.tensordot(W0, h, axes=(0, 0))  # (p, q, r)
    return _unscale(m, shape)


def _unscale(m: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """Undo the [-1, 1] scaling of the weights: ``m[p, q, r] * h0^p h1^q h2^r``."""
    n1 = m.shape[0]
    scale = [_half_width(n) ** np.arange(n1) for n in shape]
    return m * scale[0][:, None, None] * scale[1][None, :, None] * scale[2][None, None, :]


def _weighted(chunk: np.ndarray, wd: np.dtype, level: float | None, mask: np.ndarray | None) -> np.ndarray:
    """``max(chunk - level, 0)`` (if a level is given), zero outside ``mask`` (if given), in ``wd``."""
    if level is None and mask is None:
        return chunk.astype(wd, copy=False)
    out = chunk.astype(wd, copy=True)
    if level is not None:
        out -= wd.type(level)
        np.maximum(out, 0, out=out)
    if mask is not None:
        out[~mask] = 0  # not a product: NaN outside the mask stays outside
    return out


def volume_index_moments(data: Any, order: int, exact: bool = False, *, level: float | None = None,
                         mask: np.ndarray | None = None, value_range: bool = False):
    """Index-space moments (centred) of a whole volume, in one pass over its memory.

    A C- or F-contiguous ndarray (or memmap) is one block (its last-axis contraction runs in chunks of
    rows, and the small second stage runs once). Anything else (a strided view, or any sliceable object
    with a 3-D ``shape``: h5py/zarr-like, dask) goes slab by slab along axis 0 through
    :func:`checked_block_moments`, each slab made an ndarray with ``np.ascontiguousarray`` (the extra
    memory is at most one slab).

    ``level`` (a background level) and ``mask`` (bool, same shape) make the density
    ``max(data - level, 0) * mask``, formed chunk by chunk in cache (no copy of the volume).

    Returns
    -------
    ndarray of shape (order + 1,) * 3, float64
        The moments; with ``value_range`` also the :class:`ValueRange` of the raw values (inside the
        mask), found in the same pass.
    """
    shape = tuple(int(s) for s in data.shape)
    contiguous = isinstance(data, np.ndarray) and (data.flags.c_contiguous or data.flags.f_contiguous)
    if contiguous and (mask is None or data.flags.c_contiguous):
        m, rng = checked_block_moments(data, (0, 0, 0), shape, order, exact, level=level, mask=mask,
                                       value_range=value_range)
        return (m, rng) if value_range else m
    plane = shape[1] * shape[2]
    step = max(1, _SLAB_ELEMENTS // max(plane, 1))
    total = np.zeros((order + 1,) * 3)
    rng = EMPTY_RANGE
    for i0 in range(0, shape[0], step):
        slab = np.ascontiguousarray(data[i0 : i0 + step])
        sm = None if mask is None else mask[i0 : i0 + step]
        m, r = checked_block_moments(slab, (i0, 0, 0), shape, order, exact, level=level, mask=sm,
                                     value_range=value_range)
        total += m
        rng = rng.merge(r)
    return (total, rng) if value_range else total


def weighted_slab(slab: np.ndarray, level: float | None, mask: np.ndarray | None) -> np.ndarray:
    """``max(slab - level, 0)`` (if a level is given), zero outside ``mask`` (if given), in the work dtype."""
    return _weighted(np.asarray(slab), _work_dtype(np.asarray(slab).dtype), level, mask)
