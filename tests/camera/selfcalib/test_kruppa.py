"""Kruppa's equations: classic (4.19-4.40) and Hartley's SVD form (4.41-4.47); Kruppa self-calibration."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera.selfcalib.simulate import synthetic_pair
from invpose.camera.epipolar import fundamental_from_motion
from invpose.camera.selfcalib.kruppa import (
    bougnoux_focal,
    kruppa_classic_residuals,
    kruppa_hartley_residuals,
    tangent_polynomial,
)
from invpose.camera.selfcalib import calibrate
from invpose.errors import InputError

K = np.array([[500.0, 0, 256], [0, 500, 256], [0, 0, 1]])


def _motions(n, seed):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        R = Rotation.from_rotvec(rng.normal(0, 0.25, 3)).as_matrix()
        t = rng.normal(0, 1, 3)
        out.append((R, t / np.linalg.norm(t)))
    return out


def test_tangent_polynomial_matches_printed_coefficients_4_29_to_4_31(rng):
    """(4.29)-(4.31) with W written through the deltas of (4.18) (zero skew)."""
    au, av, u0, v0 = 510.0, 490.0, 250.0, 240.0
    W = np.array([[au**2 + u0**2, u0 * v0, u0], [u0 * v0, av**2 + v0**2, v0], [u0, v0, 1.0]])
    d23, d13, d12 = -W[0, 0], -W[1, 1], -W[2, 2]
    d3, d2, d1 = W[0, 1], W[0, 2], W[1, 2]
    p1, p2, p3 = rng.normal(size=3)
    k0 = -d13 * p3**2 - d12 * p2**2 - 2 * d1 * p2 * p3
    k1 = 2 * (d12 * p1 * p2 - d3 * p3**2 + d2 * p2 * p3 + d1 * p1 * p3)
    k2 = -d23 * p3**2 - d12 * p1**2 - 2 * d2 * p1 * p3
    assert np.allclose(tangent_polynomial(np.array([p1, p2, p3]), W), [k0, k1, k2], rtol=1e-12)


@pytest.mark.parametrize("form", [kruppa_classic_residuals, kruppa_hartley_residuals])
def test_kruppa_equations_vanish_at_the_true_conic_only(form):
    K2 = np.array([[450.0, 3, 250], [0, 470, 260], [0, 0, 1]])
    N = np.array([[1 / 512, 0, -0.5], [0, 1 / 512, -0.5], [0, 0, 1]])  # normalised pixels
    for R, t in _motions(3, 0):
        Fn = np.linalg.inv(N).T @ fundamental_from_motion(K, K2, R, t) @ np.linalg.inv(N)
        W1, W2 = N @ K @ K.T @ N.T, N @ K2 @ K2.T @ N.T
        assert np.abs(form(Fn, W1, W2)).max() < 1e-10
        Kw = np.array([[700.0, 0, 200], [0, 650, 300], [0, 0, 1]])
        assert np.abs(form(Fn, N @ Kw @ Kw.T @ N.T, W2)).max() > 1e-4


def test_kruppa_calibrates_from_three_exact_displacements():
    pairs = [synthetic_pair(K, R, t, 30, rng=np.random.default_rng(i)) for i, (R, t) in enumerate(_motions(3, 1))]
    pairs = [type(p)(p.x1, p.x2) for p in pairs]  # no motion given
    c = calibrate(pairs, "kruppa", (512, 512))
    assert not c.degenerate
    assert np.abs(c.K - K).max() < 1e-4
    assert np.abs(c.K_method - K).max() < 1e-4


def test_kruppa_with_noise_and_known_aspect(rng):
    pairs = [synthetic_pair(K, R, t, 100, noise=0.5, rng=rng) for R, t in _motions(4, 2)]
    pairs = [type(p)(p.x1, p.x2) for p in pairs]
    c = calibrate(pairs, "kruppa", (512, 512), aspect=1.0)
    assert c.K[1, 1] == pytest.approx(c.K[0, 0])
    assert abs(c.K[0, 0] - 500) < 25
    assert np.abs(c.K[:2, 2] - 256).max() < 25


def test_kruppa_needs_three_pairs(rng):
    p = synthetic_pair(K, *_motions(1, 3)[0], 20, rng=rng)
    with pytest.raises(InputError):
        calibrate([p, p], "kruppa", (512, 512))


def test_bougnoux_focal_two_views():
    K2 = np.array([[450.0, 0, 250], [0, 450, 260], [0, 0, 1]])
    R, t = _motions(1, 4)[0]
    F = fundamental_from_motion(K, K2, R, t)
    assert bougnoux_focal(F, K[:2, 2], K2[:2, 2]) == pytest.approx(500, rel=1e-9)
    assert bougnoux_focal(F.T, K2[:2, 2], K[:2, 2]) == pytest.approx(450, rel=1e-9)
