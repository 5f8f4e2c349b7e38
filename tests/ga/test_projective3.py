"""P^3 in G(1,3,0) (Rosenhahn (1999), Sec. 2.6.2) against linear algebra.

The camera in it is checked in ``tests/camera/test_p3camera.py``."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.linalg import null_space

from invpose.errors import InputError
from invpose.ga import _blades3, pga
from invpose.ga import projective3 as p3

SEEDS = st.integers(0, 2**32 - 1)
FEW = settings(max_examples=25, deadline=None)


def _residual(a, b):
    """Largest distance of the rows of a and b (..., n) after scaling both to one ray (complex-safe)."""
    a = np.asarray(a).reshape(-1, np.shape(a)[-1])
    b = np.asarray(b).reshape(-1, np.shape(b)[-1])
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    s = np.einsum("ni,ni->n", np.conj(b), a)
    return float(np.max(np.linalg.norm(a - s[:, None] * b, axis=-1)))


def _well_spread(x, floor=1e-2):
    """Points (k, 4) whose matrix is not nearly rank deficient (keeps 1e-12 comparisons fair)."""
    sv = np.linalg.svd(x / np.linalg.norm(x, axis=-1, keepdims=True), compute_uv=False)
    return sv[-1] > floor


def _line_coords(L):
    """The seed coordinates (2.57) of a line (..., 6) from its public Pluecker numbers: ``(-m, d)``."""
    d, m = p3.line_plucker(L)
    return np.concatenate([-m, d], axis=-1)


def _bivector(p, q):
    """Seed coordinates (..., 6) of p ^ q from 2x2 minors (the linear-algebra Pluecker numbers)."""
    m = lambda i, j: p[..., i] * q[..., j] - p[..., j] * q[..., i]  # noqa: E731
    return np.stack([m(1, 2), m(2, 0), m(0, 1), m(3, 0), m(3, 1), m(3, 2)], axis=-1)


# ---------------------------------------------------------------- basis, bracket, coordinates


def test_basis_2_57_on_kingdon():
    """(2.57)-(2.59): sigma_4^2 = 1, sigma_k^2 = -1, I^2 = -1; the blade table is the products."""
    b = p3.algebra().blades
    s = [b["e2"], b["e3"], b["e4"], b["e1"]]
    assert [(x * x).e for x in s] == [-1, -1, -1, 1]
    big_i = s[0] * s[1] * s[2] * s[3]
    assert big_i.e1234 == -1 and (big_i * big_i).e == -1
    products = {2: [(1, 2), (2, 0), (0, 1), (3, 0), (3, 1), (3, 2)], 3: [(1, 2, 3), (2, 0, 3), (0, 1, 3), (0, 1, 2)]}
    for grade, idx in products.items():
        for ids, (key, sign) in zip(idx, _blades3.BASIS[grade]):
            prod = s[ids[0]]
            for i in ids[1:]:
                prod = prod * s[i]
            assert getattr(prod, key) == sign


@FEW
@given(SEEDS)
def test_bracket_is_the_determinant(seed):
    """Lemma 2.7: [x1 x2 x3 x4] = det[x1 x2 x3 x4], batched; also [L M] and [Phi x] = u . x."""
    x = np.random.default_rng(seed).normal(size=(3, 4, 4))
    br = p3.bracket(x[:, 0], x[:, 1], x[:, 2], x[:, 3])
    np.testing.assert_allclose(br, np.linalg.det(np.swapaxes(x, -1, -2)), rtol=1e-12, atol=1e-13)
    L, M = p3.join(x[:, 0], x[:, 1]), p3.join(x[:, 2], x[:, 3])
    np.testing.assert_allclose(p3.bracket(L, M), br, rtol=1e-12, atol=1e-13)
    phi = p3.join(x[:, 0], x[:, 1], x[:, 2])
    u = p3.plane_coordinates(phi)
    np.testing.assert_allclose(np.einsum("ni,ni->n", u, x[:, 3]), br, rtol=1e-12, atol=1e-13)


def test_coordinate_round_trips(rng):
    X = rng.normal(size=(2, 3, 4)) + 1j * rng.normal(size=(2, 3, 4))
    np.testing.assert_array_equal(p3.point_coordinates(p3.point(X)), X)
    u = rng.normal(size=(5, 4))
    np.testing.assert_allclose(p3.plane_coordinates(p3.plane(u)), u)
    d, c = rng.normal(size=(2, 5, 3))
    L = p3.line_from_plucker(d, np.cross(d, c))
    d2, m2 = p3.line_plucker(L)
    np.testing.assert_allclose(d2, d)
    np.testing.assert_allclose(m2, np.cross(d, c))


def test_plucker_of_a_join_matches_the_pga_layer(rng):
    """Direction X2 - X1 and moment d x X1 (the PGA sign), = pga.line_plucker times |d|."""
    x1, x2 = rng.normal(size=(2, 6, 3))
    h = lambda x: np.concatenate([x, np.ones(x.shape[:-1] + (1,))], -1)  # noqa: E731
    d, m = p3.line_plucker(p3.join(h(x1), h(x2)))
    np.testing.assert_allclose(d, x2 - x1, atol=1e-14)
    np.testing.assert_allclose(m, np.cross(x2 - x1, x1), atol=1e-13)
    n, mp = pga.line_plucker(pga.line_through_points(x1, x2))
    length = np.linalg.norm(x2 - x1, axis=-1, keepdims=True)
    np.testing.assert_allclose(d, length * n, atol=1e-13)
    np.testing.assert_allclose(m, length * mp, atol=1e-12)


def test_sign_of_the_dual(rng):
    """A~ = A I^-1 (2.133): a point's dual is its polar plane diag(-1,-1,-1,1) X; A~~ = -A (I^2 = -1)."""
    X = rng.normal(size=(4, 4))
    np.testing.assert_allclose(p3.plane_coordinates(p3.dual(p3.point(X))), X * [-1, -1, -1, 1])
    L = p3.join(X[0], X[1])
    np.testing.assert_allclose(_line_coords(p3.dual(p3.dual(L))), -_line_coords(L))


