"""G(3,0,0): rotors, the sandwich product, quaternions, and the incidence algebra of P^2 (Rosenhahn (1999), ch. 2).

A thin layer over kingdon's ``Algebra(3, 0, 0)``: functions take and return numpy arrays
(batched over leading axes, real or complex where it makes sense) or kingdon multivectors.

Basis and sign conventions (checked in ``tests/ga/test_g3.py``)
---------------------------------------------------------------
* Rosenhahn's ``sigma_1, sigma_2, sigma_3`` are kingdon's ``e1, e2, e3``; ``I = sigma_1 sigma_2 sigma_3``
  = ``e123``, ``I^2 = -1``. Rosenhahn's bivector basis ``sigma_2 sigma_3, sigma_3 sigma_1, sigma_1 sigma_2``
  is kingdon's ``e23, -e13, e12``; the bivector of a vector ``v`` is its dual ``I v``
  (:func:`bivector_from_vector`).
* Quaternion units (Rosenhahn (1999), eqs. (2.41)-(2.43)): ``i = -sigma_2 sigma_3``,
  ``j = -sigma_3 sigma_1``, ``k = -sigma_1 sigma_2``. This is an algebra isomorphism of the even
  subalgebra onto the quaternions, and the rotor ``R = w - I u`` of the unit quaternion ``(w, u)``
  turns vectors exactly as the quaternion does: ``R x R~ = q x q^-1`` (scalar-first ``(w, u)``,
  active, as in :mod:`invpose.rotations`). So Rosenhahn's eq. (2.74) ``R = cos(theta/2) +
  sin(theta/2) n`` (``n`` a unit bivector) turns by ``theta`` about the axis ``-I^-1 n``, i.e. by
  ``-theta`` about the vector whose dual is ``n``.

References
----------
.. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
   mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Secs. 2.3, 2.6.2, eqs.
   (2.39)-(2.56), (2.133)-(2.147).
"""

from __future__ import annotations

import numpy as np

from .. import rotations as _rot
from ._kingdon import algebra as _algebra
from ._kingdon import MultiVector, coeff, mv, stack, vec
from ._kingdon import unit as _unit

__all__ = [
    "algebra",
    "vector",
    "vector_coordinates",
    "bivector_from_vector",
    "vector_from_bivector",
    "rotor_from_quaternion",
    "quaternion_from_rotor",
    "sandwich",
    "rotate",
    "rotor_between",
    "dual",
    "join",
    "meet",
    "bracket",
]

_BIV = ("e23", "e13", "e12")
_BIV_SIGN = (1.0, -1.0, 1.0)  # sigma2 sigma3 = e23, sigma3 sigma1 = -e13, sigma1 sigma2 = e12


def algebra():
    """kingdon's ``Algebra(3, 0, 0)`` (cached).

    Returns
    -------
    kingdon.Algebra
        The same object on every call.

    Examples
    --------
    >>> from invpose.ga import g3
    >>> g3.algebra() is g3.algebra(), g3.algebra().d
    (True, 3)
    """
    return _algebra(3, 0, 0)


def vector(v: np.ndarray) -> MultiVector:
    """The vector ``v1 sigma_1 + v2 sigma_2 + v3 sigma_3`` for v of shape (..., 3), real or complex.

    Parameters
    ----------
    v : ndarray of shape (..., 3), real or complex
        Coordinates on ``sigma_1, sigma_2, sigma_3``.

    Returns
    -------
    kingdon MultiVector
        Grade 1, batched over (...).

    Examples
    --------
    >>> from invpose.ga import g3
    >>> x = g3.vector([1.0, 2.0, 2.0])
    >>> float((x * x).e)  # the geometric square of a vector is its squared length
    9.0
    """
    v = vec(v)
    return mv(algebra(), {"e1": v[..., 0], "e2": v[..., 1], "e3": v[..., 2]})


def vector_coordinates(x: MultiVector) -> np.ndarray:
    """The grade-1 coefficients ``(x1, x2, x3)`` of a multivector, shape (..., 3).

    Parameters
    ----------
    x : kingdon MultiVector
        Any multivector of G(3,0,0).

    Returns
    -------
    ndarray of shape (..., 3)
        The coefficients on ``sigma_1, sigma_2, sigma_3``.

    Examples
    --------
    >>> from invpose.ga import g3
    >>> g3.vector_coordinates(g3.vector([1.0, 2.0, 3.0])).tolist()
    [1.0, 2.0, 3.0]
    """
    return stack(x, ("e1", "e2", "e3"))


