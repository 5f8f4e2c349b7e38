"""Points, lines and vectors on the image plane (Kanatani (1987), Thms 1-2, Lemmas 2-3, App. A).

The pinhole itself is checked in ``tests/camera/test_pinhole.py``."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from invpose.camera import (
    axes_from_point_and_line,
    conjugate_point,
    dual_line,
    dual_point,
    line_from_vector,
    point_from_vector,
    rotate_lines,
    rotate_points,
    vector_from_line,
    vector_from_point,
)
from invpose.camera.pinhole import intrinsics, rotation_homography

F = 700.0


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_theorem_1_as_printed_and_as_a_homography(seed):
    rng = np.random.default_rng(seed)
    R = Rotation.random(random_state=seed).as_matrix()
    x, y = rng.uniform(-300, 300, 2)
    r = R
    den = r[0, 2] * x + r[1, 2] * y + r[2, 2] * F
    want = F * np.array([r[0, 0] * x + r[1, 0] * y + r[2, 0] * F, r[0, 1] * x + r[1, 1] * y + r[2, 1] * F]) / den
    got = rotate_points(np.array([x, y]), R, F)
    assert np.allclose(got, want, rtol=1e-12, atol=1e-9 * max(1, np.abs(want).max()))
    # the pixel homography K R^T K^-1 does the same with a principal point
    K = intrinsics(F, 320.0, 240.0)
    p = rotation_homography(K, R) @ [x + 320.0, y + 240.0, 1.0]
    assert np.allclose(p[:2] / p[2] - [320.0, 240.0], want, rtol=1e-10, atol=1e-7 * max(1, np.abs(want).max()))


def test_transposed_homomorphism_4_2():
    """M[R2] o M[R1] = M[R1 R2]: turning by R1 then (in the new frame) by R2."""
    R1, R2 = Rotation.random(2, random_state=1).as_matrix()
    p = np.array([[12.0, -40.0], [100.0, 3.0]])
    np.testing.assert_allclose(rotate_points(rotate_points(p, R1, F), R2, F), rotate_points(p, R1 @ R2, F), rtol=1e-9)


def test_theorem_2_lines_follow_their_points():
    rng = np.random.default_rng(2)
    R = Rotation.random(random_state=3).as_matrix()
    A, B, C = rng.normal(size=3) * [1, 1, 200]
    xs = np.linspace(-100, 100, 5)
    pts = np.c_[xs, -(A * xs + C) / B]
    L2 = rotate_lines(np.array([A, B, C]), R, F)
    r = R
    want = np.array([r[0, 0] * A + r[1, 0] * B + r[2, 0] * C / F, r[0, 1] * A + r[1, 1] * B + r[2, 1] * C / F,
                     F * (r[0, 2] * A + r[1, 2] * B) + r[2, 2] * C])  # eq. (2.8)
    np.testing.assert_allclose(L2, want, rtol=1e-12)
    p2 = rotate_points(pts, R, F)
    resid = p2 @ L2[:2] + L2[2]
    assert np.abs(resid).max() < 1e-9 * np.abs(L2).max() * np.abs(p2).max()


def test_lemmas_2_and_3_and_duality():
    v = np.array([0.3, -0.2, 0.9])
    p = point_from_vector(v, F)
    np.testing.assert_allclose(p, F * v[:2] / v[2])
    l = line_from_vector(v, F)
    np.testing.assert_allclose(l, [0.3, -0.2, F * 0.9])
    np.testing.assert_allclose(np.cross(vector_from_point(p, F), v), 0, atol=1e-12)
    np.testing.assert_allclose(vector_from_line(l, F), v)
    # (A.2): the line x cos t + y sin t = d has the dual point -(f^2 / d)(cos t, sin t)
    t, d = 0.7, 120.0
    expected = -(F * F / d) * np.array([np.cos(t), np.sin(t)])
    np.testing.assert_allclose(dual_point(np.array([np.cos(t), np.sin(t), -d]), F), expected)
    q = np.array([40.0, -25.0])
    np.testing.assert_allclose(dual_point(dual_line(q, F), F), q)


def test_conjugate_points_have_orthogonal_vectors_and_the_corrected_distance():
    line = np.array([0.6, 0.8, -150.0])  # distance D = 150 from the origin
    n = line[:2]
    H = 150.0 * n  # foot of the perpendicular
    tangent = np.array([-0.8, 0.6])
    P = H + 90.0 * tangent
    Q = conjugate_point(P, line, F)
    assert abs(vector_from_point(P, F) @ vector_from_point(Q, F)) < 1e-6 * F * F
    assert abs(Q @ n - 150.0) < 1e-9  # on the line
    s = (Q - H) @ tangent
    assert s == pytest.approx(-(F**2 + 150.0**2) / 90.0)  # not the printed -f^2/d (D != 0)


def test_axes_from_a_point_and_a_line_through_it():
    E = Rotation.random(random_state=5).as_matrix()
    if E[2, 2] < 0:
        E = E @ np.diag([1.0, -1.0, -1.0])
    P3 = point_from_vector(E[:, 2], F)
    l1 = line_from_vector(E[:, 0], F)  # dual of P1, passes through P3 and P2
    assert abs(np.r_[P3, 1.0] @ l1) < 1e-9 * np.abs(l1).max() * F
    got = axes_from_point_and_line(P3, l1, F)
    for i in range(3):
        assert abs(abs(got[:, i] @ E[:, i]) - 1) < 1e-12
    assert np.linalg.det(got) == pytest.approx(1.0)
