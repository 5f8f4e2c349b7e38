"""Short names for the quaternion helpers of :mod:`invpose.rotations` that the eye package uses.

Scalar first ``(w, x, y, z)``, active, batched over leading axes. Only :func:`geodesic` and
:func:`unit` add something: the eye package treats the saccade to the opposite direction as an input
error (it is not unique), where :func:`invpose.rotations.rotor_between` picks one half-turn.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..rotations import (
    as_quaternion,
    gibbs_from_quaternion,
    quaternion_apply,
    quaternion_conjugate,
    quaternion_from_axis_angle,
    quaternion_product,
    rotor_between,
    unit_vectors,
)

#: The reference gaze direction in the eye frame: the thesis' start position ``c_s = (1, 0, 0)``.
C_S = np.array([1.0, 0.0, 0.0])

#: Hamilton product ``q p`` ("q after p"), Rosenhahn (1999), eq. (2.26).
qmul = quaternion_product
#: Conjugate, the inverse of a unit quaternion.
qconj = quaternion_conjugate
#: Unit quaternions (..., 4); zero or non-finite ones raise :class:`InputError`.
qnormalize = as_quaternion
#: Rotate vectors (..., 3): ``q v q^-1``.
qrotate = quaternion_apply
#: Unit quaternion of the rotation by ``angle`` (radians) about ``axis``.
qaxis_angle = quaternion_from_axis_angle
#: Gibbs (rotation) vector ``tan(theta/2) n``, Rosenhahn (1999), eq. (2.12).
gibbs = gibbs_from_quaternion


def pure(v: np.ndarray) -> np.ndarray:
    """The pure quaternion ``(0, v)`` of vectors (..., 3)."""
    v = np.asarray(v, dtype=float)
    return np.concatenate([np.zeros(v.shape[:-1] + (1,)), v], axis=-1)


def geodesic(c: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Unit quaternion of the shortest rotation carrying direction ``c`` onto ``b`` (..., 3).

    Rosenhahn (1999), Lemma 2.4, eqs. (2.44)/(2.56): ``R = (1 + b c) / |1 + b c|``, the
    quaternion ``(1 + b.c, c x b)`` normalized (:func:`invpose.rotations.rotor_between`).

    Raises
    ------
    InputError
        For ``b = -c``: the rotation to the opposite direction is not unique.
    """
    c = unit(c, "direction")
    b = unit(b, "direction")
    if np.any(1.0 + np.sum(c * b, axis=-1) < 1e-12):
        raise InputError("the rotation from a direction to its opposite is not unique")
    return rotor_between(c, b)


def unit(v: np.ndarray, name: str = "direction") -> np.ndarray:
    """Unit vectors (..., 3): :func:`invpose.rotations.unit_vectors` (zero or non-finite: InputError)."""
    return unit_vectors(v, name, dim=3)
