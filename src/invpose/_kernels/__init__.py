"""The compiled kernels of invpose's hot loops (extra ``[fast]``, numba), and the one place that picks them.

Each kernel module here has a numpy twin in the module that calls it, which is the reference path (the
tests compare the two) and the path without numba:

==================  ==========================================  ==============================================
kernel module       entry points                                numpy twin (caller)
==================  ==========================================  ==============================================
``histogram_numba`` ``bin_counts``                              :mod:`invpose.background` (``np.bincount``)
``volume_numba``    ``rows_moments``, ``rows_moments_level``    :mod:`invpose.moments._volume` (``np.einsum``)
``mesh_numba``      ``face_sums``                               :mod:`invpose.moments._mesh`
``wigner_numba``    ``stacked_values``, ``acted_parts``         :mod:`invpose.moments.wigner`,
                                                                :mod:`invpose.objects3d.refine`
``warp_numba``      ``warp_kernel``                             :mod:`invpose.imaging._warp_kernel`
==================  ==========================================  ==============================================

:func:`kernel` is the backend choice (as scipy's ``select_backend``): it imports the kernel module
(by an ordinary import statement, so the import graph shows it) only when numba is installed and wanted,
and returns None otherwise; ``INVPOSE_NO_NUMBA=1`` forces the numpy paths. A one-shot CLI process does
not start numba (~1.5 s) for a call that it would speed up by less (:func:`invpose._accel.set_one_shot`).
"""

from __future__ import annotations

import os
import sys
from functools import cache
from types import ModuleType
from typing import Any, Literal

from .._accel import START_UP_S, one_shot

__all__ = ["KINDS", "kernel"]

Kind = Literal["histogram", "volume", "mesh", "wigner", "warp"]
#: The kernel modules, by the topic of their numpy twin.
KINDS: tuple[str, ...] = ("histogram", "volume", "mesh", "wigner", "warp")


def kernel(kind: Kind, name: str, saving_s: float = float("inf")) -> Any:
    """The compiled ``name`` of the ``kind`` kernel module, or None where the numpy twin must run.

    Parameters
    ----------
    kind : {"histogram", "volume", "mesh", "wigner", "warp"}
        The kernel module (see the table above).
    name : str
        The entry point in it, e.g. ``"rows_moments"``.
    saving_s : float, optional
        The caller's estimate of the seconds the kernel saves on this call. In a one-shot process
        (:func:`invpose._accel.set_one_shot`) with numba not yet imported, a saving below
        :data:`invpose._accel.START_UP_S` gives None (numba's start-up would cost more).

    Returns
    -------
    callable or None
        None without numba, with ``INVPOSE_NO_NUMBA=1``, or by the one-shot rule.

    Examples
    --------
    >>> from invpose._kernels import kernel
    >>> k = kernel("histogram", "bin_counts")
    >>> k is None or callable(k)
    True
    """
    if one_shot() and saving_s < START_UP_S and "numba" not in sys.modules:
        return None
    return _entry(kind, name)


@cache
def _entry(kind: str, name: str) -> Any:
    if os.environ.get("INVPOSE_NO_NUMBA", "") not in ("", "0"):
        return None
    try:
        return getattr(_module(kind), name)
    except ImportError:  # numba is not installed (extra [fast])
        return None


def _module(kind: str) -> ModuleType:
    """Import the kernel module of ``kind`` (numba is imported with it)."""
    if kind == "histogram":
        from . import histogram_numba as mod
    elif kind == "volume":
        from . import volume_numba as mod
    elif kind == "mesh":
        from . import mesh_numba as mod
    elif kind == "wigner":
        from . import wigner_numba as mod
    elif kind == "warp":
        from . import warp_numba as mod
    else:
        raise ValueError(f"unknown kernel kind {kind!r}; expected one of {KINDS}")
    return mod
