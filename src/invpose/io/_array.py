"""Array files (private helper of :mod:`invpose.io`): ``.npy``, ``.npz`` and TIFF stacks, see ``docs/io.md``.

``.npy``/``.npz`` are computed data (``Volume.scan`` False, affine ``diag(spacing, 1)``); a TIFF stack is a
scanner image with :func:`invpose.io._base.tiff_affine`. Headers are checked (declared size, voxel limit,
no pickles) before any data is read.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from .._files import check_declared_bytes, check_voxels
from ._base import points, real_array, tiff_affine, volume
from ..density import Density, Volume, affine_from_spacing
from ..errors import InputError


def npy_header(f: Any) -> tuple[tuple[int, ...], bool, np.dtype]:
    """``(shape, fortran_order, dtype)`` of the ``.npy`` stream ``f`` (positioned at its start), read
    without loading the data; an object dtype (pickles) is refused.

    Parameters
    ----------
    f : binary file-like
        Open on a ``.npy`` stream, at its start; left after the header.

    Returns
    -------
    shape : tuple of int
        The array's shape.
    fortran_order : bool
        Whether the data are stored column-major.
    dtype : numpy.dtype
        The stored element type.

    Raises
    ------
    InputError
        An unsupported format version or an object dtype.

    Examples
    --------
    >>> import io
    >>> from invpose.io import npy_header
    >>> buf = io.BytesIO(); np.save(buf, np.zeros((3, 4), np.float32)); _ = buf.seek(0)
    >>> npy_header(buf)
    ((3, 4), False, dtype('float32'))
    """
    version = np.lib.format.read_magic(f)
    read = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}.get(version)
    if read is None:
        raise InputError(f".npy format version {version} is not supported")
    shape, fortran, dtype = read(f)
    if dtype.hasobject:
        raise InputError("the array holds Python objects (pickles are never loaded)")
    return tuple(shape), fortran, dtype


def checked_npy_header(p: Path) -> tuple[tuple[int, ...], bool, np.dtype, int]:
    """:func:`npy_header` of the file ``p`` plus its data offset; the declared bytes must fit in the file."""
    with open(p, "rb") as f:
        shape, fortran, dtype = npy_header(f)
        offset = f.tell()
    check_declared_bytes(math.prod(shape) * dtype.itemsize, offset, p)
    return shape, fortran, dtype, offset


def from_array(arr: np.ndarray, spacing: Any, signed: bool) -> Density:
    """An array as the ``.npy`` convention reads it: 3-D -> Volume, (N, 3|4) -> PointSet."""
    if arr.ndim == 3:
        return volume(arr, affine_from_spacing(spacing), signed)
    if arr.ndim == 2:
        return points(arr, None, signed)
    raise InputError(f"expected a 3-D volume or (N, 3) / (N, 4) points, got an array of shape {arr.shape}")


def read_npy(p: Path, *, spacing: Any, signed: bool, **_: Any) -> Density:
    """``.npy``: a 3-D array is a Volume (memory mapped), (N, 3) / (N, 4) rows a PointSet."""
    checked_npy_header(p)
    return from_array(np.load(p, mmap_mode="r", allow_pickle=False), spacing, signed)


def read_npz(p: Path, *, spacing: Any, signed: bool, **_: Any) -> Density:
    """``.npz``: one array (as ``.npy``), ``volume``/``data`` (+ ``affine`` (4, 4) or ``spacing`` (3,)),
    or ``points`` (+ ``weights``)."""
    _check_npz_members(p)
    with np.load(p, allow_pickle=False) as npz:
        keys = list(npz.keys())
        if not keys:
            raise InputError("the .npz archive holds no arrays")
        if "points" in keys:
            return points(npz["points"], npz["weights"] if "weights" in keys else None, signed)
        vol_keys = [k for k in ("volume", "data") if k in keys]
        if len(vol_keys) == 2:
            raise InputError("the .npz has both 'volume' and 'data': give one")
        if not vol_keys:
            if len(keys) != 1:
                raise InputError(f"cannot tell which array to use among {keys}: name it 'volume' or 'points'")
            return from_array(npz[keys[0]], spacing, signed)
        data = npz[vol_keys[0]]
        if "affine" in keys and "spacing" in keys:
            raise InputError("the .npz has both 'affine' and 'spacing': give one")
        if spacing is not None and ("affine" in keys or "spacing" in keys):
            raise InputError("the .npz has its own affine/spacing; do not pass spacing too")
        if "affine" in keys:
            affine = real_array(npz["affine"], "the affine").astype(float)
        else:
            affine = affine_from_spacing(npz["spacing"] if "spacing" in keys else spacing)
        return volume(data, affine, signed)


def _check_npz_members(p: Path) -> None:
    """Every array of an ``.npz`` within the voxel limit, from its header (before anything is inflated)."""
    import zipfile

    with zipfile.ZipFile(p) as z:
        for info in z.infolist():
            if info.filename.endswith(".npy"):
                with z.open(info) as f:
                    shape, _fortran, _dtype = npy_header(f)
                check_voxels(shape, f"the array {info.filename[:-4]!r}")


def read_tiff(p: Path, *, spacing: Any, signed: bool, **_: Any) -> Volume:
    """``.tif`` / ``.tiff`` (tifffile): a (page, row, column) stack, a scanner Volume."""
    import tifffile

    with tifffile.TiffFile(p) as tif:
        if not tif.series:
            raise InputError("the TIFF file holds no image")
        check_voxels(tif.series[0].shape, "the TIFF stack")
    data = tifffile.imread(p)
    if data.ndim > 3:
        data = np.squeeze(data)
    if data.ndim == 2:
        raise InputError(f"a single 2-D page {data.shape} is not a 3-D stack")
    if data.ndim != 3:
        raise InputError(f"expected a 3-D (page, row, column) stack, got shape {data.shape}")
    return volume(data, tiff_affine(spacing), signed, scan=True)
