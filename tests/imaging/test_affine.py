"""002: Euler z-x-z, planar motion k R(psi) diag(1, cos theta) R(phi), invariants of map groups."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from invpose.imaging.affine import (
    vector_angle,
    are_parallel,
    decompose_planar,
    euler_zxz_from_matrix,
    euler_zxz_inverse,
    euler_zxz_matrix,
    is_congruent,
    is_similarity,
    lengths,
    parallel_ratio,
    planar_motion,
    rot2,
)

angles = st.floats(-np.pi, np.pi, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(psi=angles, theta=st.floats(0, np.pi), phi=angles)
def test_euler_matrix_entries_inverse_and_round_trip(psi, theta, phi):
    A = euler_zxz_matrix(psi, theta, phi)
    c1, c2, c3, s1, s2, s3 = np.cos(theta), np.cos(psi), np.cos(phi), np.sin(theta), np.sin(psi), np.sin(phi)
    printed = np.array([
        [c2 * c3 - c1 * s2 * s3, -c2 * s3 - c1 * s2 * c3, s1 * s2],
        [s2 * c3 + c1 * c2 * s3, -s2 * s3 + c1 * c2 * c3, -s1 * c2],
        [s1 * s3, s1 * c3, c1],
    ])
    np.testing.assert_allclose(A, printed, atol=1e-14)
    np.testing.assert_allclose(A, Rotation.from_euler("ZXZ", [psi, theta, phi]).as_matrix(), atol=1e-14)
    np.testing.assert_allclose(euler_zxz_inverse(psi, theta, phi) @ A, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(euler_zxz_matrix(*euler_zxz_from_matrix(A)), A, atol=1e-10)
    # planar motion = the upper-left block
    np.testing.assert_allclose(planar_motion(psi, theta, phi), A[:2, :2], atol=1e-14)


def test_gimbal_lock_round_trip():
    for theta in (0.0, np.pi):
        A = euler_zxz_matrix(0.4, theta, 0.3)
        np.testing.assert_allclose(euler_zxz_matrix(*euler_zxz_from_matrix(A)), A, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(entries=st.lists(st.floats(-10, 10, allow_nan=False), min_size=4, max_size=4))
def test_every_2x2_matrix_decomposes(entries):
    M = np.array(entries).reshape(2, 2)
    d = decompose_planar(M)
    if d.k == 0:
        assert d.degenerate
        return
    np.testing.assert_allclose(d.matrix(), M, atol=1e-9 * max(1.0, np.abs(M).max()))
    assert -1 <= d.c <= 1 and 0 <= d.theta <= np.pi and d.k >= 0
    assert d.reflection == (np.linalg.det(M) < 0) or abs(np.linalg.det(M)) < 1e-9 * d.k**2


def test_decomposition_recovers_generating_angles_and_flags_similarities():
    M = planar_motion(0.3, 1.0, -0.7, k=2.5)
    d = decompose_planar(M)
    assert (d.k, d.theta) == (pytest.approx(2.5), pytest.approx(1.0))
    np.testing.assert_allclose(rot2(d.psi) @ np.diag([1, d.c]) @ rot2(d.phi), M / 2.5, atol=1e-12)
    s = decompose_planar(3.0 * rot2(0.4))
    assert s.degenerate and s.c == pytest.approx(1.0) and s.psi == pytest.approx(0.4)
    r = decompose_planar(np.diag([2.0, -2.0]))
    assert r.degenerate and r.reflection and r.c == pytest.approx(-1.0)
    np.testing.assert_allclose(r.matrix(), np.diag([2.0, -2.0]), atol=1e-12)
    z = decompose_planar(np.zeros((2, 2)))
    assert z.degenerate and z.k == 0


def test_congruences_keep_lengths_similarities_angles_affinities_parallels():
    rng = np.random.default_rng(4)
    x, y = rng.normal(size=(2, 10, 2))
    Q = rot2(0.8) @ np.diag([1.0, -1.0])
    S = 2.5 * rot2(-0.3)
    A = np.array([[1.5, 0.7], [-0.2, 0.4]])
    assert is_congruent(Q) and not is_congruent(S) and is_similarity(S) and not is_similarity(A)
    np.testing.assert_allclose(lengths(x @ Q.T), lengths(x), rtol=1e-12)
    np.testing.assert_allclose(vector_angle(x @ S.T, y @ S.T), vector_angle(x, y), atol=1e-12)
    assert not np.allclose(vector_angle(x @ A.T, y @ A.T), vector_angle(x, y), atol=1e-3)
    l = rng.normal(size=2)
    p1, p2 = rng.normal(size=(2, 2))
    alpha = 1.7
    q1, q2 = p1 @ A.T, (p1 + alpha * l) @ A.T  # points on a line parallel to l
    assert are_parallel(q2 - q1, A @ l)
    assert parallel_ratio(A @ l, q2 - q1) == pytest.approx(alpha)
    assert not are_parallel(A @ l, A @ np.array([l[1], -l[0]]))
