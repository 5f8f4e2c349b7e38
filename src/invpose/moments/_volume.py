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
contractions are done in float64. The Vandermonde matrices use coordinates scaled to [-1, 1]; the
scale is undone exactly per block (a diagonal factor), so summing blocks is in plain voxel units.
"""

from __future__ import annotations

from functools import lru_cache
from math import comb
from typing import Any

import numpy as np

#: elements per BLAS call: measured fastest for 256^3 float32 on the development machine (about 256 KB)
_BLOCK_ELEMENTS = 1 << 16
#: elements per slab when a volume is not one contiguous ndarray (bounds the extra memory)
_SLAB_ELEMENTS = 1 << 22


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
    if dtype == np.float32 or dtype == np.float16 or dtype == bool:
        return np.dtype(np.float32)
    if np.issubdtype(dtype, np.integer) and dtype.itemsize <= 2:
        return np.dtype(np.float32)
    return np.dtype(np.float64)


def block_index_moments(
    block: np.ndarray, offset: tuple[int, int, int], shape: tuple[int, int, int], order: int,
    exact: bool = False,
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

    Returns
    -------
    ndarray of shape (order + 1,) * 3, float64
        ``m[p, q, r] = sum (or integral) f u_0^p u_1^q u_2^r`` (all p, q, r <= order; entries with
        p + q + r > order are left as computed, the caller zeroes them).
    """
    block = np.asarray(block)
    if not block.flags.c_contiguous:
        if block.flags.f_contiguous:
            m = block_index_moments(block.T, offset[::-1], shape[::-1], order, exact)
            return m.transpose(2, 1, 0)
        block = np.ascontiguousarray(block)  # a strided view: one block-sized copy
    wd = _work_dtype(block.dtype)
    b0, b1, b2 = block.shape
    W = [axis_weights(offset[a], offset[a] + block.shape[a], shape[a], order, exact, float)
         for a in range(2)]
    Wz = axis_weights(offset[2], offset[2] + b2, shape[2], order, exact, wd)
    n1 = order + 1
    rows = max(1, _BLOCK_ELEMENTS // max(b2, 1))
    flat = block.reshape(b0 * b1, b2)
    g = np.empty((b0 * b1, n1), dtype=wd)
    for r0 in range(0, b0 * b1, rows):
        np.matmul(flat[r0 : r0 + rows].astype(wd, copy=False), Wz, out=g[r0 : r0 + rows])
    # small per-plane products (batched, below BLAS's threading threshold: steadier on a busy machine)
    h = np.matmul(W[1].T, g.astype(float, copy=False).reshape(b0, b1, n1))  # (i, q, r)
    m = np.tensordot(W[0], h, axes=(0, 0))  # (p, q, r)
    scale = [_half_width(n) ** np.arange(n1) for n in shape]
    return m * scale[0][:, None, None] * scale[1][None, :, None] * scale[2][None, None, :]


def volume_index_moments(data: Any, order: int, exact: bool = False, *, level: float | None = None,
                         mask: np.ndarray | None = None) -> np.ndarray:
    """Index-space moments (centred) of a whole volume.

    A C- or F-contiguous ndarray (or memmap) is one block (its last-axis contraction runs in chunks of
    rows, and the small second stage runs once). Anything else (a strided view, or any sliceable object
    with a 3-D ``shape``: h5py/zarr-like, dask) goes slab by slab along axis 0 through
    :func:`block_index_moments`, each slab made an ndarray with ``np.ascontiguousarray`` (the extra
    memory is at most one slab).

    ``level`` (a background level) and ``mask`` (bool, same shape) make the density
    ``max(data - level, 0) * mask``, formed slab by slab (one slab-sized temporary, no copy of the
    volume).
    """
    shape = tuple(int(s) for s in data.shape)
    weighted = level is not None or mask is not None
    if not weighted and isinstance(data, np.ndarray) and (data.flags.c_contiguous or data.flags.f_contiguous):
        return block_index_moments(data, (0, 0, 0), shape, order, exact)
    plane = shape[1] * shape[2]
    step = max(1, _SLAB_ELEMENTS // max(plane, 1))
    total = np.zeros((order + 1,) * 3)
    for i0 in range(0, shape[0], step):
        slab = np.ascontiguousarray(data[i0 : i0 + step])
        if weighted:
            slab = weighted_slab(slab, level, None if mask is None else mask[i0 : i0 + step])
        total += block_index_moments(slab, (i0, 0, 0), shape, order, exact)
    return total


def weighted_slab(slab: np.ndarray, level: float | None, mask: np.ndarray | None) -> np.ndarray:
    """``max(slab - level, 0)`` (if a level is given) times ``mask`` (if given), in the work dtype."""
    wd = _work_dtype(slab.dtype)
    out = slab.astype(wd, copy=True)
    if level is not None:
        out -= wd.type(level)
        np.maximum(out, 0, out=out)
    if mask is not None:
        out *= mask
    return out