def bivector_from_vector(v: np.ndarray) -> MultiVector:
    """``I v = v1 sigma_2 sigma_3 + v2 sigma_3 sigma_1 + v3 sigma_1 sigma_2`` (Rosenhahn (1999), eqs. (2.39)-(2.43)).

    Parameters
    ----------
    v : ndarray of shape (..., 3), real or complex
        The vector whose dual is wanted.

    Returns
    -------
    kingdon MultiVector
        Grade 2, batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.39)-(2.43).

    Examples
    --------
    >>> from invpose.ga import g3
    >>> b = g3.bivector_from_vector([0.0, 0.0, 1.0])
    >>> float(b.e12), g3.vector_from_bivector(b).tolist()
    (1.0, [0.0, 0.0, 1.0])
    """
    v = vec(v)
    return mv(algebra(), {b: s * v[..., k] for k, (b, s) in enumerate(zip(_BIV, _BIV_SIGN))})


def vector_from_bivector(b: MultiVector) -> np.ndarray:
    """Inverse of :func:`bivector_from_vector`: the coefficients on ``sigma_2 sigma_3, sigma_3 sigma_1,
    sigma_1 sigma_2``, shape (..., 3).

    Parameters
    ----------
    b : kingdon MultiVector
        A bivector (other grades are ignored).

    Returns
    -------
    ndarray of shape (..., 3)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.39)-(2.43).

    Examples
    --------
    >>> from invpose.ga import g3
    >>> g3.vector_from_bivector(g3.bivector_from_vector([1.0, -2.0, 3.0])).tolist()
    [1.0, -2.0, 3.0]
    """
    return stack(b, _BIV, _BIV_SIGN)


def rotor_from_quaternion(q: np.ndarray) -> MultiVector:
    """The rotor ``R = w - x sigma_2 sigma_3 - y sigma_3 sigma_1 - z sigma_1 sigma_2`` of q = (w, x, y, z).

    Rosenhahn (1999), eqs. (2.41)-(2.43) (``i = -sigma_2 sigma_3`` etc.), so that
    ``R v R~`` is ``R(q) @ v``.

    Parameters
    ----------
    q : ndarray of shape (..., 4)
        Quaternions, scalar first (scaled to unit length here).

    Returns
    -------
    kingdon MultiVector
        Even: scalar and bivector parts, batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.41)-(2.43).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.ga import g3
    >>> q = np.array([np.cos(0.4), 0.0, 0.0, np.sin(0.4)])  # 0.8 rad about z
    >>> R = g3.rotor_from_quaternion(q)
    >>> np.allclose(g3.rotate(R, [1.0, 0.0, 0.0]), Rotation.from_rotvec([0.0, 0.0, 0.8]).apply([1.0, 0.0, 0.0]))
    True
    """
    q = _rot.as_quaternion(q)
    parts = {"e": q[..., 0]}
    parts.update({b: -s * q[..., k + 1] for k, (b, s) in enumerate(zip(_BIV, _BIV_SIGN))})
    return mv(algebra(), parts)


def quaternion_from_rotor(r: MultiVector) -> np.ndarray:
    """Inverse of :func:`rotor_from_quaternion`: (..., 4), scalar first (not re-normalised).

    Parameters
    ----------
    r : kingdon MultiVector
        An even multivector (scalar + bivector).

    Returns
    -------
    ndarray of shape (..., 4)
        ``(w, x, y, z)``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.41)-(2.43).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import g3
    >>> q = np.array([0.5, 0.5, -0.5, 0.5])
    >>> np.allclose(g3.quaternion_from_rotor(g3.rotor_from_quaternion(q)), q)
    True
    """
    w = coeff(r, "e")
    u = -vector_from_bivector(r)
    w = np.broadcast_to(w, u.shape[:-1])[..., None]
    return np.concatenate([w, u], axis=-1)


def sandwich(r: MultiVector, x: MultiVector) -> MultiVector:
    """The sandwich product ``R x R~`` (Rosenhahn (1999), eqs. (2.55), (2.75)); kingdon's ``R >> x``.

    Parameters
    ----------
    r : kingdon MultiVector
        A rotor (or any versor).
    x : kingdon MultiVector
        The multivector to transform.

    Returns
    -------
    kingdon MultiVector
        ``R x R~``, of the grade of ``x``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.55),
       (2.75).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import g3
    >>> R = g3.rotor_between([1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    >>> np.allclose(g3.vector_coordinates(g3.sandwich(R, g3.vector([1.0, 0.0, 0.0]))), [0.0, 1.0, 0.0])
    True
    """
    return r >> x


def rotate(r: MultiVector, v: np.ndarray) -> np.ndarray:
    """Vectors (..., 3) turned by the rotor: the coordinates of ``R v R~``.

    Parameters
    ----------
    r : kingdon MultiVector
        A rotor.
    v : ndarray of shape (..., 3)
        Vectors.

    Returns
    -------
    ndarray of shape (..., 3)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.55).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import g3
    >>> R = g3.rotor_from_quaternion([np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0])  # 90 degrees about x
    >>> np.allclose(g3.rotate(R, [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0])
    True
    """
    return vector_coordinates(sandwich(r, vector(v)))


