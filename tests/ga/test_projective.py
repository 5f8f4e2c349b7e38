"""Projective plane geometry (Rosenhahn (1999), Sec. 2.6) against plain numpy linear algebra, real and complex."""

from __future__ import annotations

import numpy as np
import pytest

from invpose.errors import InputError
from invpose.ga import projective as pg

# the five points of the absolute conic, Rosenhahn (1999), eq. (4.58), without their (zero) fourth coordinate
ABSOLUTE = np.array([[1, 1j, 0], [1j, 1, 0], [1j, 0, 1], [1, 0, 1j], [0, 1j, 1]])


def _vectors(rng, shape, complex_):
    v = rng.normal(size=shape + (3,))
    if complex_:
        v = v + 1j * rng.normal(size=shape + (3,))
    return v


def _proportional(u, v, tol=1e-10):
    """u ~ v along the last axis: |u x v| small relative to |u| |v| (complex-safe via rank)."""
    u, v = np.asarray(u), np.asarray(v)
    m = np.stack([u, v], axis=-2)
    s = np.linalg.svd(m, compute_uv=False)
    return np.all(s[..., 1] <= tol * s[..., 0])


def _random_homography(rng, complex_=False):
    t = rng.normal(size=(3, 3)) + np.eye(3) * 2
    if complex_:
        t = t + 1j * rng.normal(size=(3, 3))
    return t


