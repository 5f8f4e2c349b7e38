"""Unit quaternions (scalar first), matrices, rotation vectors and Euler angles; see
:mod:`invpose.rotations` for the conventions. Public names are re-exported there.

Sources: the quaternions of Rosenhahn (1999), Sec. 2.1 (eqs. (2.9)-(2.30)); the z-x-z Euler factorisation
of the affine-group lecture notes (n.d.), "Faktorisierung der Drehmatrix"; Markley (2008) for the
matrix-to-quaternion choice of :func:`quaternion_of_orthogonal`.
"""

from __future__ import annotations

import math
import warnings
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ._checks import _as_array, _check_seq, _scipy_rotation

if TYPE_CHECKING:
    from scipy.spatial.transform import Rotation


def as_quaternion(q: np.ndarray, *, normalize: bool = True) -> np.ndarray:
    """Check quaternions (..., 4), scalar first, and scale them to unit length.

    Parameters
    ----------
    q : array_like of shape (..., 4)
        Quaternions, scalar first.
    normalize : bool, keyword-only
        Scale each to unit length (default); ``False`` only checks shape and finiteness.

    Returns
    -------
    ndarray of shape (..., 4)
        Float quaternions, unit where ``normalize``.

    Raises
    ------
    InputError
        On a wrong shape, a non-finite entry or a zero quaternion.

    Examples
    --------
    >>> from invpose.rotations import as_quaternion
    >>> print(as_quaternion([2.0, 0.0, 0.0, 0.0]))
    [1. 0. 0. 0.]
    """
    q = _as_array(q, (4,), "quaternions")
    if not normalize:
        return q
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(n == 0):
        raise InputError("quaternions must be non-zero")
    return q / n


def as_rotation_matrix(m: np.ndarray) -> np.ndarray:
    """Check rotation matrices (..., 3, 3): finite, proper (``det > 0``).

    Parameters
    ----------
    m : array_like of shape (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    ndarray of shape (..., 3, 3)
        The matrices as floats (not re-orthonormalized).

    Raises
    ------
    InputError
        On a wrong shape, a non-finite entry or ``det <= 0``.

    Examples
    --------
    >>> from invpose.rotations import as_rotation_matrix
    >>> as_rotation_matrix(np.eye(3)).shape
    (3, 3)
    """
    m = _as_array(m, (3, 3), "rotation matrices")
    if np.any(np.linalg.det(m) <= 0):
        raise InputError("rotation matrices must have det > 0 (use a reflection separately)")
    return m


def _rotation(q: np.ndarray) -> Rotation:
    return _scipy_rotation().from_quat(q, scalar_first=True)


