"""Listing's law: saccades, the linear map of the displacement plane, torsion, Fick and Helmholtz angles.

Conventions (``docs/listing.md``): quaternions are scalar first ``(w, x, y, z)`` and **active**: an
eye orientation ``q`` turns eye-frame vectors into head-frame vectors, so the gaze is
``q (1, 0, 0) q^-1``. The reference orientation is the identity (eye frame = head frame); its gaze is
the thesis' start position ``c_s = (1, 0, 0)`` (Rosenhahn (1999), Sec. 3.2.1). Head frame:
x forward, y left, z up (right-handed). Angles are radians unless ``degrees=True``.

Listing's law with primary position ``p`` and primary orientation ``q_p`` (``q_p c_s q_p^-1 = p``):
every orientation is ``L(g) = G(p -> g) q_p``, where ``G(p -> g)`` is the shortest (geodesic) rotation
from ``p`` to the gaze ``g``; its rotation axis is perpendicular to ``p``. The *torsion* of an
orientation ``q`` with gaze ``g`` is the angle ``tau`` of ``q L(g)^-1``, a rotation about ``g``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import InputError
from ._quat import C_S, geodesic, pure, qaxis_angle, qmul, qnormalize, qrotate, unit

GimbalSystem = Literal["fick", "helmholtz"]
#: scipy intrinsic Euler sequences: Fick = Rz(horizontal) Ry(vertical) Rx(torsion), Helmholtz =
#: Ry(vertical) Rz(horizontal) Rx(torsion).
_SEQUENCES = {"fick": "ZYX", "helmholtz": "YZX"}
#: position of (horizontal, vertical, torsion) in each sequence's angle triple
_ORDER = {"fick": [0, 1, 2], "helmholtz": [1, 0, 2]}


def saccade(b: np.ndarray, c_s: np.ndarray = C_S) -> np.ndarray:
    """The saccade ``S(b) = 1 + b c_s`` from the start position to gaze ``b``, as a unit quaternion.

    Rosenhahn (1999), eq. (3.9): ``S(b) = 1 + b.c_s + I (b x c_s)``, the geodesic rotation of
    ``c_s`` onto ``b`` (Lemma 2.4); its rotation vector is perpendicular to ``c_s`` (Listing's plane
    (3.1)).

    Parameters
    ----------
    b : ndarray of shape (..., 3)
        Target gaze directions (normalized here).
    c_s : ndarray of shape (3,)
        Start position (primary gaze), default ``(1, 0, 0)``.

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions with ``w > 0``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1, eq. (3.9), Lemma 2.4.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import saccade, gaze_direction
    >>> q = saccade([1.0, 1.0, 0.0])  # 45 degrees to the left
    >>> np.round(q, 6).tolist()
    [0.92388, 0.0, 0.0, 0.382683]
    >>> np.allclose(gaze_direction(q), [np.sqrt(0.5), np.sqrt(0.5), 0.0])
    True
    """
    return geodesic(unit(c_s, "c_s"), unit(b, "gaze"))


def saccade_between(b: np.ndarray, a: np.ndarray, c_s: np.ndarray = C_S) -> np.ndarray:
    """The Listing saccade ``S(b, a) = S(b) S(a)^-1`` from gaze ``a`` to gaze ``b`` (unit quaternion).

    Rosenhahn (1999), eqs. (3.10)-(3.15), in the closed form (3.15):
    ``S(b, a) ~ (1 + c.a + b.c + b.a) - I((a - b) x c + a x b)``, i.e. the quaternion
    ``(1 + c.a + b.c + a.b, (a - b) x c + a x b)`` normalized. It is the head-frame rotation that
    takes the Listing orientation ``S(a)`` to ``S(b)``: ``S(b) = S(b, a) S(a)`` (3.10).

    Parameters
    ----------
    b, a : ndarray of shape (..., 3)
        Target and initial gaze directions (normalized here).
    c_s : ndarray of shape (3,)
        Start position.

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions: the rotation from ``S(a)`` to ``S(b)`` in the head frame.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1, eqs. (3.10)-(3.15).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import saccade, saccade_between
    >>> from invpose.eye._quat import qmul
    >>> a, b = np.array([1.0, 1.0, 0.0]), np.array([1.0, 0.0, 1.0])
    >>> np.allclose(qmul(saccade_between(b, a), saccade(a)), saccade(b))
    True
    """
    c = unit(c_s, "c_s")
    a = unit(a, "gaze a")
    b = unit(b, "gaze b")
    w = 1.0 + np.sum(c * a, axis=-1) + np.sum(b * c, axis=-1) + np.sum(b * a, axis=-1)
    v = np.cross(a - b, c) + np.cross(a, b)
    return qnormalize(np.concatenate([w[..., None], v], axis=-1))


def listing_map(a: np.ndarray, c_s: np.ndarray = C_S) -> np.ndarray:
    """The linear map ``P(b) = M (b, 1)``: the rotation-vector direction of ``S(b, a)`` (Rosenhahn (1999), (3.20)).

    Rosenhahn (1999), eqs. (3.16)-(3.20): the vector part ``(a - b) x c + a x b`` of (3.15) is
    affine in ``b``: ``M = [[a + c]_x | a x c]`` (3 x 4); for ``c = (1, 0, 0)`` this is the printed
    matrix ``[[0, -a3, a2, 0], [a3, 0, -(a1+1), a3], [-a2, a1+1, 0, -a2]]``. Its rank is 2 (3.21)-(3.27)
    unless ``a = -c``, so every rotation vector of a saccade from ``a`` lies in one plane through the
    origin, the displacement plane, with normal ``a + c`` (see :func:`displacement_plane_normal`).

    Parameters
    ----------
    a : ndarray of shape (3,)
        Initial gaze (normalized here).
    c_s : ndarray of shape (3,)
        Start position, default ``(1, 0, 0)``.

    Returns
    -------
    ndarray of shape (3, 4)
        ``M``, of rank 2 unless ``a = -c_s``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1, eqs. (3.16)-(3.27).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import listing_map
    >>> M = listing_map([1.0, 1.0, 0.0])
    >>> M.shape, int(np.linalg.matrix_rank(M))
    ((3, 4), 2)
    """
    a = unit(a, "gaze a")
    c = unit(c_s, "c_s")
    s = a + c
    skew = np.array([[0.0, -s[2], s[1]], [s[2], 0.0, -s[0]], [-s[1], s[0], 0.0]])
    return np.concatenate([skew, np.cross(a, c)[:, None]], axis=1)


def displacement_plane_normal(a: np.ndarray, c_s: np.ndarray = C_S) -> np.ndarray:
    """Unit normal (..., 3) of the plane of rotation vectors of saccades from gaze ``a``.

    The half-angle rule (Rosenhahn (1999), Sec. 3.2.1, eqs. (3.2)-(3.8)): the
    normal ``(a + c_s) / |a + c_s|`` lies halfway
    between the start position and the gaze, so the plane turns by ``alpha`` when the gaze turns by
    ``2 alpha``. Follows from (3.15): ``((a - b) x c + a x b) . (a + c) = 0`` for every ``b``.

    Parameters
    ----------
    a : ndarray of shape (..., 3)
        Initial gaze directions (normalized here); ``a = -c_s`` has no plane (InputError).
    c_s : ndarray of shape (3,)
        Start position, default ``(1, 0, 0)``.

    Returns
    -------
    ndarray of shape (..., 3)
        Unit normals ``(a + c_s) / |a + c_s|``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1, eqs. (3.2)-(3.8),
       (3.15).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import displacement_plane_normal
    >>> n = displacement_plane_normal([0.0, 1.0, 0.0])  # gaze 90 degrees left: the plane turns by 45
    >>> np.allclose(n, [np.sqrt(0.5), np.sqrt(0.5), 0.0])
    True
    """
    return unit(unit(a, "gaze a") + unit(c_s, "c_s"), "a + c_s (a = -c_s has no plane)")


def gaze_direction(q: np.ndarray) -> np.ndarray:
    """Gaze directions (..., 3) in the head frame: ``q (1, 0, 0) q^-1`` for orientations (..., 4).

    The start position ``c_s = (1, 0, 0)`` turned by ``q`` (Rosenhahn (1999), Sec. 3.2.1).

    Parameters
    ----------
    q : ndarray of shape (..., 4)
        Eye orientations, scalar-first quaternions (normalized here).

    Returns
    -------
    ndarray of shape (..., 3)
        Unit gaze directions in the head frame.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import gaze_direction
    >>> q = [np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)]  # 90 degrees about z (up)
    >>> np.allclose(gaze_direction(q), [0.0, 1.0, 0.0])
    True
    """
    return qrotate(qnormalize(q), C_S)


def primary_orientation(
    primary_position: np.ndarray = C_S, torsion: float = 0.0, *, degrees: bool = False
) -> np.ndarray:
    """The primary orientation ``q_p = R_p(torsion) G(c_s -> p)`` (4,) for a primary position ``p``.

    ``torsion = 0`` makes the reference orientation (the identity) obey Listing's law for ``p``; other
    values turn the whole Listing set about ``p``.

    Parameters
    ----------
    primary_position : ndarray of shape (3,)
        Primary gaze ``p`` in the head frame (normalized here), default ``(1, 0, 0)``.
    torsion : float
        Turn of the Listing set about ``p`` (radians, or degrees with ``degrees=True``).
    degrees : bool
        Whether ``torsion`` is in degrees.

    Returns
    -------
    ndarray of shape (4,)
        Unit quaternion ``q_p`` with ``q_p c_s q_p^-1 = p``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1 (Listing's law), Lemma
       2.4, eq. (2.44) (the geodesic rotation).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import gaze_direction, primary_orientation
    >>> qp = primary_orientation([1.0, 1.0, 0.0])
    >>> np.allclose(gaze_direction(qp), [np.sqrt(0.5), np.sqrt(0.5), 0.0])
    True
    """
    p = unit(primary_position, "primary position")
    t = np.radians(torsion) if degrees else float(torsion)
    return qmul(qaxis_angle(p, t), geodesic(C_S, p))


def listing_orientation(gaze: np.ndarray, primary: np.ndarray | None = None) -> np.ndarray:
    """The orientation (..., 4) that Listing's law assigns to each gaze: ``L(g) = G(p -> g) q_p``.

    Rosenhahn (1999), Sec. 3.2.1, formulation 2 and (3.9)-(3.10) with ``c_s`` replaced by the
    primary position: the torsion is that of the shortest rotation from the primary position.

    Parameters
    ----------
    gaze : ndarray of shape (..., 3)
        Gaze directions in the head frame (normalized here).
    primary : ndarray of shape (4,), optional
        Primary orientation ``q_p`` (unit quaternion); default the identity (primary position
        ``(1, 0, 0)``).

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions (eye -> head) with zero torsion about Listing's law.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1, eqs. (3.9)-(3.10).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import gaze_direction, listing_orientation, listing_torsion
    >>> q = listing_orientation([[1.0, 1.0, 0.0], [1.0, 0.0, 1.0]])
    >>> q.shape
    (2, 4)
    >>> np.allclose(listing_torsion(q), 0.0)
    True
    """
    qp = np.array([1.0, 0.0, 0.0, 0.0]) if primary is None else qnormalize(primary)
    p = qrotate(qp, C_S)
    return qmul(geodesic(p, unit(gaze, "gaze")), qp)


def listing_torsion(
    q: np.ndarray, primary: np.ndarray | None = None, *, degrees: bool = False
) -> np.ndarray:
    """Torsion (...) of orientations ``q`` about Listing's law: the angle of ``q L(g)^-1`` about ``g``.

    Listing's law as in Rosenhahn (1999), Sec. 3.2.1. Closed form used here (exact, sign-invariant in
    ``q`` and ``m``): with ``m = (0, p) q_p`` the unit normal of Listing's 3-D subspace of quaternions and
    ``g`` the gaze of ``q``, ``q.m = sin(tau/2) cos(beta/2)`` and ``((0, g) q).m = cos(tau/2) cos(beta/2)``
    (``beta`` the angle between ``g`` and ``p``), so ``tau = 2 atan(q.m / ((0, g) q).m)``.

    Parameters
    ----------
    q : ndarray of shape (..., 4)
        Orientations (normalized here).
    primary : ndarray of shape (4,), optional
        Primary orientation; default the identity.
    degrees : bool
        Return degrees instead of radians.

    Returns
    -------
    ndarray of shape (...)
        Signed torsion, right-handed about the gaze, in ``(-pi, pi)``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1 (Listing's law; the
       closed form is derived in ``docs/listing.md``).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import listing_orientation, listing_torsion
    >>> from invpose.eye._quat import qaxis_angle, qmul
    >>> g = np.array([1.0, 0.0, 1.0]) / np.sqrt(2.0)
    >>> q = qmul(qaxis_angle(g, np.radians(5.0)), listing_orientation(g))  # 5 degrees about the gaze
    >>> round(float(listing_torsion(q, degrees=True)), 6)
    5.0
    """
    qp = np.array([1.0, 0.0, 0.0, 0.0]) if primary is None else qnormalize(primary)
    return torsion_from_normal(q, qmul(pure(qrotate(qp, C_S)), qp), degrees=degrees)


def torsion_from_normal(q: np.ndarray, m: np.ndarray, *, degrees: bool = False) -> np.ndarray:
    """Torsion (...) of orientations (..., 4) about the Listing set ``{q : q . m = 0}`` of normal ``m``.

    See :func:`listing_torsion`; ``m`` is a unit 4-vector (either sign), its primary position is
    ``m c_s m^-1``.

    Parameters
    ----------
    q : ndarray of shape (..., 4)
        Orientations (normalized here).
    m : ndarray of shape (4,)
        Unit normal of the Listing set in quaternion space (e.g. from :func:`invpose.eye.listing_plane`).
    degrees : bool
        Return degrees instead of radians.

    Returns
    -------
    ndarray of shape (...)
        Signed torsion about the gaze, in ``(-pi, pi)``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1 (Listing's law; the
       closed form is derived in ``docs/listing.md``).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import listing_orientation, torsion_from_normal
    >>> q = listing_orientation([1.0, 0.5, 0.2])
    >>> m = np.array([0.0, 1.0, 0.0, 0.0])  # primary position (1, 0, 0), primary orientation the identity
    >>> round(abs(float(torsion_from_normal(q, m))), 9)
    0.0
    """
    q = qnormalize(q)
    m = np.asarray(m, dtype=float)
    g = qrotate(q, C_S)
    x = np.sum(q * m, axis=-1)
    y = np.sum(qmul(pure(g), q) * m, axis=-1)
    with np.errstate(divide="ignore"):
        tau = 2.0 * np.arctan(x / y)
    return np.degrees(tau) if degrees else tau


def primary_position_from_normal(m: np.ndarray) -> np.ndarray:
    """Primary position (..., 3) of the Listing set with quaternion normal ``m`` (..., 4): ``m c_s m^-1``.

    Derivation (``docs/listing.md``): the Listing set ``{r q_p}`` (axes of ``r`` perpendicular to ``p``)
    is the unit sphere of the 3-D subspace orthogonal to ``m = (0, p) q_p``; then
    ``m c_s m^-1 = R_p(180 deg) p = p``.

    Parameters
    ----------
    m : ndarray of shape (..., 4)
        Unit normals of Listing sets in quaternion space (either sign; normalized here).

    Returns
    -------
    ndarray of shape (..., 3)
        Unit primary positions in the head frame.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1 (Listing's law; the
       derivation is in ``docs/listing.md``).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import primary_position_from_normal
    >>> np.allclose(primary_position_from_normal([0.0, 1.0, 0.0, 0.0]), [1.0, 0.0, 0.0])
    True
    """
    return qrotate(qnormalize(m), C_S)


def gimbal_to_quaternion(
    angles: np.ndarray, system: GimbalSystem = "fick", *, degrees: bool = False
) -> np.ndarray:
    """Orientation quaternions (..., 4) from gimbal angles (..., 3) = (horizontal, vertical, torsion).

    Fick: ``R = Rz(theta) Ry(phi) Rx(psi)`` (horizontal gimbal outermost); Helmholtz:
    ``R = Ry(phi) Rz(theta) Rx(psi)`` (vertical gimbal outermost). Right-handed about the head axes
    (x forward, y left, z up): positive horizontal turns the gaze left, positive vertical turns it
    down, torsion turns the eye about its own line of sight.

    Parameters
    ----------
    angles : ndarray of shape (..., 3)
        ``(horizontal, vertical, torsion)`` per orientation.
    system : {"fick", "helmholtz"}
        Gimbal system.
    degrees : bool
        Whether ``angles`` are in degrees.

    Returns
    -------
    ndarray of shape (..., 4)
        Unit quaternions (scalar first, ``w >= 0``).

    References
    ----------
    .. [1] T. Haslwanter, "Mathematics of three-dimensional eye rotations", Vision Research 35(12), 1727-1739, 1995.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import gaze_direction, gimbal_to_quaternion
    >>> q = gimbal_to_quaternion([90.0, 0.0, 0.0], degrees=True)  # Fick: 90 degrees to the left
    >>> np.allclose(gaze_direction(q), [0.0, 1.0, 0.0])
    True
    """
    angles = np.asarray(angles, dtype=float)
    if angles.shape[-1:] != (3,):
        raise InputError(f"gimbal angles must have shape (..., 3), got {angles.shape}")
    seq = _sequence(system)
    r = Rotation.from_euler(seq, angles.reshape(-1, 3)[:, _ORDER[system]], degrees=degrees)
    return r.as_quat(canonical=True, scalar_first=True).reshape(angles.shape[:-1] + (4,))


def quaternion_to_gimbal(
    q: np.ndarray, system: GimbalSystem = "fick", *, degrees: bool = False
) -> np.ndarray:
    """Gimbal angles (..., 3) = (horizontal, vertical, torsion) of orientations (..., 4).

    Inverse of :func:`gimbal_to_quaternion`; the middle (inner gimbal) angle is in ``[-90, 90]`` degrees.

    Parameters
    ----------
    q : ndarray of shape (..., 4)
        Orientations (normalized here).
    system : {"fick", "helmholtz"}
        Gimbal system.
    degrees : bool
        Return degrees instead of radians.

    Returns
    -------
    ndarray of shape (..., 3)
        ``(horizontal, vertical, torsion)``.

    References
    ----------
    .. [1] T. Haslwanter, "Mathematics of three-dimensional eye rotations", Vision Research 35(12), 1727-1739, 1995.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import gimbal_to_quaternion, quaternion_to_gimbal
    >>> q = gimbal_to_quaternion([20.0, 10.0, 3.0], "helmholtz", degrees=True)
    >>> np.round(quaternion_to_gimbal(q, "helmholtz", degrees=True), 6).tolist()
    [20.0, 10.0, 3.0]
    """
    q = qnormalize(q)
    seq = _sequence(system)
    ang = Rotation.from_quat(q.reshape(-1, 4), scalar_first=True).as_euler(seq, degrees=degrees)
    return ang[:, _ORDER[system]].reshape(q.shape[:-1] + (3,))


def false_torsion(gaze: np.ndarray, system: GimbalSystem = "fick", *, degrees: bool = False) -> np.ndarray:
    """Gimbal torsion (...) that Listing's law (primary position ``(1, 0, 0)``) predicts for each gaze.

    A Listing orientation has no torsion about Listing's law, yet its Fick or Helmholtz torsion angle is
    not zero (the "false torsion"): by hand from the quaternion product (Rosenhahn (1999), eq. (2.26)),
    ``tan(psi/2) = tan(theta/2) tan(phi/2)`` (Fick) and ``-tan(theta/2) tan(phi/2)`` (Helmholtz). Computed
    here from :func:`listing_orientation` and :func:`quaternion_to_gimbal`; the tests check the closed forms.

    Parameters
    ----------
    gaze : ndarray of shape (..., 3)
        Gaze directions in the head frame (normalized here).
    system : {"fick", "helmholtz"}
        Gimbal system.
    degrees : bool
        Return degrees instead of radians.

    Returns
    -------
    ndarray of shape (...)
        Fick or Helmholtz torsion angle of the Listing orientation of each gaze.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1, eq. (2.26).
    .. [2] T. Haslwanter, "Mathematics of three-dimensional eye rotations", Vision Research 35(12), 1727-1739, 1995.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import false_torsion
    >>> round(float(false_torsion([1.0, 1.0, 1.0], degrees=True)), 6)  # Fick (45, -35.26): tan(psi/2) rule
    -15.0
    """
    return quaternion_to_gimbal(listing_orientation(gaze), system, degrees=degrees)[..., 2]


def _sequence(system: str) -> str:
    try:
        return _SEQUENCES[system]
    except KeyError:
        raise InputError(f"gimbal system must be 'fick' or 'helmholtz', got {system!r}") from None
