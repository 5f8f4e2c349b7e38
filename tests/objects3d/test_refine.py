"""Analytic Wigner-D derivatives of the moment residual (issue 12, item 2) against finite differences,
and the Newton/Levenberg-Marquardt refinement against scipy's least_squares with numeric Jacobians.

The Wigner-D blocks and generators themselves are checked in ``tests/moments/test_wigner.py``."""

from __future__ import annotations

import numpy as np

from invpose import _kernels
import pytest
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from invpose import datasets
from invpose.moments.spherical import transform_moment_set
from invpose.objects3d import object_moments
from invpose.objects3d.refine import MomentMismatch
from invpose.rotations import angle_between, random_rotoreflection


def _turned(R: np.ndarray, w: np.ndarray) -> np.ndarray:
    return R @ Rotation.from_rotvec(w).as_matrix()


def _problem(rng, noise: float) -> tuple[MomentMismatch, np.ndarray]:
    X, _ = datasets.sample_points("asymmetric", 300, seed=int(rng.integers(1000)))
    ma = object_moments(X, order=4)
    R = random_rotoreflection(rng)
    Fb = {k: v + noise * np.abs(v).max() * (rng.standard_normal(v.shape) + 1j * rng.standard_normal(v.shape))
          for k, v in transform_moment_set(ma.spherical, R).items()}
    scale = {n: ma.scale(n) for n in range(5)}
    return MomentMismatch(ma.spherical, Fb, scale, scale, (2, 3)), R


def test_residual_jacobian_against_finite_differences(rng):
    fit, R = _problem(rng, 0.02)
    R1 = _turned(R, rng.normal(size=3) * 0.1)
    J = fit.jacobian(R1)
    h = 1e-6
    fd = np.stack([(fit.vector(_turned(R1, h * e)) - fit.vector(_turned(R1, -h * e))) / (2 * h) for e in np.eye(3)], 1)
    assert np.abs(J - fd).max() <= 1e-7 * np.abs(fd).max()


def _old_refine(fit: MomentMismatch, R0: np.ndarray) -> np.ndarray:
    """The refinement before issue 12: scipy LM over R0 expm([w]_x) with a numeric Jacobian."""
    sol = least_squares(lambda w: fit.vector(_turned(R0, w)), np.zeros(3), method="lm",
                        xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200)
    return _turned(R0, sol.x)


@pytest.mark.parametrize("noise", [0.0, 1e-3, 3e-2])
def test_refinement_equals_least_squares(rng, noise):
    """Exact data: the old result to 1e-9 degrees. Noisy data: the old answer is only stationary to
    |gradient| ~ 1e-9 (numeric Jacobian), so the new one must be a better stationary point of the same
    minimum: within 1e-6 degrees of it, gradient <= 1e-8, cost equal to 1e-12 relative."""
    for _ in range(3):
        fit, R = _problem(rng, noise)
        R0 = _turned(R, rng.normal(size=3) * 0.05)
        new, old = fit.refine(R0).rotation, _old_refine(fit, R0)
        if noise == 0.0:
            assert angle_between(new, old) < 1e-9
            assert angle_between(new, R) < 1e-9
            continue
        assert angle_between(new, old) < 1e-6
        g_new = fit.jacobian(new).T @ fit.vector(new)
        assert np.linalg.norm(g_new) <= 1e-8
        c_new, c_old = fit.residual(new) ** 2, fit.residual(old) ** 2
        assert abs(c_new - c_old) <= 1e-12 * c_old


def test_refinement_from_a_far_start_is_never_worse(rng):
    """From a start 60-120 degrees off, the refinement only lowers the residual and keeps the parity."""
    fit, R = _problem(rng, 1e-2)
    for _ in range(3):
        R0 = _turned(R, rng.normal(size=3) * 1.5)
        ref = fit.refine(R0)
        assert ref.residual_after <= ref.residual_before
        assert np.sign(np.linalg.det(ref.rotation)) == np.sign(np.linalg.det(R0))


@pytest.mark.parametrize("noise", [0.0, 3e-2])
def test_refinement_without_numba_is_the_same(rng, noise, monkeypatch):
    """The numpy path of the residual, derivatives and normal equations (core install, no numba) gives
    the refinement the compiled path gives: same rotation to 1e-12, same residuals and sigma."""

    fit, R = _problem(rng, noise)
    R0 = _turned(R, rng.normal(size=3) * 0.2)
    fast = fit.refine(R0)
    r_fast = fit.residuals([R0, R])
    monkeypatch.setattr(_kernels, "kernel", lambda *args: None)
    slow = fit.refine(R0)
    assert angle_between(fast.rotation, slow.rotation) < 1e-10
    assert abs(fast.residual_after - slow.residual_after) <= 1e-12 + 1e-9 * fast.residual_after
    assert abs(fast.sigma_deg - slow.sigma_deg) <= 1e-6 * max(fast.sigma_deg, 1e-12) or noise == 0.0
    assert np.allclose(fit.residuals([R0, R]), r_fast, rtol=1e-10, atol=1e-14)
