"""Join and meet of points, lines and planes of P^3, with degeneracy flags, and incidence tests.

Rosenhahn (1999), Sec. 2.6.2: the join is the outer product (``L12 = x1 ^ x2``,
``Phi_123 = x1 ^ x2 ^ x3``), the meet ``A v B = (A~ ^ B~) I`` (2.145), with the line-plane meet
(2.170) and the line-line meet (2.171). Conventions as in :mod:`invpose.ga.projective3`, which
re-exports every name here.

Degenerate cases (never NaN)
----------------------------
:func:`meet_checked` and :func:`join_checked` return a :class:`Subspace` with flags; :func:`meet`
and :func:`join` return its blade. An undetermined result is the **zero blade** of the expected grade
(``degenerate`` True): coincident or collinear points in a join, a line lying in the plane, coincident
planes, coincident lines, skew lines (no common point). A result at infinity is a proper answer
(``at_infinity`` True): a line parallel to a plane meets it in its direction ``(d, 0)``; parallel
planes meet in a line at infinity (``d = 0``); parallel coplanar lines meet in their common direction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ._blades3 import as_blade, blade, regressive, unit_rows, wedge
from ._kingdon import MultiVector
from ._p3_elements import bracket


_NAMES = {1: "point", 2: "line", 3: "plane", 4: "pseudoscalar", 0: "scalar"}


@dataclass(frozen=True)
class Subspace:
    """A join or meet with its flags.

    Attributes
    ----------
    blade : kingdon MultiVector, batched over (...)
        The result (grade ``grade``); the zero blade where ``degenerate``.
    grade : int
        1 point, 2 line, 3 plane, 4 the whole space (a multiple of ``I``).
    degenerate : ndarray of bool, shape (...)
        The result is undetermined (see the module notes) and ``blade`` is zero there.
    at_infinity : ndarray of bool, shape (...)
        A point with ``W = 0`` or a line at infinity (``d = 0``); not degenerate.
    reason : str
        Empty, or what made some entry degenerate.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2, eq. (2.145).

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> s = p3.meet_checked(p3.plane([0.0, 0.0, 1.0, 0.0]), p3.plane([0.0, 0.0, 1.0, -1.0]))  # z = 0, z = 1
    >>> s.grade, bool(s.degenerate), bool(s.at_infinity)  # parallel planes: a line at infinity
    (2, False, True)
    """

    blade: MultiVector
    grade: int
    degenerate: np.ndarray
    at_infinity: np.ndarray
    reason: str = ""


def _infinite(c: np.ndarray, g: int, tol: float) -> np.ndarray:
    """Whether a point (grade 1) or line (grade 2) lies at infinity, relative to its size."""
    n = np.linalg.norm(c, axis=-1)
    if g == 1:
        return (np.abs(c[..., 3]) <= tol * n) & (n > 0)
    if g == 2:
        return (np.linalg.norm(c[..., 3:], axis=-1) <= tol * n) & (n > 0)
    return np.zeros(c.shape[:-1], dtype=bool)


def _result(c: np.ndarray, g: int, size: np.ndarray, tol: float, reason: str) -> Subspace:
    bad = np.broadcast_to(size <= tol, c.shape[:-1])
    c = np.where(bad[..., None], 0.0 * c, c)
    return Subspace(blade(c, g), g, np.asarray(bad), _infinite(c, g, tol), reason if np.any(bad) else "")


def join_checked(*items, tol: float = 1e-10) -> Subspace:
    """The join (outer product) ``x1 ^ x2 ^ ...`` of points or blades, with its degeneracy flag.

    Rosenhahn (1999), Sec. 2.6.2: a line is ``L12 = x1 ^ x2``, a plane ``Phi_123 = x1 ^ x2 ^ x3``. Degenerate (zero
    blade) where the inputs are dependent: ``|x1^ ^ x2^ ^ ...| <= tol`` for the inputs scaled to unit
    coordinate norm (coincident points; three collinear points; a point on the line).

    Parameters
    ----------
    *items : ndarray of shape (..., 4) or kingdon MultiVector
        Points (real or complex) or blades; total grade at most 4.
    tol : float
        Threshold on the join of the inputs scaled to unit coordinate norm.

    Returns
    -------
    Subspace
        The blade, its grade and the flags.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2.

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> s = p3.join_checked([0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0], [2.0, 0.0, 0.0, 1.0])
    >>> s.grade, bool(s.degenerate), s.reason
    (3, True, 'dependent inputs in the join point + point + point')
    """
    if not items:
        raise InputError("join needs at least one point or blade")
    parts = [as_blade(x, f"item {i}") for i, x in enumerate(items)]
    g = sum(gr for _, gr in parts)
    if g > 4:
        raise InputError(f"the grades of a join add up to {g} > 4")
    c, _ = wedge(*parts)
    size, _ = wedge(*((unit_rows(ci)[0], gi) for ci, gi in parts))
    names = " + ".join(_NAMES[gi] for _, gi in parts)
    return _result(c, g, np.linalg.norm(size, axis=-1), tol, f"dependent inputs in the join {names}")


def join(*items) -> MultiVector:
    """``x1 ^ x2 (^ x3)``: the line or plane through points (arrays (..., 4) or blades).

    Rosenhahn (1999), Sec. 2.6.2 (``L12 = x1 ^ x2``, ``Phi_123 = x1 ^ x2 ^ x3``).

    See :func:`join_checked` for the flags; the zero blade marks dependent inputs.

    Parameters
    ----------
    *items : ndarray of shape (..., 4) or kingdon MultiVector
        Points (real or complex) or blades; total grade at most 4.

    Returns
    -------
    kingdon MultiVector
        The blade of the summed grade (zero where the inputs are dependent).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2.

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> L = p3.join([0.0, 0.0, 0.0, 1.0], [1.0, 1.0, 1.0, 1.0])
    >>> bool(p3.incident([2.0, 2.0, 2.0, 1.0], L)), bool(p3.incident([2.0, 2.0, 1.0, 1.0], L))
    (True, False)
    """
    return join_checked(*items).blade


def meet_checked(a: MultiVector, b: MultiVector, tol: float = 1e-10) -> Subspace:
    """The meet ``A v B = (A~ ^ B~) I`` of a line or plane with a line or plane (Rosenhahn (1999), eq. (2.145)).

    * line v plane (either order): a point, exactly Rosenhahn's eq. (2.170)
      ``[x1 x2 y2 y3] y1 + [x1 x2 y3 y1] y2 + [x1 x2 y1 y2] y3``; the line's direction ``(d, 0)`` if it
      is parallel to the plane; zero (degenerate) if the line lies in it.
    * plane v plane: a line (Rosenhahn's item-5 formula up to the sign -1); a line at infinity for
      parallel planes; zero (degenerate) for coincident planes.
    * line v line: the common point of two coplanar lines, (2.171) ``[x1 x2 y1] y2 - [x1 x2 y2] y1``
      with 3-brackets relative to their plane ``J``; computed as ``A v (B ^ z)`` with the basis vector
      ``z`` farthest from ``J`` (equal to (2.171) up to a factor). Parallel lines meet at infinity;
      skew lines (``[x1 x2 y1 y2] != 0``, "existiert, falls A ^ B = 0") and coincident lines give zero.

    Thresholds are relative: each input is scaled to unit coordinate norm and a result (or, for
    lines, ``|[A B]|``) smaller than ``tol`` counts as zero.

    Parameters
    ----------
    a, b : kingdon MultiVector
        Lines or planes (grade 2 or 3), batched over (...), real or complex.
    tol : float
        Relative threshold (see above).

    Returns
    -------
    Subspace
        The blade, its grade and the flags.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2, eqs.
       (2.145), (2.170), (2.171).

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> L = p3.join([0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0])  # the x axis
    >>> s = p3.meet_checked(L, p3.plane([0.0, 1.0, 0.0, -1.0]))  # the plane y = 1 is parallel to it
    >>> s.grade, bool(s.degenerate), bool(s.at_infinity)
    (1, False, True)
    """
    (ca, ga), (cb, gb) = as_blade(a, "a"), as_blade(b, "b")
    if ga not in (2, 3) or gb not in (2, 3):
        raise InputError(f"meet takes lines and planes (grades 2, 3), got grades {ga} and {gb}")
    ua, ub = unit_rows(ca)[0], unit_rows(cb)[0]
    if ga + gb > 4:
        c, g = regressive((ca, ga), (cb, gb))
        size = np.linalg.norm(regressive((ua, ga), (ub, gb))[0], axis=-1)
        what = "the line lies in the plane" if g == 1 else "the planes coincide"
        what += " (or an input is zero)"
        return _result(c, g, size, tol, what)
    skew = np.abs(wedge((ua, 2), (ub, 2))[0][..., 0]) > tol
    # A v (B ^ z) for z = sigma_1 .. sigma_4, raw and for unit inputs; keep the best-conditioned z
    cands = [
        [regressive((la, 2), wedge((lb, 2), (np.eye(4)[k], 1)))[0] for k in range(4)] for la, lb in ((ca, cb), (ua, ub))
    ]
    sizes = np.stack(np.broadcast_arrays(*(np.linalg.norm(v, axis=-1) for v in cands[1])), axis=-1)
    raw = np.stack(np.broadcast_arrays(*cands[0]), axis=-2)
    k = sizes.argmax(axis=-1)
    c = np.take_along_axis(raw, k[..., None, None], axis=-2)[..., 0, :]
    best = np.take_along_axis(sizes, k[..., None], axis=-1)[..., 0]
    same = ~skew & (best <= tol)
    why = [w for w, flag in (("skew lines (no common point)", skew), ("coincident lines", same)) if np.any(flag)]
    return _result(c, 1, np.where(skew, 0.0, best), tol, "; ".join(why))


def meet(a: MultiVector, b: MultiVector) -> MultiVector:
    """``A v B``: point of a line and a plane, line of two planes, point of two coplanar lines.

    Rosenhahn (1999), eq. (2.145); (2.170) and (2.171) for line-plane and line-line.

    See :func:`meet_checked` for the formulas, the flags and the degenerate (zero) results.

    Parameters
    ----------
    a, b : kingdon MultiVector
        Lines or planes (grades 2 or 3), batched over (...), real or complex.

    Returns
    -------
    kingdon MultiVector
        A point (line v plane, line v line) or a line (plane v plane); zero where undetermined.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.145),
       (2.170), (2.171).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import projective3 as p3
    >>> L = p3.join([0.0, 0.0, 0.0, 1.0], [1.0, 1.0, 1.0, 1.0])
    >>> X = p3.point_coordinates(p3.meet(L, p3.plane([0.0, 0.0, 1.0, -2.0])))  # with z = 2
    >>> np.allclose(X / X[3], [2.0, 2.0, 2.0, 1.0])
    True
    """
    return meet_checked(a, b).blade


def incident(a, b, tol: float = 1e-10) -> np.ndarray:
    """Whether the lower-grade blade lies in the other (Rosenhahn (1999), Sec. 2.6.2: ``x in L  <=>  L ^ x = 0``).

    Point in line or plane: ``|x^ ^ B^| <= tol``; line in plane: ``|L^ v Phi^| <= tol``; two blades
    of one grade: equal up to scale. Inputs are scaled to unit coordinate norm; a zero blade (an
    undetermined join or meet) is incident with nothing.

    Returns
    -------
    ndarray of bool, shape (...)

    Parameters
    ----------
    a, b : ndarray of shape (..., 4) or kingdon MultiVector
        Points, lines or planes, in either order.
    tol : float
        Threshold for unit-norm coordinates.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2.

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> z0 = p3.plane([0.0, 0.0, 1.0, 0.0])
    >>> L = p3.join([0.0, 0.0, 0.0, 1.0], [1.0, 2.0, 0.0, 1.0])  # a line in z = 0
    >>> bool(p3.incident(L, z0)), bool(p3.incident([0.0, 0.0, 1.0, 1.0], z0))
    (True, False)
    """
    (ca, ga), (cb, gb) = as_blade(a, "a"), as_blade(b, "b")
    if ga > gb:
        (ca, ga), (cb, gb) = (cb, gb), (ca, ga)
    (ua, na), (ub, nb) = unit_rows(ca), unit_rows(cb)
    if ga == gb:
        ip = np.abs(np.einsum("...i,...i->...", np.conj(ua), ub))
        off = np.sqrt(np.maximum(1.0 - ip**2, 0.0))
    elif ga == 2 and gb == 3:
        off = np.linalg.norm(regressive((ua, 2), (ub, 3))[0], axis=-1)
    elif ga == 1:
        off = np.linalg.norm(wedge((ua, 1), (ub, gb))[0], axis=-1)
    else:
        raise InputError(f"incidence is defined for points, lines and planes, got grades {ga}, {gb}")
    return (off <= tol) & (na > 0) & (nb > 0)


def coplanar(L: MultiVector, M: MultiVector, tol: float = 1e-10) -> np.ndarray:
    """Whether two lines lie in one plane (meet in a point, possibly at infinity): ``[L M] = 0``.

    Rosenhahn (1999), Sec. 2.6.2 item 6; ``[L M] = [x1 x2 y1 y2]`` for unit-norm coordinates, shape (...).

    Parameters
    ----------
    L, M : kingdon MultiVector
        Two lines (2-blades).
    tol : float
        Threshold on ``|[L M]|`` for unit-norm coordinates.

    Returns
    -------
    ndarray of bool, shape (...)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2.

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> x_axis = p3.join([0.0, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 1.0])
    >>> through_origin = p3.join([0.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 1.0])
    >>> skew = p3.join([0.0, 0.0, 1.0, 1.0], [0.0, 1.0, 1.0, 1.0])
    >>> bool(p3.coplanar(x_axis, through_origin)), bool(p3.coplanar(x_axis, skew))
    (True, False)
    """
    (ca, ga), (cb, gb) = as_blade(L, "L"), as_blade(M, "M")
    if ga != 2 or gb != 2:
        raise InputError(f"coplanar takes two lines, got grades {ga}, {gb}")
    return np.abs(bracket(blade(unit_rows(ca)[0], 2), blade(unit_rows(cb)[0], 2))) <= tol