def quaternion_product(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Hamilton product ``q p`` ("q after p" as rotations), scalar first.

    Rosenhahn (1999), eqs. (2.26), (2.30):
    ``q p = (q0 p0 - q.p) + (q0 p + p0 q + q x p) I``.

    Parameters
    ----------
    q, p : ndarray of shape (..., 4)
        Quaternions (not necessarily unit); broadcast against each other.

    Returns
    -------
    ndarray of shape (..., 4)
        ``q p``, scalar first.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.26),
       (2.30).

    Examples
    --------
    >>> from invpose.rotations import quaternion_product
    >>> i, j = [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]
    >>> print(quaternion_product(i, j))  # i j = k
    [0. 0. 0. 1.]
    """
    q = as_quaternion(q, normalize=False)
    p = as_quaternion(p, normalize=False)
    q0, qv = q[..., :1], q[..., 1:]
    p0, pv = p[..., :1], p[..., 1:]
    w = q0 * p0 - np.sum(qv * pv, axis=-1, keepdims=True)
    v = q0 * pv + p0 * qv + np.cross(qv, pv)
    return np.concatenate([np.broadcast_to(w, v.shape[:-1] + (1,)), v], axis=-1)


def quaternion_conjugate(q: np.ndarray) -> np.ndarray:
    """``q* = (q0, -q)``, shape (..., 4); the inverse rotation for unit quaternions.

    Parameters
    ----------
    q : array_like of shape (..., 4)
        Quaternions, scalar first (any length).

    Returns
    -------
    ndarray of shape (..., 4)
        ``(q0, -q1, -q2, -q3)``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.1.

    Examples
    --------
    >>> from invpose.rotations import quaternion_conjugate
    >>> print(quaternion_conjugate([1.0, 2.0, 3.0, 4.0]))
    [ 1. -2. -3. -4.]
    """
    q = as_quaternion(q, normalize=False)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quaternion_inverse(q: np.ndarray) -> np.ndarray:
    """``q^-1 = q* / |q|^2``, shape (..., 4) (Rosenhahn (1999), eq. (2.16), uses it in ``q x q^-1``).

    Parameters
    ----------
    q : array_like of shape (..., 4)
        Non-zero quaternions, scalar first.

    Returns
    -------
    ndarray of shape (..., 4)
        ``q^-1``, with ``q q^-1 = 1``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.16).

    Examples
    --------
    >>> from invpose.rotations import quaternion_inverse, quaternion_product
    >>> q = np.array([1.0, 2.0, 3.0, 4.0])
    >>> print(np.round(quaternion_product(q, quaternion_inverse(q)), 12) + 0.0)
    [1. 0. 0. 0.]
    """
    q = as_quaternion(q, normalize=False)
    n2 = np.sum(q * q, axis=-1, keepdims=True)
    if np.any(n2 == 0):
        raise InputError("quaternions must be non-zero")
    return quaternion_conjugate(q) / n2


def quaternion_apply(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors: the vector part of ``q (v . I) q^-1`` (Rosenhahn (1999), eqs. (2.16)-(2.20)).

    Parameters
    ----------
    q : ndarray of shape (..., 4)
        Quaternions, scalar first (scaled to unit length here).
    v : ndarray of shape (..., 3)
        Vectors; broadcast against ``q``.

    Returns
    -------
    ndarray of shape (..., 3)
        ``R(q) @ v``, computed as ``v + 2 w (u x v) + 2 u x (u x v)`` with ``q = (w, u)``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 2.2, eqs.
       (2.16)-(2.20).

    Examples
    --------
    >>> from invpose.rotations import quaternion_apply, quaternion_from_axis_angle
    >>> q = quaternion_from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)
    >>> print(np.round(quaternion_apply(q, [1.0, 0.0, 0.0]), 12) + 0.0)  # x -> y about z
    [0. 1. 0.]
    """
    q = as_quaternion(q)
    v = _as_array(v, (3,), "vectors")
    w, u = q[..., :1], q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def quaternion_canonical(q: np.ndarray) -> np.ndarray:
    """The representative of ``+-q`` with ``w > 0`` (or the first non-zero entry positive), unit.

    Parameters
    ----------
    q : array_like of shape (..., 4)
        Non-zero quaternions, scalar first.

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions, the first non-zero entry positive.

    Examples
    --------
    >>> from invpose.rotations import quaternion_canonical
    >>> print(quaternion_canonical([0.0, -2.0, 0.0, 0.0]) + 0.0)
    [0. 1. 0. 0.]
    """
    q = as_quaternion(q)
    nz = np.abs(q) > 1e-15
    first = np.take_along_axis(q, np.argmax(nz, axis=-1)[..., None], axis=-1)
    return np.where(first < 0, -q, q)


