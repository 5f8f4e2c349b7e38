"""Points, lines and planes of P^3 as blades of G(1,3,0), the bracket and the dual.

Rosenhahn (1999), Sec. 2.4.1 (the basis (2.57)-(2.59)), Sec. 2.6.2 ("Projektive Interpretation
von Blades", Lemma 2.7 for the bracket) and eq. (2.133) for the dual. The conventions (basis, signs,
plane and Pluecker coordinates) are those of :mod:`invpose.ga.projective3`, which re-exports every
name here; join and meet are in :mod:`invpose.ga._p3_incidence`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ._blades3 import PLANE_SIGN, as_blade, blade, wedge
from ._blades3 import dual as _dual
from ._kingdon import MultiVector, vec


def point(X: np.ndarray) -> MultiVector:
    """The point ``X sigma_1 + Y sigma_2 + Z sigma_3 + W sigma_4`` of homogeneous ``X`` (..., 4).

    Rosenhahn (1999), Sec. 2.6.2 ("Projektive Interpretation von Blades"): a point of P^3 is
    a ray of R^4; ``sigma_4`` is the projective split. Real or complex; returns a grade-1 MultiVector.

    Parameters
    ----------
    X : ndarray of shape (..., 4), real or complex
        Homogeneous coordinates ``(X, Y, Z, W)``.

    Returns
    -------
    kingdon MultiVector
        Grade 1, batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2.

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> p3.point_coordinates(p3.point([1.0, 2.0, 3.0, 1.0])).tolist()
    [1.0, 2.0, 3.0, 1.0]
    """
    return blade(X, 1)


def point_coordinates(p: MultiVector) -> np.ndarray:
    """Homogeneous coordinates (..., 4) ``(X, Y, Z, W)`` of a grade-1 blade (not rescaled).

    Parameters
    ----------
    p : kingdon MultiVector
        A grade-1 blade.

    Returns
    -------
    ndarray of shape (..., 4)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2.

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> p3.point_coordinates(p3.point([0.0, 0.0, 1.0, 0.0])).tolist()  # a point at infinity
    [0.0, 0.0, 1.0, 0.0]
    """
    c, g = as_blade(p, "p")
    if g != 1:
        raise InputError(f"p must be a point (grade 1), got grade {g}")
    return c


def plane(u: np.ndarray) -> MultiVector:
    """The plane ``{X : u . X = 0}`` as a 3-blade, for plane coordinates ``u`` (..., 4).

    Inverse of :func:`plane_coordinates`: ``[plane(u) X] = u . X`` (Lemma 2.7).

    Parameters
    ----------
    u : ndarray of shape (..., 4), real or complex
        Plane coordinates.

    Returns
    -------
    kingdon MultiVector
        Grade 3, batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2,
       Lemma 2.7.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import projective3 as p3
    >>> z1 = p3.plane([0.0, 0.0, 1.0, -1.0])  # z = 1
    >>> bool(np.isclose(p3.bracket(z1, [5.0, 7.0, 1.0, 1.0]), 0.0)), float(p3.bracket(z1, [0.0, 0.0, 3.0, 1.0]))
    (True, 2.0)
    """
    c, _ = as_blade(u, "u")
    return blade(PLANE_SIGN * c, 3)


def plane_coordinates(phi: MultiVector) -> np.ndarray:
    """Plane coordinates ``u`` (..., 4) of a 3-blade: ``u_k = [Phi sigma_k]``, so ``u . X = [Phi X]``.

    The bracket of Rosenhahn (1999), Lemma 2.7.

    For ``Phi = x1 ^ x2 ^ x3`` this is the vector of cofactors ``det[x1 x2 x3 e_k]``, the null vector
    of the 3x4 matrix with rows ``x_i``.

    Parameters
    ----------
    phi : kingdon MultiVector
        A grade-3 blade.

    Returns
    -------
    ndarray of shape (..., 4)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2,
       Lemma 2.7.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import projective3 as p3
    >>> phi = p3.join([0.0, 0.0, 1.0, 1.0], [1.0, 0.0, 1.0, 1.0], [0.0, 1.0, 1.0, 1.0])  # z = 1
    >>> u = p3.plane_coordinates(phi)
    >>> np.allclose(u / u[2], [0.0, 0.0, 1.0, -1.0])
    True
    """
    c, g = as_blade(phi, "phi")
    if g != 3:
        raise InputError(f"phi must be a plane (grade 3), got grade {g}")
    return PLANE_SIGN * c


def line_from_plucker(direction: np.ndarray, moment: np.ndarray) -> MultiVector:
    """The 2-blade with Pluecker coordinates ``(d, m)``, ``m = d x c`` (the PGA layer's sign).

    Parameters
    ----------
    direction, moment : ndarray of shape (..., 3)
        Should satisfy ``d . m = 0`` (the Pluecker condition, ``L ^ L = 0``); not enforced.

    Returns
    -------
    kingdon MultiVector
        Grade 2, batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import projective3 as p3
    >>> d, c = np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    >>> L = p3.line_from_plucker(d, np.cross(d, c))
    >>> bool(p3.incident([1.0, 0.0, 5.0, 1.0], L))
    True
    """
    d, m = np.broadcast_arrays(vec(direction, 3, "direction"), vec(moment, 3, "moment"))
    return blade(np.concatenate([-m, d], axis=-1), 2)


def line_plucker(L: MultiVector) -> tuple[np.ndarray, np.ndarray]:
    """Direction ``d`` and moment ``m = d x c`` (each (..., 3)) of a line (2-blade), unnormalised.

    For ``L = join(X1, X2)`` of points with ``W = 1``: ``d = X2 - X1`` and ``m = d x X1``; this is
    :func:`invpose.ga.pga.line_plucker` of ``pga.line_through_points(X1, X2)`` times ``|X2 - X1|``.
    A line at infinity has ``d = 0``.

    Parameters
    ----------
    L : kingdon MultiVector
        A 2-blade.

    Returns
    -------
    d, m : ndarray of shape (..., 3)
        Direction and moment.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2.

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> d, m = p3.line_plucker(p3.join([1.0, 0.0, 0.0, 1.0], [1.0, 0.0, 2.0, 1.0]))
    >>> d.tolist(), (m + 0.0).tolist()  # + 0.0 turns -0.0 into 0.0
    ([0.0, 0.0, 2.0], [0.0, 2.0, 0.0])
    """
    c, g = as_blade(L, "L")
    if g != 2:
        raise InputError(f"L must be a line (grade 2), got grade {g}")
    return c[..., 3:], -c[..., :3]


def bracket(*blades) -> np.ndarray:
    """``[x1 x2 x3 x4] = (x1 ^ x2 ^ x3 ^ x4) I^-1`` (Rosenhahn (1999), Sec. 2.6.2, Lemma 2.7), shape (...).

    Parameters
    ----------
    *blades : points (..., 4) or blades whose grades add up to 4
        ``bracket(x1, x2, x3, x4)`` is ``det`` of the 4x4 matrix with columns ``x_i``; also
        ``bracket(L, M) = [x1 x2 y1 y2]`` for ``L = x1 ^ x2``, ``M = y1 ^ y2``, or
        ``bracket(Phi, x)`` = ``u . x``.

    Returns
    -------
    ndarray of shape (...)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2,
       Lemma 2.7.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import projective3 as p3
    >>> X = np.array([[1.0, 2.0, 0.0, 1.0], [0.0, 1.0, 3.0, 1.0], [2.0, 0.0, 1.0, 1.0], [1.0, 1.0, 1.0, 2.0]])
    >>> bool(np.isclose(p3.bracket(*X), np.linalg.det(X.T)))
    True
    """
    items = [as_blade(b, f"blade {i}") for i, b in enumerate(blades)]
    if sum(g for _, g in items) != 4:
        raise InputError(f"the grades of a bracket must add up to 4, got {[g for _, g in items]}")
    c, _ = wedge(*items)
    return c[..., 0]  # the coefficient of I: (a I) I^-1 = a


def dual(a: MultiVector) -> MultiVector:
    """``A~ = A I^-1`` (Rosenhahn (1999), eq. (2.133)); a point's dual is a plane, a line's dual a line.

    Parameters
    ----------
    a : kingdon MultiVector
        A blade of G(1,3,0).

    Returns
    -------
    kingdon MultiVector
        Grade ``4 - k`` for a k-blade.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.133).

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> (p3.plane_coordinates(p3.dual(p3.point([1.0, 2.0, 3.0, 1.0]))) + 0.0).tolist()  # diag(-1, -1, -1, 1) X
    [-1.0, -2.0, -3.0, 1.0]
    """
    c, g = as_blade(a, "a")
    return blade(*_dual(c, g))