# ---------------------------------------------------------------- joins and meets vs linear algebra


@FEW
@given(SEEDS)
def test_join_matches_null_spaces(seed):
    """The plane of three points is the null vector of their 3x4 matrix; a line its 2x2 minors."""
    x = np.random.default_rng(seed).normal(size=(3, 4))
    assume(_well_spread(x))
    phi = p3.join(*x)
    assert _residual(p3.plane_coordinates(phi), null_space(x)[:, 0]) < 1e-12
    L = p3.join(x[0], x[1])
    assert _residual(_line_coords(L), _bivector(x[0], x[1])) < 1e-12
    assert np.all(p3.incident(x, phi)) and np.all(p3.incident(x[:2], L))


@FEW
@given(SEEDS)
def test_meet_line_plane_is_2_170_and_the_null_space(seed):
    """(2.170) exactly; up to scale the null space of the plane and the two planes through the line."""
    x1, x2, y1, y2, y3 = np.random.default_rng(seed).normal(size=(5, 4))
    assume(_well_spread(np.stack([x1, x2, y1, y2])) and _well_spread(np.stack([x1, x2, y2, y3])))
    L, phi = p3.join(x1, x2), p3.join(y1, y2, y3)
    res = p3.meet_checked(L, phi)
    assert res.grade == 1 and not res.degenerate and not res.reason
    p = p3.point_coordinates(res.blade)
    b = p3.bracket
    seed_form = b(x1, x2, y2, y3) * y1 + b(x1, x2, y3, y1) * y2 + b(x1, x2, y1, y2) * y3
    np.testing.assert_allclose(p, seed_form, rtol=1e-12, atol=1e-12 * np.linalg.norm(seed_form))
    lin = null_space(np.vstack([null_space(np.stack([y1, y2, y3])).T, null_space(np.stack([x1, x2])).T]))
    assert lin.shape[1] == 1 and _residual(p, lin[:, 0]) < 1e-12
    assert _residual(p3.point_coordinates(p3.meet(phi, L)), p) < 1e-12  # either order
    assert p3.incident(res.blade, L) and p3.incident(res.blade, phi)


