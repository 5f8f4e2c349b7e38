"""Euler z-x-z rotations, planar motion as a 2-D affine map, and invariants of the affine subgroups.

Source: the lecture notes "Die Gruppe der affinen Abbildungen" (n.d., German; see ``docs/references.md``).
Their Euler angles: precession ``psi``,
nutation ``theta``, spin ``phi``; the rotation is ``A = R_z(psi) R_x(theta) R_z(phi)`` (the printed
factorisation, "Faktorisierung der Drehmatrix"), whose entries are the printed matrix with
``c1 = cos theta, c2 = cos psi, c3 = cos phi``; its inverse is ``R_z(-phi) R_x(-theta) R_z(-psi)``
("Zurückdrehen durch Umkehrung der Reihenfolge"). In scipy's terms ``A`` is
``Rotation.from_euler("ZXZ", [psi, theta, phi])`` (intrinsic axes).

A planar object (x3 = 0) moved by A and projected in parallel onto the (e1, e2) plane undergoes the
2 x 2 map ``A' = R(psi) diag(1, cos theta) R(phi)`` (3 degrees of freedom); with a scale ``k`` every
real 2 x 2 matrix is ``k R(psi) diag(1, c) R(phi)``, ``|c| <= 1``: :func:`decompose_planar`, with
``c < 0`` for a reflection (the plane seen from behind, theta > 90 deg).

:func:`vector_angle` was called ``angle_between`` (renamed: :func:`invpose.rotations.angle_between` is
the angle between two rotations, in degrees); the old name is a deprecated alias.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = [
    "rot_x",
    "rot_z",
    "rot2",
    "euler_zxz_matrix",
    "euler_zxz_inverse",
    "euler_zxz_from_matrix",
    "planar_motion",
    "PlanarDecomposition",
    "decompose_planar",
    "is_congruent",
    "is_similarity",
    "lengths",
    "vector_angle",
    "are_parallel",
    "parallel_ratio",
]


def rot_z(t: float) -> np.ndarray:
    """Rotation about z by ``t`` (the lecture notes' "Drehung um z-Achse"), shape (3, 3).

    Parameters
    ----------
    t : float
        Angle, radians.

    Returns
    -------
    ndarray of shape (3, 3)

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Drehung um z-Achse".

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging.affine import rot_z
    >>> np.allclose(rot_z(np.pi / 2) @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    True
    """
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_x(t: float) -> np.ndarray:
    """Rotation about x by ``t`` (the lecture notes' "Drehung um x-Achse"), shape (3, 3).

    Parameters
    ----------
    t : float
        Angle, radians.

    Returns
    -------
    ndarray of shape (3, 3)

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Drehung um x-Achse".

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging.affine import rot_x
    >>> np.allclose(rot_x(np.pi / 2) @ [0.0, 1.0, 0.0], [0.0, 0.0, 1.0])
    True
    """
    c, s = np.cos(t), np.sin(t)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot2(t: float) -> np.ndarray:
    """2-D rotation ``[[cos, -sin], [sin, cos]]``.

    Parameters
    ----------
    t : float
        Angle, radians.

    Returns
    -------
    ndarray of shape (2, 2)

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging.affine import rot2
    >>> np.allclose(rot2(np.pi / 2) @ [1.0, 0.0], [0.0, 1.0])
    True
    """
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s], [s, c]])


def euler_zxz_matrix(psi: float, theta: float, phi: float) -> np.ndarray:
    """The lecture notes' rotation ``A = R_z(psi) R_x(theta) R_z(phi)`` (3, 3), entries as printed.

    ``A11 = c2 c3 - c1 s2 s3``, ``A12 = -c2 s3 - c1 s2 c3``, ``A13 = s1 s2``, ``A21 = s2 c3 + c1 c2 s3``,
    ``A22 = -s2 s3 + c1 c2 c3``, ``A23 = -s1 c2``, ``A31 = s1 s3``, ``A32 = s1 c3``, ``A33 = c1``.

    Parameters
    ----------
    psi, theta, phi : float
        Precession, nutation and spin, radians.

    Returns
    -------
    ndarray of shape (3, 3)
        The rotation matrix ``A``.

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Faktorisierung der Drehmatrix".

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.imaging import euler_zxz_matrix
    >>> A = euler_zxz_matrix(0.3, 0.5, -0.2)
    >>> np.allclose(A, Rotation.from_euler("ZXZ", [0.3, 0.5, -0.2]).as_matrix())
    True
    """
    return rot_z(psi) @ rot_x(theta) @ rot_z(phi)


def euler_zxz_inverse(psi: float, theta: float, phi: float) -> np.ndarray:
    """The lecture notes' ``A^-1 = A^T = R_z(-phi) R_x(-theta) R_z(-psi)`` (turn back in reverse order).

    Parameters
    ----------
    psi, theta, phi : float
        Precession, nutation and spin of ``A``, radians.

    Returns
    -------
    ndarray of shape (3, 3)
        ``A^-1``.

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Zurückdrehen durch Umkehrung der Reihenfolge".

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging import euler_zxz_inverse, euler_zxz_matrix
    >>> np.allclose(euler_zxz_inverse(0.3, 0.5, -0.2) @ euler_zxz_matrix(0.3, 0.5, -0.2), np.eye(3))
    True
    """
    return rot_z(-phi) @ rot_x(-theta) @ rot_z(-psi)


def euler_zxz_from_matrix(A: np.ndarray) -> tuple[float, float, float]:
    """``(psi, theta, phi)`` with ``theta`` in [0, pi] such that ``euler_zxz_matrix(...) = A``.

    The lecture notes' matrix, inverted from the printed entries (:func:`euler_zxz_matrix`):
    ``theta = atan2(|(A13, A23)|, A33)``, ``psi = atan2(A13, -A23)``,
    ``phi = atan2(A31, A32)``. For ``sin theta = 0`` (gimbal lock) only ``psi +- phi`` is determined;
    ``phi = 0`` is returned then.

    Parameters
    ----------
    A : ndarray of shape (3, 3)
        A rotation matrix.

    Returns
    -------
    psi, theta, phi : float
        Radians; ``theta`` in ``[0, pi]``.

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Faktorisierung der Drehmatrix".

    Examples
    --------
    >>> from invpose.imaging import euler_zxz_from_matrix, euler_zxz_matrix
    >>> [round(a, 6) for a in euler_zxz_from_matrix(euler_zxz_matrix(0.3, 0.5, -0.2))]
    [0.3, 0.5, -0.2]
    """
    A = np.asarray(A, dtype=float)
    if A.shape != (3, 3):
        raise InputError(f"A must have shape (3, 3), got {A.shape}")
    s1 = np.hypot(A[0, 2], A[1, 2])  # = sin(theta) >= 0
    theta = float(np.arctan2(s1, A[2, 2]))  # not arccos(A33): that loses small angles (theta = 1e-9 -> 0)
    if s1 > 1e-12:
        return float(np.arctan2(A[0, 2], -A[1, 2])), theta, float(np.arctan2(A[2, 0], A[2, 1]))
    # theta = 0: A = R_z(psi + phi); theta = pi: A = R_z(psi - phi) diag(1, -1, -1)
    return float(np.arctan2(A[1, 0], A[0, 0])), theta, 0.0


def planar_motion(psi: float, theta: float, phi: float, k: float = 1.0) -> np.ndarray:
    """The 2 x 2 map of a moved planar object (lecture notes), ``k R(psi) diag(1, cos theta) R(phi)``.

    Equal to ``k`` times the upper-left 2 x 2 block of :func:`euler_zxz_matrix`.

    Parameters
    ----------
    psi, theta, phi : float
        Euler z-x-z angles of the motion, radians.
    k : float
        Scale.

    Returns
    -------
    ndarray of shape (2, 2)

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., the motion of a planar object.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging import euler_zxz_matrix, planar_motion
    >>> np.allclose(planar_motion(0.3, 0.5, -0.2), euler_zxz_matrix(0.3, 0.5, -0.2)[:2, :2])
    True
    """
    return float(k) * rot2(psi) @ np.diag([1.0, np.cos(theta)]) @ rot2(phi)


@dataclass(frozen=True)
class PlanarDecomposition:
    """``M = k R(psi) diag(1, c) R(phi)`` (lecture notes), ``k >= 0``, ``|c| <= 1``, ``c = cos(theta)``.

    Attributes
    ----------
    k, psi, theta, phi, c : float
        Scale, precession, nutation (in [0, pi]), spin, and ``cos theta``.
    reflection : bool
        ``det M < 0`` (then ``c < 0``).
    degenerate : bool
        True when the angles are not unique: ``|c| = 1`` (a similarity: only ``psi + phi``, or
        ``psi - phi`` for ``c = -1``, is determined; ``phi = 0`` is returned) or ``k = 0``.
    reason : str
        Why it is degenerate ("" otherwise).

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., the motion of a planar object.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging import decompose_planar
    >>> d = decompose_planar(np.diag([2.0, -1.0]))  # a scaled reflection
    >>> round(d.k, 6), round(d.c, 6), d.reflection, np.allclose(d.matrix(), np.diag([2.0, -1.0]))
    (2.0, -0.5, True, True)
    """

    k: float
    psi: float
    theta: float
    phi: float
    c: float
    reflection: bool
    degenerate: bool
    reason: str

    def matrix(self) -> np.ndarray:
        return self.k * rot2(self.psi) @ np.diag([1.0, self.c]) @ rot2(self.phi)


def decompose_planar(M: np.ndarray, *, tol: float = 1e-12) -> PlanarDecomposition:
    """Decompose a real 2 x 2 matrix as ``k R(psi) diag(1, cos theta) R(phi)`` (lecture notes, 4 degrees of freedom).

    From the SVD ``M = U diag(s1, s2) V^T``: ``k = s1``, ``c = det(M) / s1^2`` (so ``|c| = s2 / s1`` and
    its sign is that of det M), ``R(psi) = U diag(1, det U)``, ``R(phi) = (V diag(1, det V))^T``.

    Parameters
    ----------
    M : ndarray of shape (2, 2)
        A finite real matrix.
    tol : float
        Relative size below which ``M`` counts as zero.

    Returns
    -------
    PlanarDecomposition
        ``k, psi, theta, phi, c``, with ``degenerate`` and a ``reason`` where the angles are not unique.

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., the motion of a planar object.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging import decompose_planar, planar_motion
    >>> d = decompose_planar(planar_motion(0.3, 0.5, -0.2, k=2.0))
    >>> round(d.k, 6), round(d.theta, 6), d.reflection, d.degenerate
    (2.0, 0.5, False, False)
    >>> np.allclose(d.matrix(), planar_motion(0.3, 0.5, -0.2, k=2.0))  # (psi, phi) up to (psi + pi, phi + pi)
    True
    """
    M = np.asarray(M, dtype=float)
    if M.shape != (2, 2) or not np.all(np.isfinite(M)):
        raise InputError("M must be a finite (2, 2) matrix")
    U, sv, Vt = np.linalg.svd(M)
    k = float(sv[0])
    if k <= tol * max(1.0, np.abs(M).max()):
        return PlanarDecomposition(0.0, 0.0, np.pi / 2, 0.0, 0.0, False, True, "zero matrix: angles undetermined")
    du, dv = np.sign(np.linalg.det(U)), np.sign(np.linalg.det(Vt))
    Ur = U @ np.diag([1.0, du])
    Vr = np.diag([1.0, dv]) @ Vt
    c = float(np.clip(sv[1] / k * du * dv, -1.0, 1.0))
    psi = float(np.arctan2(Ur[1, 0], Ur[0, 0]))
    phi = float(np.arctan2(Vr[1, 0], Vr[0, 0]))
    degenerate, reason = False, ""
    if abs(abs(c) - 1.0) <= 1e-9:
        # similarity: fold phi into psi (R(psi) diag(1, c) R(phi) = R(psi +- phi) diag(1, c))
        psi = float(np.arctan2(np.sin(psi + np.sign(c) * phi), np.cos(psi + np.sign(c) * phi)))
        phi = 0.0
        degenerate, reason = True, "similarity (|cos theta| = 1): only psi + phi (psi - phi if reflected) is determined"
    return PlanarDecomposition(k, psi, float(np.arccos(c)), phi, c, bool(c < 0), degenerate, reason)


# --------------------------------------------------------------------------------------------------
# invariants of congruent, similar and affine maps (lecture notes, "Invarianten geometrischer Abbildungen")


def is_congruent(A: np.ndarray, tol: float = 1e-10) -> bool:
    """``A^T A = I``: a congruence, which keeps lengths (lecture notes).

    Parameters
    ----------
    A : ndarray of shape (m, n)
        Linear map.
    tol : float
        Absolute tolerance on ``A^T A - I``.

    Returns
    -------
    bool

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Invarianten geometrischer Abbildungen".

    Examples
    --------
    >>> from invpose.imaging import is_congruent, planar_motion
    >>> is_congruent(planar_motion(0.3, 0.0, 0.2)), is_congruent(planar_motion(0.3, 0.5, 0.2))
    (True, False)
    """
    A = np.asarray(A, dtype=float)
    return bool(np.allclose(A.T @ A, np.eye(A.shape[1]), atol=tol, rtol=0))


def is_similarity(A: np.ndarray, tol: float = 1e-10) -> bool:
    """``A^T A = mu I`` with ``mu > 0``: a similarity, which keeps angles (lecture notes).

    Parameters
    ----------
    A : ndarray of shape (m, n)
        Linear map.
    tol : float
        Tolerance on ``A^T A - mu I``, relative to ``mu``.

    Returns
    -------
    bool

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Invarianten geometrischer Abbildungen".

    Examples
    --------
    >>> from invpose.imaging import is_similarity, planar_motion
    >>> is_similarity(planar_motion(0.3, 0.0, 0.2, k=3.0)), is_similarity(planar_motion(0.3, 0.5, 0.2))
    (True, False)
    """
    A = np.asarray(A, dtype=float)
    G = A.T @ A
    mu = np.trace(G) / G.shape[0]
    return bool(mu > 0 and np.allclose(G, mu * np.eye(G.shape[0]), atol=tol * mu, rtol=0))


def lengths(x: np.ndarray) -> np.ndarray:
    """Euclidean lengths of vectors (..., d) -> (...); kept by congruences.

    Lecture notes, section "Invarianten geometrischer Abbildungen" (invariants of maps).

    Parameters
    ----------
    x : ndarray of shape (..., d)
        Vectors.

    Returns
    -------
    ndarray of shape (...)

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Invarianten geometrischer Abbildungen".

    Examples
    --------
    >>> from invpose.imaging import lengths
    >>> lengths([[3.0, 4.0], [0.0, 2.0]]).tolist()
    [5.0, 2.0]
    """
    return np.linalg.norm(np.asarray(x, dtype=float), axis=-1)


def vector_angle(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Angle (radians) between vectors (..., d): ``acos(<x, y> / (|x| |y|))``; kept by similarities.

    Formerly ``invpose.imaging.angle_between`` (renamed: :func:`invpose.rotations.angle_between` is the
    angle between two rotations, in degrees); the old name is a deprecated alias.

    Parameters
    ----------
    x, y : ndarray of shape (..., d)
        Non-zero vectors.

    Returns
    -------
    ndarray of shape (...)
        Angles in ``[0, pi]``.

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Invarianten geometrischer Abbildungen".

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging import vector_angle
    >>> round(float(np.degrees(vector_angle([1.0, 0.0], [1.0, 1.0]))), 6)
    45.0
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    c = np.sum(x * y, axis=-1) / (lengths(x) * lengths(y))
    return np.arccos(np.clip(c, -1.0, 1.0))


def angle_between(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Deprecated alias of :func:`vector_angle` (the name clashed with :func:`invpose.rotations.angle_between`).

    .. deprecated:: 0.1.0
       Use :func:`invpose.imaging.vector_angle`; this alias emits a :class:`DeprecationWarning`.

    Parameters
    ----------
    x, y : ndarray of shape (..., d)
        Non-zero vectors.

    Returns
    -------
    ndarray of shape (...)
        :func:`vector_angle` of ``x`` and ``y`` (radians).

    Examples
    --------
    >>> import warnings
    >>> from invpose.imaging import angle_between
    >>> with warnings.catch_warnings(record=True) as caught:
    ...     warnings.simplefilter("always")
    ...     angle = angle_between([1.0, 0.0], [0.0, 1.0])
    >>> round(float(angle), 6), caught[0].category.__name__
    (1.570796, 'DeprecationWarning')
    """
    warnings.warn(
        "invpose.imaging.angle_between is deprecated; use invpose.imaging.vector_angle "
        "(invpose.rotations.angle_between is the angle between two rotations, in degrees)",
        DeprecationWarning,
        stacklevel=2,
    )
    return vector_angle(x, y)


def are_parallel(u: np.ndarray, v: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """2-D direction vectors (..., 2) parallel (cross product ~ 0); kept by affine maps (lecture notes).

    Parameters
    ----------
    u, v : ndarray of shape (..., 2)
        Direction vectors.
    tol : float
        Tolerance on ``|u x v| / (|u| |v|)``.

    Returns
    -------
    ndarray of shape (...), bool

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Invarianten geometrischer Abbildungen".

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.imaging import are_parallel, planar_motion
    >>> A = planar_motion(0.3, 0.5, 0.2, k=2.0)
    >>> bool(are_parallel(A @ [1.0, 2.0], A @ [-2.0, -4.0]))  # an affine map keeps parallels
    True
    """
    u = np.asarray(u, dtype=float)
    v = np.asarray(v, dtype=float)
    cross = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    return np.abs(cross) <= tol * lengths(u) * lengths(v)


def parallel_ratio(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Signed ratio ``alpha`` with ``v = alpha u`` for parallel vectors; kept by affine maps (lecture notes).

    Parameters
    ----------
    u, v : ndarray of shape (..., d)
        Parallel vectors, ``u`` non-zero.

    Returns
    -------
    ndarray of shape (...)
        ``alpha`` with ``v = alpha u`` (least squares where not exactly parallel).

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., "Invarianten geometrischer Abbildungen".

    Examples
    --------
    >>> from invpose.imaging import parallel_ratio, planar_motion
    >>> A = planar_motion(0.3, 0.5, 0.2, k=2.0)
    >>> round(float(parallel_ratio(A @ [1.0, 2.0], A @ [-2.0, -4.0])), 6)  # an affine map keeps the ratio
    -2.0
    """
    u = np.asarray(u, dtype=float)
    v = np.asarray(v, dtype=float)
    return np.sum(u * v, axis=-1) / np.sum(u * u, axis=-1)
