"""Quaternions, rotation vectors and Euler angles of invpose.rotations against scipy's Rotation and the
sources' formulas (Rosenhahn (1999), ch. 2; the affine-group lecture notes, n.d.)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose import rotations as rot
from invpose.errors import InputError

TOL = 1e-12


def _rand(rng, shape=(5, 4)) -> Rotation:
    return Rotation.random(int(np.prod(shape)), random_state=rng)


def _quats(rng, shape=(5, 4)):
    return _rand(rng, shape).as_quat(scalar_first=True).reshape(shape + (4,))


def _same_rotation_quat(q, p, tol=TOL):
    """q ~ +-p along the last axis."""
    d = np.minimum(np.linalg.norm(q - p, axis=-1), np.linalg.norm(q + p, axis=-1))
    assert d.max() < tol


def _rx(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rz(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


# --- quaternions --------------------------------------------------------------------------------

def test_matrix_quaternion_round_trip_batched(rng):
    q = _quats(rng)
    m = rot.matrix_from_quaternion(q)
    assert m.shape == (5, 4, 3, 3)
    ref = Rotation.from_quat(q.reshape(-1, 4), scalar_first=True).as_matrix().reshape(5, 4, 3, 3)
    np.testing.assert_allclose(m, ref, atol=TOL)
    back = rot.quaternion_from_matrix(m)
    assert np.all(back[..., 0] >= 0)
    _same_rotation_quat(back, q)


def test_quaternion_matrix_is_the_seed_sandwich(rng):
    """003 (2.13)-(2.25): q (x . I) q^-1 turns x by theta about z for q = (cos, 0, 0, sin)."""
    t = 0.83
    q = np.array([np.cos(t / 2), 0, 0, np.sin(t / 2)])
    np.testing.assert_allclose(rot.matrix_from_quaternion(q), _rz(t), atol=TOL)
    x = rng.normal(size=(6, 3))
    np.testing.assert_allclose(rot.quaternion_apply(q, x), x @ _rz(t).T, atol=TOL)


def test_quaternion_product_is_composition(rng):
    """(2.26): the matrix of q p is R(q) R(p), and it matches scipy's r_q * r_p."""
    q, p = _quats(rng, (7,)), _quats(rng, (7,))
    qp = rot.quaternion_product(q, p)
    np.testing.assert_allclose(
        rot.matrix_from_quaternion(qp), rot.matrix_from_quaternion(q) @ rot.matrix_from_quaternion(p), atol=TOL
    )
    ref = (Rotation.from_quat(q, scalar_first=True) * Rotation.from_quat(p, scalar_first=True)).as_quat(
        scalar_first=True
    )
    _same_rotation_quat(qp, ref)
    # i j = k, j i = -k (Hamilton)
    i, j, k = np.eye(4)[1:]
    np.testing.assert_array_equal(rot.quaternion_product(i, j), k)
    np.testing.assert_array_equal(rot.quaternion_product(j, i), -k)


def test_conjugate_inverse_apply(rng):
    q = _quats(rng, (6,)) * rng.uniform(0.5, 3, size=(6, 1))  # not unit
    one = rot.quaternion_product(q, rot.quaternion_inverse(q))
    np.testing.assert_allclose(one, np.tile([1.0, 0, 0, 0], (6, 1)), atol=TOL)
    np.testing.assert_allclose(rot.quaternion_conjugate(q)[:, 1:], -q[:, 1:])
    v = rng.normal(size=(6, 3))
    ref = Rotation.from_quat(q, scalar_first=True).apply(v)
    np.testing.assert_allclose(rot.quaternion_apply(q, v), ref, atol=1e-12)
    # broadcasting one rotation over many vectors
    many = rng.normal(size=(3, 5, 3))
    np.testing.assert_allclose(
        rot.quaternion_apply(q[0], many), many @ rot.matrix_from_quaternion(q[0]).T, atol=1e-12
    )


def test_canonical_and_axis_angle(rng):
    q = _quats(rng, (8,))
    c = rot.quaternion_canonical(-q)
    assert np.all(c[:, 0] > 0)
    _same_rotation_quat(c, q)
    axis, ang = rot.axis_angle_from_quaternion(q)
    _same_rotation_quat(rot.quaternion_from_axis_angle(axis, ang), q)
    assert np.all((ang >= 0) & (ang <= np.pi))
    # (2.10): q0 = cos(theta/2), |q| = sin(theta/2)
    np.testing.assert_allclose(np.abs(q[:, 0]), np.cos(ang / 2), atol=TOL)
    ax, an = rot.axis_angle_from_quaternion([1.0, 0, 0, 0])
    assert an == 0 and np.allclose(ax, [1, 0, 0])


# --- rotation vectors ---------------------------------------------------------------------------

def test_rotvec_round_trips_and_scipy(rng):
    r = _rand(rng, (10,))
    rv = r.as_rotvec()
    np.testing.assert_allclose(rot.matrix_from_rotvec(rv), r.as_matrix(), atol=TOL)
    np.testing.assert_allclose(rot.rotvec_from_matrix(r.as_matrix()), rv, atol=1e-10)
    q = rot.quaternion_from_rotvec(rv)
    _same_rotation_quat(q, r.as_quat(scalar_first=True))
    np.testing.assert_allclose(rot.rotvec_from_quaternion(q), rv, atol=1e-10)


