"""The motor algebra G(3,0,1)+ (Rosenhahn (1999), Sec. 2.5, eqs. (2.60)-(2.94)) over kingdon.

Points, lines and planes are even multivectors; rigid motions are motors ``M = T R``. Functions take
numpy arrays (..., 3) (batched over leading axes) and return kingdon multivectors, or the reverse.

Basis and sign conventions (all checked against 4x4 homogeneous matrices in ``tests/ga/test_pga.py``)
-----------------------------------------------------------------------------------------------------
* Rosenhahn's ``sigma_1, sigma_2, sigma_3`` (square 1) are kingdon's ``e1, e2, e3``; its null vector
  ``sigma_4`` (2.61) is kingdon's ``e0``. Hence ``I = sigma_1 sigma_2 sigma_3 sigma_4 = -e0123`` and
  ``I sigma_2 sigma_3 = e01``, ``I sigma_3 sigma_1 = e02``, ``I sigma_1 sigma_2 = e03``; ``I^2 = 0`` (2.63).
* A vector ``v`` enters as the bivector ``v_B = v1 sigma_2 sigma_3 + v2 sigma_3 sigma_1 +
  v3 sigma_1 sigma_2`` (as in :mod:`invpose.ga.g3`), so ``I v_B = v1 e01 + v2 e02 + v3 e03``.
* Point (2.67): ``P(x) = 1 + I x_B``. Line (2.69): ``L = n_B + I m_B`` with unit direction ``n`` and
  moment ``m = n x c`` for a point ``c`` on the line (the sign that makes (2.80) ``T L T~`` a
  translation; (2.91) writes it ``n ^ t_c``). Plane (2.70)/(2.71): ``E = n_B + I s`` with unit normal
  ``n`` and ``s = -d`` for the plane ``n . x = d`` (the sign that makes (2.81) ``T E T`` a translation).
* Rotor (2.72)-(2.74): the quaternion ``(w, u)`` is ``R = w - u_B`` (the identification (2.41)-(2.43),
  see :mod:`invpose.ga.g3`); Rosenhahn's ``cos(theta/2) + sin(theta/2) n`` therefore turns by
  ``-theta`` about ``n``. The public functions here take right-handed (active, scipy-like) angles.
* Action of a motor ``M``: points and planes ``X -> M X bar(M~)`` (for ``M = T`` this is ``T X T``,
  (2.79)/(2.81); for ``M = R`` it is ``R X R~``, (2.75)/(2.77)); lines ``L -> M L M~`` (2.76)/(2.80).
  ``bar`` flips the sign of the ``I`` part (kingdon: of every blade containing ``e0``).

References
----------
.. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
   mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 2.5, eqs. (2.60)-(2.94).
"""

from __future__ import annotations

import numpy as np

from .. import rotations as _rot
from ._kingdon import MultiVector, coeff, mv, vec
from ._kingdon import unit as _unit
from ._pga_elements import (_parts, _spatial, algebra, bar, line, line_plucker, line_through_points,
                            outer_product_line, plane, plane_normal_distance, point, point_coordinates)

__all__ = [
    "algebra",
    "point",
    "point_coordinates",
    "line",
    "line_through_points",
    "outer_product_line",
    "line_plucker",
    "plane",
    "plane_normal_distance",
    "rotor",
    "translator",
    "rotor_about_line",
    "motor_from_screw",
    "screw_motor",
    "motor_from_matrix",
    "matrix_from_motor",
    "transform_point",
    "transform_line",
    "transform_plane",
    "apply_motor",
    "bar",
]


