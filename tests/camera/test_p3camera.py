"""The camera in P^3, G(1,3,0) (Rosenhahn (1999), Sec. 2.6.2): projection by meets against ``P = K [R|t]``, the
principal plane, epipoles and the image of the absolute conic, against linear algebra and the camera code.

The algebra of P^3 itself is checked in ``tests/ga/test_projective3.py``."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import null_space
from scipy.spatial.transform import Rotation

from invpose.camera import p3camera
from invpose.camera.epipolar import epipoles, fundamental_from_motion
from invpose.camera.pinhole import intrinsics
from invpose.camera.selfcalib.absolute_conic import image_of_absolute_conic
from invpose.errors import InputError
from invpose.ga import projective as p2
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


def _h(v, w=1.0):
    return np.append(np.asarray(v, dtype=float), w)


def _camera(seed):
    rng = np.random.default_rng(seed)
    f = rng.uniform(200, 2000)
    K = intrinsics(f, *rng.uniform(-500, 1500, size=2), skew=rng.uniform(-5, 5), aspect=rng.uniform(0.7, 1.4))
    R = Rotation.random(random_state=rng).as_matrix()
    t = rng.normal(scale=3.0, size=3)
    return p3camera.pinhole_camera(K, R, t), K, R, t, rng


@FEW
@given(SEEDS)
def test_projection_by_meets_is_K_R_t(seed):
    """The meet of the ray C ^ X with the image plane, in pixels, is P X = K [R|t] X up to scale."""
    cam, K, R, t, rng = _camera(seed)
    P = cam.matrix
    np.testing.assert_allclose(cam.centre[:3], -R.T @ t, rtol=1e-12, atol=1e-12)
    assert _residual(cam.centre, null_space(P)[:, 0]) < 1e-12
    assert _residual(p3camera.optical_centre(P), cam.centre) < 1e-12
    X = np.concatenate([rng.normal(scale=5.0, size=(8, 3)), rng.uniform(0.2, 2.0, size=(8, 1))], -1)
    X = np.vstack([X, np.append(rng.normal(size=3), 0.0)])  # and a point at infinity
    assert _residual(p3camera.project(cam, X), X @ P.T) < 1e-12
    Y = p3.meet(p3.join(cam.centre, X), cam.image_plane)
    assert np.all(p3.incident(Y, cam.image_plane)) and np.all(p3.incident(Y, p3.join(cam.centre, X)))
    np.testing.assert_allclose(cam.frame @ P.T, np.eye(3), atol=1e-9)  # P b_i = e_i


def test_principal_plane_and_centre():
    K = intrinsics(500.0, 320.0, 240.0)
    cam = p3camera.pinhole_camera(K)
    at_inf = p3camera.project(cam, _h([1.0, 2.0, 0.0]))  # depth 0: ray parallel to the image plane
    assert abs(at_inf[2]) <= 1e-12 * np.linalg.norm(at_inf) and _residual(at_inf, K @ [1.0, 2.0, 0.0]) < 1e-12
    np.testing.assert_array_equal(p3camera.project(cam, cam.centre), 0.0)


@FEW
@given(SEEDS)
def test_epipoles_are_meets_of_the_baseline(seed):
    """e = P1 C2 (4.13), = the epipoles of F = K2^-T [t]x R K1^-1 for the relative pose."""
    _, K1, R, t, rng = _camera(seed)
    K2 = intrinsics(rng.uniform(300, 900), 300.0, 200.0)
    c1, c2 = p3camera.pinhole_camera(K1), p3camera.pinhole_camera(K2, R, t)
    e1, e2 = p3camera.epipole(c1, c2), p3camera.epipole(c2, c1)
    assert _residual(e1, c1.matrix @ c2.centre) < 1e-12 and _residual(e2, c2.matrix @ c1.centre) < 1e-12
    f1, f2 = epipoles(fundamental_from_motion(K1, K2, R, t))
    assert _residual(e1, f1) < 1e-9 and _residual(e2, f2) < 1e-9  # SVD reference
    assert np.all(p3camera.epipole(c1, c1) == 0.0)


@FEW
@given(SEEDS)
def test_absolute_conic_through_five_projected_points_is_KKT_inverse(seed):
    """(4.58) projected by meets; the conic through the images is omega = (K K^T)^-1 (Lemma 4.1)."""
    cam, K, *_ = _camera(seed)
    pts = p3camera.ABSOLUTE_CONIC_POINTS
    np.testing.assert_allclose(np.einsum("ni,ni->n", pts[:, :3], pts[:, :3]), 0.0)
    np.testing.assert_array_equal(pts[:, 3], 0.0)
    conic = p3camera.absolute_conic_image(cam)
    omega = image_of_absolute_conic(K)
    assert _residual(conic.reshape(1, 9), omega.reshape(1, 9)) < 1e-10
    assert np.max(np.abs(conic.imag)) < 1e-10
    img = p3camera.project(cam, pts)
    a, b, a2, b2, c2 = img / np.linalg.norm(img, axis=-1, keepdims=True)
    br = p2.bracket
    inv = br(a2, b2, c2) * br(a, b, c2) / (br(a, b2, c2) * br(a2, b, c2))
    np.testing.assert_allclose(inv, 2.0, rtol=1e-9)  # the seed's Inv = 2 (4.67)


def test_camera_input_errors():
    with pytest.raises(InputError):
        p3camera.pinhole_camera(np.eye(2))
    with pytest.raises(InputError):
        p3camera.optical_centre(np.eye(3))
