"""invpose.rotations' own functions (Cayley-Klein parameters, Canterakis (1995), Sec. 4.2; random rotoreflections and
the angle between two) against scipy's Rotation; quaternions, rotation vectors and Euler angles are checked in
``tests/rotations/test_quaternion.py``, Gibbs vectors and the rotor between two vectors in
``tests/rotations/test_gibbs.py``."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from invpose import rotations as rot

TOL = 1e-12


def _rand(rng, shape=(5, 4)) -> Rotation:
    return Rotation.random(int(np.prod(shape)), random_state=rng)


def _same_rotation_quat(q, p, tol=TOL):
    """q ~ +-p along the last axis."""
    d = np.minimum(np.linalg.norm(q - p, axis=-1), np.linalg.norm(q + p, axis=-1))
    assert d.max() < tol


# --- Cayley-Klein -------------------------------------------------------------------------------

def test_cayley_klein_batched_round_trips(rng):
    r = _rand(rng, (3, 5))
    m = r.as_matrix().reshape(3, 5, 3, 3)
    a, b = rot.cayley_klein_from_matrix(m)
    assert a.shape == (3, 5)
    np.testing.assert_allclose(np.abs(a) ** 2 + np.abs(b) ** 2, 1, atol=TOL)
    np.testing.assert_allclose(rot.matrix_from_cayley_klein(a, b), m, atol=TOL)
    np.testing.assert_allclose(rot.matrix_from_cayley_klein(-a, -b), m, atol=TOL)
    # Canterakis (1995), Sec. 4.2: P(a, b)^-1 = P(a, b)^T = P(a*, -b); I = P(1, 0)
    np.testing.assert_allclose(rot.matrix_from_cayley_klein(np.conj(a), -b), np.swapaxes(m, -1, -2), atol=TOL)
    np.testing.assert_allclose(rot.matrix_from_cayley_klein(1, 0), np.eye(3), atol=0)
    q = rot.quaternion_from_cayley_klein(a, b)
    _same_rotation_quat(q, r.as_quat(scalar_first=True).reshape(3, 5, 4))


def test_cayley_klein_composition_is_su2_product(rng):
    m1, m2 = _rand(rng, (6,)).as_matrix(), _rand(rng, (6,)).as_matrix()
    a1, b1 = rot.cayley_klein_from_matrix(m1)
    a2, b2 = rot.cayley_klein_from_matrix(m2)
    a, b = rot.compose_cayley_klein(a1, b1, a2, b2)
    np.testing.assert_allclose(rot.matrix_from_cayley_klein(a, b), m1 @ m2, atol=TOL)
    u = rot.su2_from_cayley_klein(a1, b1) @ rot.su2_from_cayley_klein(a2, b2)
    np.testing.assert_allclose(u, rot.su2_from_cayley_klein(a, b), atol=TOL)
    np.testing.assert_allclose(u @ np.conj(np.swapaxes(u, -1, -2)), np.broadcast_to(np.eye(2), u.shape), atol=TOL)


def test_random_rotoreflection_and_angle_between(rng):
    r = rot.random_rotoreflection(rng, reflection=True)
    assert np.isclose(np.linalg.det(r), -1)
    p = rot.random_rotoreflection(rng, reflection=False)
    d = rot.matrix_from_rotvec([0, 0, np.radians(37.0)])
    assert abs(rot.angle_between(p, p @ d) - 37.0) < 1e-9
