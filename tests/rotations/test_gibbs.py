"""Gibbs vectors, their composition and the rotor between two vectors (invpose.rotations, Rosenhahn (1999), ch. 2)
against scipy's Rotation and the source's formulas."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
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


# --- Gibbs vectors ------------------------------------------------------------------------------

def test_gibbs_round_trip_and_definition(rng):
    q = _quats(rng, (4, 3))
    g = rot.gibbs_from_quaternion(q)
    ang = np.linalg.norm(Rotation.from_quat(q.reshape(-1, 4), scalar_first=True).as_rotvec(), axis=-1)
    np.testing.assert_allclose(np.linalg.norm(g, axis=-1).ravel(), np.tan(ang / 2), rtol=1e-10)
    _same_rotation_quat(rot.quaternion_from_gibbs(g), q)
    np.testing.assert_allclose(rot.gibbs_from_quaternion(-q), g, rtol=1e-12)
    np.testing.assert_allclose(rot.matrix_from_gibbs(g), rot.matrix_from_quaternion(q), atol=TOL)
    np.testing.assert_allclose(rot.gibbs_from_matrix(rot.matrix_from_quaternion(q)), g, rtol=1e-9, atol=1e-12)


def _printed_2_29(g_q, g_p):
    """Rosenhahn (1999), Lemma 2.3 as printed: (r_p + r_q + r_p x r_q) / (1 - r_q . r_p)."""
    return (g_p + g_q + np.cross(g_p, g_q)) / (1 - np.sum(g_q * g_p, axis=-1, keepdims=True))


def test_compose_gibbs_is_q_after_p_and_the_printed_229_is_reversed(rng):
    rq, rp = _rand(rng, (20,)), _rand(rng, (20,))
    g_q = rot.gibbs_from_quaternion(rq.as_quat(scalar_first=True))
    g_p = rot.gibbs_from_quaternion(rp.as_quat(scalar_first=True))
    want = rot.gibbs_from_quaternion((rq * rp).as_quat(scalar_first=True))  # scipy: rq after rp
    np.testing.assert_allclose(rot.compose_gibbs(g_q, g_p), want, rtol=1e-9, atol=1e-12)
    printed = _printed_2_29(g_q, g_p)
    assert np.min(np.linalg.norm(printed - want, axis=-1)) > 1e-3  # wrong for every pair
    reversed_ = rot.gibbs_from_quaternion((rp * rq).as_quat(scalar_first=True))
    np.testing.assert_allclose(printed, reversed_, rtol=1e-9, atol=1e-12)  # it is "p after q"


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(-3, 3), min_size=3, max_size=3),
    st.lists(st.floats(-3, 3), min_size=3, max_size=3),
)
def test_compose_gibbs_property(gq, gp):
    g_q, g_p = np.array(gq), np.array(gp)
    if abs(1 - g_q @ g_p) < 1e-3:
        return
    m = rot.matrix_from_gibbs(g_q) @ rot.matrix_from_gibbs(g_p)
    np.testing.assert_allclose(rot.matrix_from_gibbs(rot.compose_gibbs(g_q, g_p)), m, atol=1e-9)


# --- rotor between two vectors ------------------------------------------------------------------

def test_rotor_between_takes_u_to_v_along_the_geodesic(rng):
    u, v = rng.normal(size=(2, 50, 3))
    q = rot.rotor_between(u, v)
    un, vn = (x / np.linalg.norm(x, axis=-1, keepdims=True) for x in (u, v))
    np.testing.assert_allclose(rot.quaternion_apply(q, un), vn, atol=1e-12)
    axis, ang = rot.axis_angle_from_quaternion(q)
    np.testing.assert_allclose(ang, np.arccos(np.clip(np.sum(un * vn, -1), -1, 1)), atol=1e-7)
    np.testing.assert_allclose(np.sum(axis * un, -1), 0, atol=1e-12)  # axis perpendicular: geodesic
    # scipy's align_vectors gives the same minimal rotation for a single pair
    ref, _ = Rotation.align_vectors(vn[:1], un[:1])
    _same_rotation_quat(q[0], ref.as_quat(scalar_first=True), tol=1e-9)


def test_rotor_between_identical_and_antiparallel(rng):
    u = rng.normal(size=(4, 3))
    np.testing.assert_allclose(rot.rotor_between(u, 3 * u), np.tile([1.0, 0, 0, 0], (4, 1)), atol=TOL)
    for w in list(-u) + [np.array([0.0, 0, -2.0]), np.array([1.0, 0, 0]) * -1]:
        q = rot.rotor_between(-w, w)
        np.testing.assert_allclose(rot.quaternion_apply(q, -w), w, atol=1e-12)
        assert abs(q[0]) < 1e-15  # a half-turn
    with pytest.raises(InputError):
        rot.rotor_between(np.zeros(3), np.ones(3))
