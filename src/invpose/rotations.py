"""Rotations in every representation used by invpose.

Conventions (see ``docs/conventions.md``): rotations are **active** and act on column vectors,
``x' = R @ x``. Quaternions are **scalar first** ``(w, x, y, z)``; conversion to and from
:class:`scipy.spatial.transform.Rotation` always passes ``scalar_first=True``. All functions are
batched over leading axes: a quaternion array has shape (..., 4), a matrix array (..., 3, 3).

Cayley-Klein parameters (000 Sec. 4.2): a pair of complex numbers ``(a, b)`` with
``|a|^2 + |b|^2 = 1``; ``(a, b)`` and ``(-a, -b)`` give the same matrix ``P(a, b)``. Checked numerically
against scipy: ``a = w + j z`` and ``b = x + j y`` for the unit quaternion ``(w, x, y, z)``.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from .errors import InputError


def matrix_from_cayley_klein(a: np.ndarray | complex, b: np.ndarray | complex) -> np.ndarray:
    """Rotation matrix ``P(a, b)`` of 000 Sec. 4.2.

    Parameters
    ----------
    a, b : complex or complex ndarray of shape (...)
        Cayley-Klein parameters with ``|a|^2 + |b|^2 = 1``.

    Returns
    -------
    ndarray of shape (..., 3, 3)
        ``[[Re(a^2+b^2), -Im(a^2-b^2), 2 Im(ab)], [Im(a^2+b^2), Re(a^2-b^2), -2 Re(ab)],
        [2 Im(a b*), 2 Re(a b*), |a|^2-|b|^2]]``. ``P(a*, -b)`` is its inverse; ``P(1, 0) = I``.
    """
    a = np.asarray(a, dtype=complex)
    b = np.asarray(b, dtype=complex)
    s = a * a + b * b
    d = a * a - b * b
    ab = a * b
    abc = a * np.conj(b)
    rows = [
        [s.real, -d.imag, 2 * ab.imag],
        [s.imag, d.real, -2 * ab.real],
        [2 * abc.imag, 2 * abc.real, (a * np.conj(a) - b * np.conj(b)).real],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def cayley_klein_from_quaternion(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cayley-Klein ``(a, b) = (w + j z, x + j y)`` from unit quaternions (..., 4), scalar first."""
    q = np.asarray(q, dtype=float)
    if q.shape[-1] != 4:
        raise InputError(f"quaternions must have shape (..., 4), got {q.shape}")
    return q[..., 0] + 1j * q[..., 3], q[..., 1] + 1j * q[..., 2]


def quaternion_from_cayley_klein(a: np.ndarray | complex, b: np.ndarray | complex) -> np.ndarray:
    """Unit quaternion (..., 4), scalar first, from Cayley-Klein ``(a, b)``; inverse of the above."""
    a = np.asarray(a, dtype=complex)
    b = np.asarray(b, dtype=complex)
    return np.stack([a.real, b.real, b.imag, a.imag], axis=-1)


def cayley_klein_from_matrix(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cayley-Klein ``(a, b)`` with ``P(a, b) = matrix`` (proper rotations, (..., 3, 3)).

    The sign is fixed so that the quaternion has ``w >= 0`` (scipy's canonical form).
    """
    m = np.asarray(matrix, dtype=float)
    if m.shape[-2:] != (3, 3):
        raise InputError(f"rotation matrices must have shape (..., 3, 3), got {m.shape}")
    q = Rotation.from_matrix(m.reshape(-1, 3, 3)).as_quat(canonical=True, scalar_first=True)
    return cayley_klein_from_quaternion(q.reshape(m.shape[:-2] + (4,)))


def random_rotoreflection(rng: np.random.Generator, reflection: bool | None = None) -> np.ndarray:
    """A uniformly random rotation, times ``diag(1, 1, -1)`` when ``reflection`` (random if None)."""
    r = Rotation.random(random_state=rng).as_matrix()
    if reflection is None:
        reflection = bool(rng.integers(2))
    if reflection:
        r = r @ np.diag([1.0, 1.0, -1.0])
    return r


def angle_between(r1: np.ndarray, r2: np.ndarray) -> float:
    """Angle in degrees of the rotation ``r1^T r2`` (both proper, or both improper)."""
    d = np.asarray(r1).T @ np.asarray(r2)
    if np.linalg.det(d) < 0:
        return 180.0
    c = np.clip((np.trace(d) - 1.0) / 2.0, -1.0, 1.0)
    # acos is ill-conditioned near 0: use the skew part for small angles
    s = np.linalg.norm([d[2, 1] - d[1, 2], d[0, 2] - d[2, 0], d[1, 0] - d[0, 1]]) / 2.0
    return float(np.degrees(np.arctan2(s, c)))
