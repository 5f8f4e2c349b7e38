"""Rotations in every representation used by invpose.

Conventions (see ``docs/conventions.md`` and ``docs/rotations.md``):

* rotations are **active** and act on **column vectors**, ``x' = R @ x``; "q after p" is
  ``R(q) @ R(p)``, the quaternion product ``q p``;
* quaternions are **scalar first** ``(w, x, y, z)``; conversion to and from
  :class:`scipy.spatial.transform.Rotation` always passes ``scalar_first=True``;
* Euler sequences follow scipy's case rule: ``"zxz"`` extrinsic, ``"ZXZ"`` intrinsic; the default
  ``"zxz"`` is the factorisation of the affine-group lecture notes (n.d.), "Faktorisierung der
  Drehmatrix" (``Rz(psi) Rx(theta) Rz(phi)``, angles ``(phi, theta, psi)``);
* rotation vectors are ``theta n`` (radians); Gibbs vectors are ``tan(theta/2) n``;
* names are ``X_from_Y`` (pytransform3d style); everything is batched over leading axes: a
  quaternion array has shape (..., 4), a matrix array (..., 3, 3), a vector array (..., 3).

Cayley-Klein parameters (Canterakis (1995), Sec. 4.2): a pair of complex numbers ``(a, b)`` with
``|a|^2 + |b|^2 = 1``; ``(a, b)`` and ``(-a, -b)`` give the same matrix ``P(a, b)``. Checked numerically
against scipy: ``a = w + j z`` and ``b = x + j y`` for the unit quaternion ``(w, x, y, z)``.
The SU(2) matrix ``[[a, b], [-b*, a*]]`` composes like the quaternion (``U(q) U(p) = U(q p)``).

References
----------
.. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects" (in
   German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 4.2.
.. [2] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
   mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.1, eqs. (2.2)-(2.30).
.. [3] "Die Gruppe der affinen Abbildungen", lecture notes, n.d., section "Faktorisierung der Drehmatrix".
"""

from __future__ import annotations

import numpy as np

from ._gibbs import (
    compose_gibbs,
    gibbs_from_matrix,
    gibbs_from_quaternion,
    matrix_from_gibbs,
    quaternion_from_gibbs,
    rotor_between,
    unit_vectors,
)
from ._quaternion import (
    as_quaternion,
    as_rotation_matrix,
    axis_angle_from_quaternion,
    euler_from_matrix,
    matrix_from_euler,
    matrix_from_quaternion,
    matrix_from_rotvec,
    quaternion_apply,
    quaternion_canonical,
    quaternion_conjugate,
    quaternion_from_axis_angle,
    quaternion_from_matrix,
    quaternion_of_orthogonal,
    quaternion_from_rotvec,
    quaternion_inverse,
    quaternion_product,
    rotvec_from_matrix,
    rotvec_from_quaternion,
)
__all__ = [
    "as_quaternion",
    "as_rotation_matrix",
    "quaternion_product",
    "quaternion_conjugate",
    "quaternion_inverse",
    "quaternion_apply",
    "quaternion_canonical",
    "matrix_from_quaternion",
    "quaternion_from_matrix",
    "quaternion_of_orthogonal",
    "quaternion_from_axis_angle",
    "axis_angle_from_quaternion",
    "matrix_from_rotvec",
    "rotvec_from_matrix",
    "quaternion_from_rotvec",
    "rotvec_from_quaternion",
    "matrix_from_euler",
    "euler_from_matrix",
    "gibbs_from_quaternion",
    "quaternion_from_gibbs",
    "matrix_from_gibbs",
    "gibbs_from_matrix",
    "compose_gibbs",
    "rotor_between",
    "unit_vectors",
    "matrix_from_cayley_klein",
    "cayley_klein_from_quaternion",
    "quaternion_from_cayley_klein",
    "cayley_klein_from_matrix",
    "su2_from_cayley_klein",
    "compose_cayley_klein",
    "random_rotoreflection",
    "angle_between",
]