def matrix_from_quaternion(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of quaternions (..., 4), scalar first (scipy; Rosenhahn (1999), Lemma 2.2).

    Parameters
    ----------
    q : array_like of shape (..., 4)
        Quaternions, scalar first (scaled to unit length here).

    Returns
    -------
    ndarray of shape (..., 3, 3)
        Proper rotation matrices.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 2.2, eqs.
       (2.16)-(2.25).

    Examples
    --------
    >>> from invpose.rotations import matrix_from_quaternion, quaternion_from_matrix
    >>> q = np.array([0.5, 0.5, 0.5, 0.5])  # 120 degrees about (1, 1, 1)
    >>> print(np.round(matrix_from_quaternion(q), 12) + 0.0)
    [[0. 0. 1.]
     [1. 0. 0.]
     [0. 1. 0.]]
    >>> bool(np.allclose(quaternion_from_matrix(matrix_from_quaternion(q)), q))
    True
    """
    return _rotation(as_quaternion(q)).as_matrix()


def quaternion_from_matrix(m: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4), scalar first, canonical ``w >= 0``, of rotation matrices (..., 3, 3).

    Parameters
    ----------
    m : array_like of shape (..., 3, 3)
        Rotation matrices (``det > 0``).

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions, scalar first, ``w >= 0``.

    Examples
    --------
    >>> from invpose.rotations import quaternion_from_matrix
    >>> print(quaternion_from_matrix(np.eye(3)))
    [1. 0. 0. 0.]
    """
    return _scipy_rotation().from_matrix(as_rotation_matrix(m)).as_quat(canonical=True, scalar_first=True)


def quaternion_of_orthogonal(m: np.ndarray) -> np.ndarray:
    """Canonical unit quaternions (..., 4), scalar first, of rotation matrices (..., 3, 3) that are
    orthogonal to rounding, in closed form: of the four expressions ``(1 + tr, m21 - m12, ...) = 4 w q``,
    ``(m21 - m12, 1 + 2 m00 - tr, ...) = 4 x q``, ... the one with the largest ``w^2, x^2, y^2, z^2``
    (Markley's choice, as scipy's ``Rotation.from_matrix(assume_valid=True)``), normalized, then the
    first non-zero component made positive (scipy's canonical form).

    :func:`quaternion_from_matrix` (scipy) first orthogonalizes its input, for ~0.2 ms a call: this
    is for the hot loops (alignment hypotheses, refinement starts) whose matrices are products and
    decompositions of rotations. Not re-orthonormalized: no input check.

    Parameters
    ----------
    m : ndarray of shape (..., 3, 3)
        Proper rotations.

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions, scalar first, the first non-zero entry positive.

    References
    ----------
    .. [1] F. L. Markley, "Unit quaternion from rotation matrix", Journal of Guidance, Control, and Dynamics
       31(2), 440-442, 2008.

    Examples
    --------
    >>> from invpose.rotations import matrix_from_rotvec, quaternion_from_matrix, quaternion_of_orthogonal
    >>> R = matrix_from_rotvec([[0.3, -2.0, 1.0], [np.pi, 0.0, 0.0]])
    >>> bool(np.allclose(quaternion_of_orthogonal(R), quaternion_from_matrix(R), atol=1e-15))
    True
    """
    m = np.asarray(m, dtype=float)
    if m.shape == (3, 3):  # one matrix: Python floats, no array temporaries
        return np.array(_quaternion_of_rows(*m.tolist()))
    flat = m.reshape(-1, 9)
    return np.array([_quaternion_of_rows(*r.reshape(3, 3).tolist()) for r in flat]).reshape(*m.shape[:-2], 4)


def _quaternion_of_rows(r0: list[float], r1: list[float], r2: list[float]) -> tuple[float, ...]:
    """:func:`quaternion_of_orthogonal` of one matrix given by its rows."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = r0, r1, r2
    tr = m00 + m11 + m22
    wx, wy, wz = m21 - m12, m02 - m20, m10 - m01
    big = max(m00, m11, m22, tr)
    if big == tr:
        q = (1 + tr, wx, wy, wz)
    elif big == m00:
        q = (wx, 1 + 2 * m00 - tr, m01 + m10, m02 + m20)
    elif big == m11:
        q = (wy, m01 + m10, 1 + 2 * m11 - tr, m12 + m21)
    else:
        q = (wz, m02 + m20, m12 + m21, 1 + 2 * m22 - tr)
    n = math.sqrt(sum(x * x for x in q))
    first = next((x for x in q if x != 0.0), 1.0)
    n = -n if first < 0 else n
    return tuple(x / n + 0.0 for x in q)  # + 0.0: no negative zeros


def quaternion_from_axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """``q = (cos(theta/2), sin(theta/2) n)`` (Rosenhahn (1999), eqs. (2.9), (2.10)).

    Parameters
    ----------
    axis : ndarray of shape (..., 3)
        Rotation axes (scaled to unit length here).
    angle : ndarray of shape (...)
        Angles in radians, right-handed about the axis.

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions, scalar first.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.9),
       (2.10).

    Examples
    --------
    >>> from invpose.rotations import quaternion_from_axis_angle
    >>> print(np.round(quaternion_from_axis_angle([0.0, 0.0, 2.0], np.pi), 12) + 0.0)
    [0. 0. 0. 1.]
    """
    axis = _as_array(axis, (3,), "axes")
    n = np.linalg.norm(axis, axis=-1, keepdims=True)
    if np.any(n == 0):
        raise InputError("axes must be non-zero")
    half = 0.5 * np.asarray(angle, dtype=float)[..., None]
    v = np.sin(half) * axis / n
    return np.concatenate([np.broadcast_to(np.cos(half), v.shape[:-1] + (1,)), v], axis=-1)


def axis_angle_from_quaternion(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse of :func:`quaternion_from_axis_angle`: unit axes (..., 3), angles (...) in [0, pi].

    The identity gives the axis (1, 0, 0) and angle 0.

    Parameters
    ----------
    q : array_like of shape (..., 4)
        Quaternions, scalar first.

    Returns
    -------
    axis : ndarray of shape (..., 3)
        Unit rotation axes.
    angle : ndarray of shape (...)
        Radians, in [0, pi].

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.9),
       (2.10).

    Examples
    --------
    >>> from invpose.rotations import axis_angle_from_quaternion, quaternion_from_axis_angle
    >>> axis, angle = axis_angle_from_quaternion(quaternion_from_axis_angle([0.0, 3.0, 0.0], 0.5))
    >>> print(np.round(axis, 12) + 0.0, round(float(angle), 12))
    [0. 1. 0.] 0.5
    """
    rv = rotvec_from_quaternion(q)
    ang = np.linalg.norm(rv, axis=-1)
    axis = np.where(ang[..., None] > 0, rv / np.where(ang > 0, ang, 1.0)[..., None], [1.0, 0.0, 0.0])
    return axis, ang


