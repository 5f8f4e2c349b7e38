"""Points, lines and planes of the motor algebra G(3,0,1)+ (kingdon ``Algebra(3, 0, 1)``), and ``bar``.

Rosenhahn (1999), Sec. 2.5: point (2.67), line and Pluecker coordinates (2.68)/(2.69), plane
(2.70)/(2.71). The basis and sign conventions are those of :mod:`invpose.ga.pga`, which re-exports
every name here and holds the motors (rotors, translators, screws) that act on these objects.
"""

from __future__ import annotations

import numpy as np

from ._kingdon import algebra as _algebra
from ._kingdon import MultiVector, coeff, mv, stack, vec
from ._kingdon import unit as _unit

_BIV = ("e23", "e13", "e12")
_BIV_SIGN = (1.0, -1.0, 1.0)
_IDEAL = ("e01", "e02", "e03")


def algebra():
    """kingdon's ``Algebra(3, 0, 1)`` (cached); ``e0`` is Rosenhahn's ``sigma_4``.

    Returns
    -------
    kingdon.Algebra
        The same object on every call.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.60)-(2.63).

    Examples
    --------
    >>> from invpose.ga import pga
    >>> pga.algebra() is pga.algebra(), pga.algebra().d
    (True, 4)
    """
    return _algebra(3, 0, 1)


def _parts(v: np.ndarray, ideal: bool) -> dict[str, np.ndarray]:
    """Blade coefficients of ``v_B`` (ideal=False) or ``I v_B`` (ideal=True)."""
    if ideal:
        return {b: v[..., k] for k, b in enumerate(_IDEAL)}
    return {b: s * v[..., k] for k, (b, s) in enumerate(zip(_BIV, _BIV_SIGN))}


def _spatial(m: MultiVector) -> np.ndarray:
    return stack(m, _BIV, _BIV_SIGN)


def _ideal(m: MultiVector) -> np.ndarray:
    return stack(m, _IDEAL)


def bar(m: MultiVector) -> MultiVector:
    """``M = q1 + I q2 -> q1 - I q2``: the sign of every blade with ``e0`` flipped (an automorphism).

    Parameters
    ----------
    m : kingdon MultiVector
        Any multivector of G(3,0,1).

    Returns
    -------
    kingdon MultiVector

    Examples
    --------
    >>> from invpose.ga import pga
    >>> p = pga.point([1.0, 2.0, 3.0])
    >>> pga.point_coordinates(pga.bar(p)).tolist()  # bar negates the I part of a point
    [-1.0, -2.0, -3.0]
    """
    vals = [(-v if k & 1 else v) for k, v in m.items()]
    return MultiVector.fromkeysvalues(m.algebra, keys=m.keys(), values=vals)


def point(x: np.ndarray) -> MultiVector:
    """``P(x) = 1 + I (x sigma_2 sigma_3 + y sigma_3 sigma_1 + z sigma_1 sigma_2)`` (Rosenhahn (1999), eq. (2.67)).

    Parameters
    ----------
    x : ndarray of shape (..., 3)
        Cartesian points.

    Returns
    -------
    kingdon MultiVector
        Even, batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.67).

    Examples
    --------
    >>> from invpose.ga import pga
    >>> pga.point_coordinates(pga.point([1.0, 2.0, 3.0])).tolist()
    [1.0, 2.0, 3.0]
    """
    x = vec(x, name="points")
    return mv(algebra(), {"e": np.ones(x.shape[:-1]), **_parts(x, ideal=True)})


def point_coordinates(p: MultiVector) -> np.ndarray:
    """Cartesian coordinates (..., 3) of a point ``s + I x_B`` (divided by its scalar ``s``).

    Inverse of :func:`point`, Rosenhahn (1999), eq. (2.67).

    Parameters
    ----------
    p : kingdon MultiVector
        A point ``s + I x_B`` with ``s != 0``.

    Returns
    -------
    ndarray of shape (..., 3)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.67).

    Examples
    --------
    >>> from invpose.ga import pga
    >>> pga.point_coordinates(2.0 * pga.point([1.0, 2.0, 3.0])).tolist()
    [1.0, 2.0, 3.0]
    """
    s = coeff(p, "e")
    x = _ideal(p)
    return x / np.broadcast_to(s, x.shape[:-1])[..., None]


def line(direction: np.ndarray, through: np.ndarray) -> MultiVector:
    """The line ``L = n + I m`` in Plucker form (Rosenhahn (1999), eq. (2.69)), ``n`` unit, ``m = n x through``.

    Parameters
    ----------
    direction : ndarray of shape (..., 3)
        Direction (scaled to unit length here).
    through : ndarray of shape (..., 3)
        Any point on the line.

    Returns
    -------
    kingdon MultiVector (bivector), batched over (...)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.69).

    Examples
    --------
    >>> from invpose.ga import pga
    >>> n, m = pga.line_plucker(pga.line([0.0, 0.0, 2.0], [1.0, 0.0, 0.0]))  # the vertical through (1, 0, 0)
    >>> n.tolist(), m.tolist()
    ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0])
    """
    n = _unit(direction, "directions")
    c = vec(through, name="points")
    n, c = np.broadcast_arrays(n, c)
    return mv(algebra(), {**_parts(n, ideal=False), **_parts(np.cross(n, c), ideal=True)})


