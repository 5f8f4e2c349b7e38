"""Checks shared by the readers of :mod:`invpose.io` (private): arrays -> Volume / PointSet."""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from ..density import PointSet, Volume, affine_from_spacing
from ..errors import InputError, one_line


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

    Returns
    -------
    ndarray of shape (4, 4)

    Examples
    --------
    >>> from invpose.io import tiff_affine
    >>> print(tiff_affine((0.5, 0.5, 2.0)))
    [[0.  0.  0.5 0. ]
     [0.  0.5 0.  0. ]
     [2.  0.  0.  0. ]
     [0.  0.  0.  1. ]]
    """
    sx, sy, sz = np.diag(affine_from_spacing(spacing))[:3]
    return np.array([[0.0, 0.0, sx, 0.0], [0.0, sy, 0.0, 0.0], [sz, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]])


Kind = Literal["volume", "mesh", "surface", "points", "image"]


@dataclass(frozen=True)
class Reader:
    """One row of :data:`READERS`: how files of one suffix (or name, or a directory) are read.

    Attributes
    ----------
    key : str
        The lower-case suffix (``".nii.gz"``); for ``by="name"`` / ``"directory"`` a label for the help.
    kind : {"volume", "mesh", "surface", "points", "image"}
        What the file holds (``"points"`` files give a PointSet; a mesh file may too: a ``.ply`` without
        faces). ``"image"`` rows are 2-D images for :func:`load_image`, not objects.
    read : callable
        Objects: ``read(path, *, mode, spacing, force, signed) -> Density``; images: ``read(path) ->
        ndarray`` (as stored).
    lazy : callable or None
        ``lazy(path, *, spacing, signed, chunk_bytes) -> Volume | None`` (dask-backed; None: the eager
        reader decides), for volumes that can be read slab by slab.
    description : str
        One line for the help and ``docs/io.md``.
    by : {"suffix", "name", "directory"}
        How a path is matched.
    single : bool
        Whether one such file is one object (``invpose batch``); False for ``.dcm``, a slice of a series.

    Examples
    --------
    >>> from invpose.io import READERS, reader_for
    >>> row = reader_for("bunny.stl")
    >>> row.kind, row.by, row.single, row.label, row in READERS
    ('mesh', 'suffix', True, 'STL', True)
    """

    key: str
    kind: Kind
    read: Callable[..., Any]
    lazy: Callable[..., Volume | None] | None
    description: str
    by: Literal["suffix", "name", "directory"] = "suffix"
    single: bool = True

    @property
    def label(self) -> str:
        """The format's name in error messages (``"cannot read as NII.GZ"``)."""
        return self.key.lstrip(".").upper() if self.by == "suffix" else self.description.split(" (")[0]


@contextlib.contextmanager
def reading(path: Path, what: str) -> Iterator[None]:
    """Turn every failure inside into ``InputError("<path>: ...")`` (one line)."""
    try:
        yield
    except InputError as exc:
        msg = one_line(exc)
        raise InputError(msg if msg.startswith(str(path)) else f"{path}: {msg}") from None
    except MemoryError:
        raise InputError(f"{path}: not enough memory to read it as {what}") from None
    except RecursionError:
        raise InputError(f"{path}: cannot read as {what} (nested too deeply)") from None
    except Exception as exc:  # third-party readers raise anything on a damaged file
        detail = one_line(exc) or type(exc).__name__
        raise InputError(f"{path}: cannot read as {what} ({detail[:200]})") from None


@contextlib.contextmanager
def native_stderr() -> Iterator[list[str]]:
    """Hold what native code (ITK's MetaIO, NRRD and GDCM readers, ITK's output window) writes straight to
    file descriptor 2 while the block runs, out of reach of ``sys.stderr``: when the block raises it is
    not shown (the caller may put it into its one-line error: the list yielded holds it then), otherwise
    it is written out after the block.

    Examples
    --------
    >>> with native_stderr() as held:
    ...     _ = os.write(2, b"")
    >>> held
    ['']
    """
    held: list[str] = []
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError, AttributeError):  # no descriptor 2 (an embedding host): nothing to hold
        yield held
        return
    ok = False
    with tempfile.TemporaryFile() as buf:
        os.dup2(buf.fileno(), 2)
        try:
            yield held
            ok = True
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            buf.seek(0)
            data = buf.read(1 << 16)
            held.append(data.decode("utf-8", "replace"))
            if ok and data:
                os.write(2, data)