def matrix_from_rotvec(r: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) of rotation vectors ``theta n`` (..., 3), radians (scipy).

    Parameters
    ----------
    r : array_like of shape (..., 3)
        Rotation vectors (axis times angle in radians).

    Returns
    -------
    ndarray of shape (..., 3, 3)
        Proper rotation matrices.

    Examples
    --------
    >>> from invpose.rotations import matrix_from_rotvec, rotvec_from_matrix
    >>> r = np.array([0.1, -0.2, 0.3])
    >>> bool(np.allclose(rotvec_from_matrix(matrix_from_rotvec(r)), r))
    True
    """
    return _scipy_rotation().from_rotvec(_as_array(r, (3,), "rotation vectors")).as_matrix()


def rotvec_from_matrix(m: np.ndarray) -> np.ndarray:
    """Rotation vectors ``theta n`` (..., 3), ``theta`` in [0, pi], of rotation matrices (scipy).

    Parameters
    ----------
    m : array_like of shape (..., 3, 3)
        Rotation matrices (``det > 0``).

    Returns
    -------
    ndarray of shape (..., 3)
        Rotation vectors, radians.

    Examples
    --------
    >>> from invpose.rotations import rotvec_from_matrix
    >>> Rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    >>> print(np.round(rotvec_from_matrix(Rz) / np.pi, 12) + 0.0)
    [0.  0.  0.5]
    """
    return _scipy_rotation().from_matrix(as_rotation_matrix(m)).as_rotvec()


def quaternion_from_rotvec(r: np.ndarray) -> np.ndarray:
    """Unit quaternions (..., 4), scalar first, ``w >= 0``, of rotation vectors (..., 3).

    Parameters
    ----------
    r : array_like of shape (..., 3)
        Rotation vectors (axis times angle in radians).

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions, scalar first, ``w >= 0``.

    Examples
    --------
    >>> from invpose.rotations import quaternion_from_rotvec
    >>> print(np.round(quaternion_from_rotvec([np.pi, 0.0, 0.0]), 12) + 0.0)
    [0. 1. 0. 0.]
    """
    rotation = _scipy_rotation().from_rotvec(_as_array(r, (3,), "rotation vectors"))
    return rotation.as_quat(canonical=True, scalar_first=True)


def rotvec_from_quaternion(q: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3), ``theta`` in [0, pi], of quaternions (..., 4), scalar first.

    Parameters
    ----------
    q : array_like of shape (..., 4)
        Quaternions, scalar first (scaled to unit length here).

    Returns
    -------
    ndarray of shape (..., 3)
        Rotation vectors, radians.

    Examples
    --------
    >>> from invpose.rotations import quaternion_from_rotvec, rotvec_from_quaternion
    >>> r = np.array([0.3, 0.2, -0.1])
    >>> bool(np.allclose(rotvec_from_quaternion(quaternion_from_rotvec(r)), r))
    True
    """
    return _rotation(as_quaternion(q)).as_rotvec()


