"""Homogeneous vectors and the bracket (Rosenhahn (1999), Lemma 2.7), shared by :mod:`invpose.ga.projective`
(private)."""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..rotations import unit_vectors


def as_points(p: np.ndarray, n: int = 3, name: str = "points") -> np.ndarray:
    """Check and return homogeneous vectors of shape (..., n) as a float or complex array.

    Raises
    ------
    InputError
        If the last axis is not ``n`` long or an entry is not finite.

    Parameters
    ----------
    p : array_like of shape (..., n)
        Homogeneous vectors, real or complex.
    n : int
        Required length of the last axis.
    name : str
        Name used in the error message.

    Returns
    -------
    ndarray of shape (..., n)
        float64 or complex128.

    Examples
    --------
    >>> from invpose.ga.projective import as_points
    >>> as_points([1, 2, 1]).dtype.name, as_points([1j, 0, 1]).dtype.name
    ('float64', 'complex128')
    """
    a = np.asarray(p)
    if not (np.issubdtype(a.dtype, np.number) or a.dtype == bool):
        raise InputError(f"{name} must be numeric, got dtype {a.dtype}")
    a = a.astype(complex if np.iscomplexobj(a) else float, copy=False)
    if a.ndim == 0 or a.shape[-1] != n:
        raise InputError(f"{name} must have shape (..., {n}), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite")
    return a


def _unit(v: np.ndarray) -> np.ndarray:
    """``v / |v|`` along the last axis (complex-safe); zero vectors (undetermined points or lines) stay
    zero: :func:`invpose.rotations.unit_vectors` with ``allow_zero=True``."""
    return unit_vectors(v, "homogeneous vectors", allow_zero=True)


def bracket(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The bracket ``[abc]`` = ``det [a b c]`` (Rosenhahn (1999), Lemma 2.7, eq. (2.136)).

    Parameters
    ----------
    a, b, c : ndarray of shape (..., 3), real or complex
        Homogeneous points (or lines); broadcast against each other.

    Returns
    -------
    ndarray of shape (...)
        The triple product ``a . (b x c)``, equal to the determinant of the matrix with columns
        ``a, b, c``; zero iff the three points are collinear (the three lines concurrent).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 2.7, eq.
       (2.136).

    Examples
    --------
    >>> from invpose.ga.projective import bracket
    >>> float(bracket([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]))
    1.0
    >>> float(bracket([0.0, 0.0, 1.0], [1.0, 1.0, 1.0], [2.0, 2.0, 1.0]))  # collinear on y = x
    0.0
    """
    a, b, c = (as_points(x, name=n) for x, n in ((a, "a"), (b, "b"), (c, "c")))
    return np.einsum("...i,...i->...", a, np.cross(b, c))
