"""The curved Listing plane as a chain of plane segments (Rosenhahn (1999), Sec. 3.2.3).

A plane is written as in the motor algebra, ``Phi = n + I d``: unit normal ``n`` and distance ``d``
from the origin, the points ``x`` with ``n . x = d``. A curved surface is approximated by segments: the
first is ``Phi_1`` for projected radii ``rho < rho_1`` (measured in ``Phi_1`` from its normal axis, along
an outward direction ``t``); each further segment is the previous one turned by ``phi_i`` about its outer
boundary line, so that the normal tilts towards ``t`` (eqs. (3.34), (3.41), (3.44)-(3.48)).

The turn is the motor ``M = T R T~`` (a rotor about a line through a point, Rosenhahn (1999), eqs. (2.88)-(2.92))
applied to the plane, ``Phi' = M Phi bar(M~)`` (:mod:`invpose.ga.pga`, over kingdon);
``tests/eye/test_curved.py`` checks the result against the thesis' closed forms and against 4 x 4
homogeneous matrices.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import InputError
from ._quat import unit


@dataclass(frozen=True)
class PlaneSegment:
    """One plane segment ``Phi_i = n_i + I d_i`` of a curved Listing plane.

    Attributes
    ----------
    normal : ndarray of shape (3,)
        Unit normal ``n_i``.
    distance : float
        ``d_i``: the plane is ``{x : n_i . x = d_i}``.
    inner, outer : ndarray of shape (3,)
        Points where the segment's inner and outer boundary lines cross the meridian plane.
    axis : ndarray of shape (3,)
        Direction of the boundary lines (the bending axis ``n_1 x t``).
    radii : tuple of float
        The projected radial range ``(sum_{j<i} rho_j, sum_{j<=i} rho_j)`` that the segment covers.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.3,
       eqs. (3.34), (3.41)-(3.48).

    Examples
    --------
    >>> from invpose.eye import segment_chain
    >>> first, second = segment_chain([1.0, 0.0, 0.0], 4.0, [0.0, 0.0, 1.0], [1.0], [17.0], degrees=True)
    >>> first.plane.tolist(), first.radii, second.radii  # the second segment is open-ended
    ([1.0, 0.0, 0.0, 4.0], (0.0, 1.0), (1.0, inf))
    """

    normal: np.ndarray
    distance: float
    inner: np.ndarray
    outer: np.ndarray
    axis: np.ndarray
    radii: tuple[float, float]

    @property
    def plane(self) -> np.ndarray:
        """``(n_1, n_2, n_3, d)``: the coefficients of ``n + I d``."""
        return np.append(self.normal, self.distance)


def segment_distance(d: float, rho: float, phi: float, *, degrees: bool = False) -> float:
    """The distance ``F(d, rho, phi)`` of the next plane segment (Rosenhahn (1999), eq. (3.40)).

    ``F = d / sin(90 - phi) - (d sin(phi) / sin(90 - phi) - rho) sin(phi)``, which simplifies to
    ``d cos(phi) + rho sin(phi)``: the plane through the boundary line at in-plane distance ``rho`` from
    the foot of the normal, tilted by ``phi``. Built from the triangle formulas (3.31)-(3.39).

    Parameters
    ----------
    d : float
        Distance of the current segment's plane from the origin.
    rho : float
        In-plane distance of the bending line from the foot of the normal.
    phi : float
        Bending angle (radians, or degrees with ``degrees=True``).
    degrees : bool
        Whether ``phi`` is in degrees.

    Returns
    -------
    float
        ``F(d, rho, phi) = d cos(phi) + rho sin(phi)``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.3, eqs. (3.31)-(3.40).

    Examples
    --------
    >>> from invpose.eye import segment_distance
    >>> round(segment_distance(4.0, 1.0, 17.0, degrees=True), 6)  # the thesis example (3.49)
    4.117591
    """
    p = np.radians(phi) if degrees else phi
    c = np.sin(np.pi / 2 - p)  # sin(90 - phi), as printed
    r1 = d * np.sin(p) / c  # (3.35)
    r2 = d / c  # (3.36)
    tau = r1 - rho  # (3.37)
    return float(r2 - tau * np.sin(p))  # (3.39)-(3.40)


def bend_plane(
    normal: np.ndarray, distance: float, point: np.ndarray, direction: np.ndarray, angle: float
) -> tuple[np.ndarray, float]:
    """Turn the plane ``n . x = d`` by ``angle`` (right-handed) about the line through ``point``.

    Rosenhahn (1999), eqs. (3.34)/(3.41) with the motor ``M = T R T~`` of (2.88)-(2.92): ``Phi' = M Phi bar(M~)``.

    Returns
    -------
    normal : ndarray of shape (3,)
    distance : float

    Parameters
    ----------
    normal : ndarray of shape (3,)
        Normal of the plane (normalized here).
    distance : float
        ``d`` of the plane ``n . x = d``.
    point : ndarray of shape (3,)
        A point of the turning line.
    direction : ndarray of shape (3,)
        Direction of the turning line (normalized here).
    angle : float
        Turning angle, radians.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.88)-(2.92), (3.34), (3.41).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import bend_plane, segment_distance
    >>> n, d = bend_plane([1.0, 0.0, 0.0], 4.0, [4.0, 0.0, 1.0], [0.0, -1.0, 0.0], np.radians(17.0))
    >>> round(d, 6) == round(segment_distance(4.0, 1.0, 17.0, degrees=True), 6)
    True
    """
    from ..ga import pga

    motor = pga.rotor_about_line(unit(direction, "axis"), np.asarray(point, dtype=float), float(angle))
    moved = pga.transform_plane(motor, pga.plane(unit(normal, "normal"), float(distance)))
    n, d = pga.plane_normal_distance(moved)
    return np.asarray(n, dtype=float).reshape(3), float(d)


def segment_chain(
    normal: np.ndarray,
    distance: float,
    outward: np.ndarray,
    widths: np.ndarray,
    angles: np.ndarray,
    *,
    degrees: bool = False,
) -> list[PlaneSegment]:
    """Plane segments ``Phi_1, ..., Phi_{k+1}`` of a curved plane along one meridian (Rosenhahn (1999), (3.45)-(3.48)).

    Parameters
    ----------
    normal : ndarray of shape (3,)
        Normal ``n_1`` of the first plane.
    distance : float
        ``d_1``.
    outward : ndarray of shape (3,)
        Direction ``t`` (in ``Phi_1``; its component along ``n_1`` is removed) in which the radius grows.
    widths : ndarray of shape (k,) or (k + 1,)
        Projected widths ``rho_1, rho_2, ...`` of the segments (measured in ``Phi_1``, as ``rho`` in
        (3.45)-(3.48)); with ``k`` widths the last segment is open-ended.
    angles : ndarray of shape (k,)
        Bending angles ``phi_1, ..., phi_k`` at the boundaries; positive tilts the normal towards
        ``t`` (the surface bends back towards the origin side).
    degrees : bool
        Whether ``angles`` are in degrees.

    Returns
    -------
    list of PlaneSegment
        ``k + 1`` segments. Segment ``i + 1`` is segment ``i`` turned by ``phi_i`` about its outer
        boundary line, so that ``d_2 = F(d_1, rho_1, phi_1)`` (3.41) and
        ``d_3 = F(d_2, rho'_2, phi_2)`` with ``rho'_2`` of (3.42)-(3.43) (3.44). The in-plane length of
        segment ``i`` is ``rho_i / cos(phi_1 + ... + phi_{i-1})``, which is (3.42) for ``i = 2``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.3, eqs. (3.41)-(3.48).

    Examples
    --------
    >>> from invpose.eye import segment_chain
    >>> chain = segment_chain([1.0, 0.0, 0.0], 4.0, [0.0, 0.0, 1.0], [1.0], [17.0], degrees=True)
    >>> len(chain), round(chain[1].distance, 6)
    (2, 4.117591)
    """
    n1 = unit(normal, "normal")
    t = np.asarray(outward, dtype=float) - np.dot(outward, n1) * n1
    t = unit(t, "outward direction (must not be parallel to the normal)")
    widths = np.atleast_1d(np.asarray(widths, dtype=float))
    angles = np.atleast_1d(np.asarray(angles, dtype=float))
    if degrees:
        angles = np.radians(angles)
    k = angles.size
    if widths.size not in (k, k + 1) or k == 0:
        raise InputError("segment_chain needs k >= 1 angles and k or k + 1 widths")
    if np.any(widths <= 0):
        raise InputError("segment widths must be positive")
    if np.sum(np.abs(angles)) >= np.pi / 2:
        raise InputError("the accumulated bending must stay below 90 degrees")
    axis = np.cross(n1, t)
    n, d, tangent = n1, float(distance), t
    start = float(distance) * n1
    segments: list[PlaneSegment] = []
    radius, tilt = 0.0, 0.0
    for i in range(k + 1):
        width = widths[i] if i < widths.size else np.inf
        end = start + tangent * (width / np.cos(tilt)) if np.isfinite(width) else start
        segments.append(PlaneSegment(n, d, start, end, axis, (float(radius), float(radius + width))))
        if i == k:
            break
        n, d = bend_plane(n, d, end, axis, angles[i])
        tangent = Rotation.from_rotvec(axis * angles[i]).apply(tangent)
        start, radius, tilt = end, radius + width, tilt + angles[i]
    return segments


def curved_plane_segments(
    normal: np.ndarray,
    distance: float,
    outward_directions: np.ndarray,
    widths: np.ndarray,
    angles: np.ndarray,
    *,
    degrees: bool = False,
) -> list[list[PlaneSegment]]:
    """Segment chains along several meridians: one :func:`segment_chain` per outward direction.

    The thesis example (Rosenhahn (1999), (3.49)-(3.50)): ``Phi_1 = (1, 0, 0) + 4 I``, ``rho = 1``, ``phi = 17`` deg
    towards +-z (rotation axis y) and ``13`` deg towards +-y (rotation axis z). ``angles`` may be one
    array for all meridians or one row per direction.

    Parameters
    ----------
    normal : ndarray of shape (3,)
        Normal ``n_1`` of the first plane.
    distance : float
        ``d_1``.
    outward_directions : ndarray of shape (m, 3)
        One outward direction ``t`` per meridian.
    widths : ndarray of shape (k,) or (k + 1,)
        Projected segment widths, shared by all meridians.
    angles : ndarray of shape (k,) or (m, k)
        Bending angles, shared or one row per direction.
    degrees : bool
        Whether ``angles`` are in degrees.

    Returns
    -------
    list of list of PlaneSegment
        ``m`` chains of ``k + 1`` segments.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.3, eqs. (3.45)-(3.50).

    Examples
    --------
    >>> from invpose.eye import curved_plane_segments
    >>> chains = curved_plane_segments(
    ...     [1.0, 0.0, 0.0], 4.0, [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0]], [1.0], [[17.0], [13.0]], degrees=True
    ... )
    >>> [round(c[1].distance, 6) for c in chains]
    [4.117591, 4.122431]
    """
    dirs = np.atleast_2d(np.asarray(outward_directions, dtype=float))
    ang = np.asarray(angles, dtype=float)
    rows = ang if ang.ndim == 2 else np.broadcast_to(np.atleast_1d(ang), (len(dirs), np.atleast_1d(ang).size))
    if len(rows) != len(dirs):
        raise InputError("give one row of angles per outward direction")
    return [segment_chain(normal, distance, t, widths, a, degrees=degrees) for t, a in zip(dirs, rows)]
