"""Projective 3-space P^3 in G(1,3,0) (003_2abb75e2e728e145.txt Sec. 2.4.1, 2.6.2), and the camera in it.

Points are 4-vectors, lines 2-blades ``x1 ^ x2``, planes 3-blades ``x1 ^ x2 ^ x3``; join is the
outer product and meet the dual of the join of the duals, ``(A v B)~ = A~ ^ B~`` (2.145). All
functions are batched over leading axes and work for real **and complex** coordinates (bilinear,
nothing conjugates), so the absolute conic's points (4.58) can be projected.

Conventions (checked in ``tests/test_ga_projective3.py``; table in ``docs/ga.md``)
------------------------------------------------------------------------------------
* Basis (2.57) on kingdon's ``Algebra(1, 3, 0)`` (signature (+, -, -, -)): the seed's
  ``sigma_1, sigma_2, sigma_3`` (square -1, (2.59)) are kingdon's ``e2, e3, e4``; the projective split
  ``sigma_4`` (square +1, (2.58)) is kingdon's ``e1``. ``I = sigma_1 sigma_2 sigma_3 sigma_4 = -e1234``,
  ``I^2 = -1``, ``I^-1 = -I``.
* A homogeneous point ``X = (X, Y, Z, W)`` is ``X sigma_1 + Y sigma_2 + Z sigma_3 + W sigma_4``;
  ``W = 0`` are the points at infinity.
* Bracket ``[x1 x2 x3 x4] = (x1 ^ x2 ^ x3 ^ x4) I^-1 = det[x1 x2 x3 x4]`` (Lemma 2.7).
* Dual ``A~ = A I^-1`` (2.133): a point's dual is the plane with coordinates ``diag(-1,-1,-1,1) X``
  (the metric of (2.58)/(2.59)), and ``A~~ = -A``. Meet ``A v B = (A~ ^ B~) I`` (the metric and the
  dual's sign cancel in it). With this sign the line-plane meet is exactly (2.170); the plane-plane
  meet is the seed's item-5 formula times -1 (= ``Phi_2 v Phi_1``).
* Plane coordinates ``u`` (:func:`plane_coordinates`): ``u . X = [Phi X]`` for every point ``X``; for
  ``Phi = x1 ^ x2 ^ x3`` they are the cofactors ``u_k = det[x1 x2 x3 e_k]``.
* Pluecker coordinates (:func:`line_plucker`) follow :mod:`invpose.ga.pga`: direction ``d`` and
  moment ``m = d x c`` for a point ``c`` on the line (the classical moment ``c x d`` is ``-m``). For
  ``join(X1, X2)`` with ``W = 1``: ``d = X2 - X1``, ``m = d x X1``. The line's bivector has ``d`` on
  ``sigma_4 sigma_k`` and ``-m`` on ``sigma_2 sigma_3, sigma_3 sigma_1, sigma_1 sigma_2``.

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

from ..camera.absolute_conic import check_intrinsics
from ..camera.pinhole import projection_matrix
from ..errors import InputError
from ._blades3 import PLANE_SIGN, as_blade, blade, regressive, unit_rows, wedge
from ._blades3 import algebra as algebra
from ._blades3 import dual as _dual
from ._homogeneous import _unit
from ._kingdon import MultiVector, vec
from .projective import conic_through_five_points

__all__ = [
    "algebra",
    "point",
    "point_coordinates",
    "plane",
    "plane_coordinates",
    "line_from_plucker",
    "line_plucker",
    "bracket",
    "dual",
    "join",
    "join_checked",
    "meet",
    "meet_checked",
    "Subspace",
    "incident",
    "coplanar",
    "PinholeCamera",
    "pinhole_camera",
    "optical_centre",
    "project",
    "image_coordinates",
    "epipole",
    "ABSOLUTE_CONIC_POINTS",
    "absolute_conic_image",
]

_NAMES = {1: "point", 2: "line", 3: "plane", 4: "pseudoscalar", 0: "scalar"}


def point(X: np.ndarray) -> MultiVector:
    """The point ``X sigma_1 + Y sigma_2 + Z sigma_3 + W sigma_4`` of homogeneous ``X`` (..., 4).

    003_2abb75e2e728e145.txt Sec. 2.6.2 ("Projektive Interpretation von Blades"): a point of P^3 is
    a ray of R^4; ``sigma_4`` is the projective split. Real or complex; returns a grade-1 MultiVector.

    Parameters
    ----------
    X : ndarray of shape (..., 4), real or complex
        Homogeneous coordinates ``(X, Y, Z, W)``.

    Returns
    -------
    kingdon MultiVector
        Grade 1, batched over (...).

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

    The bracket of 003_2abb75e2e728e145.txt Lemma 2.7.

    For ``Phi = x1 ^ x2 ^ x3`` this is the vector of cofactors ``det[x1 x2 x3 e_k]``, the null vector
    of the 3x4 matrix with rows ``x_i``.

    Parameters
    ----------
    phi : kingdon MultiVector
        A grade-3 blade.

    Returns
    -------
    ndarray of shape (..., 4)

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
    """``[x1 x2 x3 x4] = (x1 ^ x2 ^ x3 ^ x4) I^-1`` (003 Sec. 2.6.2, Lemma 2.7), shape (...).

    Parameters
    ----------
    *blades : points (..., 4) or blades whose grades add up to 4
        ``bracket(x1, x2, x3, x4)`` is ``det`` of the 4x4 matrix with columns ``x_i``; also
        ``bracket(L, M) = [x1 x2 y1 y2]`` for ``L = x1 ^ x2``, ``M = y1 ^ y2``, or
        ``bracket(Phi, x)`` = ``u . x``.

    Returns
    -------
    ndarray of shape (...)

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
    """``A~ = A I^-1`` (003 eq. (2.133)); a point's dual is a plane, a line's dual a line.

    Parameters
    ----------
    a : kingdon MultiVector
        A blade of G(1,3,0).

    Returns
    -------
    kingdon MultiVector
        Grade ``4 - k`` for a k-blade.

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> (p3.plane_coordinates(p3.dual(p3.point([1.0, 2.0, 3.0, 1.0]))) + 0.0).tolist()  # diag(-1, -1, -1, 1) X
    [-1.0, -2.0, -3.0, 1.0]
    """
    c, g = as_blade(a, "a")
    return blade(*_dual(c, g))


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

    003 Sec. 2.6.2: a line is ``L12 = x1 ^ x2``, a plane ``Phi_123 = x1 ^ x2 ^ x3``. Degenerate (zero
    blade) where the inputs are dependent: ``|x1^ ^ x2^ ^ ...| <= tol`` for the inputs scaled to unit
    coordinate norm (coincident points; three collinear points; a point on the line).

    Parameters
    ----------
    *items : points (..., 4) (real or complex) or blades; total grade at most 4
    tol : float

    Returns
    -------
    Subspace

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

    003_2abb75e2e728e145.txt Sec. 2.6.2 (``L12 = x1 ^ x2``, ``Phi_123 = x1 ^ x2 ^ x3``).

    See :func:`join_checked` for the flags; the zero blade marks dependent inputs.

    Parameters
    ----------
    *items : ndarray of shape (..., 4) or kingdon MultiVector
        Points (real or complex) or blades; total grade at most 4.

    Returns
    -------
    kingdon MultiVector
        The blade of the summed grade (zero where the inputs are dependent).

    Examples
    --------
    >>> from invpose.ga import projective3 as p3
    >>> L = p3.join([0.0, 0.0, 0.0, 1.0], [1.0, 1.0, 1.0, 1.0])
    >>> bool(p3.incident([2.0, 2.0, 2.0, 1.0], L)), bool(p3.incident([2.0, 2.0, 1.0, 1.0], L))
    (True, False)
    """
    return join_checked(*items).blade