def matrix_from_cayley_klein(a: np.ndarray | complex, b: np.ndarray | complex) -> np.ndarray:
    """Rotation matrix ``P(a, b)`` of Canterakis (1995), Sec. 4.2 (the matrix before eq. (18)).

    Parameters
    ----------
    a, b : complex or complex ndarray of shape (...)
        Cayley-Klein parameters with ``|a|^2 + |b|^2 = 1``.

    Returns
    -------
    ndarray of shape (..., 3, 3)
        ``[[Re(a^2+b^2), -Im(a^2-b^2), 2 Im(ab)], [Im(a^2+b^2), Re(a^2-b^2), -2 Re(ab)],
        [2 Im(a b*), 2 Re(a b*), |a|^2-|b|^2]]``. ``P(a*, -b)`` is its inverse; ``P(1, 0) = I``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 4.2.

    Examples
    --------
    >>> from invpose.rotations import matrix_from_cayley_klein
    >>> a = b = np.sqrt(0.5)  # 90 degrees about the x axis
    >>> print(np.round(matrix_from_cayley_klein(a, b), 12) + 0.0)
    [[ 1.  0.  0.]
     [ 0.  0. -1.]
     [ 0.  1.  0.]]
    """
    one = np.isscalar(a) and np.isscalar(b)  # one rotation: Python complex arithmetic, no array temporaries
    a, b = (complex(a), complex(b)) if one else (np.asarray(a, dtype=complex), np.asarray(b, dtype=complex))
    s, d, ab, abc = a * a + b * b, a * a - b * b, a * b, a * b.conjugate()
    rows = [
        [s.real, -d.imag, 2 * ab.imag],
        [s.imag, d.real, -2 * ab.real],
        [2 * abc.imag, 2 * abc.real, (a * a.conjugate() - b * b.conjugate()).real],
    ]
    return np.array(rows) if one else np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def cayley_klein_from_quaternion(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cayley-Klein ``(a, b) = (w + j z, x + j y)`` from quaternions (..., 4), scalar first.

    The correspondence with the ``P(a, b)`` of Canterakis (1995), Sec. 4.2, is checked numerically against
    scipy (the report gives ``P`` only). Quaternions are scaled to unit length.

    Parameters
    ----------
    q : array_like of shape (..., 4)
        Quaternions, scalar first.

    Returns
    -------
    a, b : complex ndarray of shape (...)
        ``a = w + j z``, ``b = x + j y``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 4.2.

    Examples
    --------
    >>> from invpose.rotations import (cayley_klein_from_quaternion, matrix_from_cayley_klein,
    ...                                matrix_from_quaternion)
    >>> q = np.array([0.5, 0.5, -0.5, 0.5])
    >>> a, b = cayley_klein_from_quaternion(q)
    >>> bool(np.allclose(matrix_from_cayley_klein(a, b), matrix_from_quaternion(q)))
    True
    """
    q = as_quaternion(q)
    return q[..., 0] + 1j * q[..., 3], q[..., 1] + 1j * q[..., 2]


def quaternion_from_cayley_klein(a: np.ndarray | complex, b: np.ndarray | complex) -> np.ndarray:
    """Unit quaternion (..., 4), scalar first, from Cayley-Klein ``(a, b)``; inverse of the above.

    Parameters
    ----------
    a, b : complex or complex ndarray of shape (...)
        Cayley-Klein parameters with ``|a|^2 + |b|^2 = 1``; broadcast against each other.

    Returns
    -------
    ndarray of shape (..., 4)
        ``(w, x, y, z) = (Re a, Re b, Im b, Im a)``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 4.2.

    Examples
    --------
    >>> from invpose.rotations import cayley_klein_from_quaternion, quaternion_from_cayley_klein
    >>> q = np.array([0.5, 0.5, -0.5, 0.5])
    >>> print(quaternion_from_cayley_klein(*cayley_klein_from_quaternion(q)))
    [ 0.5  0.5 -0.5  0.5]
    """
    a = np.asarray(a, dtype=complex)
    b = np.asarray(b, dtype=complex)
    a, b = np.broadcast_arrays(a, b)
    return np.stack([a.real, b.real, b.imag, a.imag], axis=-1)


def cayley_klein_from_matrix(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cayley-Klein ``(a, b)`` with ``P(a, b) = matrix`` (proper rotations, (..., 3, 3)).

    The sign is fixed so that the quaternion has ``w >= 0`` (scipy's canonical form).

    Parameters
    ----------
    matrix : array_like of shape (..., 3, 3)
        Rotation matrices (``det > 0``).

    Returns
    -------
    a, b : complex ndarray of shape (...)
        Cayley-Klein parameters, ``|a|^2 + |b|^2 = 1``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 4.2.

    Examples
    --------
    >>> from invpose.rotations import cayley_klein_from_matrix, matrix_from_cayley_klein, matrix_from_rotvec
    >>> R = matrix_from_rotvec([0.3, -0.4, 1.2])
    >>> bool(np.allclose(matrix_from_cayley_klein(*cayley_klein_from_matrix(R)), R))
    True
    """
    return cayley_klein_from_quaternion(quaternion_from_matrix(matrix))


def su2_from_cayley_klein(a: np.ndarray | complex, b: np.ndarray | complex) -> np.ndarray:
    """The SU(2) matrix ``U(a, b) = [[a, b], [-b*, a*]]`` (..., 2, 2) (Canterakis (1995), Sec. 4.2: the
    "Homomorphismus von SO(3) zu der speziellen unitaeren Gruppe SU(2)"); ``U(q) U(p) = U(q p)`` with
    ``(a, b)`` from :func:`cayley_klein_from_quaternion`, and ``U`` and ``-U`` give the same rotation.

    Parameters
    ----------
    a, b : complex or complex ndarray of shape (...)
        Cayley-Klein parameters; broadcast against each other.

    Returns
    -------
    complex ndarray of shape (..., 2, 2)
        ``[[a, b], [-b*, a*]]``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 4.2.

    Examples
    --------
    >>> from invpose.rotations import su2_from_cayley_klein
    >>> U = su2_from_cayley_klein(0.6, 0.8j)
    >>> bool(np.allclose(U @ U.conj().T, np.eye(2))), round(float(np.linalg.det(U).real), 12)
    (True, 1.0)
    """
    a = np.asarray(a, dtype=complex)
    b = np.asarray(b, dtype=complex)
    a, b = np.broadcast_arrays(a, b)
    return np.stack([np.stack([a, b], -1), np.stack([-np.conj(b), np.conj(a)], -1)], -2)


def compose_cayley_klein(a1, b1, a2, b2) -> tuple[np.ndarray, np.ndarray]:
    """``(a, b)`` of "1 after 2", ``P(a, b) = P(a1, b1) @ P(a2, b2)``: the SU(2) product
    ``a = a1 a2 - b1 b2*``, ``b = a1 b2 + b1 a2*`` (first row of ``U(a1, b1) U(a2, b2)``).

    Parameters
    ----------
    a1, b1, a2, b2 : complex or complex ndarray of shape (...)
        Cayley-Klein parameters of the rotation applied second (1) and first (2).

    Returns
    -------
    a, b : complex ndarray of shape (...)
        Python complex numbers where all four inputs are Python numbers (the refinement's inner loop).

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 4.2.

    Examples
    --------
    >>> from invpose.rotations import cayley_klein_from_matrix, compose_cayley_klein, matrix_from_cayley_klein
    >>> from invpose.rotations import matrix_from_rotvec
    >>> R1, R2 = matrix_from_rotvec([0.2, 0.0, 0.5]), matrix_from_rotvec([0.0, -0.7, 0.1])
    >>> a, b = compose_cayley_klein(*cayley_klein_from_matrix(R1), *cayley_klein_from_matrix(R2))
    >>> bool(np.allclose(matrix_from_cayley_klein(a, b), R1 @ R2))
    True
    """
    if not all(isinstance(x, (complex, float, int)) for x in (a1, b1, a2, b2)):  # Python numbers stay so
        a1, b1, a2, b2 = (np.asarray(x, dtype=complex) for x in (a1, b1, a2, b2))
    return a1 * a2 - b1 * b2.conjugate(), a1 * b2 + b1 * a2.conjugate()


def random_rotoreflection(rng: np.random.Generator, reflection: bool | None = None) -> np.ndarray:
    """A uniformly random rotation, times ``diag(1, 1, -1)`` when ``reflection`` (random if None).

    Parameters
    ----------
    rng : numpy.random.Generator
        The random source.
    reflection : bool, optional
        ``True``: ``det = -1``; ``False``: a proper rotation; ``None``: either, with probability 1/2.

    Returns
    -------
    ndarray of shape (3, 3)
        Orthogonal; Haar-uniform on its component of O(3).

    Examples
    --------
    >>> from invpose.rotations import random_rotoreflection
    >>> R = random_rotoreflection(np.random.default_rng(0), reflection=True)
    >>> bool(np.allclose(R.T @ R, np.eye(3))), round(float(np.linalg.det(R)), 9)
    (True, -1.0)
    """
    from scipy.spatial.transform import Rotation  # lazy: scipy.spatial is slow to import

    r = Rotation.random(random_state=rng).as_matrix()
    if reflection is None:
        reflection = bool(rng.integers(2))
    if reflection:
        r = r @ np.diag([1.0, 1.0, -1.0])
    return r


def angle_between(r1: np.ndarray, r2: np.ndarray) -> float:
    """Angle in degrees of the rotation ``r1^T r2`` (both proper, or both improper).

    Parameters
    ----------
    r1, r2 : array_like of shape (3, 3)
        Orthogonal matrices.

    Returns
    -------
    float
        Degrees in [0, 180]; 180 where the determinants differ, NaN for a non-finite input.

    Examples
    --------
    >>> from invpose.rotations import angle_between, matrix_from_rotvec
    >>> round(angle_between(np.eye(3), matrix_from_rotvec([0.0, 0.0, np.radians(30.0)])), 9)
    30.0
    """
    d = np.asarray(r1).T @ np.asarray(r2)
    if not np.all(np.isfinite(d)):
        return float("nan")
    if np.linalg.det(d) < 0:
        return 180.0
    c = np.clip((np.trace(d) - 1.0) / 2.0, -1.0, 1.0)
    # acos is ill-conditioned near 0: use the skew part for small angles
    s = np.linalg.norm([d[2, 1] - d[1, 2], d[0, 2] - d[2, 0], d[1, 0] - d[0, 1]]) / 2.0
    return float(np.degrees(np.arctan2(s, c)))
