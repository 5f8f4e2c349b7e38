"""Lazy volume readers (private helper of :mod:`invpose.io`): files read slab by slab through dask.

Each chunk is one contiguous byte range of the file read into ordinary memory (``np.fromfile``,
nibabel's array proxy without a memory map, or a range of TIFF pages), so nothing stays mapped and
the resident memory stays at a few chunks. See ``docs/scale.md``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


class SlabFile:
    """A read-only array-like over a volume file, read by whole slabs along its slowest ``axis``.

    What :func:`dask.array.from_array` needs (``shape``, ``dtype``, ``ndim``, ``__getitem__``); each
    read is one contiguous range of the file (``np.fromfile``, or tifffile for TIFF pages) into
    ordinary memory, so nothing stays mapped. Picklable (a path and numbers): workers of a
    ``dask.distributed`` cluster read their own chunks.
    """

    def __init__(self, path: Path, kind: str, shape: tuple[int, int, int], dtype: np.dtype, axis: int,
                 offset: int = 0) -> None:
        self.path, self.kind, self.shape, self.dtype = str(path), kind, shape, np.dtype(dtype)
        self.axis, self.offset, self.ndim = axis, offset, 3

    def _read(self, start: int, stop: int) -> np.ndarray:
        n = stop - start
        if self.kind == "nifti":  # nibabel reads the byte range of the slabs and applies the scaling
            import nibabel

            proxy = nibabel.load(self.path, mmap=False).dataobj
            return np.asarray(proxy[:, :, start:stop], dtype=self.dtype).reshape(*self.shape[:2], n)
        if self.kind == "tiff":
            import tifffile

            pages = tifffile.imread(self.path, key=range(start, stop)) if n else np.empty((0, *self.shape[1:]))
            return np.asarray(pages, dtype=self.dtype).reshape(n, *self.shape[1:])
        if self.axis == 0:  # C order: rows of axis 0 are contiguous
            plane = self.shape[1] * self.shape[2]
            flat = np.fromfile(self.path, self.dtype, n * plane, offset=self.offset + start * plane * self.dtype.itemsize)
            return flat.reshape(n, *self.shape[1:])
        plane = self.shape[0] * self.shape[1]  # Fortran order: slabs of axis 2 are contiguous
        flat = np.fromfile(self.path, self.dtype, n * plane, offset=self.offset + start * plane * self.dtype.itemsize)
        return flat.reshape(n, self.shape[1], self.shape[0]).T

    def __getitem__(self, key: Any) -> np.ndarray:
        key = key if isinstance(key, tuple) else (key,)
        key = tuple(key) + (slice(None),) * (3 - len(key))
        if not all(isinstance(k, slice) for k in key):
            raise TypeError("only slices are supported")
        start, stop, step = key[self.axis].indices(self.shape[self.axis])
        block = self._read(start, max(start, stop))
        sub = list(key)
        sub[self.axis] = slice(None, None, step)
        return block[tuple(sub)]


def lazy_array(source: Any, shape: tuple[int, ...], dtype: np.dtype, axis: int, name: str, chunk_bytes: int) -> Any:
    """A dask array over ``source`` (a :class:`SlabFile`) in whole slabs of about ``chunk_bytes`` along ``axis``."""
    import dask.array as da

    itemsize = np.dtype(dtype).itemsize
    plane = int(np.prod(shape)) // max(shape[axis], 1) * itemsize
    chunks = list(shape)
    chunks[axis] = max(1, min(shape[axis], chunk_bytes // max(plane, 1)))
    return da.from_array(source, chunks=tuple(chunks), name=name, asarray=True, meta=np.empty((0, 0, 0), dtype=dtype))
