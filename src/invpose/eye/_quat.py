"""Private quaternion helpers for :mod:`invpose.eye` (scalar first ``(w, x, y, z)``, active, batched).

Kept here (not in :mod:`invpose.rotations`, which another part of the project owns) so that the eye
package only needs numpy. Every helper is checked against :class:`scipy.spatial.transform.Rotation`
in ``tests/test_eye_listing.py``.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

#: The reference gaze direction in the eye frame: the thesis' start position ``c_s = (1, 0, 0)``.
C_S = np.array([1.0, 0.0, 0.0])


def qmul(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Hamilton product ``q p`` ("q after p") of quaternions (..., 4), broadcast.

    003_2abb75e2e728e145.txt eq. (2.26): ``qp = (q0 p0 - q.p, q0 p + p0 q + q x p)``.
    """
    q = np.asarray(q, dtype=float)
    p = np.asarray(p, dtype=float)
    w = q[..., :1] * p[..., :1] - np.sum(q[..., 1:] * p[..., 1:], axis=-1, keepdims=True)
    v = q[..., :1] * p[..., 1:] + p[..., :1] * q[..., 1:] + np.cross(q[..., 1:], p[..., 1:])
    return np.concatenate([w, v], axis=-1)


def qconj(q: np.ndarray) -> np.ndarray:
    """Conjugate ``(w, -x, -y, -z)``; the inverse of a unit quaternion."""
    q = np.asarray(q, dtype=float)
    return np.concatenate([q[..., :1], -q[..., 1:]], axis=-1)


def qnormalize(q: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4); a zero quaternion raises :class:`InputError`."""
    q = np.asarray(q, dtype=float)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n == 0) or not np.all(np.isfinite(n)):
        raise InputError("quaternions must be finite and non-zero")
    return q / n


def qrotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors (..., 3) by unit quaternions (..., 4): ``q v q^-1`` (active)."""
    q = np.asarray(q, dtype=float)
    v = np.asarray(v, dtype=float)
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def qaxis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Unit quaternion (..., 4) of the rotation by ``angle`` (radians, ...) about unit ``axis`` (..., 3)."""
    axis = np.asarray(axis, dtype=float)
    half = 0.5 * np.asarray(angle, dtype=float)[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * axis], axis=-1)


def pure(v: np.ndarray) -> np.ndarray:
    """The pure quaternion ``(0, v)`` of vectors (..., 3)."""
    v = np.asarray(v, dtype=float)
    return np.concatenate([np.zeros(v.shape[:-1] + (1,)), v], axis=-1)


def gibbs(q: np.ndarray) -> np.ndarray:
    """Gibbs (rotation) vector ``tan(theta/2) n = q_vec / q_w`` (..., 3); 003 eq. (2.12)."""
    q = np.asarray(q, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return q[..., 1:] / q[..., :1]


def from_gibbs(g: np.ndarray) -> np.ndarray:
    """Unit quaternion (..., 4) with ``w > 0`` from Gibbs vectors (..., 3)."""
    g = np.asarray(g, dtype=float)
    return qnormalize(np.concatenate([np.ones(g.shape[:-1] + (1,)), g], axis=-1))


def geodesic(c: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Unit quaternion of the shortest rotation carrying unit vector ``c`` onto ``b`` (..., 3).

    003_2abb75e2e728e145.txt Lemma 2.4, eqs. (2.44)/(2.56): ``R = (1 + b c) / |1 + b c|``; in
    quaternion form ``(1 + b.c, c x b)`` normalized (the bivector ``I (b x c)`` is the quaternion
    vector ``c x b`` under (2.41)-(2.43)). Undefined for ``b = -c``.
    """
    c = np.asarray(c, dtype=float)
    b = np.asarray(b, dtype=float)
    w = 1.0 + np.sum(b * c, axis=-1, keepdims=True)
    q = np.concatenate([w + 0.0 * b[..., :1], np.cross(c, b) + 0.0 * b], axis=-1)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n < 1e-12):
        raise InputError("the rotation from a direction to its opposite is not unique")
    return q / n


def unit(v: np.ndarray, name: str = "direction") -> np.ndarray:
    """Unit vectors (..., 3); a zero or non-finite vector raises :class:`InputError`."""
    v = np.asarray(v, dtype=float)
    if v.shape[-1:] != (3,):
        raise InputError(f"{name} must have shape (..., 3), got {v.shape}")
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    if not np.all(np.isfinite(n)) or np.any(n == 0):
        raise InputError(f"{name} must be finite and non-zero")
    return v / n