@pytest.mark.parametrize("complex_", [False, True])
def test_bracket_is_determinant(rng, complex_):
    a, b, c = (_vectors(rng, (7, 2), complex_) for _ in range(3))
    det = np.linalg.det(np.stack([a, b, c], axis=-1))
    np.testing.assert_allclose(pg.bracket(a, b, c), det, rtol=1e-12, atol=1e-12)
    # antisymmetry and multilinearity
    np.testing.assert_allclose(pg.bracket(b, a, c), -det, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(pg.bracket(2.5 * a, b, c), 2.5 * det, rtol=1e-12, atol=1e-12)


def test_bracket_under_linear_map_scales_by_det(rng):
    """|T [P1 P2 P3]| = |T| |[P1 P2 P3]| (the step (2.112)-(2.113) of Lemma 2.5)."""
    t = _random_homography(rng)
    a, b, c = (_vectors(rng, (5,), False) for _ in range(3))
    lhs = pg.bracket(a @ t.T, b @ t.T, c @ t.T)
    np.testing.assert_allclose(lhs, np.linalg.det(t) * pg.bracket(a, b, c), rtol=1e-11)


@pytest.mark.parametrize("complex_", [False, True])
def test_join_meet_incidence(rng, complex_):
    p, q, r, s = (_vectors(rng, (10,), complex_) for _ in range(4))
    l = pg.join(p, q)
    assert np.all(pg.incident(p, l)) and np.all(pg.incident(q, l))
    assert not np.any(pg.incident(r, l, tol=1e-6))
    m = pg.join(r, s)
    x = pg.meet(l, m)
    assert np.all(pg.incident(x, l)) and np.all(pg.incident(x, m))
    # (2.147): the bracket form of the meet is the same point
    y = pg.meet_of_joins(p, q, r, s)
    np.testing.assert_allclose(y, -x, rtol=1e-10, atol=1e-10)


def test_meet_of_parallel_lines_is_at_infinity():
    l = np.array([1.0, 2.0, 3.0])
    m = np.array([2.0, 4.0, -1.0])
    x = pg.meet(l, m)
    assert abs(x[2]) < 1e-12 and np.linalg.norm(x[:2]) > 1
    assert np.isinf(pg.dehomogenize(x)).any()


def test_collinear_and_concurrent(rng):
    a, b = rng.normal(size=(2, 3))
    c = 0.3 * a - 1.7 * b
    assert pg.collinear(a, b, c)
    assert not pg.collinear(a, b, c + rng.normal(size=3) * 1e-3)
    assert pg.concurrent(a, b, c)  # same test on line coordinates


@pytest.mark.parametrize("complex_", [False, True])
def test_cross_ratio_invariant_under_homography(rng, complex_):
    """Lemma 2.5, (2.117)-(2.120): Cr is projectively invariant and scale-free."""
    p0, d = _vectors(rng, (2, 6), complex_)
    s = rng.normal(size=(4, 6))
    pts = [p0 + s[i][:, None] * d for i in range(4)]
    expected = (s[2] - s[0]) * (s[3] - s[1]) / ((s[2] - s[1]) * (s[3] - s[0]))
    np.testing.assert_allclose(pg.cross_ratio(*pts), expected, rtol=1e-9)
    t = _random_homography(rng, complex_)
    moved = [(p @ t.T) * (1.0 + rng.uniform(size=(6, 1))) for p in pts]  # re-scaled, too
    np.testing.assert_allclose(pg.cross_ratio(*moved), expected, rtol=1e-9)


def test_cross_ratio_on_the_projective_line(rng):
    """(2.106)-(2.119) with two homogeneous coordinates: D(ij) are 2x2 determinants."""
    x = rng.normal(size=4)
    lam = rng.uniform(0.5, 2, size=4)
    pts = [lam[i] * np.array([x[i], 1.0]) for i in range(4)]
    expected = (x[2] - x[0]) * (x[3] - x[1]) / ((x[2] - x[1]) * (x[3] - x[0]))
    np.testing.assert_allclose(pg.cross_ratio(*pts), expected, rtol=1e-12)
    t = rng.normal(size=(2, 2))
    np.testing.assert_allclose(pg.cross_ratio(*(t @ p for p in pts)), expected, rtol=1e-10)


def test_cross_ratio_of_pencil_matches_sines_and_transversal(rng):
    centre = np.array([0.3, -0.2, 1.0])
    ang = np.sort(rng.uniform(0, np.pi, size=4))
    dirs = np.stack([np.cos(ang), np.sin(ang), np.zeros(4)], axis=-1)
    lines = [pg.join(centre, centre + d) for d in dirs]
    sines = np.sin(ang[2] - ang[0]) * np.sin(ang[3] - ang[1]) / (np.sin(ang[2] - ang[1]) * np.sin(ang[3] - ang[0]))
    np.testing.assert_allclose(pg.cross_ratio_pencil(*lines), sines, rtol=1e-10)
    transversal = pg.join(np.array([-5.0, 3.0, 1.0]), np.array([4.0, 2.5, 1.0]))
    cuts = [pg.meet(l, transversal) for l in lines]
    np.testing.assert_allclose(pg.cross_ratio(*cuts), sines, rtol=1e-9)


def test_point_from_cross_ratio_round_trip(rng):
    x1, x2, x3, tau = rng.normal(size=(4, 20))
    x = pg.point_from_cross_ratio(x1, x2, x3, tau)
    cr = (x3 - x1) * (x - x2) / ((x3 - x2) * (x - x1))
    np.testing.assert_allclose(cr, tau, rtol=1e-8, atol=1e-10)


def test_homography_from_four_cartesian_points_matches_opencv(rng):
    cv2 = pytest.importorskip("cv2")
    src = rng.uniform(-1, 1, size=(4, 2)) + np.array([[0, 0], [3, 0], [3, 3], [0, 3]])
    t_true = np.array([[1.1, 0.2, 0.3], [-0.1, 0.9, 0.5], [0.05, -0.02, 1.0]])
    dst = pg.apply_homography(t_true, src)
    h = pg.homography_from_four_points(src, dst)
    assert not h.degenerate and h.reason == ""
    np.testing.assert_allclose(h.matrix, t_true, rtol=1e-10, atol=1e-12)
    # OpenCV takes float32 points: agreement to float32 precision
    ref = cv2.getPerspectiveTransform(src.astype(np.float32), dst.astype(np.float32))
    h32 = pg.homography_from_four_points(src.astype(np.float32), dst.astype(np.float32))
    np.testing.assert_allclose(h32.matrix, ref, rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("complex_", [False, True])
def test_homography_from_four_homogeneous_points_batched(rng, complex_):
    t_true = np.stack([_random_homography(rng, complex_) for _ in range(5)])
    src = _vectors(rng, (5, 4), complex_)
    dst = np.einsum("bij,bkj->bki", t_true, src) * rng.uniform(0.5, 2, size=(5, 4, 1))
    h = pg.homography_from_four_points(src, dst)
    assert not h.degenerate.any()
    for k in range(5):
        assert _proportional(h.matrix[k].ravel(), t_true[k].ravel(), tol=1e-9)


def test_homography_degenerate_when_three_points_collinear(rng):
    src = np.array([[0.0, 0], [1, 1], [2, 2], [0, 1]])
    dst = rng.normal(size=(4, 2))
    h = pg.homography_from_four_points(src, dst)
    assert h.degenerate and "collinear" in h.reason and np.isnan(h.matrix).all()


def test_homography_rejects_bad_shapes():
    with pytest.raises(InputError):
        pg.homography_from_four_points(np.zeros((3, 2)), np.zeros((3, 2)))
    with pytest.raises(InputError):
        pg.bracket(np.zeros(4), np.zeros(4), np.zeros(4))


@pytest.mark.parametrize("complex_", [False, True])
def test_conic_through_five_points_matches_null_space(rng, complex_):
    pts = _vectors(rng, (8, 5), complex_)
    c = pg.conic_through_five_points(pts)
    np.testing.assert_allclose(c, np.swapaxes(c, -1, -2), atol=1e-15)
    vals = np.einsum("bki,bij,bkj->bk", pts, c, pts)
    assert np.abs(vals).max() < 1e-12
    ref = pg.conic_through_five_points_lstsq(pts)
    for k in range(8):
        assert _proportional(c[k].ravel(), ref[k].ravel(), tol=1e-9)
    assert np.all(pg.on_conic(c[:, None], pts))


def test_absolute_conic_from_its_five_points():
    """The points (4.58) satisfy x^T x = 0: the conic through them is the identity (up to scale)."""
    c = pg.conic_through_five_points(ABSOLUTE)
    assert _proportional(c.ravel(), np.eye(3).ravel(), tol=1e-12)
    a, b, a2, b2, c2 = ABSOLUTE
    inv = pg.bracket(a2, b2, c2) * pg.bracket(a, b, c2) / (pg.bracket(a, b2, c2) * pg.bracket(a2, b, c2))
    np.testing.assert_allclose(inv, 2.0, atol=1e-14)  # "Inv = 2", 003 after (4.58)/(4.67)


def test_conic_transforms_contragrediently(rng):
    """x' = T x on the conic C  <=>  x' on T^-T C T^-1."""
    pts = _vectors(rng, (5,), False)
    t = _random_homography(rng)
    c = pg.conic_through_five_points(pts)
    c2 = pg.conic_through_five_points(pts @ t.T)
    ti = np.linalg.inv(t)
    assert _proportional(c2.ravel(), (ti.T @ c @ ti).ravel(), tol=1e-9)


@pytest.mark.parametrize("complex_", [False, True])
def test_six_point_condition(rng, complex_):
    """(2.168)/(4.56): zero iff the sixth point is on the conic; (4.57) divides it through."""
    five = _vectors(rng, (5,), complex_)
    a, b, a2, b2, c2 = five
    conic = pg.conic_through_five_points(five)
    # a sixth point on the conic: intersect the conic with a line through a
    d = _vectors(rng, (), complex_)
    qa, qd = a @ conic @ d, d @ conic @ d  # (a + s d)^T C (a + s d) = 2 s qa + s^2 qd, a on C
    on = a - 2 * qa / qd * d
    off = _vectors(rng, (), complex_)
    cond = pg.conic_six_point_condition
    scale = np.prod([np.linalg.norm(v) for v in five]) ** 2
    assert abs(cond(a, b, a2, b2, c2, on)) < 1e-10 * scale * np.linalg.norm(on) ** 2
    assert abs(cond(a, b, a2, b2, c2, off)) > 1e-4 * scale * np.linalg.norm(off) ** 2
    # the condition is the quadratic form of the conic matrix, up to one factor for all c
    cs = _vectors(rng, (6,), complex_)
    ratio = cond(a, b, a2, b2, c2, cs) / np.einsum("ki,ij,kj->k", cs, conic, cs)
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-9)
    # (4.57): [abc][a'b'c] - Inv [ab'c][a'bc] = 0
    br = pg.bracket
    inv = br(a2, b2, c2) * br(a, b, c2) / (br(a, b2, c2) * br(a2, b, c2))
    v = br(a, b, on) * br(a2, b2, on) - inv * br(a, b2, on) * br(a2, b, on)
    assert abs(v) < 1e-9 * np.linalg.norm(on) ** 2 * np.prod([np.linalg.norm(x) for x in (a, b, a2, b2)])


def _points_on_random_conic(rng, n, complex_):
    """n points on an ellipse moved by a random homography (any non-degenerate conic)."""
    t = rng.uniform(0, 2 * np.pi, size=n)
    circle = np.stack([np.cos(t), np.sin(t), np.ones(n)], axis=-1)
    if complex_:  # complex points on the circle x^2 + y^2 = z^2
        z = rng.normal(size=n) + 1j * rng.normal(size=n)
        circle = np.stack([np.cos(z), np.sin(z), np.ones(n)], axis=-1)
    return circle @ _random_homography(rng, complex_).T


@pytest.mark.parametrize("complex_", [False, True])
def test_pascal_theorem(rng, complex_):
    """(2.169)/(4.106): six points on a conic <=> the three meets of opposite sides are collinear."""
    for _ in range(5):
        six = _points_on_random_conic(rng, 6, complex_)
        assert pg.pascal_collinear(six)
        line = pg.pascal_line(six)
        al = pg.pascal_points(six)
        assert np.all(np.abs(al @ line) < 1e-9)
        moved = six.copy()
        moved[4] = moved[4] + 0.05 * np.linalg.norm(moved[4]) * _vectors(rng, (), complex_)
        assert not pg.pascal_collinear(moved)


def test_pascal_bracket_is_the_seed_expression_and_the_conic_condition(rng):
    """The hexagon (a, c', c, b', b, a') gives (4.106) literally, and it is a quadratic form in c
    proportional to the six-point condition (2.168)."""
    a, b, a2, b2, c2 = rng.normal(size=(5, 3))
    cs = rng.normal(size=(6, 3))
    j, m = pg.join, pg.meet
    seed = [
        pg.bracket(m(j(a2, b), j(c2, c)), m(j(b2, c), j(a2, a)), m(j(a, c2), j(b2, b))) for c in cs
    ]
    hexa = np.stack([np.stack([a, c2, c, b2, b, a2]) for c in cs])
    ours = pg.pascal_bracket(hexa)
    np.testing.assert_allclose(np.abs(ours), np.abs(seed), rtol=1e-10)
    ratio = ours / pg.conic_six_point_condition(a, b, a2, b2, c2, cs)
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-9)