@FEW
@given(SEEDS)
def test_meet_of_two_planes(seed):
    """The seed's item 5 (times -1) and the null space of the two plane rows."""
    x1, x2, x3, y1, y2, y3 = np.random.default_rng(seed).normal(size=(6, 4))
    assume(_well_spread(np.stack([x1, x2, x3, y1])) and _well_spread(np.stack([x1, x2, x3, y2])))
    f1, f2 = p3.join(x1, x2, x3), p3.join(y1, y2, y3)
    res = p3.meet_checked(f1, f2)
    assert res.grade == 2 and not res.degenerate
    c = _line_coords(res.blade)
    b = p3.bracket
    item5 = (
        b(x1, x2, x3, y1) * _bivector(y2, y3)
        + b(x1, x2, x3, y2) * _bivector(y3, y1)
        + b(x1, x2, x3, y3) * _bivector(y1, y2)
    )
    np.testing.assert_allclose(c, -item5, rtol=1e-12, atol=1e-12 * np.linalg.norm(item5))
    ns = null_space(np.stack([p3.plane_coordinates(f1), p3.plane_coordinates(f2)]))
    assert _residual(c, _bivector(ns[:, 0], ns[:, 1])) < 1e-12
    assert np.all(p3.incident(ns.T, res.blade))
    assert p3.incident(res.blade, f1) and p3.incident(res.blade, f2)


@FEW
@given(SEEDS)
def test_meet_of_coplanar_lines_is_2_171(seed):
    """Four points of one plane: the point a x1 + b x2 = c y1 + d y2 (null space) and (2.171)."""
    rng = np.random.default_rng(seed)
    frame = rng.normal(size=(3, 4))
    x1, x2, y1, y2 = rng.normal(size=(4, 3)) @ frame
    z = rng.normal(size=4)
    assume(_well_spread(np.stack([x1, x2, y1, z])) and _well_spread(np.stack([x1, x2, y2, z])))
    assume(_well_spread(np.stack([x1, x2, y1])) and _well_spread(np.stack([y1, y2, x1])))
    A, B = p3.join(x1, x2), p3.join(y1, y2)
    assert p3.coplanar(A, B)
    res = p3.meet_checked(A, B)
    assert res.grade == 1 and not res.degenerate
    p = p3.point_coordinates(res.blade)
    ab = null_space(np.stack([x1, x2, -y1, -y2], axis=1))
    assert ab.shape[1] == 1
    assert _residual(p, ab[0, 0] * x1 + ab[1, 0] * x2) < 1e-12
    b = p3.bracket  # 3-brackets relative to the plane J, as 4-brackets with z off J
    assert _residual(p, b(x1, x2, y1, z) * y2 - b(x1, x2, y2, z) * y1) < 1e-12
    assert p3.incident(res.blade, A) and p3.incident(res.blade, B)


def test_meets_are_batched_and_broadcast(rng):
    x = rng.normal(size=(2, 3, 5, 4))
    L = p3.join(x[0, :, 0], x[0, :, 1])  # (3,)
    phi = p3.join(x[1, 0, 2], x[1, 0, 3], x[1, 0, 4])  # ()
    p = p3.point_coordinates(p3.meet(L, phi))
    assert p.shape == (3, 4)
    for i in range(3):
        one = p3.point_coordinates(p3.meet(p3.join(x[0, i, 0], x[0, i, 1]), phi))
        np.testing.assert_allclose(p[i], one, rtol=1e-13)


# ---------------------------------------------------------------- degenerate inputs


def _h(v, w=1.0):
    return np.append(np.asarray(v, dtype=float), w)