def meet_checked(a: MultiVector, b: MultiVector, tol: float = 1e-10) -> Subspace:
    """The meet ``A v B = (A~ ^ B~) I`` of a line or plane with a line or plane (003 eq. (2.145)).

    * line v plane (either order): a point, exactly the seed's (2.170)
      ``[x1 x2 y2 y3] y1 + [x1 x2 y3 y1] y2 + [x1 x2 y1 y2] y3``; the line's direction ``(d, 0)`` if it
      is parallel to the plane; zero (degenerate) if the line lies in it.
    * plane v plane: a line (the seed's item-5 formula up to the sign -1); a line at infinity for
      parallel planes; zero (degenerate) for coincident planes.
    * line v line: the common point of two coplanar lines, (2.171) ``[x1 x2 y1] y2 - [x1 x2 y2] y1``
      with 3-brackets relative to their plane ``J``; computed as ``A v (B ^ z)`` with the basis vector
      ``z`` farthest from ``J`` (equal to (2.171) up to a factor). Parallel lines meet at infinity;
      skew lines (``[x1 x2 y1 y2] != 0``, "existiert, falls A ^ B = 0") and coincident lines give zero.

    Thresholds are relative: each input is scaled to unit coordinate norm and a result (or, for
    lines, ``|[A B]|``) smaller than ``tol`` counts as zero.

    Parameters
    ----------
    a, b : kingdon MultiVector (grade 2 or 3), batched over (...), real or complex
    tol : float

    Returns
    -------
    Subspace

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

    003_2abb75e2e728e145.txt eq. (2.145); (2.170) and (2.171) for line-plane and line-line.

    See :func:`meet_checked` for the formulas, the flags and the degenerate (zero) results.

    Parameters
    ----------
    a, b : kingdon MultiVector
        Lines or planes (grades 2 or 3), batched over (...), real or complex.

    Returns
    -------
    kingdon MultiVector
        A point (line v plane, line v line) or a line (plane v plane); zero where undetermined.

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
    """Whether the lower-grade blade lies in the other (003 Sec. 2.6.2: ``x in L  <=>  L ^ x = 0``).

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

    003 Sec. 2.6.2 item 6; ``[L M] = [x1 x2 y1 y2]`` for unit-norm coordinates, shape (...).

    Parameters
    ----------
    L, M : kingdon MultiVector
        Two lines (2-blades).
    tol : float
        Threshold on ``|[L M]|`` for unit-norm coordinates.

    Returns
    -------
    ndarray of bool, shape (...)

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


