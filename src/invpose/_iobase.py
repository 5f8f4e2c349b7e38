"""Checks shared by the readers of :mod:`invpose.io` (private): arrays -> Volume / PointSet."""

from __future__ import annotations

from typing import Any

import numpy as np

from .density import PointSet, Volume, affine_from_spacing
from .errors import InputError


def real_array(arr: Any, what: str) -> np.ndarray:
    """``arr`` itself when it is an ndarray of real numbers (bool, integers, floats), else InputError."""
    if not isinstance(arr, np.ndarray):
        raise InputError(f"{what} is not an array")
    if arr.dtype.kind not in "biuf":
        raise InputError(f"{what} has dtype {arr.dtype}; expected real numbers")
    return arr


def volume(data: np.ndarray, affine: np.ndarray, signed: bool, *, scan: bool = False, units: str | None = None,
           notes: tuple[str, ...] = ()) -> Volume:
    """A :class:`Volume` from a 3-D real array (``scan``: read from a scanner image file or object)."""
    data = real_array(data, "the volume")
    if data.ndim != 3:
        raise InputError(f"expected a 3-D volume, got an array of shape {data.shape}")
    return Volume(data, affine=affine, signed=signed, scan=scan, notes=notes, units=units)


def points(arr: np.ndarray, weights: Any, signed: bool, units: str | None = None) -> PointSet:
    """A :class:`PointSet` from (N, 3) points (+ ``weights``) or (N, 4) ``x, y, z, w`` rows."""
    arr = real_array(arr, "the points")
    if arr.ndim != 2 or arr.shape[1] not in (3, 4):
        raise InputError(f"points must have shape (N, 3) or (N, 4) (x, y, z, weight), got {arr.shape}")
    if arr.shape[1] == 4:
        if weights is not None:
            raise InputError("points have a weight column and separate weights: give one")
        weights = arr[:, 3]
    if weights is not None:
        weights = real_array(np.asarray(weights), "the weights")
    return PointSet(arr[:, :3], weights, signed=signed, units=units)


def tiff_affine(spacing: Any = None) -> np.ndarray:
    """The 4x4 affine of a TIFF stack: index (page, row, column) -> world (column, row, page) * spacing.

    Parameters
    ----------
    spacing : float or (3,) floats, optional
        ``(sx, sy, sz)``: column, row and page pitch, in world (x, y, z) order. 1 by default.
    """
    sx, sy, sz = np.diag(affine_from_spacing(spacing))[:3]
    return np.array([[0.0, 0.0, sx, 0.0], [0.0, sy, 0.0, 0.0], [sz, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])
