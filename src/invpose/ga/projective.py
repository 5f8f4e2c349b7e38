"""Projective plane geometry on homogeneous 3-vectors (Rosenhahn (1999), Sec. 2.6), real or complex.

Every function takes plain numpy arrays: points and lines are homogeneous 3-vectors of shape
(..., 3), batched over leading axes, real **or complex** (the absolute conic's points in
Rosenhahn (1999), eq. (4.58), are complex). Nothing conjugates: the bracket, the incidence
``l . p = 0`` and the conic ``x^T C x = 0`` are bilinear, as in the thesis.

A point ``p`` and ``lambda p`` are the same point; results are defined up to such a factor. A line
``u`` is the set of points with ``u . p = 0`` (Rosenhahn (1999), Sec. 2.6.1, "Projektive Gerade"); by duality the
same formulas serve for lines and points (join = meet = cross product in P^2).

The geometric-algebra spelling of the same operations (join as outer product, meet by de Morgan
(2.145), bracket as the pseudoscalar part) is in :mod:`invpose.ga.g3`; the tests check that both
agree.

References
----------
.. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
   mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Secs. 2.6.1, 2.6.2, 4.4, 4.5.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ._conic import (
    conic_six_point_condition,
    conic_through_five_points,
    conic_through_five_points_lstsq,
    on_conic,
    pascal_bracket,
    pascal_collinear,
    pascal_line,
    pascal_points,
)
from ._homogeneous import _unit, as_points, bracket

__all__ = [
    "as_points",
    "bracket",
    "join",
    "meet",
    "meet_of_joins",
    "incident",
    "collinear",
    "concurrent",
    "dehomogenize",
    "cross_ratio",
    "cross_ratio_pencil",
    "point_from_cross_ratio",
    "Homography",
    "homography_from_four_points",
    "apply_homography",
    "conic_six_point_condition",
    "conic_through_five_points",
    "conic_through_five_points_lstsq",
    "on_conic",
    "pascal_points",
    "pascal_line",
    "pascal_bracket",
    "pascal_collinear",
]


def join(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The line through two points, ``p x q`` (Rosenhahn (1999), Sec. 2.6.1; ``p ^ q`` dualised, eq. (2.145)).

    Parameters
    ----------
    p, q : ndarray of shape (..., 3), real or complex
        Homogeneous points.

    Returns
    -------
    ndarray of shape (..., 3)
        Line coordinates ``u`` with ``u . p = u . q = 0``; zero when ``p ~ q``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.1, eq.
       (2.145).

    Examples
    --------
    >>> from invpose.ga.projective import join
    >>> join([0.0, 0.0, 1.0], [1.0, 1.0, 1.0]).tolist()  # the line y = x: -x + y = 0
    [-1.0, 1.0, 0.0]
    """
    return np.cross(as_points(p, name="p"), as_points(q, name="q"))


def meet(l: np.ndarray, m: np.ndarray) -> np.ndarray:
    """The point where two lines meet, ``l x m`` (the dual of :func:`join`, eq. (2.145)).

    Parameters
    ----------
    l, m : ndarray of shape (..., 3), real or complex
        Homogeneous lines.

    Returns
    -------
    ndarray of shape (..., 3)
        Homogeneous point on both lines (third coordinate 0 for parallel lines); zero when ``l ~ m``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.1, eq.
       (2.145).

    Examples
    --------
    >>> from invpose.ga.projective import dehomogenize, meet
    >>> dehomogenize(meet([1.0, 0.0, -2.0], [0.0, 1.0, -3.0])).tolist()  # x = 2 and y = 3
    [2.0, 3.0]
    """
    return np.cross(as_points(l, name="l"), as_points(m, name="m"))