def rotor_between(u: np.ndarray, v: np.ndarray) -> MultiVector:
    """The rotor ``R = (1 + v u) / |1 + v u|`` with ``R u R~ = v`` for unit u, v (Rosenhahn (1999), eq. (2.44)).

    The thesis writes ``(1 + b c) / |1 + b c|`` for the rotation from ``c`` to ``b``; here ``c = u`` and
    ``b = v``. ``|1 + v u|^2 = (1 + v.u)^2 + |v ^ u|^2``. The antiparallel case (``1 + v u = 0``) has
    no unique rotor and takes the half-turn of :func:`invpose.rotations.rotor_between`.

    Parameters
    ----------
    u, v : ndarray of shape (..., 3)
        Directions (scaled to unit length here).

    Returns
    -------
    kingdon MultiVector
        Even (scalar + bivector), batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 2.4, eqs.
       (2.44), (2.56).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import g3
    >>> u, v = np.array([1.0, 2.0, 2.0]) / 3.0, np.array([0.0, 0.6, 0.8])
    >>> np.allclose(g3.rotate(g3.rotor_between(u, v), u), v)
    True
    """
    u, v = np.broadcast_arrays(_unit(u, "u"), _unit(v, "v"))
    s = 1.0 + vector(v) * vector(u)  # (2.44): 1 + b c
    q = quaternion_from_rotor(s)
    n = np.linalg.norm(q, axis=-1, keepdims=True)
    anti = n < 1e-14
    q = np.where(anti, _rot.rotor_between(u, v), q / np.where(anti, 1.0, n))
    return rotor_from_quaternion(q)


def dual(a: MultiVector) -> MultiVector:
    """The dual ``A~ = A I^-1`` (Rosenhahn (1999), eq. (2.133)); for a bivector ``a ^ b`` it is the vector ``a x b``.

    Parameters
    ----------
    a : kingdon MultiVector
        Any multivector of G(3,0,0).

    Returns
    -------
    kingdon MultiVector
        ``a I^-1`` (grade ``3 - k`` for a k-vector).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.133).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import g3
    >>> a, b = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    >>> np.allclose(g3.vector_coordinates(g3.dual(g3.vector(a) ^ g3.vector(b))), np.cross(a, b))
    True
    """
    i_inv = algebra().blades["e123"].inv()
    return a * i_inv


def join(a: np.ndarray, b: np.ndarray) -> MultiVector:
    """The join of two points of P^2, the bivector ``a ^ b`` (Rosenhahn (1999), Sec. 2.6.2, "Algebra der Inzidenz").

    Parameters
    ----------
    a, b : ndarray of shape (..., 3), real or complex
        Homogeneous points (rays of R^3).

    Returns
    -------
    kingdon MultiVector
        The line as a 2-blade; ``dual(join(a, b))`` is :func:`invpose.ga.projective.join`.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import g3, projective
    >>> a, b = np.array([0.0, 0.0, 1.0]), np.array([1.0, 1.0, 1.0])
    >>> np.allclose(g3.vector_coordinates(g3.dual(g3.join(a, b))), projective.join(a, b))
    True
    """
    return vector(a) ^ vector(b)


def meet(a: MultiVector, b: MultiVector) -> np.ndarray:
    """The meet of two lines (2-blades) of P^2, ``A v B = A~ . B`` (Rosenhahn (1999), eqs. (2.145)-(2.147)).

    Returns
    -------
    ndarray of shape (..., 3)
        The intersection point; for ``A = a ^ a'``, ``B = b ^ b'`` it is
        ``[a a' b] b' - [a a' b'] b`` (2.147).

    Parameters
    ----------
    a, b : kingdon MultiVector
        Two lines of P^2 as 2-blades (e.g. from :func:`join`).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.145)-(2.147).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import g3, projective
    >>> l1 = g3.join([0.0, 0.0, 1.0], [1.0, 1.0, 1.0])  # y = x
    >>> l2 = g3.join([2.0, 0.0, 1.0], [0.0, 2.0, 1.0])  # x + y = 2
    >>> projective.dehomogenize(g3.meet(l1, l2)).tolist()
    [1.0, 1.0]
    """
    return vector_coordinates(dual(a).lc(b))


def bracket(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The bracket ``[abc] = (a ^ b ^ c) I^-1`` (Rosenhahn (1999), eq. (2.136), Lemma 2.7), shape (...).

    Parameters
    ----------
    a, b, c : ndarray of shape (..., 3), real or complex
        Homogeneous points.

    Returns
    -------
    ndarray of shape (...)
        Equal to :func:`invpose.ga.projective.bracket`.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 2.7, eq.
       (2.136).

    Examples
    --------
    >>> from invpose.ga import g3
    >>> float(g3.bracket([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]))
    1.0
    """
    return coeff(dual(vector(a) ^ vector(b) ^ vector(c)), "e")
