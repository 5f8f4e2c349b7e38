"""HDF5 transform files (``.h5``, ``.x5``), read so that a damaged one cannot hang the process (private).

libhdf5 (under SimpleITK's and h5py's readers alike) loops without end on some damaged files (measured:
one flipped byte in an ITK ``.h5`` transform's object header or heap), in C, where no signal reaches
it. Such a file is read in a child process (:func:`in_child`: a fork of a forkserver that has the
readers imported, about 0.1 s a file) that is ended when it does not answer within
:data:`HDF5_SECONDS`; :func:`check_hdf5` walks the file with h5py first, which refuses most damage at once.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

from ..errors import InputError, one_line

#: The most values one dataset of an HDF5 transform file may hold (a linear transform holds 12 + 3).
MAX_HDF5_VALUES = 1 << 16
#: How long a child may take to read one HDF5 transform file (a good one takes well under a second).
HDF5_SECONDS = 30.0
T = TypeVar("T")


def check_hdf5(path: Path) -> None:
    """Walk an HDF5 file with h5py (when installed): every object's header parses and every dataset is
    small (:data:`MAX_HDF5_VALUES`) and reads; else :class:`InputError`."""
    try:
        import h5py
    except ImportError:
        return

    def visit(name: str, obj: Any) -> None:
        if isinstance(obj, h5py.Dataset):
            if obj.size > MAX_HDF5_VALUES:
                raise InputError(f"{path.name}: the HDF5 dataset {name} holds {obj.size} values: not a linear "
                                 "transform")
            obj[()]

    try:
        with h5py.File(path, "r") as f:
            f.visititems(visit)
    except InputError:
        raise
    except Exception as exc:  # noqa: BLE001 - h5py raises OSError, RuntimeError, KeyError ... on damage
        raise InputError(f"{path.name}: a damaged HDF5 file ({one_line(exc)[:200] or type(exc).__name__})") from None


def _checked(fn: Callable[..., T], path: Path, *args: Any) -> T:
    check_hdf5(path)
    return fn(path, *args)


def in_child(fn: Callable[..., T], path: Path, *args: Any) -> T:
    """``fn(path, *args)`` after :func:`check_hdf5`, in a child process ended after :data:`HDF5_SECONDS`
    (an :class:`InputError` then); the child's InputError is raised here."""
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["invpose.io._transforms", "SimpleITK", "h5py"])
    with ctx.Pool(1) as pool:  # leaving the block ends a child that is still reading
        job = pool.apply_async(_checked, (fn, path, *args))
        try:
            return job.get(timeout=HDF5_SECONDS)
        except multiprocessing.TimeoutError:
            raise InputError(f"{path.name}: reading this HDF5 file did not finish in {HDF5_SECONDS:g} s "
                             "(a damaged file?)") from None