def rotor(q: np.ndarray) -> MultiVector:
    """The rotor ``R = w - u_B`` of the unit quaternion ``(w, u)`` (Rosenhahn (1999), eqs. (2.72)-(2.74)).

    ``R P(x) R~ = P(R(q) x)`` (2.75).

    Parameters
    ----------
    q : ndarray of shape (..., 4)
        Quaternions ``(w, x, y, z)``, scalar first (scaled to unit length here).

    Returns
    -------
    kingdon MultiVector
        Even (scalar + bivector), batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.41)-(2.43), (2.72)-(2.75).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import pga
    >>> R = pga.rotor([np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)])  # 90 degrees about z
    >>> np.allclose(pga.apply_motor(R, [1.0, 0.0, 0.0]), [0.0, 1.0, 0.0])
    True
    """
    q = _rot.as_quaternion(q)
    return mv(algebra(), {"e": q[..., 0], **_parts(-q[..., 1:], ideal=False)})


def translator(t: np.ndarray) -> MultiVector:
    """``T = 1 + I t_B / 2`` (Rosenhahn (1999), eq. (2.78)); ``T P(x) T = P(x + t)`` (2.79), (2.82)-(2.87).

    Parameters
    ----------
    t : ndarray of shape (..., 3)
        Translations.

    Returns
    -------
    kingdon MultiVector
        Even, batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.78),
       (2.79), (2.82)-(2.87).

    Examples
    --------
    >>> from invpose.ga import pga
    >>> pga.apply_motor(pga.translator([1.0, 2.0, 3.0]), [1.0, 1.0, 1.0]).tolist()
    [2.0, 3.0, 4.0]
    """
    t = vec(t, name="translations")
    return mv(algebra(), {"e": np.ones(t.shape[:-1]), **_parts(t / 2.0, ideal=True)})


def rotor_about_line(direction: np.ndarray, through: np.ndarray, angle: np.ndarray) -> MultiVector:
    """Rotation by ``angle`` (right-handed about ``direction``) about the line through ``through``.

    ``R_s = T_c R T_c~`` (Rosenhahn (1999), eqs. (2.88)-(2.90)) with ``T_c = translator(through)``; it equals
    ``cos(angle/2) - sin(angle/2) l`` with ``l = line(direction, through)``, Rosenhahn's eqs. (2.91)/(2.92)
    for its angle ``theta = -angle`` (see the module notes on the rotor's sign).

    Parameters
    ----------
    direction, through : ndarray of shape (..., 3)
        The axis: direction (scaled to unit length here) and a point on it.
    angle : ndarray of shape (...)
        Radians, right-handed about ``direction``.

    Returns
    -------
    kingdon MultiVector
        The motor, batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs.
       (2.88)-(2.92).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import pga
    >>> M = pga.rotor_about_line([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], np.pi / 2)  # about x = 1, y = 0
    >>> np.allclose(pga.apply_motor(M, [0.0, 0.0, 0.0]), [1.0, -1.0, 0.0])
    True
    """
    n = _unit(direction, "directions")
    half = 0.5 * np.asarray(angle, dtype=float)[..., None]
    u = np.sin(half) * n
    q = np.concatenate([np.broadcast_to(np.cos(half), u.shape[:-1] + (1,)), u], axis=-1)
    t_c = translator(through)
    return t_c * rotor(q) * ~t_c


def motor_from_screw(theta: np.ndarray, d: np.ndarray, l: MultiVector) -> MultiVector:
    """The screw motor ``cos(theta/2 + I d/2) + sin(theta/2 + I d/2) l`` of Rosenhahn (1999), eq. (2.94).

    With dual-number sine and cosine (``I^2 = 0``): ``cos(a + I b) = cos a - I b sin a``,
    ``sin(a + I b) = sin a + I b cos a``. ``l`` is a unit line (:func:`line`); ``theta`` is in the
    thesis' sense (a turn by ``-theta`` about the direction of ``l``, see the module notes) and ``d``
    the shift along that direction.

    Parameters
    ----------
    theta : ndarray of shape (...)
        Rosenhahn's angle, radians (a turn by ``-theta`` about the line's direction).
    d : ndarray of shape (...)
        Shift along the line's direction.
    l : kingdon MultiVector
        Unit line, e.g. from :func:`line`.

    Returns
    -------
    kingdon MultiVector
        The motor, batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.94).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import pga
    >>> axis, c = [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]
    >>> M = pga.motor_from_screw(-0.7, 2.0, pga.line(axis, c))
    >>> np.allclose(pga.matrix_from_motor(M), pga.matrix_from_motor(pga.screw_motor(axis, c, 0.7, 2.0)))
    True
    """
    alg = algebra()
    theta = np.asarray(theta, dtype=float)
    d = np.asarray(d, dtype=float)
    c, s = np.cos(theta / 2), np.sin(theta / 2)
    # Rosenhahn's I is -e0123: a + I b = a - b e0123
    cos_dual = mv(alg, {"e": c, "e0123": d / 2 * s})
    sin_dual = mv(alg, {"e": s, "e0123": -d / 2 * c})
    return cos_dual + sin_dual * l