def line_through_points(x: np.ndarray, y: np.ndarray) -> MultiVector:
    """``L(x, y)``, the line through two points, directed from x to y (Rosenhahn (1999), eqs. (2.68)/(2.69)).

    Parameters
    ----------
    x, y : ndarray of shape (..., 3)
        Two distinct points.

    Returns
    -------
    kingdon MultiVector
        The line ``n + I m`` with unit ``n`` along ``y - x``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.68),
       (2.69).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import pga
    >>> n, m = pga.line_plucker(pga.line_through_points([1.0, 0.0, 0.0], [1.0, 0.0, 5.0]))
    >>> np.allclose(n, [0.0, 0.0, 1.0]), np.allclose(m, np.cross(n, [1.0, 0.0, 0.0]))
    (True, True)
    """
    x, y = vec(x, name="x"), vec(y, name="y")
    return line(y - x, x)


def outer_product_line(x: np.ndarray, y: np.ndarray) -> MultiVector:
    """``p1 ^ p2`` for the 4-D points ``p = x sigma_1 + y sigma_2 + z sigma_3 + sigma_4`` (eq. (2.68)).

    Its six coefficients are the same Plucker numbers as :func:`line_through_points` (unnormalised) in
    swapped roles: ``p1 ^ p2 = -(m_B) + I (y - x)_B``, i.e. the direction sits in the ``I`` part. The
    tests check this; transform lines in the ``n + I m`` form of (2.69).

    Parameters
    ----------
    x, y : ndarray of shape (..., 3)
        Two points.

    Returns
    -------
    kingdon MultiVector
        A bivector of G(3,0,1), batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.68).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import pga
    >>> x, y = np.array([1.0, 0.0, 0.0]), np.array([1.0, 0.0, 5.0])
    >>> n, m = pga.line_plucker(pga.outer_product_line(x, y))
    >>> np.allclose(m, y - x), np.allclose(n, -np.cross(y - x, x))  # roles of n and m swapped
    (True, True)
    """
    x, y = vec(x, name="x"), vec(y, name="y")
    alg = algebra()

    def p4(v):
        return mv(alg, {"e1": v[..., 0], "e2": v[..., 1], "e3": v[..., 2], "e0": np.ones(v.shape[:-1])})

    return p4(x) ^ p4(y)


def line_plucker(l: MultiVector) -> tuple[np.ndarray, np.ndarray]:
    """Direction ``n`` and moment ``m`` (each (..., 3)) of a line ``n_B + I m_B``.

    The Plucker form of Rosenhahn (1999), eq. (2.69).

    Parameters
    ----------
    l : kingdon MultiVector
        A line ``n_B + I m_B``.

    Returns
    -------
    n, m : ndarray of shape (..., 3)
        Direction and moment.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.69).

    Examples
    --------
    >>> from invpose.ga import pga
    >>> n, m = pga.line_plucker(pga.line([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]))
    >>> n.tolist(), m.tolist()
    ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    """
    return _spatial(l), _ideal(l)


def plane(normal: np.ndarray, distance: np.ndarray) -> MultiVector:
    """The plane ``n . x = d`` as ``E = n_B + I s`` with ``s = -d`` (Rosenhahn (1999), eqs. (2.70)/(2.71)).

    Parameters
    ----------
    normal : ndarray of shape (..., 3)
        Normal (scaled to unit length here; ``d`` is scaled with it).
    distance : ndarray of shape (...)
        ``d``, the signed distance from the origin along the given normal (before scaling).

    Returns
    -------
    kingdon MultiVector, batched over (...)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.70),
       (2.71).

    Examples
    --------
    >>> from invpose.ga import pga
    >>> n, d = pga.plane_normal_distance(pga.plane([0.0, 0.0, 2.0], 6.0))  # 2 z = 6
    >>> n.tolist(), float(d)
    ([0.0, 0.0, 1.0], 3.0)
    """
    nn = vec(normal, name="normals")
    length = np.linalg.norm(nn, axis=-1)
    n = _unit(nn, "normals")
    d = np.asarray(distance, dtype=float) / length
    return mv(algebra(), {**_parts(n, ideal=False), "e0123": d})  # I s = -e0123 s = d e0123


def plane_normal_distance(e: MultiVector) -> tuple[np.ndarray, np.ndarray]:
    """Unit normal (..., 3) and distance ``d`` (...) of a plane ``n_B + I s`` (``n . x = d``).

    Inverse of :func:`plane`, Rosenhahn (1999), eqs. (2.70)/(2.71).

    Parameters
    ----------
    e : kingdon MultiVector
        A plane ``n_B + I s``.

    Returns
    -------
    normal : ndarray of shape (..., 3)
        Unit normal.
    distance : ndarray of shape (...)
        ``d`` with ``normal . x = d``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.70),
       (2.71).

    Examples
    --------
    >>> from invpose.ga import pga
    >>> n, d = pga.plane_normal_distance(pga.plane([1.0, 0.0, 0.0], 4.0))
    >>> n.tolist(), float(d)
    ([1.0, 0.0, 0.0], 4.0)
    """
    n = _spatial(e)
    length = np.linalg.norm(n, axis=-1)
    d = np.broadcast_to(coeff(e, "e0123"), length.shape)
    return n / length[..., None], d / length
