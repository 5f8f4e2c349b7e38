"""Input checks and the lazy scipy import shared by :mod:`invpose.rotations._quaternion` and
:mod:`invpose.rotations._gibbs`: trailing-shape and finiteness checks (InputError), the Euler sequence rule
of :func:`invpose.rotations.matrix_from_euler` (scipy's case rule), and scipy's ``Rotation`` imported
on first use. Conventions: :mod:`invpose.rotations`."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation


def _scipy_rotation() -> type[Rotation]:
    """scipy's :class:`~scipy.spatial.transform.Rotation`, imported on first use.

    ``scipy.spatial`` pulls in ``scipy.sparse`` and the k-d tree (about 0.4 s), so ``import invpose``
    does not import it; the first conversion that needs scipy does.
    """
    from scipy.spatial.transform import Rotation

    return Rotation


def _as_array(x: np.ndarray, tail: tuple[int, ...], name: str) -> np.ndarray:
    """Float array with trailing shape ``tail``; InputError on a wrong shape or a non-finite entry."""
    a = np.asarray(x, dtype=float)
    if a.shape[a.ndim - len(tail):] != tail or a.ndim < len(tail):
        want = "(..., " + ", ".join(map(str, tail)) + ")"
        raise InputError(f"{name} must have shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite")
    return a


def _check_seq(seq: str) -> str:
    if not isinstance(seq, str) or len(seq) != 3 or not (set(seq) <= set("xyz") or set(seq) <= set("XYZ")):
        raise InputError(f"Euler sequence must be 3 letters of xyz (extrinsic) or XYZ (intrinsic), got {seq!r}")
    if seq[0].lower() == seq[1].lower() or seq[1].lower() == seq[2].lower():
        raise InputError(f"Euler sequence must not repeat an axis twice in a row, got {seq!r}")
    return seq
