"""Epipolar geometry: 8-point, refinement (5.3), RANSAC, epipoles (5.4), E and its decomposition."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera.selfcalib.simulate import synthetic_pair
from invpose.camera.epipolar import (
    decompose_essential,
    eight_point,
    epipoles,
    essential_from_fundamental,
    estimate_fundamental,
    fundamental_from_motion,
    refine_fundamental,
    sampson_residuals,
    symmetric_epipolar_distance,
)
from invpose.errors import InputError

K1 = np.array([[520.0, 0, 250], [0, 500, 260], [0, 0, 1]])
K2 = np.array([[480.0, 0, 262], [0, 470, 245], [0, 0, 1]])


def _motion(seed: int):
    rng = np.random.default_rng(seed)
    R = Rotation.from_rotvec(rng.normal(0, 0.15, 3)).as_matrix()
    t = rng.normal(0, 1, 3)
    return R, t / np.linalg.norm(t)


def _same(F, G):
    F = F / np.linalg.norm(F)
    G = G / np.linalg.norm(G)
    return min(np.abs(F - G).max(), np.abs(F + G).max())


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_eight_point_exact_recovers_F_of_the_motion(seed):
    R, t = _motion(seed)
    pr = synthetic_pair(K1, R, t, 20, rng=np.random.default_rng(seed), K2=K2)
    F = eight_point(pr.x1, pr.x2)
    assert _same(F, fundamental_from_motion(K1, K2, R, t)) < 1e-8
    assert np.linalg.svd(F, compute_uv=False)[2] < 1e-12


def test_F_from_motion_satisfies_epipolar_constraint_and_epipoles(rng):
    R, t = _motion(3)
    pr = synthetic_pair(K1, R, t, 15, rng=rng, K2=K2)
    F = fundamental_from_motion(K1, K2, R, t)
    assert np.abs(sampson_residuals(F, pr.x1, pr.x2)).max() < 1e-9
    e1, e2 = epipoles(F)
    c2 = K1 @ (-R.T @ t)  # camera-2 centre seen in image 1
    c1 = K2 @ t  # camera-1 centre seen in image 2
    assert np.linalg.norm(np.cross(e1, c2 / np.linalg.norm(c2))) < 1e-10
    assert np.linalg.norm(np.cross(e2, c1 / np.linalg.norm(c1))) < 1e-10


def test_refinement_lowers_symmetric_distance_and_keeps_rank2(rng):
    R, t = _motion(4)
    pr = synthetic_pair(K1, R, t, 40, noise=1.0, rng=rng, K2=K2)
    F0 = eight_point(pr.x1, pr.x2)
    F1 = refine_fundamental(F0, pr.x1, pr.x2)
    d0 = symmetric_epipolar_distance(F0, pr.x1, pr.x2).sum()
    d1 = symmetric_epipolar_distance(F1, pr.x1, pr.x2).sum()
    assert d1 < d0
    assert np.linalg.svd(F1, compute_uv=False)[2] / np.linalg.norm(F1) < 1e-12
    # the minimiser fits the noise at least as well as the true F (noise in both images: each
    # point-line distance has about sqrt(2) px standard deviation at 1 px noise)
    dt = symmetric_epipolar_distance(fundamental_from_motion(K1, K2, R, t), pr.x1, pr.x2).sum()
    assert d1 <= dt
    assert 0.8 < np.sqrt(d1 / (2 * len(pr.x1))) < 1.6


def test_ransac_rejects_outliers(rng):
    R, t = _motion(5)
    pr = synthetic_pair(K1, R, t, 80, noise=0.3, rng=rng, K2=K2)
    x2 = pr.x2.copy()
    bad = rng.choice(80, 20, replace=False)
    x2[bad] = rng.uniform(0, 511, (20, 2))
    est = estimate_fundamental(pr.x1, x2, threshold=1.0)
    assert est.inliers[bad].sum() <= 2
    assert est.inliers.sum() >= 55
    assert est.rms < 0.6
    Ft = fundamental_from_motion(K1, K2, R, t)
    e_true = epipoles(Ft)[0]
    e_est = epipoles(est.F)[0]
    assert np.linalg.norm(np.cross(e_true, e_est)) < 0.02


@pytest.mark.parametrize("seed", [6, 7])
def test_essential_decomposition_with_cheirality(seed):
    R, t = _motion(seed)
    pr = synthetic_pair(K1, R, t, 25, rng=np.random.default_rng(seed), K2=K2)
    F = fundamental_from_motion(K1, K2, R, t)
    E = essential_from_fundamental(F, K1, K2)
    Re, te, n_front = decompose_essential(E, pr.x1, pr.x2, K1, K2)
    assert n_front == 25
    assert np.abs(Re - R).max() < 1e-9
    assert np.abs(te - t).max() < 1e-9


def test_too_few_or_bad_points_are_input_errors():
    x = np.zeros((5, 2))
    with pytest.raises(InputError):
        eight_point(x, x)
    with pytest.raises(InputError):
        eight_point(np.full((9, 2), np.nan), np.zeros((9, 2)))