def test_identity_and_half_turn_edge_cases():
    ident = np.eye(3)
    np.testing.assert_array_equal(rot.quaternion_from_matrix(ident), [1.0, 0, 0, 0])
    np.testing.assert_array_equal(rot.rotvec_from_matrix(ident), [0.0, 0, 0])
    np.testing.assert_array_equal(rot.gibbs_from_matrix(ident), [0.0, 0, 0])
    np.testing.assert_allclose(rot.euler_from_matrix(ident, "xyz"), [0, 0, 0], atol=TOL)
    for axis in np.eye(3):
        half = rot.matrix_from_rotvec(np.pi * axis)
        np.testing.assert_allclose(half, 2 * np.outer(axis, axis) - np.eye(3), atol=TOL)
        rv = rot.rotvec_from_matrix(half)
        np.testing.assert_allclose(np.abs(rv), np.pi * axis, atol=1e-10)
        q = rot.quaternion_from_matrix(half)
        np.testing.assert_allclose(np.abs(q), np.r_[0.0, axis], atol=TOL)
        g = rot.gibbs_from_quaternion(np.r_[0.0, axis])
        assert np.all(np.isinf(g[axis == 1])) and np.all(g[axis == 0] == 0)


def test_bad_input_is_input_error():
    with pytest.raises(InputError):
        rot.matrix_from_quaternion(np.zeros(3))
    with pytest.raises(InputError):
        rot.matrix_from_quaternion(np.zeros(4))
    with pytest.raises(InputError):
        rot.quaternion_from_matrix(np.diag([1.0, 1.0, -1.0]))
    with pytest.raises(InputError):
        rot.matrix_from_euler([0.1, 0.2, np.nan], "zxz")
    with pytest.raises(InputError):
        rot.matrix_from_euler([0.1, 0.2, 0.3], "zzx")
    with pytest.raises(InputError):
        rot.matrix_from_euler([0.1, 0.2, 0.3], "zXz")


# --- Euler angles -------------------------------------------------------------------------------

def test_euler_zxz_is_the_002_factorisation(rng):
    """002: A = Rz(psi) Rx(theta) Rz(phi) for the angles (phi, theta, psi) in order of application."""
    for _ in range(5):
        phi, theta, psi = rng.uniform(-np.pi, np.pi), rng.uniform(0, np.pi), rng.uniform(-np.pi, np.pi)
        a = _rz(psi) @ _rx(theta) @ _rz(phi)
        np.testing.assert_allclose(rot.matrix_from_euler([phi, theta, psi], "zxz"), a, atol=TOL)
        np.testing.assert_allclose(rot.matrix_from_euler([psi, theta, phi], "ZXZ"), a, atol=TOL)
        np.testing.assert_allclose(rot.euler_from_matrix(a, "zxz"), [phi, theta, psi], atol=1e-10)
        # 002: A^-1 = A^T = Rz(-phi) Rx(-theta) Rz(-psi)
        np.testing.assert_allclose(a.T, _rz(-phi) @ _rx(-theta) @ _rz(-psi), atol=TOL)


@pytest.mark.parametrize("seq", ["zxz", "ZXZ", "xyz", "XYZ", "zyx", "ZYX", "yzy"])
def test_euler_round_trip_and_scipy(rng, seq):
    r = _rand(rng, (3, 4))
    m = r.as_matrix().reshape(3, 4, 3, 3)
    ang = rot.euler_from_matrix(m, seq)
    assert ang.shape == (3, 4, 3)
    np.testing.assert_allclose(ang.reshape(-1, 3), r.as_euler(seq), atol=1e-10)
    np.testing.assert_allclose(rot.matrix_from_euler(ang, seq), m, atol=TOL)
    np.testing.assert_allclose(
        rot.matrix_from_euler(np.degrees(ang), seq, degrees=True), m, atol=TOL
    )


def test_euler_gimbal_lock_still_reproduces_the_matrix():
    for seq, ang in (("zxz", [0.4, 0.0, 0.3]), ("zxz", [0.4, np.pi, 0.3]), ("xyz", [0.2, np.pi / 2, -0.7])):
        m = rot.matrix_from_euler(ang, seq)
        back = rot.euler_from_matrix(m, seq)  # no warning (warnings are errors here)
        np.testing.assert_allclose(rot.matrix_from_euler(back, seq), m, atol=1e-12)


def test_quaternion_of_orthogonal_matches_scipy_on_random_and_half_turns(rng):
    """The closed form (Markley's branch choice, scipy's canonical sign) equals scipy's from_matrix to
    rounding on random rotations, on every half turn about an axis (w = 0) and on the identity; one
    matrix and a batch give the same numbers."""
    R = Rotation.random(2000, random_state=int(rng.integers(1 << 30))).as_matrix()
    axes = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [0, -1, 1], [1, 1, 1]]
    half = Rotation.from_rotvec(np.pi * np.array(axes, float) / np.linalg.norm(axes, axis=1)[:, None]).as_matrix()
    R = np.concatenate([R, half, np.eye(3)[None]])
    ours = rot.quaternion_of_orthogonal(R)
    theirs = Rotation.from_matrix(R).as_quat(canonical=True, scalar_first=True)
    assert np.abs(ours - theirs).max() < 1e-15
    assert np.abs(rot.quaternion_of_orthogonal(R[7]) - ours[7]).max() == 0.0
    assert rot.quaternion_of_orthogonal(R.reshape(-1, 1, 3, 3)).shape == (len(R), 1, 4)
    a, b = rot.cayley_klein_from_matrix(R)
    assert np.allclose(rot.matrix_from_cayley_klein(a, b), R, atol=1e-15)