def test_coincident_and_collinear_points_give_a_flagged_zero_join():
    a, b = _h([1.0, 2.0, 3.0]), _h([0.0, 1.0, -1.0])
    res = p3.join_checked(a, 2.5 * a)
    assert res.degenerate and res.grade == 2 and "dependent" in res.reason
    np.testing.assert_array_equal(_line_coords(res.blade), 0.0)
    res = p3.join_checked(a, b, 0.3 * a + 0.7 * b)
    assert res.degenerate and res.grade == 3
    np.testing.assert_array_equal(p3.plane_coordinates(res.blade), 0.0)
    assert not p3.incident(a, res.blade)  # a zero blade is incident with nothing
    good = p3.join_checked(np.stack([a, a]), np.stack([2 * a, b]))
    np.testing.assert_array_equal(good.degenerate, [True, False])


def test_line_in_the_plane_and_line_parallel_to_it():
    """z = 0 plane; a line in it is undetermined (zero), a parallel line meets at its direction."""
    phi = p3.plane([0.0, 0.0, 1.0, 0.0])
    inside = p3.meet_checked(p3.join(_h([1, 2, 0]), _h([-3, 1, 0])), phi)
    assert inside.degenerate and inside.grade == 1 and "lies in the plane" in inside.reason
    np.testing.assert_array_equal(p3.point_coordinates(inside.blade), 0.0)
    par = p3.meet_checked(p3.join(_h([1, 2, 5]), _h([-3, 1, 5])), phi)
    assert not par.degenerate and par.at_infinity
    assert _residual(p3.point_coordinates(par.blade), [-4.0, -1.0, 0.0, 0.0]) < 1e-14


def test_parallel_planes_meet_in_a_line_at_infinity_coincident_planes_in_zero():
    n = np.array([1.0, -2.0, 0.5])
    f1, f2 = p3.plane(np.append(n, -1.0)), p3.plane(np.append(2 * n, 7.0))
    res = p3.meet_checked(f1, f2)
    assert not res.degenerate and res.at_infinity
    d, m = p3.line_plucker(res.blade)
    np.testing.assert_allclose(d, 0.0, atol=1e-14)
    assert _residual(m, n) < 1e-14
    v = np.cross(n, [0.3, 1.0, 0.2])
    assert p3.incident(_h(v, 0.0), res.blade) and not p3.incident(_h(v, 1.0), res.blade)
    same = p3.meet_checked(f1, p3.plane(np.append(-3 * n, 3.0)))
    assert same.degenerate and "coincide" in same.reason
    np.testing.assert_array_equal(_line_coords(same.blade), 0.0)


def test_skew_coincident_and_parallel_lines():
    a = p3.join(_h([0, 0, 0]), _h([1, 0, 0]))
    skew = p3.meet_checked(a, p3.join(_h([0, 0, 1]), _h([0, 1, 1])))
    assert skew.degenerate and "skew" in skew.reason
    np.testing.assert_array_equal(p3.point_coordinates(skew.blade), 0.0)
    same = p3.meet_checked(a, p3.join(_h([2, 0, 0]), _h([5, 0, 0])))
    assert same.degenerate and same.reason == "coincident lines"
    np.testing.assert_array_equal(p3.point_coordinates(same.blade), 0.0)
    par = p3.meet_checked(a, p3.join(_h([0, 3, 0]), _h([2, 3, 0])))
    assert not par.degenerate and par.at_infinity
    assert _residual(p3.point_coordinates(par.blade), [1.0, 0, 0, 0]) < 1e-14


def test_bad_inputs_raise():
    x = np.eye(4)
    with pytest.raises(InputError):
        p3.meet(p3.point(x[0]), p3.join(x[1], x[2], x[3]))
    with pytest.raises(InputError):
        p3.join(x[0], p3.join(x[1], x[2], x[3]), x[1])
    with pytest.raises(InputError):
        p3.bracket(x[0], x[1], x[2])
    with pytest.raises(InputError):
        p3.point(np.ones(3))
    with pytest.raises(InputError):
        p3.join(pga.point(np.zeros(3)), x[0])
    with pytest.raises(InputError):
        p3.line_plucker(p3.point(x[0]) + p3.join(x[1], x[2]))
    with pytest.raises(InputError):
        p3.point(np.array([1.0, np.nan, 0.0, 1.0]))