def screw_motor(direction: np.ndarray, through: np.ndarray, angle: np.ndarray, shift: np.ndarray) -> MultiVector:
    """Turn by ``angle`` (right-handed) about the line, then shift by ``shift`` along its direction.

    ``M = T_s R_s`` (Rosenhahn (1999), eq. (2.93)) with ``R_s`` from :func:`rotor_about_line` and
    ``T_s = translator(shift * n)``; equal to Rosenhahn's eq. (2.94), :func:`motor_from_screw`, with
    ``theta = -angle``, ``d = shift`` (the tests check both forms and the 4x4 matrix).

    Parameters
    ----------
    direction, through : ndarray of shape (..., 3)
        The screw axis: direction (scaled to unit length here) and a point on it.
    angle : ndarray of shape (...)
        Radians, right-handed about ``direction``.
    shift : ndarray of shape (...)
        Shift along the unit direction.

    Returns
    -------
    kingdon MultiVector
        The motor, batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.93),
       (2.94).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import pga
    >>> M = pga.screw_motor([0.0, 0.0, 1.0], [0.0, 0.0, 0.0], np.pi, 3.0)
    >>> np.allclose(pga.apply_motor(M, [1.0, 0.0, 0.0]), [-1.0, 0.0, 3.0])
    True
    """
    n = _unit(direction, "directions")
    shift = np.asarray(shift, dtype=float)
    return translator(shift[..., None] * n) * rotor_about_line(n, through, angle)


def motor_from_matrix(h: np.ndarray) -> MultiVector:
    """The motor ``M = T R`` of a rigid motion ``[[R, t], [0, 1]]`` (..., 4, 4) (Rosenhahn (1999), eq. (2.66)).

    Parameters
    ----------
    h : ndarray of shape (..., 4, 4)
        Rigid motions (rotation block orthonormal, last row ``(0, 0, 0, 1)``).

    Returns
    -------
    kingdon MultiVector
        Unit motors, batched over (...).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.66).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.ga import pga
    >>> h = np.eye(4)
    >>> h[:3, :3], h[:3, 3] = Rotation.from_rotvec([0.1, 0.2, 0.3]).as_matrix(), [1.0, 2.0, 3.0]
    >>> np.allclose(pga.matrix_from_motor(pga.motor_from_matrix(h)), h)
    True
    """
    h = np.asarray(h, dtype=float)
    if h.ndim < 2 or h.shape[-2:] != (4, 4):
        from ..errors import InputError

        raise InputError(f"homogeneous matrices must have shape (..., 4, 4), got {h.shape}")
    q = _rot.quaternion_from_matrix(h[..., :3, :3])
    return translator(h[..., :3, 3]) * rotor(q)