# ---------------------------------------------------------------------------------------------
# The pinhole camera in P^3 (003 Sec. 4.1, 4.2, 4.4)
# ---------------------------------------------------------------------------------------------

#: The five points of the absolute conic (003 eq. (4.58)): A, B, A', B', C' (rows), complex, W = 0.
ABSOLUTE_CONIC_POINTS = np.array(
    [[1, 1j, 0, 0], [1j, 1, 0, 0], [1j, 0, 1, 0], [1, 0, 1j, 0], [0, 1j, 1, 0]], dtype=complex
)
ABSOLUTE_CONIC_POINTS.setflags(write=False)


@dataclass(frozen=True)
class PinholeCamera:
    """A pinhole camera ``P = K [R | t]`` as objects of P^3 (003 Sec. 4.1).

    Attributes
    ----------
    K, R : ndarray of shape (3, 3)
    t : ndarray of shape (3,)
    centre : ndarray of shape (4,)
        The optical centre, the meet of the three planes of the rows of P (Lemma 2.9), scaled to
        ``W = 1``: ``(-R^-1 t, 1)``.
    frame : ndarray of shape (3, 4)
        Rows ``b1, b2, b3``: the pixel ``x = (u, v, w)`` is the point ``u b1 + v b2 + w b3`` of the
        image plane (the plane at depth 1 in front of the centre, ``Z_cam = 1``). ``b3`` is the pixel
        origin, ``b1, b2`` the directions (at infinity) of the pixel axes; ``P b_i = e_i``.
    """

    K: np.ndarray
    R: np.ndarray
    t: np.ndarray
    centre: np.ndarray
    frame: np.ndarray

    @property
    def matrix(self) -> np.ndarray:
        """``P = K [R | t]`` (3, 4), from :func:`invpose.camera.pinhole.projection_matrix`."""
        return projection_matrix(self.K, self.R, self.t)

    @property
    def image_plane(self) -> MultiVector:
        """The image plane ``b1 ^ b2 ^ b3`` (a 3-blade)."""
        return join(*self.frame)


