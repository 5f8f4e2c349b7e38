"""The image of the absolute conic (Lemma 4.1), its dual W = K K^T (4.15) and K back by Cholesky."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera.selfcalib.absolute_conic import (
    dual_image_of_absolute_conic,
    image_of_absolute_conic,
    intrinsics_from_dual_conic,
)
from invpose.errors import InputError


def _K(rng, skew=True):
    return np.array(
        [[rng.uniform(300, 900), rng.uniform(-20, 20) if skew else 0.0, rng.uniform(200, 300)],
         [0, rng.uniform(300, 900), rng.uniform(200, 300)], [0, 0, 1]]
    )


def test_imaged_absolute_conic_points_lie_on_omega(rng):
    """Points at infinity with X.X = 0 (complex) image onto omega for any pose (Lemma 4.1, 4.2)."""
    K = _K(rng)
    omega = image_of_absolute_conic(K)
    R = Rotation.random(random_state=1).as_matrix()
    for X in ([1, 1j, 0], [1j, 0, 1], [0, 1j, 1], [1, 0, 1j]):
        x = K @ R @ np.array(X)
        assert abs(x @ omega @ x) / np.linalg.norm(x) ** 2 < 1e-12
    assert np.allclose(np.linalg.inv(omega) / np.linalg.inv(omega)[2, 2], dual_image_of_absolute_conic(K))


@pytest.mark.parametrize("seed", range(4))
def test_cholesky_recovers_K(seed):
    rng = np.random.default_rng(seed)
    K = _K(rng)
    W = dual_image_of_absolute_conic(K) * rng.uniform(0.1, 10)  # any scale
    assert np.abs(intrinsics_from_dual_conic(W) - K).max() < 1e-8
    assert np.abs(intrinsics_from_dual_conic(-W) - K).max() < 1e-8


def test_zero_skew_option():
    K = np.array([[500.0, 0, 250], [0, 480, 240], [0, 0, 1]])
    K0 = intrinsics_from_dual_conic(K @ K.T, zero_skew=True)
    assert K0[0, 1] == 0 and np.abs(K0 - K).max() < 1e-9


def test_not_positive_definite_is_rejected():
    with pytest.raises(InputError):
        intrinsics_from_dual_conic(np.diag([1.0, -1.0, 1.0]))
    with pytest.raises(InputError):
        intrinsics_from_dual_conic(np.ones((3, 3)))
    with pytest.raises(InputError):
        image_of_absolute_conic(np.array([[1.0, 0, 0], [1, 1, 0], [0, 0, 1]]))