def meet_of_joins(a: np.ndarray, a2: np.ndarray, b: np.ndarray, b2: np.ndarray) -> np.ndarray:
    """``(a ^ a') v (b ^ b') = [a a' b] b' - [a a' b'] b`` (Rosenhahn (1999), eq. (2.147)).

    The intersection of the line through ``a, a'`` with the line through ``b, b'``, written with
    brackets only; equal to ``-meet(join(a, a'), join(b, b'))``.

    Parameters
    ----------
    a, a2, b, b2 : ndarray of shape (..., 3), real or complex
        Homogeneous points: ``a, a'`` span one line, ``b, b'`` the other.

    Returns
    -------
    ndarray of shape (..., 3)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.147).

    Examples
    --------
    >>> from invpose.ga.projective import dehomogenize, meet_of_joins
    >>> a, a2 = [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]  # the diagonal y = x
    >>> b, b2 = [2.0, 0.0, 1.0], [0.0, 2.0, 1.0]  # the line x + y = 2
    >>> dehomogenize(meet_of_joins(a, a2, b, b2)).tolist()
    [1.0, 1.0]
    """
    a, a2, b, b2 = np.broadcast_arrays(*(as_points(x) for x in (a, a2, b, b2)))
    return bracket(a, a2, b)[..., None] * b2 - bracket(a, a2, b2)[..., None] * b