def optical_centre(P: np.ndarray) -> np.ndarray:
    """The centre ``C`` (4,) of a camera (3, 4): the meet of its three row planes, ``P C = 0``.

    ``C = p1 v p2 v p3`` (003 Lemma 2.9) with ``p_i = plane(P[i])``; the zero vector if the rows
    are dependent (rank P < 3).

    Parameters
    ----------
    P : ndarray of shape (3, 4)
        Camera matrix.

    Returns
    -------
    ndarray of shape (4,)
        Homogeneous centre (not rescaled).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.ga import projective3 as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> C = p3.optical_centre(cam.matrix)
    >>> np.allclose(cam.matrix @ (C / C[3]), 0.0, atol=1e-9), np.allclose(C[:3] / C[3], -R.T @ [0.5, 0.0, 4.0])
    (True, True)
    """
    P = np.asarray(P)
    if P.shape != (3, 4):
        raise InputError(f"P must have shape (3, 4), got {P.shape}")
    return point_coordinates(meet(meet(plane(P[0]), plane(P[1])), plane(P[2])))


def pinhole_camera(K: np.ndarray, R: np.ndarray | None = None, t: np.ndarray | None = None) -> PinholeCamera:
    """The :class:`PinholeCamera` of ``P = K [R | t]`` (``X_cam = R X + t``; R defaults to I, t to 0).

    003_2abb75e2e728e145.txt Sec. 4.1, eq. (4.6).

    ``K`` is checked by :func:`invpose.camera.absolute_conic.check_intrinsics` (scaled to
    ``K[2, 2] = 1``); ``R`` may be any invertible 3x3 matrix (a rotation in practice).

    Parameters
    ----------
    K : ndarray of shape (3, 3)
        Intrinsics (upper triangular, positive focal lengths).
    R : ndarray of shape (3, 3), optional
        World -> camera rotation (default identity).
    t : ndarray of shape (3,), optional
        Translation (default zero).

    Returns
    -------
    PinholeCamera

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.ga import projective3 as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> np.allclose(cam.matrix @ cam.frame.T, np.eye(3))  # P b_i = e_i
    True
    """
    K = check_intrinsics(K)
    P = projection_matrix(K, R, t)  # validates the shapes
    A = P[:, :3]
    if abs(np.linalg.det(A)) <= 1e-12 * np.linalg.norm(A) ** 3:
        raise InputError("R must be invertible")
    c = optical_centre(P)
    frame = np.zeros((3, 4))
    frame[:, :3] = np.linalg.inv(A).T  # b_i = (A^-1 e_i, 0) ...
    frame[2] += c / c[3]  # ... and the pixel origin b3 = (A^-1 e3 + C, 1), so that P b_i = e_i
    return PinholeCamera(K, np.linalg.solve(K, A), np.linalg.solve(K, P[:, 3]), c / c[3], frame)


def image_coordinates(cam: PinholeCamera, Y) -> np.ndarray:
    """Homogeneous pixels (..., 3) of points ``Y`` of the image plane, by brackets with the centre.

    ``Y = y1 b1 + y2 b2 + y3 b3``, so ``y1 = [C Y b2 b3] / [C b1 b2 b3]`` (and cyclically): the
    plane's own 3-brackets, taken as 4-brackets with the centre ``C`` off the plane (Lemma 2.7).

    Parameters
    ----------
    cam : PinholeCamera
        The camera.
    Y : ndarray of shape (..., 4) or kingdon MultiVector
        Points of the image plane.

    Returns
    -------
    ndarray of shape (..., 3)
        Homogeneous pixels ``y`` with ``Y = y1 b1 + y2 b2 + y3 b3``.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.ga import projective3 as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> np.allclose(p3.image_coordinates(cam, 2.0 * cam.frame[0] + 3.0 * cam.frame[2]), [2.0, 0.0, 3.0])
    True
    """
    C, b = cam.centre, cam.frame
    den = bracket(C, b[0], b[1], b[2])
    rows = [bracket(C, Y, b[(i + 1) % 3], b[(i + 2) % 3]) for i in range(3)]
    return np.stack(np.broadcast_arrays(*rows), axis=-1) / den


