"""Camera rotation between two views (Kanatani (1987), Sec. 7), equivalence (Thm 5) and standard position (Sec. 8)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera import (
    Features,
    camera_rotation,
    equivalence,
    estimate_camera_rotation,
    rotation_invariants,
    point_from_vector,
    rotation_features,
    standard_position,
    standard_position_image,
    warp_camera_rotation,
)
from invpose.camera.synthetic import ellipse_region, polygon_region, render
from invpose.errors import DegenerateError

F_PX = 1000.0
SHAPE = (240, 320)
CENTRE = np.array([159.5, 119.5])


def _angle_deg(R1: np.ndarray, R2: np.ndarray) -> float:
    return float(np.degrees(Rotation.from_matrix(R1 @ R2.T).magnitude()))


def _random_polygon(rng: np.random.Generator, centre, radius=32.0, n=7):
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = radius * rng.uniform(0.6, 1.3, n)
    return polygon_region(np.asarray(centre) + np.c_[r * np.cos(t), r * np.sin(t)] + rng.normal(0, 0.01, (n, 2)))


def _random_turn(rng: np.random.Generator) -> np.ndarray:
    """Any roll about the optical axis, a tilt of a few degrees (the region stays in view)."""
    return Rotation.from_rotvec(rng.normal(size=3) * [0.025, 0.025, 1.2]).as_matrix()


def _pair(region, R, shape=SHAPE, supersample=4):
    i1 = render(region, shape, F_PX, supersample=supersample)
    i2 = render(region, shape, F_PX, R, supersample=supersample)
    return i1, i2, rotation_features(i1, F_PX), rotation_features(i2, F_PX)


def test_kanatanis_printed_matrix_is_60_degrees_about_the_printed_axis():
    printed = np.array([[0.573, -0.761, -0.296], [0.567, 0.631, -0.530], [0.591, 0.136, 0.795]])
    axis = np.array([0.384, -0.512, 0.768])
    R = Rotation.from_rotvec(np.radians(60) * axis / np.linalg.norm(axis)).as_matrix()
    assert np.abs(R - printed).max() < 4e-3  # printed to 3 digits, axis to 3 digits


def test_kanatanis_example_rotation_is_recovered():
    axis = np.array([0.384, -0.512, 0.768])
    axis /= np.linalg.norm(axis)
    R = Rotation.from_rotvec(np.radians(60) * axis).as_matrix()
    n = 1600  # the region near the axis is 40 degrees off the optical axis in both views
    c = (n - 1) / 2 + F_PX * axis[:2] / axis[2]
    rng = np.random.default_rng(60)
    region = _random_polygon(rng, c, radius=40.0)
    _, _, fa, fb = _pair(region, R, shape=(n, n))
    assert fa.support >= 2000 and fb.support >= 2000
    est = estimate_camera_rotation(fa, fb)
    assert not est.degenerate and est.case == "distinct"
    assert _angle_deg(est.rotation, R) <= 0.1
    assert equivalence(fa, fb).equivalent
    np.testing.assert_allclose(rotation_invariants(fb), rotation_invariants(fa), rtol=3e-3)


@pytest.mark.parametrize("seed", [1, 2, 3, 4])
def test_random_rotations_on_masks(seed):
    rng = np.random.default_rng(seed)
    region = _random_polygon(rng, CENTRE + rng.normal(0, 15, 2))
    R = _random_turn(rng)
    _, _, fa, fb = _pair(region, R)
    assert min(fa.support, fb.support) >= 2000
    est = estimate_camera_rotation(fa, fb)
    assert not est.degenerate, est.reason
    assert _angle_deg(est.rotation, R) <= 0.1
    assert _angle_deg(camera_rotation(fa, fb), R) <= 0.1
    eq = equivalence(fa, fb)
    assert eq.equivalent and eq.score < eq.threshold / 3
    np.testing.assert_allclose(rotation_invariants(fb), rotation_invariants(fa), rtol=3e-3)


@pytest.fixture(scope="module")
def astronaut_gray() -> np.ndarray:
    skdata = pytest.importorskip("skimage.data")
    rgb = skdata.astronaut().astype(float)
    return rgb @ [0.2125, 0.7154, 0.0721]


@pytest.mark.parametrize("seed", [11, 12])
def test_random_rotations_on_a_textured_gray_region(seed, astronaut_gray):
    rng = np.random.default_rng(seed)
    region = _random_polygon(rng, CENTRE, radius=34.0).with_texture(astronaut_gray, (-100.0, -20.0))
    R = _random_turn(rng)
    ia, ib, fa, fb = _pair(region, R)
    assert ia.max() > 100 and np.std(ia[ia > 0]) > 20  # really textured
    est = estimate_camera_rotation(fa, fb)
    assert not est.degenerate
    assert _angle_deg(est.rotation, R) <= 0.1
    assert equivalence(fa, fb).equivalent


def test_disc_at_the_image_centre_is_degenerate():
    region = ellipse_region(tuple(CENTRE + 0.013), (27.0, 27.0))
    R = Rotation.from_rotvec([0.0, 0.0, 0.7]).as_matrix()
    _, _, fa, fb = _pair(region, R)
    est = estimate_camera_rotation(fa, fb)
    assert est.degenerate and "undetermined" in est.reason
    assert est.case in ("two-equal-higher", "undetermined")
    # what is determined is still right: the mean direction maps onto the other
    abar_a, abar_b = fa.a / np.linalg.norm(fa.a), fb.a / np.linalg.norm(fb.a)
    assert np.degrees(np.arccos(min(1.0, (est.rotation.T @ abar_a) @ abar_b))) < 0.01
    with pytest.raises(DegenerateError):
        camera_rotation(fa, fb, strict=True)


def test_symmetric_ellipse_reports_the_half_turn_ambiguity():
    region = ellipse_region((160.2, 118.7), (40.0, 22.0), 0.3)
    R = Rotation.from_rotvec([0.01, -0.02, 0.4]).as_matrix()
    ia, ib, fa, fb = _pair(region, R)
    est = estimate_camera_rotation(fa, fb, images=(ia, ib))
    assert est.case == "distinct" and est.margin < 3.0
    assert est.overlap is not None and est.overlap[0] >= max(est.overlap[1:])
    errs = [_angle_deg(c, R) for c in est.candidates]
    assert min(errs) <= 0.1  # the truth is among the candidates
    if est.degenerate:
        assert "overlap" in est.reason
    else:
        assert _angle_deg(est.rotation, R) <= 0.1


def _isotropic_polygon(rng, centre, radius=34.0, n=7):
    """A random polygon made isotropic (equal second moments) by an affine map: not symmetric."""
    v = _random_polygon(rng, (0.0, 0.0), radius, n).params
    mask = render(polygon_region(v + CENTRE), SHAPE, F_PX, supersample=8)
    yy, xx = np.nonzero(mask)
    w = mask[yy, xx]
    X = np.c_[xx, yy] - np.average(np.c_[xx, yy], axis=0, weights=w)
    cov = (X * w[:, None]).T @ X / w.sum()
    ev, E = np.linalg.eigh(cov)
    whiten = E @ np.diag(np.sqrt(ev.mean() / ev)) @ E.T
    c0 = np.average(np.c_[xx, yy], axis=0, weights=w)
    return polygon_region(centre + (v + CENTRE - c0) @ whiten.T)


def test_equal_eigenvalues_asymmetric_region_is_resolved():
    """B has two equal eigenvalues (to the noise) and a lies near the single axis: Kanatani's
    construction, then the weight-3 features fix the angle about that axis."""
    rng = np.random.default_rng(5)
    region = _isotropic_polygon(rng, CENTRE)
    R = Rotation.from_rotvec([0.02, 0.01, -0.9]).as_matrix()
    _, _, fa, fb = _pair(region, R)
    est = estimate_camera_rotation(fa, fb)
    assert est.case in ("two-equal", "two-equal-higher") and not est.degenerate, est
    assert _angle_deg(est.rotation, R) <= 0.1


def test_threefold_symmetric_region_is_degenerate():
    """An equilateral triangle: three rotations about its axis fit (120 degrees apart)."""
    t = np.radians([90, 210, 330]) + 0.1
    region = polygon_region(CENTRE + 0.017 + 40 * np.c_[np.cos(t), np.sin(t)])
    R = Rotation.from_rotvec([0.02, 0.01, -0.9]).as_matrix()
    _, _, fa, fb = _pair(region, R)
    est = estimate_camera_rotation(fa, fb)
    assert est.case == "two-equal-higher" and est.degenerate
    assert min(_angle_deg(c, R) for c in est.candidates[:3]) < 1.0  # the truth is one of the minima


def _features(C, a, B, T, f=1.0) -> Features:
    # mass, perimeter and support of a large region: negligible discretization noise
    return Features(float(C), np.asarray(a), np.asarray(B), np.asarray(T), f, (0.0, 0.0), (1, 1), 1e8, 4e4, 1e8)


def _sym3(rng):
    t = rng.normal(size=(3, 3, 3))
    perms = [(0, 1, 2), (0, 2, 1), (1, 0, 2), (1, 2, 0), (2, 0, 1), (2, 1, 0)]
    return sum(np.transpose(t, p) for p in perms) / 6


def test_exact_features_give_the_exact_rotation_in_every_case():
    rng = np.random.default_rng(7)
    Q = Rotation.random(random_state=8).as_matrix()
    R = Rotation.random(random_state=9).as_matrix()
    for sig, case in [((0.1, 0.2, 1.0), "distinct"), ((0.15, 0.15, 1.0), "two-equal")]:
        B = Q @ np.diag(sig) @ Q.T
        a = Q @ [0.1, 0.05, 0.9]  # not parallel to the single axis Q[:, 2]
        fa = _features(1.3, a, B, _sym3(rng))
        est = estimate_camera_rotation(fa, fa.transformed(R), parallel_tol=1e-6)
        assert est.case == case and not est.degenerate
        np.testing.assert_allclose(est.rotation, R, atol=1e-10)
        assert est.residual < 1e-10


def test_different_regions_are_rejected():
    rng = np.random.default_rng(21)
    base = _random_polygon(rng, CENTRE)
    verts = base.params
    stretched = polygon_region(CENTRE + (verts - CENTRE) * [1.06, 1 / 1.06])  # same area, other shape
    other = ellipse_region(tuple(CENTRE), (36.0, 26.0), 0.4)
    R = _random_turn(rng)
    fa = rotation_features(render(base, SHAPE, F_PX), F_PX)
    for reg in (stretched, other):
        fb = rotation_features(render(reg, SHAPE, F_PX, R), F_PX)
        eq = equivalence(fa, fb)
        assert not eq.equivalent and eq.score > eq.threshold
    fb = rotation_features(render(base, SHAPE, F_PX, R), F_PX)
    assert equivalence(fa, fb).equivalent
    assert not equivalence(fa, fb, threshold=1e-6).equivalent  # the threshold is used


def test_standard_position_diagonalizes_B():
    rng = np.random.default_rng(31)
    img = render(_random_polygon(rng, CENTRE + [30, -20]), SHAPE, F_PX)
    ft = rotation_features(img, F_PX)
    sp = standard_position(ft)
    R = sp.rotation
    assert np.linalg.det(R) == pytest.approx(1.0)
    D = R.T @ ft.B @ R
    assert np.abs(D - np.diag(np.diag(D))).max() < 1e-12 * np.abs(D).max()
    assert D[2, 2] == D.max() and D[0, 0] >= D[1, 1]
    assert (R.T @ ft.a)[2] > 0 and not sp.degenerate
    # the warped image is in the standard position, up to discretization
    warped, sp2 = standard_position_image(img, F_PX)
    fw = rotation_features(warped, F_PX)
    g = point_from_vector(np.linalg.eigh(fw.B)[1][:, 2], F_PX)
    assert np.abs(g).max() < 0.5  # invariant centre of inertia at the principal point (pixels)
    ev = np.linalg.eigh(fw.B)[1]
    assert abs(abs(ev[0, 1]) - 1) < 1e-3  # the major invariant axis along x
    np.testing.assert_allclose(rotation_invariants(fw), rotation_invariants(ft), rtol=3e-3)


def test_camera_rotation_warp_matches_a_rendered_view():
    rng = np.random.default_rng(41)
    region = _random_polygon(rng, CENTRE)
    R = _random_turn(rng)
    ia, ib, _, _ = _pair(region, R)
    warped = warp_camera_rotation(ia, R, F_PX)
    # equal up to interpolation at the anti-aliased boundary
    assert np.abs(warped - ib).sum() / ib.sum() < 0.05
    assert np.abs(warped - ia).sum() / ib.sum() > 0.5
