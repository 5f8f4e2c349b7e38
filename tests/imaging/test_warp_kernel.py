"""The fast warp kernel (issue 12, item 3): exact against a float64 reference, colour kept, CLI too.

The reference below is written out independently of the kernel: positions ``H^-1 (x, y, 1)`` in
float64 (einsum), the bilinear formula of the affine-group lecture notes with edge replication (the notes,
"Interpolation") and ``floor(x + 1/2)`` for nearest, validity from the pixel area and ``q_3 > 0``.
Both paths (numba kernel and pure-numpy fallback) must match it to 1e-9 grey levels (the issue asks
1e-4) with the same validity mask.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from invpose.imaging import _warp_kernel
from invpose.imaging.warp import warp_projective


def _reference(img, Hm, shape, interp, fill=0.0):
    img = np.asarray(img, dtype=np.float64)
    chans = img[..., None] if img.ndim == 2 else img
    h, w = chans.shape[:2]
    ho, wo = shape
    yy, xx = np.mgrid[0:ho, 0:wo].astype(np.float64)
    q = np.einsum("ij,jab->iab", np.linalg.inv(Hm), np.stack([xx, yy, np.ones_like(xx)]))
    with np.errstate(divide="ignore", invalid="ignore"):
        x, y = q[0] / q[2], q[1] / q[2]
        valid = (q[2] > 0) & (x >= -0.5) & (x <= w - 0.5) & (y >= -0.5) & (y <= h - 0.5)
    x, y = np.where(valid, x, 0.0), np.where(valid, y, 0.0)
    if interp == "nearest":
        out = chans[np.minimum(np.floor(y + 0.5).astype(int), h - 1), np.minimum(np.floor(x + 0.5).astype(int), w - 1)]
    else:
        x0, y0 = np.floor(x), np.floor(y)
        eps, eta = (x - x0)[..., None], (y - y0)[..., None]
        j0, i0 = x0.astype(int), y0.astype(int)
        ja, jb = np.clip(j0, 0, w - 1), np.clip(j0 + 1, 0, w - 1)
        ia, ic = np.clip(i0, 0, h - 1), np.clip(i0 + 1, 0, h - 1)
        xa, xb, xc, xd = chans[ia, ja], chans[ia, jb], chans[ic, ja], chans[ic, jb]
        out = xa + eps * (xb - xa) + eta * (xc - xa) + eps * eta * (xa - xb - xc + xd)
    out = np.where(valid[..., None], out, fill)
    return (out[..., 0] if img.ndim == 2 else out), valid


def _homographies():
    rng = np.random.default_rng(12)
    out = [np.array([[0.93, 0.31, -9.0], [-0.28, 0.97, 14.0], [4e-4, -6e-4, 1.0]])]  # projective, horizon
    for _ in range(3):
        A = np.eye(3) + 0.15 * rng.standard_normal((3, 3))
        A[2] = [rng.normal(0, 2e-3), rng.normal(0, 2e-3), 1.0]
        A[:2, 2] = rng.normal(0, 8, 2)
        out.append(A)
    out.append(np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]))
    return out


@pytest.fixture(params=["kernel", "numpy"])
def path(request, monkeypatch):
    if request.param == "kernel":
        pytest.importorskip("numba")
        if os.environ.get("INVPOSE_NO_NUMBA", "") not in ("", "0"):
            pytest.skip("INVPOSE_NO_NUMBA is set: the numpy path only")
        assert _warp_kernel.compiled_kernel() is not None
    else:
        monkeypatch.setattr(_warp_kernel, "compiled_kernel", lambda *args: None)
    return request.param


@pytest.mark.parametrize("interp", ["bilinear", "nearest"])
@pytest.mark.parametrize("kind", ["grey-float32", "colour-uint8", "grey-uint16", "colour-float64"])
def test_matches_the_float64_reference(path, interp, kind):
    rng = np.random.default_rng(3)
    dtype = {"grey-float32": np.float32, "colour-uint8": np.uint8, "grey-uint16": np.uint16,
             "colour-float64": np.float64}[kind]
    shape = (47, 61, 3) if kind.startswith("colour") else (47, 61)
    top = {np.float32: 1.0, np.uint8: 255, np.uint16: 65535, np.float64: 1000.0}[dtype]
    img = (rng.random(shape) * top).astype(dtype)
    for Hm in _homographies():
        for out_shape in ((47, 61), (39, 70)):
            got, valid = warp_projective(img, Hm, out_shape, interp=interp, fill=-3.0, return_mask=True)
            ref, rvalid = _reference(img, Hm, out_shape, interp, fill=-3.0)
            assert got.shape == ref.shape and got.dtype == np.float64
            np.testing.assert_array_equal(valid, rvalid)
            assert 0 < valid.sum() or Hm[2, 0] != 0
            np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9 * top)


def test_colour_is_every_channel_warped_alike(path):
    rng = np.random.default_rng(5)
    img = rng.random((40, 52, 4))
    Hm = _homographies()[0]
    got = warp_projective(img, Hm, interp="bilinear")
    assert got.shape == (40, 52, 4)
    for c in range(4):
        np.testing.assert_array_equal(got[..., c], warp_projective(np.ascontiguousarray(img[..., c]), Hm))


@pytest.mark.parametrize("interp", ["bilinear", "nearest"])
@pytest.mark.parametrize("kind", ["grey-float32", "colour-uint8"])
def test_tiles_and_thread_bands_match_the_reference(path, interp, kind):
    """Outputs larger than one tile (128 x 128), with partial tiles at the right and bottom edges: one
    run in the calling thread (tile seams inside a band) and one above SERIAL_PIXELS (bands on the
    pool): every tile and band seam is exact."""
    rng = np.random.default_rng(21)
    shape = (211, 333, 3) if kind == "colour-uint8" else (211, 333)
    img = (rng.random(shape) * 255).astype(np.uint8 if kind == "colour-uint8" else np.float32)
    Hm = np.array([[0.96, -0.29, 40.0], [0.27, 0.95, -30.0], [2e-4, -3e-4, 1.0]])
    serial, banded = (200, 300), (270, 301)
    assert serial[0] * serial[1] < _warp_kernel.SERIAL_PIXELS <= banded[0] * banded[1]
    for out_shape in (serial, banded):
        got, valid = warp_projective(img, Hm, out_shape, interp=interp, fill=7.5, return_mask=True)
        ref, rvalid = _reference(img, Hm, out_shape, interp, fill=7.5)
        np.testing.assert_array_equal(valid, rvalid)
        assert 0.3 < valid.mean() < 0.95  # both valid pixels and fill in the picture
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9 * 255)


@pytest.mark.parametrize("interp", ["bilinear", "nearest"])
@pytest.mark.parametrize("shape", [(1, 7), (9, 1), (1, 1), (2, 2)])
def test_one_pixel_wide_or_high_images(path, interp, shape):
    """A single row or column is its own edge: bilinear along it, replicated across it."""
    img = np.arange(1.0, 1.0 + np.prod(shape)).reshape(shape) * 3.0
    Hm = np.array([[1.1, 0.05, 0.2], [-0.04, 0.9, 0.3], [0.0, 0.0, 1.0]])
    got, valid = warp_projective(img, Hm, (5, 8), interp=interp, fill=-1.0, return_mask=True)
    ref, rvalid = _reference(img, Hm, (5, 8), interp, fill=-1.0)
    np.testing.assert_array_equal(valid, rvalid)
    assert valid.any()
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)


def test_kernel_and_fallback_agree_on_edges_and_strided_input(monkeypatch):
    pytest.importorskip("numba")
    rng = np.random.default_rng(8)
    base = rng.random((30, 80, 3)).astype(np.float32)
    img = base[:, ::2]  # a strided view
    Hm = np.array([[1.0, 0.0, 0.5], [0.0, 1.0, -0.5], [0.0, 0.0, 1.0]])  # samples on the half-pixel ring
    fast = warp_projective(img, Hm, interp="bilinear", return_mask=True)
    monkeypatch.setattr(_warp_kernel, "compiled_kernel", lambda *args: None)
    slow = warp_projective(img, Hm, interp="bilinear", return_mask=True)
    np.testing.assert_array_equal(fast[1], slow[1])
    np.testing.assert_allclose(fast[0], slow[0], rtol=0, atol=1e-12)
    # edge replication: x' = 0 samples x = -1/2 (the first column itself), y' = i samples y = i + 1/2
    col = img[:, 0].astype(float)
    np.testing.assert_allclose(fast[0][:-1, 0], (col[:-1] + col[1:]) / 2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(fast[0][-1, 0], col[-1], rtol=0, atol=1e-12)
    assert fast[1].all()


def test_cli_warp_keeps_colour(tmp_path):
    imageio = pytest.importorskip("imageio.v3")
    rng = np.random.default_rng(9)
    rgb = rng.integers(0, 256, (48, 64, 3), dtype=np.uint8)
    src, out = tmp_path / "rgb.png", tmp_path / "out.npy"
    imageio.imwrite(src, rgb)
    r = subprocess.run(
        [sys.executable, "-m", "invpose", "warp", str(src), "--rotation-vector", "0.01", "-0.02", "0.3",
         "--focal", "300", "-o", str(out), "--json"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    got = np.load(out)
    assert got.shape == (48, 64, 3) and json.loads(r.stdout)["channels"] == 3
    Hm = np.array(json.loads(r.stdout)["homography"])
    for c in range(3):
        np.testing.assert_allclose(got[..., c], warp_projective(rgb[..., c].astype(float), Hm), rtol=0, atol=1e-9)
    assert np.ptp(got[..., 0] - got[..., 1]) > 10  # not three copies of one grey image