def project(cam: PinholeCamera, X: np.ndarray) -> np.ndarray:
    """Project ``X`` (..., 4) as the meet of the ray ``C ^ X`` with the image plane (003 Sec. 4.1).

    Returns homogeneous pixels (..., 3), equal to ``P X`` up to a factor (real or complex X). A point
    on the principal plane (depth 0) has a ray parallel to the image plane: its image is at infinity
    (``w = 0``). The centre itself has no image: the zero vector.

    Parameters
    ----------
    cam : PinholeCamera
        The camera.
    X : ndarray of shape (..., 4), real or complex
        Homogeneous points.

    Returns
    -------
    ndarray of shape (..., 3)
        Homogeneous pixels.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.ga import projective3 as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> X = np.array([0.3, -0.2, 1.0, 1.0])
    >>> x, Px = p3.project(cam, X), cam.matrix @ X
    >>> np.allclose(x / x[2], Px / Px[2])
    True
    """
    ray = join(cam.centre, X)
    return image_coordinates(cam, point_coordinates(meet(ray, cam.image_plane)))


def epipole(cam: PinholeCamera, other: PinholeCamera) -> np.ndarray:
    """The epipole (3,) in ``cam``'s image: the meet of the baseline ``C ^ C'`` with its image plane.

    003 Sec. 4.2, eq. (4.13): ``e = P C'``. Zero if the two centres coincide.

    Parameters
    ----------
    cam, other : PinholeCamera
        The camera whose image holds the epipole, and the second camera.

    Returns
    -------
    ndarray of shape (3,)
        Homogeneous pixel.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.ga import projective3 as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> other = p3.pinhole_camera(K, np.eye(3), [-1.0, 0.0, 4.0])
    >>> e, PC = p3.epipole(cam, other), cam.matrix @ other.centre
    >>> np.allclose(e / e[2], PC / PC[2])
    True
    """
    return image_coordinates(cam, point_coordinates(meet(join(cam.centre, other.centre), cam.image_plane)))


def absolute_conic_image(cam: PinholeCamera, points: np.ndarray = ABSOLUTE_CONIC_POINTS) -> np.ndarray:
    """The image of the absolute conic from five of its points projected by meets (003 Sec. 4.4).

    The seed's five complex points A, B, A', B', C' (4.58) (or any five points of ``Omega_inf``,
    (..., 5, 4)) are projected by :func:`project` and the conic through their images is
    :func:`invpose.ga.projective.conic_through_five_points` (the bracket form (2.168) = (4.56)). It
    equals ``omega = (K K^T)^-1`` (Lemma 4.1, eq. (4.9)) up to a factor, independent of R and t.

    Returns
    -------
    ndarray of shape (..., 3, 3), complex
        Scaled so that the entry of largest modulus is 1 (imaginary parts at rounding level for a
        real camera).

    Parameters
    ----------
    cam : PinholeCamera
        The camera.
    points : ndarray of shape (..., 5, 4), complex
        Five points of the absolute conic, default the seed's (4.58).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.ga import projective3 as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> omega = p3.absolute_conic_image(cam)
    >>> w = np.linalg.inv(K @ K.T)
    >>> np.allclose(omega.real / omega.real[2, 2], w / w[2, 2]), bool(np.abs(omega.imag).max() < 1e-9)
    (True, True)
    """
    images = _unit(project(cam, np.asarray(points)))  # unit rows: the conic's threshold is not scale-free
    c = conic_through_five_points(images)
    flat = c.reshape(c.shape[:-2] + (9,))
    big = np.take_along_axis(flat, np.abs(flat).argmax(-1)[..., None], -1)
    return c / np.where(big == 0, 1.0, big)[..., None]