def matrix_from_motor(m: MultiVector) -> np.ndarray:
    """The 4x4 matrix (..., 4, 4) of a unit motor, from its action on the origin and its rotor part.

    Inverse of :func:`motor_from_matrix` (Rosenhahn (1999), eq. (2.66)).

    Parameters
    ----------
    m : kingdon MultiVector
        A unit motor.

    Returns
    -------
    ndarray of shape (..., 4, 4)
        ``[[R, t], [0, 1]]``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (2.66).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import pga
    >>> h = pga.matrix_from_motor(pga.translator([1.0, 2.0, 3.0]))
    >>> np.allclose(h[:3, :3], np.eye(3)), h[:3, 3].tolist()
    (True, [1.0, 2.0, 3.0])
    """
    u = -_spatial(m)
    q = np.concatenate([np.broadcast_to(coeff(m, "e"), u.shape[:-1])[..., None], u], axis=-1)
    r = _rot.matrix_from_quaternion(q)
    t = point_coordinates(transform_point(m, point(np.zeros(3))))
    out = np.zeros(r.shape[:-2] + (4, 4))
    out[..., :3, :3] = r
    out[..., :3, 3] = np.broadcast_to(t, r.shape[:-2] + (3,))
    out[..., 3, 3] = 1.0
    return out


def transform_point(m: MultiVector, p: MultiVector) -> MultiVector:
    """``M P bar(M~)`` (Rosenhahn (1999), eqs. (2.75), (2.79)).

    Parameters
    ----------
    m : kingdon MultiVector
        A motor.
    p : kingdon MultiVector
        A point (:func:`point`).

    Returns
    -------
    kingdon MultiVector
        The moved point.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.75),
       (2.79).

    Examples
    --------
    >>> from invpose.ga import pga
    >>> moved = pga.transform_point(pga.translator([0.0, 0.0, 1.0]), pga.point([1.0, 2.0, 3.0]))
    >>> pga.point_coordinates(moved).tolist()
    [1.0, 2.0, 4.0]
    """
    return m * p * bar(~m)


def transform_plane(m: MultiVector, e: MultiVector) -> MultiVector:
    """``M E bar(M~)`` (Rosenhahn (1999), eqs. (2.77), (2.81)).

    Parameters
    ----------
    m : kingdon MultiVector
        A motor.
    e : kingdon MultiVector
        A plane (:func:`plane`).

    Returns
    -------
    kingdon MultiVector
        The moved plane.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.77),
       (2.81).

    Examples
    --------
    >>> from invpose.ga import pga
    >>> moved = pga.transform_plane(pga.translator([0.0, 0.0, 2.0]), pga.plane([0.0, 0.0, 1.0], 1.0))
    >>> float(pga.plane_normal_distance(moved)[1])  # z = 1 shifted up by 2
    3.0
    """
    return m * e * bar(~m)


def transform_line(m: MultiVector, l: MultiVector) -> MultiVector:
    """``M L M~`` (Rosenhahn (1999), eqs. (2.76), (2.80)).

    Parameters
    ----------
    m : kingdon MultiVector
        A motor.
    l : kingdon MultiVector
        A line (:func:`line`).

    Returns
    -------
    kingdon MultiVector
        The moved line.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.76),
       (2.80).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import pga
    >>> moved = pga.transform_line(pga.translator([1.0, 0.0, 0.0]), pga.line([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]))
    >>> n, m = pga.line_plucker(moved)
    >>> np.allclose(n, [0.0, 0.0, 1.0]), np.allclose(m, np.cross(n, [1.0, 0.0, 0.0]))
    (True, True)
    """
    return m * l * ~m


def apply_motor(m: MultiVector, x: np.ndarray) -> np.ndarray:
    """Points (..., 3) moved by the motor: the coordinates of ``M P(x) bar(M~)``.

    Rosenhahn (1999), eqs. (2.75), (2.79).

    Parameters
    ----------
    m : kingdon MultiVector
        A motor.
    x : ndarray of shape (..., 3)
        Points.

    Returns
    -------
    ndarray of shape (..., 3)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (2.75),
       (2.79).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.ga import pga
    >>> M = pga.translator([0.0, 1.0, 0.0]) * pga.rotor([0.0, 0.0, 0.0, 1.0])  # half-turn about z, then shift
    >>> np.allclose(pga.apply_motor(M, [[1.0, 0.0, 0.0], [0.0, 0.0, 2.0]]), [[-1.0, 1.0, 0.0], [0.0, 1.0, 2.0]])
    True
    """
    return point_coordinates(transform_point(m, point(x)))