def incident(p: np.ndarray, l: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """Whether point ``p`` lies on line ``l``: ``|l . p| <= tol |l| |p|`` (Rosenhahn (1999), Sec. 2.6.1).

    Returns
    -------
    ndarray of bool, shape (...)

    Parameters
    ----------
    p : ndarray of shape (..., 3), real or complex
        Homogeneous points.
    l : ndarray of shape (..., 3), real or complex
        Homogeneous lines.
    tol : float
        Tolerance on ``|l . p|`` for unit ``l`` and ``p``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.1.

    Examples
    --------
    >>> from invpose.ga.projective import incident
    >>> bool(incident([2.0, 2.0, 1.0], [-1.0, 1.0, 0.0])), bool(incident([2.0, 1.0, 1.0], [-1.0, 1.0, 0.0]))
    (True, False)
    """
    p, l = as_points(p, name="p"), as_points(l, name="l")
    return np.abs(np.einsum("...i,...i->...", _unit(l), _unit(p))) <= tol


def collinear(a: np.ndarray, b: np.ndarray, c: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """Whether three points are collinear: ``|[abc]| <= tol |a| |b| |c|`` (Lemma 2.7).

    Returns
    -------
    ndarray of bool, shape (...)

    Parameters
    ----------
    a, b, c : ndarray of shape (..., 3), real or complex
        Homogeneous points.
    tol : float
        Tolerance on the bracket of the unit-length points.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 2.7.

    Examples
    --------
    >>> from invpose.ga.projective import collinear
    >>> bool(collinear([0.0, 0.0, 1.0], [1.0, 1.0, 1.0], [5.0, 5.0, 2.0]))
    True
    """
    return np.abs(bracket(_unit(as_points(a)), _unit(as_points(b)), _unit(as_points(c)))) <= tol


def concurrent(l: np.ndarray, m: np.ndarray, n: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """Whether three lines pass through one point (Rosenhahn (1999), Sec. 2.6.2, item 4: ``<ABC> = 0`` in P^2).

    Parameters
    ----------
    l, m, n : ndarray of shape (..., 3), real or complex
        Homogeneous lines.
    tol : float
        Tolerance on the bracket of the unit-length lines.

    Returns
    -------
    ndarray of bool, shape (...)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.2.

    Examples
    --------
    >>> from invpose.ga.projective import concurrent
    >>> # x = 0, y = 0 and y = x all pass through the origin
    >>> bool(concurrent([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 1.0, 0.0]))
    True
    """
    return collinear(l, m, n, tol)


def dehomogenize(p: np.ndarray) -> np.ndarray:
    """Cartesian coordinates ``(x1/x3, x2/x3)`` of homogeneous points (..., 3) (Rosenhahn (1999), Sec. 2.6.1).

    Points at infinity (``x3 == 0``) give ``inf`` or ``nan`` entries.

    Parameters
    ----------
    p : ndarray of shape (..., 3), real or complex
        Homogeneous points.

    Returns
    -------
    ndarray of shape (..., 2)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.1.

    Examples
    --------
    >>> from invpose.ga.projective import dehomogenize
    >>> dehomogenize([[2.0, 4.0, 2.0], [3.0, 0.0, 1.0]]).tolist()
    [[1.0, 2.0], [3.0, 0.0]]
    """
    p = as_points(p)
    with np.errstate(divide="ignore", invalid="ignore"):
        return p[..., :2] / p[..., 2:3]


def _line_brackets(p: tuple[np.ndarray, ...]) -> tuple[np.ndarray, ...]:
    """2x2 determinants D(ij) of points on one projective line, for (i, j) in 31, 42, 32, 41.

    (..., 2) inputs are points of P^1 (Rosenhahn (1999), eqs. (2.106)-(2.108)); for (..., 3) inputs in P^2 the
    determinant is taken as ``[o p_i p_j]`` with a fixed point ``o`` off the line (the basis vector
    ``e_k`` with the largest ``|u_k|`` of the line ``u``); every D then carries the same factor,
    which cancels in the cross-ratio.
    """
    n = p[0].shape[-1]
    p = np.broadcast_arrays(*p)
    if n == 2:
        def d(i, j):
            return p[i][..., 0] * p[j][..., 1] - p[i][..., 1] * p[j][..., 0]
    else:
        # the line through the four points: the pair with the largest join
        cands = [np.cross(p[i], p[j]) for i, j in ((0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3))]
        norms = np.stack([np.linalg.norm(c, axis=-1) for c in cands], axis=-1)
        u = np.take_along_axis(np.stack(cands, axis=-2), norms.argmax(-1)[..., None, None], -2)[..., 0, :]
        o = np.zeros(u.shape, dtype=float)
        np.put_along_axis(o, np.abs(u).argmax(-1)[..., None], 1.0, axis=-1)

        def d(i, j):
            return bracket(o, p[i], p[j])
    return d(2, 0), d(3, 1), d(2, 1), d(3, 0)


def cross_ratio(p1: np.ndarray, p2: np.ndarray, p3: np.ndarray, p4: np.ndarray) -> np.ndarray:
    """Cross-ratio of four collinear points (Rosenhahn (1999), eqs. (2.117)-(2.119)).

    ``Cr(P1, P2, P3, P4) = (X3 - X1)(X4 - X2) / ((X3 - X2)(X4 - X1)) = D(31) D(42) / (D(32) D(41))``,
    invariant under projective maps (Lemma 2.5) and independent of the scale of each point.

    Parameters
    ----------
    p1, p2, p3, p4 : ndarray of shape (..., 2) or (..., 3), real or complex
        Homogeneous points of a projective line (..., 2), or collinear points of the projective
        plane (..., 3). Collinearity is not checked (see :func:`collinear`).

    Returns
    -------
    ndarray of shape (...)
        Real or complex; ``inf`` where ``P3 = P2`` or ``P4 = P1``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 2.5, eqs.
       (2.106)-(2.119).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga.projective import cross_ratio
    >>> pts = [np.array([x, 0.0, 1.0]) for x in (0.0, 1.0, 2.0, 4.0)]
    >>> round(float(cross_ratio(*pts)), 6)  # (2 - 0)(4 - 1) / ((2 - 1)(4 - 0))
    1.5
    >>> T = np.array([[2.0, 1.0, 0.0], [0.0, 1.0, 1.0], [1.0, 0.0, 3.0]])  # any projective map
    >>> round(float(cross_ratio(*(T @ p for p in pts))), 6)
    1.5
    """
    n = np.shape(p1)[-1] if np.ndim(p1) else 0
    if n not in (2, 3):
        raise InputError(f"points must have shape (..., 2) or (..., 3), got {np.shape(p1)}")
    pts = tuple(as_points(x, n=n) for x in (p1, p2, p3, p4))
    d31, d42, d32, d41 = _line_brackets(pts)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (d31 * d42) / (d32 * d41)


def cross_ratio_pencil(l1: np.ndarray, l2: np.ndarray, l3: np.ndarray, l4: np.ndarray) -> np.ndarray:
    """Cross-ratio of four concurrent lines, a pencil (Rosenhahn (1999), Sec. 2.6.1, after Lemma 2.5).

    The dual of :func:`cross_ratio`: the same bracket formula on line coordinates. For real lines it
    equals ``sin(a13) sin(a24) / (sin(a23) sin(a14))`` with ``a_ij`` the angle from line i to line j,
    and it equals the cross-ratio of the four points where any other line cuts the pencil.

    Parameters
    ----------
    l1, l2, l3, l4 : ndarray of shape (..., 3), real or complex
        Lines through one point (not checked; see :func:`concurrent`).

    Returns
    -------
    ndarray of shape (...)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.6.1,
       Lemma 2.5.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga.projective import cross_ratio, cross_ratio_pencil, join
    >>> o = np.array([0.0, 0.0, 1.0])
    >>> pts = [np.array([x, 1.0, 1.0]) for x in (0.0, 1.0, 2.0, 4.0)]  # on the line y = 1
    >>> lines = [join(o, p) for p in pts]
    >>> bool(np.isclose(cross_ratio_pencil(*lines), cross_ratio(*pts)))
    True
    """
    return cross_ratio(*(as_points(x, name="lines") for x in (l1, l2, l3, l4)))


def point_from_cross_ratio(x1: np.ndarray, x2: np.ndarray, x3: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """The position ``x`` on a line with ``Cr(x1, x2, x3, x) = tau`` (Rosenhahn (1999), Lemma 2.6, eq. (2.124)).

    ``x = (x2 (x3 - x1) - tau x1 (x3 - x2)) / ((x3 - x1) - tau (x3 - x2))``.

    Parameters
    ----------
    x1, x2, x3, tau : array_like of shape (...)
        Cartesian positions of three points on a line and the wanted cross-ratio.

    Returns
    -------
    ndarray of shape (...)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 2.6, eq.
       (2.124).

    Examples
    --------
    >>> from invpose.ga.projective import point_from_cross_ratio
    >>> float(point_from_cross_ratio(0.0, 1.0, 2.0, 1.5))  # inverts the cross-ratio example
    4.0
    """
    x1, x2, x3, tau = (np.asarray(v) for v in (x1, x2, x3, tau))
    with np.errstate(divide="ignore", invalid="ignore"):
        return (x2 * (x3 - x1) - tau * x1 * (x3 - x2)) / ((x3 - x1) - tau * (x3 - x2))


@dataclass(frozen=True)
class Homography:
    """A plane projective map ``x ~ T X`` (Rosenhahn (1999), eq. (2.99)).

    Attributes
    ----------
    matrix : ndarray of shape (..., 3, 3)
        ``T`` scaled to ``t33 = 1`` where ``|t33|`` is not tiny, else to unit Frobenius norm; NaN
        where degenerate.
    degenerate : ndarray of bool, shape (...)
        True where three of the four source or target points are collinear (T undetermined).
    reason : str
        Empty, or why some entry is degenerate.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.99)-(2.102).

    Examples
    --------
    >>> from invpose.ga.projective import homography_from_four_points
    >>> square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    >>> h = homography_from_four_points(square, 2.0 * square)
    >>> print(np.round(h.matrix, 12) + 0.0, bool(h.degenerate), repr(h.reason))
    [[2. 0. 0.]
     [0. 2. 0.]
     [0. 0. 1.]] False ''
    """

    matrix: np.ndarray
    degenerate: np.ndarray
    reason: str = ""


def _basis_map(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Matrix H (..., 3, 3) with H e_i ~ p_i (i < 3) and H (1,1,1) ~ p_3; and its degeneracy flags."""
    m = np.swapaxes(p[..., :3, :], -1, -2)  # columns p0, p1, p2
    u = _unit(p)
    flags = np.zeros(p.shape[:-2], dtype=bool)
    for i, j, k in ((0, 1, 2), (0, 1, 3), (0, 2, 3), (1, 2, 3)):
        flags |= np.abs(np.einsum("...i,...i->...", u[..., i, :], np.cross(u[..., j, :], u[..., k, :]))) < 1e-12
    safe = np.where(flags[..., None, None], np.eye(3), m)
    lam = np.linalg.solve(safe, p[..., 3, :][..., None])[..., 0]
    return safe * lam[..., None, :], flags


def homography_from_four_points(src: np.ndarray, dst: np.ndarray) -> Homography:
    """The projective map T with ``dst_i ~ T src_i`` for four correspondences (Rosenhahn (1999), eq. (2.102)).

    Parameters
    ----------
    src, dst : ndarray of shape (..., 4, 2) or (..., 4, 3)
        Cartesian points ``(X_i, Y_i)`` -> ``(x_i, y_i)``, solved as the 8x8 system (2.102) with
        ``t33 = 1``; or homogeneous points (real or complex, points at infinity allowed), solved in
        closed form through the map that sends the standard frame ``e1, e2, e3, (1,1,1)`` to the
        points.

    Returns
    -------
    Homography

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.99)-(2.102).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga.projective import apply_homography, homography_from_four_points
    >>> src = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    >>> dst = np.array([[1.0, 1.0], [3.0, 1.0], [2.5, 2.0], [1.5, 2.0]])
    >>> h = homography_from_four_points(src, dst)
    >>> bool(h.degenerate), np.allclose(apply_homography(h.matrix, src), dst)
    (False, True)
    """
    src, dst = np.asarray(src), np.asarray(dst)
    if src.shape[-2:] != dst.shape[-2:] or src.ndim < 2 or src.shape[-2] != 4 or src.shape[-1] not in (2, 3):
        raise InputError(f"src and dst must have shape (..., 4, 2) or (..., 4, 3), got {src.shape}, {dst.shape}")
    n = src.shape[-1]
    src, dst = as_points(src, n, "src"), as_points(dst, n, "dst")
    src, dst = np.broadcast_arrays(src, dst)
    if n == 2:
        hs = np.concatenate([src, np.ones(src.shape[:-1] + (1,))], axis=-1)
        hd = np.concatenate([dst, np.ones(dst.shape[:-1] + (1,))], axis=-1)
        _, f1 = _basis_map(hs)
        _, f2 = _basis_map(hd)
        flags = f1 | f2
        X, Y = src[..., 0], src[..., 1]
        x, y = dst[..., 0], dst[..., 1]
        z, o = np.zeros_like(X), np.ones_like(X)
        rows_x = np.stack([X, Y, o, z, z, z, -x * X, -x * Y], axis=-1)
        rows_y = np.stack([z, z, z, X, Y, o, -y * X, -y * Y], axis=-1)
        a = np.stack([rows_x, rows_y], axis=-2).reshape(src.shape[:-2] + (8, 8))
        rhs = np.stack([x, y], axis=-1).reshape(src.shape[:-2] + (8,))
        a = np.where(flags[..., None, None], np.eye(8), a)
        t = np.linalg.solve(a, rhs[..., None])[..., 0]
        mat = np.concatenate([t, np.ones(t.shape[:-1] + (1,))], axis=-1).reshape(src.shape[:-2] + (3, 3))
    else:
        h1, f1 = _basis_map(src)
        h2, f2 = _basis_map(dst)
        flags = f1 | f2
        mat = h2 @ np.linalg.inv(h1)
        t33 = mat[..., 2, 2]
        big = np.abs(t33) > 1e-12 * np.linalg.norm(mat, axis=(-2, -1))
        scale = np.where(big, t33, np.linalg.norm(mat, axis=(-2, -1)))
        mat = mat / scale[..., None, None]
    mat = np.where(flags[..., None, None], np.nan, mat)
    reason = "three of the four points are collinear" if np.any(flags) else ""
    return Homography(mat, np.asarray(flags), reason)


def apply_homography(t: np.ndarray, p: np.ndarray) -> np.ndarray:
    """``T p`` for homogeneous points p (..., 3), or Cartesian (..., 2) mapped as (2.100)/(2.101).

    Parameters
    ----------
    t : ndarray of shape (..., 3, 3)
        The map ``T``.
    p : ndarray of shape (..., 3) or (..., 2)
        Homogeneous points, or Cartesian points (mapped and dehomogenized).

    Returns
    -------
    ndarray of shape (..., 3) or (..., 2)
        Homogeneous (not rescaled) or Cartesian images, matching ``p``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.99)-(2.101).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga.projective import apply_homography
    >>> T = np.array([[2.0, 0.0, 1.0], [0.0, 2.0, 0.0], [0.0, 0.0, 1.0]])  # scale 2, shift x by 1
    >>> apply_homography(T, [[1.0, 1.0]]).tolist()
    [[3.0, 2.0]]
    """
    t = np.asarray(t)
    p = np.asarray(p)
    if p.shape[-1] == 2:
        hp = np.concatenate([p, np.ones(p.shape[:-1] + (1,))], axis=-1)
        return dehomogenize(np.einsum("...ij,...j->...i", t, hp))
    return np.einsum("...ij,...j->...i", t, as_points(p))
