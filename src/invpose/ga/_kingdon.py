"""Shared glue between numpy arrays (..., k) and kingdon multivectors (private)."""

from __future__ import annotations

from functools import cache

import numpy as np

from ..errors import MissingExtraError
from ..rotations import unit_vectors
from ._homogeneous import as_points

#: The one error for a missing kingdon (it brings sympy and anywidget: the [ga] extra).
KINGDON_MISSING = "invpose.ga needs kingdon: pip install 'invpose[ga]'"

try:
    from kingdon import Algebra
    from kingdon.multivector import MultiVector
except ImportError as exc:
    raise MissingExtraError(KINGDON_MISSING) from exc


@cache
def algebra(p: int, q: int, r: int) -> Algebra:
    """The kingdon algebra R_{p,q,r}, built once (kingdon names the null vector e0)."""
    return Algebra(p, q, r)


def vec(x: np.ndarray, n: int = 3, name: str = "vectors") -> np.ndarray:
    """Check a real or complex array of shape (..., n) (the same check as the projective module's)."""
    return as_points(x, n, name)


def unit(x: np.ndarray, name: str = "vectors") -> np.ndarray:
    """3-vectors (..., 3) scaled to unit length: :func:`invpose.rotations.unit_vectors`."""
    return unit_vectors(x, name, dim=3)


def mv(alg: Algebra, parts: dict[str, np.ndarray | float]) -> MultiVector:
    """Multivector with the given blade coefficients, all broadcast to one batch shape (...)."""
    arrays = np.broadcast_arrays(*(np.asarray(v) for v in parts.values()))
    dtype = np.result_type(*arrays, float)
    coeffs = {k: np.asarray(a, dtype=dtype) for k, a in zip(parts, arrays)}
    if all(a.ndim == 0 for a in coeffs.values()):
        coeffs = {k: a.item() for k, a in coeffs.items()}
    return alg.multivector(**coeffs)


def coeff(m: MultiVector, blade: str) -> np.ndarray:
    """The coefficient of a basis blade (0 where the multivector has no such key), as an array."""
    try:
        v = getattr(m, blade)
    except AttributeError:  # pragma: no cover - kingdon returns 0 for absent blades
        v = 0.0
    return np.asarray(v)


def stack(m: MultiVector, blades: tuple[str, ...], signs: tuple[float, ...] | None = None) -> np.ndarray:
    """Coefficients of ``blades`` stacked on a last axis, (..., len(blades)), times ``signs``."""
    signs = signs or (1.0,) * len(blades)
    vals = np.broadcast_arrays(*(s * coeff(m, b) for b, s in zip(blades, signs)))
    return np.stack(vals, axis=-1)
