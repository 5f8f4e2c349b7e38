"""Conics and Pascal's theorem on homogeneous 3-vectors, real or complex (Rosenhahn (1999), Secs. 2.6.2, 4.4, 4.5).

Private: the public names are re-exported by :mod:`invpose.ga.projective`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ._homogeneous import _unit, as_points, bracket


def _five(points: np.ndarray) -> np.ndarray:
    pts = np.asarray(points)
    if pts.ndim < 2 or pts.shape[-2:] != (5, 3):
        raise InputError(f"five points must have shape (..., 5, 3), got {pts.shape}")
    return as_points(pts)


def conic_six_point_condition(a, b, a2, b2, c2, c) -> np.ndarray:
    """The six-point bracket condition of a conic (Rosenhahn (1999), eq. (2.168) = (4.56)).

    ``[abc][ab'c'][a'bc'][a'b'c] - [a'b'c'][ab'c][a'bc][abc']``: zero iff ``c`` lies on the conic
    through ``a, b, a', b', c'``. Dividing by ``[ab'c'][a'bc']`` gives the form (4.57),
    ``[abc][a'b'c] - Inv [ab'c][a'bc]`` with ``Inv = [a'b'c'][abc'] / ([ab'c'][a'bc'])`` (4.67).

    Parameters
    ----------
    a, b, a2, b2, c2, c : ndarray of shape (..., 3), real or complex
        ``a2, b2, c2`` stand for Rosenhahn's primed points ``a', b', c'``.

    Returns
    -------
    ndarray of shape (...)
        A quadratic form in ``c`` (and in each other point); its matrix is
        :func:`conic_through_five_points` up to a factor.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.168),
       (4.56), (4.57), (4.67).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(6.0)  # six points on the unit circle
    >>> hexagon = np.stack([np.cos(t), np.sin(t), np.ones(6)], axis=-1)
    >>> from invpose.ga.projective import conic_six_point_condition
    >>> a, b, a2, b2, c2, c = hexagon
    >>> round(abs(float(conic_six_point_condition(a, b, a2, b2, c2, c))), 12)
    0.0
    >>> abs(float(conic_six_point_condition(a, b, a2, b2, c2, [0.0, 0.0, 1.0]))) > 1e-3  # the centre
    True
    """
    br = bracket
    return br(a, b, c) * br(a, b2, c2) * br(a2, b, c2) * br(a2, b2, c) - br(a2, b2, c2) * br(
        a, b2, c
    ) * br(a2, b, c) * br(a, b, c2)


def conic_through_five_points(points: np.ndarray) -> np.ndarray:
    """The symmetric 3x3 matrix C of the conic through five points (Rosenhahn (1999), eqs. (2.166)-(2.168), (2.125)).

    With ``points = (a, b, a', b', c')`` the quadratic form ``x -> (2.168)(x)`` is
    ``k1 [xab][xa'b'] - k2 [xab'][xa'b]`` with ``k1 = [c'ab'][c'a'b]``, ``k2 = [c'ab][c'a'b']``;
    since ``[xuv] = x . (u x v)`` its matrix is
    ``C = k1 sym((a x b)(a' x b')^T) - k2 sym((a x b')(a' x b)^T)``. Closed form, batched, exact for
    complex points (no conjugation: ``x^T C x = 0``, not ``x^H C x``).

    Parameters
    ----------
    points : ndarray of shape (..., 5, 3), real or complex
        Five homogeneous points ``a, b, a', b', c'``.

    Returns
    -------
    ndarray of shape (..., 3, 3)
        Symmetric, scaled to unit Frobenius norm; zero where the conic is undetermined (four of the
        five points collinear, or two equal).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.125),
       (2.166)-(2.168).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(6.0)  # six points on the unit circle
    >>> hexagon = np.stack([np.cos(t), np.sin(t), np.ones(6)], axis=-1)
    >>> from invpose.ga.projective import conic_through_five_points
    >>> C = conic_through_five_points(hexagon[:5])
    >>> np.allclose(C / C[0, 0], np.diag([1.0, 1.0, -1.0]))  # x^2 + y^2 - 1 = 0
    True
    """
    p = _five(points)
    a, b, a2, b2, c2 = (p[..., i, :] for i in range(5))
    k1 = bracket(c2, a, b2) * bracket(c2, a2, b)
    k2 = bracket(c2, a, b) * bracket(c2, a2, b2)
    u1, u2, u3, u4 = np.cross(a, b), np.cross(a2, b2), np.cross(a, b2), np.cross(a2, b)
    m = (
        k1[..., None, None] * u1[..., :, None] * u2[..., None, :]
        - k2[..., None, None] * u3[..., :, None] * u4[..., None, :]
    )
    m = 0.5 * (m + np.swapaxes(m, -1, -2))
    n = np.linalg.norm(m, axis=(-2, -1))
    scale = np.max(np.linalg.norm(p, axis=-1), axis=-1) ** 6
    ok = n > 1e-13 * scale
    return np.where(ok[..., None, None], m / np.where(ok, n, 1.0)[..., None, None], 0.0 * m)


def conic_through_five_points_lstsq(points: np.ndarray) -> np.ndarray:
    """The same conic as :func:`conic_through_five_points`, as the null vector of the 5x6 system
    ``a x^2 + b xy + c y^2 + d xz + e yz + f z^2 = 0`` (Rosenhahn (1999), eq. (2.125)); a plain linear-algebra
    reference, scaled to unit Frobenius norm.

    Parameters
    ----------
    points : ndarray of shape (..., 5, 3), real or complex
        Five homogeneous points.

    Returns
    -------
    ndarray of shape (..., 3, 3)
        Symmetric, unit Frobenius norm (the sign is arbitrary).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.125).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(6.0)  # six points on the unit circle
    >>> hexagon = np.stack([np.cos(t), np.sin(t), np.ones(6)], axis=-1)
    >>> from invpose.ga.projective import conic_through_five_points, conic_through_five_points_lstsq
    >>> C, D = conic_through_five_points(hexagon[:5]), conic_through_five_points_lstsq(hexagon[:5])
    >>> np.allclose(C / C[0, 0], D / D[0, 0])
    True
    """
    p = _five(points)
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    a = np.stack([x * x, x * y, y * y, x * z, y * z, z * z], axis=-1)
    _, _, vh = np.linalg.svd(a)
    v = np.conj(vh[..., -1, :])
    ca, cb, cc, cd, ce, cf = (v[..., i] for i in range(6))
    m = np.stack(
        [np.stack([ca, cb / 2, cd / 2], -1), np.stack([cb / 2, cc, ce / 2], -1), np.stack([cd / 2, ce / 2, cf], -1)],
        axis=-2,
    )
    return m / np.linalg.norm(m, axis=(-2, -1))[..., None, None]


def on_conic(conic: np.ndarray, x: np.ndarray, tol: float = 1e-10) -> np.ndarray:
    """Whether ``x^T C x = 0`` (Rosenhahn (1999), eq. (2.125)), relative to ``|C| |x|^2``.

    Parameters
    ----------
    conic : ndarray of shape (..., 3, 3)
        The symmetric matrix ``C``.
    x : ndarray of shape (..., 3), real or complex
        Homogeneous points.
    tol : float
        Tolerance on ``|x^T C x|`` relative to ``|C| |x|^2``.

    Returns
    -------
    ndarray of bool, shape (...)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.125).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(6.0)  # six points on the unit circle
    >>> hexagon = np.stack([np.cos(t), np.sin(t), np.ones(6)], axis=-1)
    >>> from invpose.ga.projective import on_conic
    >>> circle = np.diag([1.0, 1.0, -1.0])
    >>> bool(on_conic(circle, hexagon).all()), bool(on_conic(circle, [0.0, 0.0, 1.0]))
    (True, False)
    """
    c = np.asarray(conic)
    x = as_points(x, name="x")
    val = np.einsum("...i,...ij,...j->...", x, c, x)
    ref = np.linalg.norm(c, axis=(-2, -1)) * np.sum(np.abs(x) ** 2, axis=-1)
    return np.abs(val) <= tol * ref


def _six(points: np.ndarray) -> np.ndarray:
    pts = np.asarray(points)
    if pts.ndim < 2 or pts.shape[-2:] != (6, 3):
        raise InputError(f"six points must have shape (..., 6, 3), got {pts.shape}")
    return as_points(pts)


def pascal_points(points: np.ndarray) -> np.ndarray:
    """The three meets of opposite sides of the hexagon ``p0 p1 p2 p3 p4 p5`` (Pascal, Rosenhahn (1999), eq. (2.169)).

    ``alpha_k = (p_k ^ p_{k+1}) v (p_{k+3} ^ p_{k+4})`` for ``k = 0, 1, 2`` (indices mod 6), each
    scaled to unit length. Rosenhahn's eqs. (2.169)/(4.106), written for ``a, b, a', b', c', c``, is this
    hexagon in the order ``(a, c', c, b', b, a')``: its ``alpha_1, alpha_2, alpha_3`` are this
    function's ``alpha_1, alpha_2, alpha_0`` (up to sign).

    Parameters
    ----------
    points : ndarray of shape (..., 6, 3), real or complex
        Hexagon vertices in order.

    Returns
    -------
    ndarray of shape (..., 3, 3)
        ``[..., k, :]`` is ``alpha_k``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.169),
       (4.106).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(6.0)  # six points on the unit circle
    >>> hexagon = np.stack([np.cos(t), np.sin(t), np.ones(6)], axis=-1)
    >>> from invpose.ga.projective import collinear, pascal_points
    >>> alpha = pascal_points(hexagon)
    >>> alpha.shape, bool(collinear(*alpha))  # Pascal's theorem
    ((3, 3), True)
    """
    return _unit(_meets(_six(points)))


def _meets(p: np.ndarray) -> np.ndarray:
    """Unscaled ``alpha_k = l_k x l_{k+3}`` (..., 3, 3) of the sides ``l_k = p_k x p_{k+1}`` (mod 6)."""
    sides = np.cross(p, p[..., [1, 2, 3, 4, 5, 0], :])
    return np.cross(sides[..., :3, :], sides[..., 3:, :])


def pascal_bracket(points: np.ndarray) -> np.ndarray:
    """``[alpha_0 alpha_1 alpha_2]`` for the hexagon (Rosenhahn (1999), eqs. (2.169)/(4.106)), unnormalised.

    A polynomial in the six points, quadratic in each: zero iff the six points lie on one conic
    (Pascal's theorem and its converse, for hexagons without three collinear vertices). Unlike
    :func:`pascal_points` the meets are not scaled, so the value is a smooth function of the points
    (for equations); use :func:`pascal_collinear` as the scale-free predicate.

    Parameters
    ----------
    points : ndarray of shape (..., 6, 3), real or complex
        Hexagon vertices in order.

    Returns
    -------
    ndarray of shape (...)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.169),
       (4.106).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(6.0)  # six points on the unit circle
    >>> hexagon = np.stack([np.cos(t), np.sin(t), np.ones(6)], axis=-1)
    >>> from invpose.ga.projective import pascal_bracket
    >>> round(abs(float(pascal_bracket(hexagon))), 12)
    0.0
    """
    al = _meets(_six(points))
    return bracket(al[..., 0, :], al[..., 1, :], al[..., 2, :])


def pascal_line(points: np.ndarray) -> np.ndarray:
    """The Pascal line of a hexagon inscribed in a conic: the join of its three points
    (:func:`pascal_points`), fitted as the least-singular direction, unit length, shape (..., 3).

    Parameters
    ----------
    points : ndarray of shape (..., 6, 3), real or complex
        Hexagon vertices in order.

    Returns
    -------
    ndarray of shape (..., 3)
        Unit line coordinates.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.169).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(6.0)  # six points on the unit circle
    >>> hexagon = np.stack([np.cos(t), np.sin(t), np.ones(6)], axis=-1)
    >>> from invpose.ga.projective import incident, pascal_line, pascal_points
    >>> bool(incident(pascal_points(hexagon), pascal_line(hexagon), tol=1e-9).all())
    True
    """
    al = pascal_points(points)
    _, _, vh = np.linalg.svd(al)
    return np.conj(vh[..., -1, :])


def pascal_collinear(points: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Pascal's theorem as a predicate (Rosenhahn (1999), eq. (4.106)): whether the three meets of opposite sides
    are collinear, ``|[alpha_0 alpha_1 alpha_2]| <= tol`` for unit ``alpha_k``.

    Parameters
    ----------
    points : ndarray of shape (..., 6, 3), real or complex
        Hexagon vertices in order; normalise them (e.g. to unit length) for a meaningful ``tol``.
    tol : float
        Threshold on the bracket of the unit-length meets.

    Returns
    -------
    ndarray of bool, shape (...)
        True iff the six points lie on a conic (for hexagons without three collinear vertices).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.169),
       (4.106).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(6.0)  # six points on the unit circle
    >>> hexagon = np.stack([np.cos(t), np.sin(t), np.ones(6)], axis=-1)
    >>> from invpose.ga.projective import pascal_collinear
    >>> moved = hexagon.copy()
    >>> moved[5] = [0.5, -0.5, 1.0]  # off the circle
    >>> bool(pascal_collinear(hexagon)), bool(pascal_collinear(moved))
    (True, False)
    """
    al = pascal_points(_unit(_six(points)))
    return np.abs(bracket(al[..., 0, :], al[..., 1, :], al[..., 2, :])) <= tol
