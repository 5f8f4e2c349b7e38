"""The curved Listing plane as a chain of plane segments (003_2abb75e2e728e145.txt Sec. 3.2.3).

A plane is written as in the motor algebra, ``Phi = n + I d``: unit normal ``n`` and distance ``d``
from the origin, the points ``x`` with ``n . x = d``. A curved surface is approximated by segments: the
first is ``Phi_1`` for projected radii ``rho < rho_1`` (measured in ``Phi_1`` from its normal axis, along
an outward direction ``t``); each further segment is the previous one turned by ``phi_i`` about its outer
boundary line, so that the normal tilts towards ``t`` (eqs. (3.34), (3.41), (3.44)-(3.48)).

The turn is the motor ``M = T R T~`` (a rotor about a line through a point, 003 eqs. (2.88)-(2.92))
applied to the plane, ``Phi' = M Phi bar(M~)`` (:mod:`invpose.ga.pga`, over kingdon);
``tests/test_eye_curved.py`` checks the result against the thesis' closed forms and against 4 x 4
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
    """The distance ``F(d, rho, phi)`` of the next plane segment (003 eq. (3.40)).

    ``F = d / sin(90 - phi) - (d sin(phi) / sin(90 - phi) - rho) sin(phi)``, which simplifies to
    ``d cos(phi) + rho sin(phi)``: the plane through the boundary line at in-plane distance ``rho`` from
    the foot of the normal, tilted by ``phi``. Built from the triangle formulas (3.31)-(3.39).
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

    003 eqs. (3.34)/(3.41) with the motor ``M = T R T~`` of (2.88)-(2.92): ``Phi' = M Phi bar(M~)``.

    Returns
    -------
    normal : ndarray of shape (3,)
    distance : float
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
    """Plane segments ``Phi_1, ..., Phi_{k+1}`` of a curved plane along one meridian (003 (3.45)-(3.48)).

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

    Returns
    -------
    list of PlaneSegment
        ``k + 1`` segments. Segment ``i + 1`` is segment ``i`` turned by ``phi_i`` about its outer
        boundary line, so that ``d_2 = F(d_1, rho_1, phi_1)`` (3.41) and
        ``d_3 = F(d_2, rho'_2, phi_2)`` with ``rho'_2`` of (3.42)-(3.43) (3.44). The in-plane length of
        segment ``i`` is ``rho_i / cos(phi_1 + ... + phi_{i-1})``, which is (3.42) for ``i = 2``.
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

    The thesis example (003 (3.49)-(3.50)): ``Phi_1 = (1, 0, 0) + 4 I``, ``rho = 1``, ``phi = 17`` deg
    towards +-z (rotation axis y) and ``13`` deg towards +-y (rotation axis z). ``angles`` may be one
    array for all meridians or one row per direction.
    """
    dirs = np.atleast_2d(np.asarray(outward_directions, dtype=float))
    ang = np.asarray(angles, dtype=float)
    rows = ang if ang.ndim == 2 else np.broadcast_to(np.atleast_1d(ang), (len(dirs), np.atleast_1d(ang).size))
    if len(rows) != len(dirs):
        raise InputError("give one row of angles per outward direction")
    return [segment_chain(normal, distance, t, widths, a, degrees=degrees) for t, a in zip(dirs, rows)]