def matrix_from_euler(angles: np.ndarray, seq: str = "zxz", *, degrees: bool = False) -> np.ndarray:
    """Rotation matrices from Euler angles, scipy's case rule.

    Lower case ``seq`` is **extrinsic** (axes fixed in space; the first angle is applied first, so
    ``"zxz"``, ``(phi, theta, psi)`` gives ``Rz(psi) Rx(theta) Rz(phi)``); upper case is
    **intrinsic** (axes move with the body; ``"ZXZ"``, ``(a, b, c)`` gives ``Rz(a) Rx(b) Rz(c)``).

    The default is the z-x-z factorisation of the affine-group lecture notes (n.d.), "Faktorisierung
    der Drehmatrix": ``A = Rz(psi) Rx(theta) Rz(phi)`` with the angles in the order of application
    (phi: Reine Drehung, theta: Nutation, psi: Praezession), i.e. ``matrix_from_euler((phi, theta,
    psi), "zxz")``. The single-axis matrices are Rosenhahn (1999), eqs. (2.2)-(2.4).

    Parameters
    ----------
    angles : ndarray of shape (..., 3)
        The three angles, in the order of ``seq``.
    seq : str
        Three of ``xyz`` (extrinsic) or of ``XYZ`` (intrinsic), e.g. ``"zxz"``, ``"ZYX"``, ``"xyz"``.
    degrees : bool, keyword-only
        Angles in degrees instead of radians.

    Returns
    -------
    ndarray of shape (..., 3, 3)
        Proper rotation matrices.

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., section "Faktorisierung der Drehmatrix".
    .. [2] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.2)-(2.4).

    Examples
    --------
    >>> from invpose.rotations import euler_from_matrix, matrix_from_euler
    >>> R = matrix_from_euler([30.0, 45.0, 60.0], "zxz", degrees=True)
    >>> print(np.round(euler_from_matrix(R, "zxz", degrees=True), 9) + 0.0)
    [30. 45. 60.]
    """
    angles = _as_array(angles, (3,), "Euler angles")
    return _scipy_rotation().from_euler(_check_seq(seq), angles, degrees=degrees).as_matrix()


def euler_from_matrix(m: np.ndarray, seq: str = "zxz", *, degrees: bool = False) -> np.ndarray:
    """Euler angles (..., 3) of rotation matrices, the inverse of :func:`matrix_from_euler`.

    Ranges as scipy's: first and third angle in (-pi, pi], the middle one in [0, pi] for symmetric
    sequences (``zxz``) and in [-pi/2, pi/2] for the others. At a gimbal lock (middle angle 0 or pi,
    resp. +-pi/2) only the sum or difference of the outer angles is determined: the third angle is
    set to 0 (scipy's choice, its warning silenced) and the matrix is still reproduced exactly.

    Parameters
    ----------
    m : ndarray of shape (..., 3, 3)
        Rotation matrices (``det > 0``).
    seq : str
        As :func:`matrix_from_euler`.
    degrees : bool, keyword-only
        Angles in degrees instead of radians.

    Returns
    -------
    ndarray of shape (..., 3)
        The angles, in the order of ``seq``.

    References
    ----------
    .. [1] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., section "Faktorisierung der Drehmatrix".

    Examples
    --------
    >>> from invpose.rotations import euler_from_matrix
    >>> Rx = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    >>> print(np.round(euler_from_matrix(Rx, "xyz", degrees=True), 9) + 0.0)
    [90.  0.  0.]
    """
    r = _scipy_rotation().from_matrix(as_rotation_matrix(m))
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="Gimbal lock detected", category=UserWarning)
        return r.as_euler(_check_seq(seq), degrees=degrees)
