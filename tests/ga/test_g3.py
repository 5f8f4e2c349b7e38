"""G(3,0,0) layer (Rosenhahn (1999), Sec. 2.3-2.4, 2.6.2) against quaternions, scipy and plain numpy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose import rotations as rot
from invpose.ga import g3
from invpose.ga import projective as pg


def test_basis_and_quaternion_units():
    """(2.39)-(2.43): I = s1 s2 s3, I^2 = -1; -s2s3, -s3s1, -s1s2 multiply like i, j, k."""
    b = g3.algebra().blades
    s1, s2, s3 = b["e1"], b["e2"], b["e3"]
    big_i = s1 * s2 * s3
    assert (big_i * big_i).e == -1
    i, j, k = -(s2 * s3), -(s3 * s1), -(s1 * s2)
    for u in (i, j, k):
        assert (u * u).e == -1
    assert np.allclose(g3.vector_from_bivector(i * j), g3.vector_from_bivector(k))
    assert np.allclose(g3.vector_from_bivector(j * k), g3.vector_from_bivector(i))
    assert np.allclose(g3.vector_from_bivector(k * i), g3.vector_from_bivector(j))
    assert (i * j * k).e == -1
    # s1 s2 = I s3 (2.41): the bivector of a vector is its dual
    np.testing.assert_allclose(g3.vector_from_bivector(s1 * s2), [0, 0, 1])
    np.testing.assert_allclose(g3.vector_from_bivector(big_i * s3), [0, 0, 1])


def test_rotor_quaternion_correspondence_and_sandwich(rng):
    q = Rotation.random(12, random_state=rng).as_quat(scalar_first=True).reshape(3, 4, 4)
    r = g3.rotor_from_quaternion(q)
    np.testing.assert_allclose(g3.quaternion_from_rotor(r), q, atol=1e-15)
    v = rng.normal(size=(3, 4, 3))
    np.testing.assert_allclose(g3.rotate(r, v), rot.quaternion_apply(q, v), atol=1e-12)
    # the rotor product is the quaternion product (an isomorphism of algebras)
    p = Rotation.random(12, random_state=rng).as_quat(scalar_first=True).reshape(3, 4, 4)
    rp = g3.rotor_from_quaternion(p)
    np.testing.assert_allclose(g3.quaternion_from_rotor(r * rp), rot.quaternion_product(q, p), atol=1e-12)
    # R R~ = 1
    np.testing.assert_allclose((r * ~r).e, 1.0, atol=1e-12)


def test_seed_rotor_form_turns_by_minus_theta():
    """(2.74) cos(t/2) + sin(t/2) n with n = s1 s2 turns by -t about z (see the module notes)."""
    t = 0.7
    b = g3.algebra().blades
    r = np.cos(t / 2) + np.sin(t / 2) * (b["e1"] * b["e2"])
    x = np.array([0.3, -1.2, 2.0])
    np.testing.assert_allclose(g3.rotate(r, x), rot.matrix_from_rotvec([0, 0, -t]) @ x, atol=1e-12)


def test_rotor_between_is_the_seed_formula(rng):
    """(2.44)/(2.56): R = (1 + b c)/|1 + b c| takes c to b; same rotation as invpose.rotations."""
    u, v = rng.normal(size=(2, 6, 3))
    un, vn = (x / np.linalg.norm(x, axis=-1, keepdims=True) for x in (u, v))
    r = g3.rotor_between(u, v)
    np.testing.assert_allclose(g3.rotate(r, un), vn, atol=1e-12)
    raw = 1.0 + g3.vector(vn) * g3.vector(un)
    norm = np.sqrt((raw * ~raw).e)
    np.testing.assert_allclose(g3.quaternion_from_rotor(r), g3.quaternion_from_rotor(raw) / norm[:, None], atol=1e-12)
    np.testing.assert_allclose(g3.quaternion_from_rotor(r), rot.rotor_between(u, v), atol=1e-12)
    # (2.44): (b + c) c / |b + c| is the same rotor
    alt = g3.vector(vn + un) * g3.vector(un)
    alt_q = g3.quaternion_from_rotor(alt) / np.linalg.norm(vn + un, axis=-1)[:, None]
    np.testing.assert_allclose(alt_q, g3.quaternion_from_rotor(r), atol=1e-12)
    anti = g3.rotor_between([0, 0, 1.0], [0, 0, -1.0])
    np.testing.assert_allclose(g3.rotate(anti, [0, 0, 1.0]), [0, 0, -1.0], atol=1e-12)


@pytest.mark.parametrize("complex_", [False, True])
def test_incidence_algebra_matches_projective_numpy(rng, complex_):
    """Join = outer product, meet by de Morgan (2.145)/(2.147), bracket = pseudoscalar part (2.136)."""
    a, a2, b, b2 = rng.normal(size=(4, 5, 3))
    if complex_:
        a, a2, b, b2 = (x + 1j * rng.normal(size=x.shape) for x in (a, a2, b, b2))
    np.testing.assert_allclose(g3.bracket(a, a2, b), pg.bracket(a, a2, b), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(g3.bracket(a, a2, b), np.linalg.det(np.stack([a, a2, b], -1)), rtol=1e-12, atol=1e-12)
    big_a, big_b = g3.join(a, a2), g3.join(b, b2)
    np.testing.assert_allclose(g3.vector_coordinates(g3.dual(big_a)), pg.join(a, a2), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(g3.meet(big_a, big_b), pg.meet_of_joins(a, a2, b, b2), rtol=1e-11, atol=1e-11)
    x = g3.meet(big_a, big_b)
    assert np.all(pg.incident(x, pg.join(a, a2))) and np.all(pg.incident(x, pg.join(b, b2)))
