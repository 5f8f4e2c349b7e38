"""Volume moments chunk by chunk on dask: out-of-core and distributed.

Moments are sums over voxels, so they reduce over chunks. Every chunk of a dask array goes through
:func:`invpose.moments._volume.block_index_moments` with its own index offset in the whole volume;
all chunks are measured in the same coordinates (voxel indices about the centre of the *whole*
volume), so combining them is a plain sum, with no re-centring and no approximation. The sum of the
small per-chunk arrays ``(N+1)^3`` is a dask tree reduction; the volume itself is never assembled.

Each chunk is contracted in float64 (converted piece by piece in cache, no chunk-sized copy), so the
chunked result is the float64 sum, independent of the chunking up to rounding (~1e-15 relative).
The in-memory path contracts float32 volumes in float32 (BLAS) for speed: the two then agree to the
float32 accuracy of the in-memory path (~1e-7), and the chunked one is the more accurate.

The same pass checks what :class:`~invpose.density.Volume` checks for in-memory arrays (a lazy
array cannot be checked when it is wrapped): NaN/inf, negative values (unless ``signed``), all zero,
from each piece's min and max taken while the piece is in cache for its product (one pass over memory).

Whatever dask scheduler is active is used (threads by default; a ``distributed.Client`` when one is
the default; ``dask.config.set(scheduler=...)``).
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np

from ..errors import InputError
from ._volume import checked_block_moments

__all__ = ["is_dask_array", "chunked_index_moments", "as_dask_volume"]

#: Default chunk size in bytes of :func:`as_dask_volume` (whole slabs of about 32 MiB).
CHUNK_BYTES = 32 << 20


def is_dask_array(data: Any) -> bool:
    """True for a dask collection (anything with a ``__dask_graph__``), without importing dask.

    Parameters
    ----------
    data : object
        Any array-like.

    Returns
    -------
    bool

    Examples
    --------
    >>> from invpose.moments.chunked import is_dask_array
    >>> is_dask_array(np.zeros((2, 2, 2)))
    False
    """
    return hasattr(data, "__dask_graph__")


def _block_summary(block: np.ndarray, block_info: Any = None, *, shape: tuple[int, int, int], order: int,
                   exact: bool, level: float | None = None, mask: Any = None) -> np.ndarray:
    """One chunk: its moments (flattened) and three checks ``(non-finite, minimum, non-zero)`` (the
    first and last are 0/1 flags: only their sums' being zero matters).

    One pass over the chunk (:func:`~invpose.moments._volume.checked_block_moments`): the raw values'
    range (inside the mask) is taken piece by piece while each piece is in cache for its product.

    Returns
    -------
    ndarray of shape (1, 1, 1, (order + 1)^3 + 3), float64
    """
    loc = block_info[0]["array-location"]
    offset = tuple(int(lo) for lo, _ in loc)
    b = np.asarray(block)
    n1 = order + 1
    if b.size == 0:
        return np.concatenate([np.zeros(n1**3), [0.0, np.inf, 0.0]]).reshape(1, 1, 1, -1)
    bm = None if mask is None else np.asarray(mask[tuple(slice(lo, hi) for lo, hi in loc)])
    m, rng = checked_block_moments(b, offset, shape, order, exact, level=level, mask=bm, value_range=True,
                                   work=np.float64)
    if rng.empty:  # no voxel inside the mask
        return np.concatenate([m.ravel(), [0.0, np.inf, 0.0]]).reshape(1, 1, 1, -1)
    nonfinite = 0.0 if (np.isfinite(rng.vmin) and np.isfinite(rng.vmax)) else 1.0
    if level is not None:  # the density max(v - level, 0) is non-negative: zero iff its sum is
        nonzero = float(m[0, 0, 0] > 0)
    else:
        nonzero = float(rng.vmin != 0 or rng.vmax != 0)
    vmin = rng.vmin if not nonfinite else 0.0
    return np.concatenate([m.ravel(), [nonfinite, vmin, nonzero]]).reshape(1, 1, 1, -1)


def chunked_index_moments(data: Any, order: int, exact: bool = False, *, signed: bool = False,
                          level: float | None = None, mask: Any = None) -> np.ndarray:
    """Index-space moments of a 3-D dask array, chunk by chunk (same result as the in-memory path).

    Parameters
    ----------
    data : dask.array.Array of shape (I, J, K)
        Any chunking; numeric or bool dtype.
    order : int
        Highest order N.
    exact : bool
        Integrate each voxel as a unit cube instead of sampling its centre.
    signed : bool
        Allow negative values.
    level : float, optional
        Background level: the density is ``max(v - level, 0)``.
    mask : array_like of bool, shape (I, J, K), optional
        Only voxels inside count.

    Returns
    -------
    ndarray of shape (N + 1,) * 3, float64
        ``m[p, q, r] = sum f u_0^p u_1^q u_2^r`` with ``u_a = i_a - (n_a - 1) / 2`` (centred voxel
        indices of the whole volume; see :mod:`invpose.moments._volume`); entries with
        ``p + q + r > N`` are as computed (the caller zeroes them).

    Raises
    ------
    InputError
        Not 3-D, non-numeric, NaN/inf, negative values (unless ``signed``), or all zero.

    Examples
    --------
    >>> import dask.array as da
    >>> from invpose.moments.chunked import chunked_index_moments
    >>> vol = np.zeros((4, 4, 4)); vol[3, 0, 0] = 2.0
    >>> m = chunked_index_moments(da.from_array(vol, chunks=2), 1)
    >>> float(m[0, 0, 0]), float(m[1, 0, 0])  # mass 2 at u_0 = 3 - 1.5
    (2.0, 3.0)
    """
    import dask
    import dask.array as da

    if getattr(data, "ndim", None) != 3:
        raise InputError(f"a volume must be a 3-D array, got shape {getattr(data, 'shape', None)}")
    dtype = np.dtype(data.dtype)
    if not (np.issubdtype(dtype, np.number) or dtype == np.dtype(bool)) or np.issubdtype(dtype, np.complexfloating):
        raise InputError(f"volume dtype {dtype} is not real numeric")
    shape = tuple(int(s) for s in data.shape)
    if 0 in shape:
        raise InputError("the volume is empty (zero voxels)")
    n1 = order + 1
    nb = data.numblocks
    fn = partial(_block_summary, shape=shape, order=order, exact=exact, level=level, mask=mask)
    per_block = da.map_blocks(
        fn, data, dtype=np.float64, new_axis=3,
        chunks=((1,) * nb[0], (1,) * nb[1], (1,) * nb[2], (n1**3 + 3,)),
        meta=np.empty((0, 0, 0, 0), dtype=np.float64),
    )
    sums = per_block[..., [*range(n1**3), n1**3, n1**3 + 2]].sum(axis=(0, 1, 2))
    vmin = per_block[..., n1**3 + 1].min()
    sums, vmin = dask.compute(sums, vmin)
    nonfinite, nonzero = sums[-2], sums[-1]
    if nonfinite > 0:
        raise InputError("the volume contains NaN or infinite values")
    if not signed and vmin < 0:
        raise InputError("the volume has negative values; pass --signed (signed=True) if that is intended")
    if nonzero == 0:
        raise InputError("the volume is empty (all voxels are zero)")
    return np.asarray(sums[: n1**3], dtype=np.float64).reshape(n1, n1, n1)


def as_dask_volume(data: Any, chunks: Any = None) -> Any:
    """Wrap an array-like volume (ndarray, memmap, h5py/zarr dataset) as a dask array.

    Parameters
    ----------
    data : array-like of shape (I, J, K)
        An ndarray, memmap, h5py or zarr dataset, or a dask array.
    chunks : dask chunk spec, optional
        Default: whole slabs along axis 0 of about :data:`CHUNK_BYTES`.

    Returns
    -------
    dask.array.Array of shape (I, J, K)

    Examples
    --------
    >>> from invpose.moments.chunked import as_dask_volume
    >>> as_dask_volume(np.zeros((8, 4, 4)), chunks=(2, 4, 4)).numblocks
    (4, 1, 1)
    """
    import dask.array as da

    if is_dask_array(data):
        return data if chunks is None else data.rechunk(chunks)
    shape = tuple(int(s) for s in data.shape)
    if chunks is None:
        plane = int(np.prod(shape[1:])) * np.dtype(data.dtype).itemsize
        chunks = (max(1, CHUNK_BYTES // max(plane, 1)), *shape[1:])
    return da.from_array(data, chunks=chunks, asarray=True)
