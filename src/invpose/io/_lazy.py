"""Lazy volume readers (private helper of :mod:`invpose.io`): files read slab by slab through dask.

Each chunk is one contiguous byte range of the file read into ordinary memory (``np.fromfile``,
nibabel's array proxy without a memory map, or a range of TIFF pages), so nothing stays mapped and
the resident memory stays at a few chunks. See ``docs/scale.md``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ._base import real_array, tiff_affine
from ..density import Volume, affine_from_spacing
from ..errors import InputError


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
        # C order: rows of axis 0 are contiguous; Fortran order: slabs of axis 2 are
        plane = self.shape[1] * self.shape[2] if self.axis == 0 else self.shape[0] * self.shape[1]
        flat = np.fromfile(self.path, self.dtype, n * plane, offset=self.offset + start * plane * self.dtype.itemsize)
        if self.axis == 0:
            return flat.reshape(n, *self.shape[1:])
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


def want_lazy(p: Path, lazy: bool | None, limit: int) -> bool:
    """``lazy`` itself when given; else whether the file is larger than ``limit`` bytes and dask is installed."""
    if lazy is not None:
        return bool(lazy)
    if p.stat().st_size <= limit:
        return False
    try:
        import dask.array  # noqa: F401
    except ImportError:
        return False
    return True


def _dask_name(p: Path) -> str:
    """A dask key for the file's array: the same file (path, size, mtime) gives the same graph."""
    try:
        from dask.base import tokenize
    except ImportError:
        raise InputError("lazy reading needs dask: pip install 'invpose[scale]'") from None
    st = p.stat()
    return "invpose-lazy-" + tokenize(str(p.resolve()), st.st_size, st.st_mtime_ns, p.suffix.lower())


def read_npy_lazy(p: Path, *, spacing: Any, signed: bool, chunk_bytes: int) -> Volume | None:
    """A ``.npy`` 3-D array as a dask-backed Volume (computed data, ``scan`` False); None for other shapes."""
    from ._array import checked_npy_header

    name = _dask_name(p)
    shape, fortran, dtype, offset = checked_npy_header(p)
    if len(shape) != 3:
        return None
    real_array(np.empty(0, dtype=dtype), "the volume")
    src = SlabFile(p, "npy", tuple(shape), dtype, 2 if fortran else 0, offset)
    data = lazy_array(src, tuple(shape), dtype, src.axis, name, chunk_bytes)
    return Volume(data, affine=affine_from_spacing(spacing), signed=signed, scan=False)


def read_nifti_lazy(p: Path, *, spacing: Any, signed: bool, chunk_bytes: int) -> Volume | None:
    """An uncompressed ``.nii`` as a dask-backed scanner Volume in mm, the dtype of the eager reader;
    None for a 4-D file with trailing singleton axes (the eager reader decides)."""
    import nibabel

    from ._medical import check_nibabel_size, check_nifti_head, scaled_dtype

    name = _dask_name(p)
    if spacing is not None:
        raise InputError("a NIfTI file has its own affine; do not pass spacing")
    check_nifti_head(p)
    img = nibabel.load(p, mmap=False)
    check_nibabel_size(img, p)
    shape = tuple(img.shape)
    if len(shape) > 3 and all(s == 1 for s in shape[3:]):
        return None
    if len(shape) != 3:
        raise InputError(f"expected a 3-D NIfTI volume, got shape {shape}")
    raw = real_array(np.empty(0, dtype=img.get_data_dtype()), "the volume").dtype
    scaled = scaled_dtype(img)  # as the eager reader: stored dtype, or float32 / float64 after scaling
    dtype = raw if scaled is None else scaled
    data = lazy_array(SlabFile(p, "nifti", shape, dtype, 2), shape, dtype, 2, name, chunk_bytes)
    return Volume(data, affine=np.asarray(img.affine, dtype=float), signed=signed, scan=True, units="mm")


def read_tiff_lazy(p: Path, *, spacing: Any, signed: bool, chunk_bytes: int) -> Volume | None:
    """A TIFF stack of one sample per page as a dask-backed scanner Volume; None for other layouts."""
    import tifffile

    name = _dask_name(p)
    with tifffile.TiffFile(p) as tif:
        series = tif.series[0]
        shape, dtype, npages = tuple(series.shape), series.dtype, len(series.pages)
    if len(shape) != 3 or npages != shape[0]:
        return None  # multi-sample pages, odd layouts: the eager reader decides
    real_array(np.empty(0, dtype=dtype), "the volume")
    data = lazy_array(SlabFile(p, "tiff", shape, dtype, 0), shape, dtype, 0, name, chunk_bytes)
    return Volume(data, affine=tiff_affine(spacing), signed=signed, scan=True)
