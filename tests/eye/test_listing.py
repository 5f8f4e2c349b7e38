"""Listing's law (Rosenhahn (1999), Sec. 3.2.1): saccades, the linear map (3.20), the half-angle rule, torsion,
gimbals."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from invpose.errors import InputError
from invpose.eye import (
    displacement_plane_normal,
    false_torsion,
    gaze_direction,
    gimbal_to_quaternion,
    listing_map,
    listing_orientation,
    listing_torsion,
    primary_orientation,
    primary_position_from_normal,
    quaternion_to_gimbal,
    saccade,
    saccade_between,
)
from invpose.rotations import (
    gibbs_from_quaternion as gibbs,
    quaternion_from_axis_angle as qaxis_angle,
    quaternion_conjugate as qconj,
    quaternion_product as qmul,
    quaternion_apply as qrotate,
)

C = np.array([1.0, 0.0, 0.0])
vec = st.lists(st.floats(-1, 1), min_size=3, max_size=3).map(np.array).filter(lambda v: np.linalg.norm(v) > 0.1)


def _rot(q: np.ndarray) -> Rotation:
    return Rotation.from_quat(q, scalar_first=True)


def _same_rotation(q1: np.ndarray, q2: np.ndarray, atol: float = 1e-12) -> bool:
    q1 = q1 / np.linalg.norm(q1, axis=-1, keepdims=True)
    q2 = q2 / np.linalg.norm(q2, axis=-1, keepdims=True)
    return bool(np.all(np.abs(np.abs(np.sum(q1 * q2, axis=-1)) - 1) < atol))


def _front(v: np.ndarray) -> np.ndarray:
    """Gaze directions in the front hemisphere (away from -c_s, where S is undefined)."""
    v = v / np.linalg.norm(v)
    return v if v[0] > -0.5 else -v


def test_quaternion_helpers_used_here_agree_with_scipy(rng):
    q, p = Rotation.random(2, random_state=1).as_quat(scalar_first=True)
    v = rng.normal(size=3)
    assert np.allclose(_rot(qmul(q, p)).as_matrix(), (_rot(q) * _rot(p)).as_matrix(), atol=1e-12)
    assert np.allclose(qrotate(q, v), _rot(q).apply(v), atol=1e-12)
    # Gibbs composition "q after p" (ARCHITECTURE; Rosenhahn (1999), Lemma 2.3 prints the cross product reversed)
    gq, gp = gibbs(q), gibbs(p)
    g = (gp + gq + np.cross(gq, gp)) / (1 - gq @ gp)
    assert np.allclose(g, gibbs(qmul(q, p)), atol=1e-10)


@settings(max_examples=30, deadline=None)
@given(vec)
def test_saccade_is_geodesic_with_vector_in_listings_plane(b):
    b = _front(b)
    s = saccade(b)
    assert np.allclose(qrotate(s, C), b, atol=1e-12)  # (3.9): c_s -> b
    assert abs(gibbs(s)[0]) < 1e-12  # the rotation vector lies in dp = {(0, x, y)} (3.1)


@settings(max_examples=30, deadline=None)
@given(vec, vec)
def test_saccade_between_closed_form_3_15(a, b):
    a, b = _front(a), _front(b)
    s = saccade_between(b, a)
    assert _same_rotation(s, qmul(saccade(b), qconj(saccade(a))))  # (3.11)
    assert _same_rotation(qmul(s, saccade(a)), saccade(b))  # (3.10)
    assert np.allclose(qrotate(s, a), b, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(vec, vec)
def test_listing_map_3_20_and_rank_two(a, b):
    a, b = _front(a), _front(b)
    assume(a @ b > -0.9)  # b = -a: a half turn, its rotation vector is infinite
    a1, a2, a3 = a
    printed = np.array([[0, -a3, a2, 0], [a3, 0, -(a1 + 1), a3], [-a2, a1 + 1, 0, -a2]])  # (3.20)
    m = listing_map(a)
    assert np.allclose(m, printed, atol=1e-15)
    assert np.linalg.matrix_rank(m, tol=1e-9) == 2  # (3.21)-(3.27)
    w = m @ np.append(b, 1.0)
    # the image is the direction of the rotation vector of S(b, a), in the plane of normal a + c_s
    assert np.linalg.norm(np.cross(w, gibbs(saccade_between(b, a)))) < 1e-12
    assert abs(w @ displacement_plane_normal(a)) < 1e-12


@pytest.mark.parametrize("two_alpha", [10.0, 64.0, 90.0, 150.0])
def test_half_angle_rule(two_alpha):
    """The displacement plane turns by alpha when the gaze turns by 2 alpha (Abb. 15-17)."""
    t = np.radians(two_alpha)
    a = np.array([np.cos(t), np.sin(t), 0.0])
    # the image of the map (3.20): its normal is the left singular vector with singular value 0
    u, sv, _ = np.linalg.svd(listing_map(a))
    normal = u[:, 2]
    assert sv[2] < 1e-12
    assert np.degrees(np.arccos(abs(normal @ C))) == pytest.approx(two_alpha / 2, abs=1e-9)
    # and (3.2)-(3.8): (0, 0, tan a) o (0, x, y) lies in dp rotated by alpha about h_3
    alpha = t / 2
    xy = np.random.default_rng(3).normal(size=(20, 2))
    r = Rotation.from_rotvec([0, 0, t]) * Rotation.from_rotvec(np.c_[np.zeros(20), xy] * 0.3)
    g = r.as_rotvec() / np.linalg.norm(r.as_rotvec(), axis=1, keepdims=True)
    g = g * np.tan(np.linalg.norm(r.as_rotvec(), axis=1, keepdims=True) / 2)
    dp1_normal = np.array([np.cos(alpha), np.sin(alpha), 0.0])  # normal of (3.4)
    assert np.allclose(np.zeros(20), g @ dp1_normal, atol=1e-12)


@settings(max_examples=25, deadline=None)
@given(vec, st.floats(-20, 20), vec, st.floats(-60, 60))
def test_torsion_recovered_exactly(pdir, ptors, gdir, tau_deg):
    p = _front(pdir) * np.array([1.0, 0.3, 0.3])  # primary position near c_s
    qp = primary_orientation(p, ptors, degrees=True)
    p = qrotate(qp, C)
    g = _front(gdir)
    if g @ p < -0.3:
        g = -g
    lq = listing_orientation(g, qp)
    assert np.allclose(gaze_direction(lq), g, atol=1e-12)
    assert abs(listing_torsion(lq, qp)) < 1e-10
    q = qmul(qaxis_angle(g, np.radians(tau_deg)), lq)
    assert listing_torsion(q, qp, degrees=True) == pytest.approx(tau_deg, abs=1e-8)
    assert listing_torsion(-q, qp, degrees=True) == pytest.approx(tau_deg, abs=1e-8)  # sign-invariant


def test_listing_orientation_rotation_vector_perpendicular_to_primary_position():
    """Formulation 1: G(p -> g) has its axis perpendicular to p; with q_p = G(c_s -> p) the Gibbs
    vectors of all Listing orientations lie on one plane through the origin with normal p + c_s."""
    p = np.array([np.cos(0.2), np.sin(0.2) * 0.6, np.sin(0.2) * 0.8])
    qp = primary_orientation(p)
    g = Rotation.random(50, random_state=4).apply(C) * np.array([1, 0.5, 0.5])
    g[:, 0] = np.abs(g[:, 0]) + 0.3
    lq = listing_orientation(g, qp)
    n = (p + C) / np.linalg.norm(p + C)
    assert np.allclose(gibbs(lq) @ n, 0.0, atol=1e-12)
    m = qmul(np.r_[0.0, p], qp)
    assert np.allclose(primary_position_from_normal(m), p, atol=1e-12)
    assert np.allclose(lq @ m, 0.0, atol=1e-12)


@pytest.mark.parametrize("system", ["fick", "helmholtz"])
def test_gimbal_round_trip_and_gaze(system, rng):
    ang = rng.uniform([-1.0, -1.0, -0.5], [1.0, 1.0, 0.5], size=(40, 3))
    q = gimbal_to_quaternion(ang, system)
    assert np.allclose(quaternion_to_gimbal(q, system), ang, atol=1e-12)
    th, ph = ang[:, 0], ang[:, 1]
    if system == "fick":  # Rz(theta) Ry(phi) e_x
        gaze = np.c_[np.cos(th) * np.cos(ph), np.sin(th) * np.cos(ph), -np.sin(ph)]
    else:  # Ry(phi) Rz(theta) e_x
        gaze = np.c_[np.cos(ph) * np.cos(th), np.sin(th), -np.sin(ph) * np.cos(th)]
    assert np.allclose(gaze_direction(q), gaze, atol=1e-12)
    rz = Rotation.from_euler("z", th[:, None]).as_matrix()
    ry = Rotation.from_euler("y", ph[:, None]).as_matrix()
    rx = Rotation.from_euler("x", ang[:, 2:]).as_matrix()
    m = rz @ ry @ rx if system == "fick" else ry @ rz @ rx
    assert np.allclose(Rotation.from_quat(q, scalar_first=True).as_matrix(), m, atol=1e-12)


def test_false_torsion_closed_forms(rng):
    """Listing orientations have Fick torsion 2 atan(tan(t/2) tan(p/2)), Helmholtz the negative."""
    gaze = np.c_[np.ones(30), rng.uniform(-0.8, 0.8, (30, 2))]
    for system, sign in (("fick", 1.0), ("helmholtz", -1.0)):
        th, ph, _ = quaternion_to_gimbal(listing_orientation(gaze), system).T
        expected = sign * 2 * np.arctan(np.tan(th / 2) * np.tan(ph / 2))
        assert np.allclose(false_torsion(gaze, system), expected, atol=1e-12)
    # a pure horizontal or vertical gaze has no false torsion; oblique gazes do
    assert np.allclose(false_torsion(np.array([[1, 0.5, 0], [1, 0, 0.5]]), "fick"), 0, atol=1e-12)
    assert abs(false_torsion(np.array([1.0, 0.5, 0.5]), "fick", degrees=True)) > 1.0


def test_bad_inputs():
    with pytest.raises(InputError):
        saccade(np.zeros(3))
    with pytest.raises(InputError):
        saccade(-C)  # the opposite of the start position has no unique saccade
    with pytest.raises(InputError):
        gimbal_to_quaternion(np.zeros(3), "euler")  # type: ignore[arg-type]
    with pytest.raises(InputError):
        displacement_plane_normal(-C)
