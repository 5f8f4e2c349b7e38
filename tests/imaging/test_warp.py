"""Warps with nearest and bilinear interpolation (002), pixel-area boundary rule, and OpenCV."""

from __future__ import annotations

import numpy as np
import pytest

from invpose.errors import InputError
from invpose.imaging.warp import sample, warp_affine, warp_projective


def _bilinear_002(img, x, y):
    """002's formula x_a + eps (x_b - x_a) + eta (x_c - x_a) + eps eta (x_a - x_b - x_c + x_d)."""
    H, W = img.shape
    xc, yc = np.clip(x, 0, W - 1), np.clip(y, 0, H - 1)
    j, i = np.minimum(np.floor(xc).astype(int), W - 2), np.minimum(np.floor(yc).astype(int), H - 2)
    eps, eta = xc - j, yc - i
    xa, xb, xcc, xd = img[i, j], img[i, j + 1], img[i + 1, j], img[i + 1, j + 1]
    return xa + eps * (xb - xa) + eta * (xcc - xa) + eps * eta * (xa - xb - xcc + xd)


def test_bilinear_is_the_002_formula_without_rounding():
    rng = np.random.default_rng(0)
    img = rng.random((20, 30))
    x, y = rng.uniform(-0.5, 29.5, 500), rng.uniform(-0.5, 19.5, 500)
    got, valid = sample(img, x, y)
    assert valid.all()
    np.testing.assert_allclose(got, _bilinear_002(img, x, y), rtol=0, atol=1e-14)
    # a 1/1000-pixel shift is visible (no 1/32 quantization)
    g2, _ = sample(img, x + 1e-3, y)
    assert np.abs(g2 - got).max() > 1e-5


def test_nearest_takes_the_pixel_whose_square_contains_the_sample():
    img = np.arange(12.0).reshape(3, 4)
    x = np.array([0.49, 0.5, 1.5, -0.5, 3.5, 2.2])
    y = np.array([0.0, 0.0, 1.49, 2.5, 0.0, 1.51])
    got, valid = sample(img, x, y, interp="nearest")
    assert valid.all()
    np.testing.assert_array_equal(got, [0, 1, 6, 8, 3, 10])


def test_boundary_rule_fill_outside_the_pixel_area():
    img = np.ones((4, 5))
    x = np.array([-0.5, -0.51, 4.5, 4.51, 2.0, np.nan])
    y = np.array([1.0, 1.0, 3.5, 1.0, -0.6, 1.0])
    for interp in ("nearest", "bilinear"):
        got, valid = sample(img, x, y, interp=interp, fill=-7.0)
        np.testing.assert_array_equal(valid, [True, False, True, False, False, False])
        np.testing.assert_array_equal(got, [1, -7, 1, -7, -7, -7])  # the half-pixel ring replicates the edge


def test_identity_and_integer_shift_are_exact():
    rng = np.random.default_rng(1)
    img = rng.random((15, 17, 3))
    for interp in ("nearest", "bilinear"):
        np.testing.assert_array_equal(warp_projective(img, np.eye(3), interp=interp), img)
        out = warp_affine(img[..., 0], np.eye(2), [2.0, -1.0], interp=interp, fill=np.nan)
        np.testing.assert_array_equal(out[:-1, 2:], img[1:, :-2, 0])
        assert np.isnan(out[:, :2]).all() and np.isnan(out[-1]).all()


def test_affine_warp_equals_the_projective_one_and_inverts():
    yy, xx = np.mgrid[0:40, 0:50]
    img = np.sin(xx / 6.0) * np.cos(yy / 7.0)  # smooth: bilinear error small
    A = np.array([[0.95, 0.1], [-0.08, 1.02]])
    t = np.array([1.5, -2.25])
    Hm = np.eye(3)
    Hm[:2, :2], Hm[:2, 2] = A, t
    a = warp_affine(img, A, t)
    np.testing.assert_array_equal(a, warp_projective(img, Hm))
    back, valid = warp_affine(a, np.linalg.inv(A), -np.linalg.inv(A) @ t, return_mask=True)
    inner = valid & (xx > 8) & (xx < 41) & (yy > 8) & (yy < 31)  # both passes inside the image
    # each bilinear pass errs by <= (|f_xx| + |f_yy|) / 8 = (1/36 + 1/49) / 8 = 0.006
    assert np.abs(back - img)[inner].max() < 0.015


def test_points_behind_the_camera_get_the_fill():
    img = np.ones((10, 10))
    Hm = np.array([[1.0, 0, 0], [0, 1.0, 0], [-0.2, 0, 1.0]])  # the horizon crosses the image
    out, valid = warp_projective(img, Hm, fill=-1.0, return_mask=True)
    Hinv = np.linalg.inv(Hm)
    w = Hinv[2, 0] * np.arange(10)[None, :] + Hinv[2, 2]
    assert not valid[:, (w <= 0)[0]].any()
    assert (out[~valid] == -1).all()


def test_opencv_bilinear_differs_by_its_1_32_pixel_rounding():
    cv2 = pytest.importorskip("cv2")
    rng = np.random.default_rng(3)
    img = rng.random((60, 80))
    Hm = np.array([[1.01, 0.02, 3.3], [-0.01, 0.99, -2.1], [1e-4, -2e-4, 1.0]])
    ours, valid = warp_projective(img, Hm, return_mask=True)
    theirs = cv2.warpPerspective(img, Hm, (80, 60), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    diff = np.abs(ours - theirs)[valid]
    # the 1/32-pixel rounding moves a sample by <= 1/64 px per axis; neighbour differences are < 1
    assert 1e-4 < diff.max() <= 2 * (1 / 64) + 1e-6


def test_bad_input():
    with pytest.raises(InputError):
        warp_projective(np.ones((3, 3)), np.zeros((3, 3)))
    with pytest.raises(InputError):
        warp_projective(np.ones(3), np.eye(3))
    with pytest.raises(InputError):
        sample(np.ones((3, 3)), np.zeros(1), np.zeros(1), interp="cubic")
    with pytest.raises(InputError):
        warp_affine(np.ones((3, 3)), np.eye(3))
