"""Motor algebra G(3,0,1)+ (Rosenhahn (1999), Sec. 2.5) against 4x4 homogeneous matrices."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose import rotations as rot
from invpose.errors import InputError
from invpose.ga import pga


def _rigid(rng, n=None):
    shape = () if n is None else (n,)
    r = Rotation.random(1 if n is None else n, random_state=rng).as_matrix().reshape(shape + (3, 3))
    h = np.zeros(shape + (4, 4))
    h[..., :3, :3] = r
    h[..., :3, 3] = rng.normal(size=shape + (3,))
    h[..., 3, 3] = 1
    return h


def _apply_h(h, x):
    return np.einsum("...ij,...j->...i", h[..., :3, :3], x) + h[..., :3, 3]


def _screw_matrix(n, c, angle, shift):
    r = rot.matrix_from_rotvec(angle * n)
    h = np.eye(4)
    h[:3, :3] = r
    h[:3, 3] = c - r @ c + shift * n
    return h


def test_algebra_signature_and_pseudoscalar():
    """(2.60)-(2.63): s_k^2 = 1, s4^2 = 0, I^2 = 0; I s2s3 = s4 s1 etc."""
    b = pga.algebra().blades
    s1, s2, s3, s4 = b["e1"], b["e2"], b["e3"], b["e0"]
    assert (s1 * s1).e == 1 and (s4 * s4).e == 0
    big_i = s1 * s2 * s3 * s4
    assert not (big_i * big_i)  # zero multivector
    assert big_i.e0123 == -1
    assert (big_i * s2 * s3).e01 == 1 and (s4 * s1).e01 == 1
    assert (big_i * s3 * s1).e02 == 1 and (big_i * s1 * s2).e03 == 1


def test_point_translation_is_the_seed_derivation(rng):
    """(2.79), (2.82)-(2.87): T P(x) T = 1 + I (t + x)."""
    x, t = rng.normal(size=(2, 7, 3))
    tr = pga.translator(t)
    moved = tr * pga.point(x) * tr
    np.testing.assert_allclose(pga.point_coordinates(moved), x + t, atol=1e-12)
    np.testing.assert_allclose(moved.e, 1.0)


def test_rotor_on_points_lines_planes(rng):
    """(2.75)-(2.77): R X R~ for points, lines and planes, vs the 3x3 matrix."""
    q = Rotation.random(5, random_state=rng).as_quat(scalar_first=True)
    m = rot.matrix_from_quaternion(q)
    r = pga.rotor(q)
    x, n, c = rng.normal(size=(3, 5, 3))
    np.testing.assert_allclose(pga.point_coordinates(r * pga.point(x) * ~r), np.einsum("kij,kj->ki", m, x), atol=1e-12)
    ln = pga.line(n, c)
    d, mo = pga.line_plucker(r * ln * ~r)
    rn, rc = np.einsum("kij,kj->ki", m, n), np.einsum("kij,kj->ki", m, c)
    rn /= np.linalg.norm(rn, axis=-1, keepdims=True)
    np.testing.assert_allclose(d, rn, atol=1e-12)
    np.testing.assert_allclose(mo, np.cross(rn, rc), atol=1e-12)
    e = pga.plane(n, 0.4)
    nn, dd = pga.plane_normal_distance(r * e * ~r)
    np.testing.assert_allclose(nn, rn, atol=1e-12)
    np.testing.assert_allclose(dd, 0.4 / np.linalg.norm(n, axis=-1), atol=1e-12)


def test_translator_on_lines_and_planes(rng):
    """(2.80) T L T~ and (2.81) T E T translate the line and the plane."""
    n, c, t = rng.normal(size=(3, 4, 3))
    tr = pga.translator(t)
    d, mo = pga.line_plucker(tr * pga.line(n, c) * ~tr)
    nu = n / np.linalg.norm(n, axis=-1, keepdims=True)
    np.testing.assert_allclose(d, nu, atol=1e-12)
    np.testing.assert_allclose(mo, np.cross(nu, c + t), atol=1e-12)
    dist = rng.normal(size=4)
    nn, dd = pga.plane_normal_distance(tr * pga.plane(nu, dist) * tr)
    np.testing.assert_allclose(nn, nu, atol=1e-12)
    np.testing.assert_allclose(dd, dist + np.sum(nu * t, axis=-1), atol=1e-12)


def test_lines_from_two_points(rng):
    """(2.68)/(2.69): L(x, y) = n + I m; the 4-D outer product carries the same six numbers."""
    x, y = rng.normal(size=(2, 3, 3))
    n, m = pga.line_plucker(pga.line_through_points(x, y))
    d = (y - x) / np.linalg.norm(y - x, axis=-1, keepdims=True)
    np.testing.assert_allclose(n, d, atol=1e-12)
    np.testing.assert_allclose(m, np.cross(d, x), atol=1e-12)
    np.testing.assert_allclose(np.cross(d, y), m, atol=1e-12)  # any point of the line
    o = pga.outer_product_line(x, y)
    spatial, ideal = pga.line_plucker(o)
    np.testing.assert_allclose(ideal, y - x, atol=1e-12)
    np.testing.assert_allclose(spatial, np.cross(x, y), atol=1e-12)


def test_motor_matches_homogeneous_matrix_batched(rng):
    h = _rigid(rng, 6)
    m = pga.motor_from_matrix(h)
    x = rng.normal(size=(6, 3))
    np.testing.assert_allclose(pga.apply_motor(m, x), _apply_h(h, x), atol=1e-12)
    np.testing.assert_allclose(pga.matrix_from_motor(m), h, atol=1e-12)
    # composition of motors is the product of matrices
    h2 = _rigid(rng, 6)
    m2 = pga.motor_from_matrix(h2)
    np.testing.assert_allclose(pga.matrix_from_motor(m2 * m), h2 @ h, atol=1e-12)
    # planes and lines follow the same motion
    n, c = rng.normal(size=(2, 6, 3))
    nu = n / np.linalg.norm(n, axis=-1, keepdims=True)
    rn = np.einsum("kij,kj->ki", h[:, :3, :3], nu)
    nn, dd = pga.plane_normal_distance(pga.transform_plane(m, pga.plane(nu, 0.0 * c[:, 0] + np.sum(nu * c, -1))))
    np.testing.assert_allclose(nn, rn, atol=1e-12)
    np.testing.assert_allclose(dd, np.sum(rn * _apply_h(h, c), -1), atol=1e-12)
    d, mo = pga.line_plucker(pga.transform_line(m, pga.line(nu, c)))
    np.testing.assert_allclose(d, rn, atol=1e-12)
    np.testing.assert_allclose(mo, np.cross(rn, _apply_h(h, c)), atol=1e-12)


def test_rotor_about_line_seed_form(rng):
    """(2.88)-(2.92): T_c R T_c~ = cos(t/2) + sin(t/2) l with the seed's angle t = -angle."""
    for _ in range(4):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        c = rng.normal(size=3)
        angle = rng.uniform(-np.pi, np.pi)
        rs = pga.rotor_about_line(n, c, angle)
        x = rng.normal(size=(5, 3))
        np.testing.assert_allclose(pga.apply_motor(rs, x), _apply_h(_screw_matrix(n, c, angle, 0.0), x), atol=1e-12)
        t = -angle
        seed = np.cos(t / 2) + np.sin(t / 2) * pga.line(n, c)
        assert np.allclose(pga.matrix_from_motor(seed), pga.matrix_from_motor(rs), atol=1e-12)
        diff = rs - seed
        assert all(abs(v) < 1e-12 for v in diff.values())
        # (2.90): R_s = a0 + a + I (a "^" t_c), the seed's "^" of two bivectors being the cross
        # product of their vectors; here a = -sin(angle/2) n (R = w - u_B)
        a = -np.sin(angle / 2) * n
        spatial, ideal = pga.line_plucker(rs)
        np.testing.assert_allclose(rs.e, np.cos(angle / 2), atol=1e-12)
        np.testing.assert_allclose(spatial, a, atol=1e-12)
        np.testing.assert_allclose(ideal, np.cross(a, c), atol=1e-12)
        np.testing.assert_allclose(pga.apply_motor(rs, c), c, atol=1e-12)  # the axis stays


def test_screw_motor_matches_matrix_and_dual_number_form(rng):
    """(2.93)/(2.94): M = T_s R_s = cos(t/2 + I d/2) + sin(t/2 + I d/2) l."""
    for _ in range(4):
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        c = rng.normal(size=3)
        angle, shift = rng.uniform(-np.pi, np.pi), rng.normal()
        m = pga.screw_motor(n, c, angle, shift)
        x = rng.normal(size=(5, 3))
        np.testing.assert_allclose(pga.apply_motor(m, x), _apply_h(_screw_matrix(n, c, angle, shift), x), atol=1e-12)
        seed = pga.motor_from_screw(-angle, shift, pga.line(n, c))
        assert all(abs(v) < 1e-12 for v in (m - seed).values())
        # a motor is unit: M M~ = 1
        mm = m * ~m
        assert abs(mm.e - 1) < 1e-12 and all(abs(v) < 1e-12 for k, v in mm.items() if k != 0)


def test_bad_input():
    with pytest.raises(InputError):
        pga.point(np.zeros(4))
    with pytest.raises(InputError):
        pga.line(np.zeros(3), np.ones(3))
    with pytest.raises(InputError):
        pga.motor_from_matrix(np.eye(3))
