"""Kanatani's features (Kanatani (1987), eqs. 5.12, 6.3, 6.5, 6.7, C.22) and their camera-rotation laws."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera import harmonic_part, rotation_invariants, rotate_tensor, rotation_features
from invpose.camera.synthetic import polygon_region, render
from invpose.errors import InputError

F_PX = 1000.0
SHAPE = (240, 320)
POLY = polygon_region([[130, 90], [200, 100], [190, 150], [160, 130], [140, 160]])


def _literal_features(img: np.ndarray, f: float, sub: int = 1):
    """Eqs. (6.3), (6.5), (6.7) as printed, by a sub x sub midpoint rule per pixel (independent code)."""
    H, W = img.shape
    cx, cy = (W - 1) / 2, (H - 1) / 2
    off = (np.arange(sub) + 0.5) / sub - 0.5
    C = 0.0
    a = np.zeros(3)
    B = np.zeros((3, 3))
    for dy in off:
        for dx in off:
            x = np.arange(W)[None, :] - cx + dx
            y = np.arange(H)[:, None] - cy + dy
            q = x * x + y * y + f * f
            w = img / sub**2
            C += f**3 * np.sum(w / q**1.5)
            a += [np.sum(w * x / q**2), np.sum(w * y / q**2), f * np.sum(w / q**2)]
            comps = [x + 0 * y, y + 0 * x, f + 0 * x * y]
            for i in range(3):
                for j in range(3):
                    B[i, j] += np.sum(w * comps[i] * comps[j] / q**2.5)
    return C, a, B


def test_features_match_the_printed_integrals():
    rng = np.random.default_rng(5)
    img = rng.random((60, 90))
    img[:10] = 0
    for f, pp in [(80.0, None), (500.0, (10.0, 70.0))]:
        ft = rotation_features(img, f, pp)
        if pp is None:
            C, a, B = _literal_features(img, f, sub=6)
            # midpoint rule vs. exact pixel-area integration: O(1/(24 sub^2 f^2)) relative
            assert abs(ft.C - C) / C < 1e-5
            assert np.abs(ft.a - a).max() / np.abs(a).max() < 1e-5
            assert np.abs(ft.B - B).max() / np.abs(B).max() < 1e-5
        assert ft.principal_point == ((89 / 2, 59 / 2) if pp is None else pp)


def test_pixel_area_quadrature_is_exact_for_the_box_model():
    """A refined midpoint rule converges to the computed value (error ~ 1/sub^2)."""
    img = np.zeros((30, 40))
    img[5:20, 8:35] = 1.0
    img[12, 3] = 0.4
    f = 25.0  # wide angle: strong weights
    ft = rotation_features(img, f)
    errs = []
    for sub in (4, 8, 16):
        C, a, B = _literal_features(img, f, sub)
        errs.append(abs(C - ft.C) / ft.C)
    assert errs[2] < 2e-5
    assert errs[0] / errs[2] > 12  # second-order convergence to our value


def test_identities_trace_and_contraction():
    rng = np.random.default_rng(1)
    ft = rotation_features(rng.random((50, 70)), 120.0)
    assert np.trace(ft.B) * ft.focal**3 == pytest.approx(ft.C, rel=1e-12)  # Tr B = C / f^3
    np.testing.assert_allclose(np.einsum("iik->k", ft.T), ft.a, rtol=1e-12)  # n . n = 1
    np.testing.assert_allclose(ft.B, ft.B.T, rtol=0, atol=1e-15 * np.abs(ft.B).max())
    assert np.all(np.linalg.eigvalsh(ft.B) > 0)  # positive definite (Sec. 6)
    h = ft.harmonic(3)
    assert np.abs(np.einsum("iik->k", h)).max() < 1e-12 * np.abs(ft.T).max()  # traceless: weight 3


def test_invariant_measure_is_annihilated_by_the_adjoint_generators():
    """(D.7): D_i^* rho = 0 with the generators (5.6) and rho = r^-3 (5.12)."""
    f = 3.0
    x, y = np.meshgrid(np.linspace(-5, 5, 11), np.linspace(-4, 4, 9))
    q = x * x + y * y + f * f
    rho, rx, ry = q**-1.5, -3 * x * q**-2.5, -3 * y * q**-2.5
    d1 = 3 * y / f * rho + x * y / f * rx + (f + y * y / f) * ry
    d2 = -3 * x / f * rho - (f + x * x / f) * rx - x * y / f * ry
    d3 = y * rx - x * ry
    for d in (d1, d2, d3):
        assert np.abs(d).max() < 1e-15


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_transformation_laws_under_a_camera_rotation(seed):
    """C' = C, a' = R^T a, B' = R^T B R, T' = T R..R for two renderings of one analytic region."""
    rng = np.random.default_rng(seed)
    R = Rotation.from_rotvec(rng.normal(size=3) * [0.03, 0.03, 1.0]).as_matrix()
    f1 = rotation_features(render(POLY, SHAPE, F_PX, supersample=8), F_PX)
    f2 = rotation_features(render(POLY, SHAPE, F_PX, R, supersample=8), F_PX)
    pred = f1.transformed(R)
    tol = 1e-3  # pixelization of ~3000 px anti-aliased at 8x8
    assert f2.C == pytest.approx(f1.C, rel=tol)
    for got, want in [(f2.a, pred.a), (f2.B, pred.B), (f2.T, pred.T)]:
        assert np.abs(got - want).max() <= tol * np.abs(want).max()
    # and not trivially: ignoring the rotation predicts far worse
    for got, before, want in [(f2.a, f1.a, pred.a), (f2.T, f1.T, pred.T)]:
        assert np.abs(got - before).max() > 10 * np.abs(got - want).max()


def test_exact_equivariance_of_the_tensor_algebra():
    rng = np.random.default_rng(3)
    ft = rotation_features(rng.random((20, 30)), 40.0)
    R = Rotation.random(random_state=4).as_matrix()
    moved = ft.transformed(R)
    np.testing.assert_allclose(rotation_invariants(moved), rotation_invariants(ft), rtol=1e-12)
    np.testing.assert_allclose(harmonic_part(moved.T), rotate_tensor(harmonic_part(ft.T), R), atol=1e-14)
    np.testing.assert_allclose(moved.B, R.T @ ft.B @ R, atol=1e-16)


def test_kanatani_invariants_are_the_seven_of_7_4():
    rng = np.random.default_rng(8)
    ft = rotation_features(rng.random((10, 12)), 5.0)
    a, B = ft.a, ft.B
    want = [ft.C, a @ a, np.trace(B), np.trace(B @ B), np.trace(B @ B @ B), a @ B @ a, a @ B @ B @ a]
    np.testing.assert_allclose(rotation_invariants(ft), want, rtol=1e-14)


def test_higher_orders_on_request():
    rng = np.random.default_rng(2)
    ft = rotation_features(rng.random((15, 15)), 30.0, order=4)
    assert ft.tensor(4).shape == (3, 3, 3, 3)
    np.testing.assert_allclose(np.einsum("iikl->kl", ft.tensor(4)), ft.B, rtol=1e-12)
    with pytest.raises(InputError):
        rotation_features(rng.random((15, 15)), 30.0).tensor(4)


@pytest.mark.parametrize(
    "bad, focal",
    [
        (np.zeros((5, 5)), 10.0),
        (np.full((5, 5), np.nan), 10.0),
        (-np.ones((5, 5)), 10.0),
        (np.ones((5, 5, 3)), 10.0),
        (np.ones((5, 5)), 0.0),
        (np.ones((5, 5)), -3.0),
    ],
)
def test_bad_input_is_an_input_error(bad, focal):
    with pytest.raises(InputError):
        rotation_features(bad, focal)


def test_bool_mask_and_perimeter():
    m = np.zeros((20, 20), bool)
    m[5:15, 4:10] = True
    ft = rotation_features(m, 100.0)
    assert ft.support == 60 and ft.boundary == 2 * (10 + 6)
    assert ft.mass == 60
