"""The pinhole camera ``P = K [R | t]``: intrinsics, projection and the homography of a turned camera."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.camera.pinhole import intrinsics, project, projection_matrix, rotation_homography
from invpose.errors import InputError


def test_pinhole_projection_of_a_turned_camera():
    K = intrinsics(800.0, 300.0, 200.0, skew=0.5, aspect=1.1)
    assert K[1, 1] == pytest.approx(880.0) and K[0, 1] == 0.5
    R = Rotation.random(random_state=6).as_matrix()
    X = np.random.default_rng(6).normal(size=(6, 3)) + [0, 0, 8]
    p1 = project(projection_matrix(K), X)
    p2 = project(projection_matrix(K, R.T), X)  # camera turned by R: camera coordinates R^T X
    q = np.c_[p1, np.ones(6)] @ rotation_homography(K, R).T
    np.testing.assert_allclose(q[:, :2] / q[:, 2:], p2, rtol=1e-10)
    with pytest.raises(InputError):
        intrinsics(-1.0, 0, 0)
    with pytest.raises(InputError):
        project(np.eye(3), X)
