"""Binocular heads (Rosenhahn (1999), Sec. 3.2.2): the admissible rotations between the two cameras."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from invpose.eye import (
    common_tilt_head_pose,
    common_tilt_head_rotations,
    listing_head_pose,
    listing_head_rotations,
    listing_torsion,
    saccade_between,
)


def _gazes(rng: np.random.Generator, n: int) -> np.ndarray:
    g = np.c_[np.ones(n), rng.uniform(-0.7, 0.7, (n, 2))]
    return g / np.linalg.norm(g, axis=1, keepdims=True)


def test_listing_head_relative_rotation_lies_in_the_left_displacement_plane(rng):
    left, right = _gazes(rng, 20), _gazes(rng, 20)
    for gl, gr in zip(left, right):
        pose = listing_head_pose(gl, gr, baseline=[0.0, -0.12, 0.0])
        plane = listing_head_rotations(gl)
        assert plane.dimension == 2 and plane.kind == "plane"
        assert plane.contains(pose.head_rotation, atol=1e-12)
        # it is the Listing saccade S(b_R, b_L)
        q = saccade_between(gr, gl)
        assert abs(abs(q @ pose.head_rotation) - 1) < 1e-12
        # relative pose X_R = R X_L + t: a point fixed in the head maps consistently
        rl = Rotation.from_quat(pose.left, scalar_first=True).as_matrix()
        rr = Rotation.from_quat(pose.right, scalar_first=True).as_matrix()
        x_head = rng.normal(size=3)
        x_left = rl.T @ x_head
        x_right = rr.T @ (x_head - np.array([0.0, -0.12, 0.0]))
        assert np.allclose(pose.rotation @ x_left + pose.translation, x_right, atol=1e-12)
    # a rotation with a component along the plane normal (pure torsion about c_s + b_L) is not admissible
    n = (left[0] + [1, 0, 0]) / np.linalg.norm(left[0] + [1, 0, 0])
    bad = np.r_[np.cos(0.05), np.sin(0.05) * n]
    assert not listing_head_rotations(left[0]).contains(bad, atol=1e-6)


@pytest.mark.parametrize("tilt", [-20.0, 0.0, 35.0])
def test_common_tilt_head_rotates_about_the_vergence_axis_only(tilt, rng):
    axis_set = common_tilt_head_rotations(tilt, degrees=True)
    assert axis_set.dimension == 1
    for vl, vr in rng.uniform(-30, 30, (10, 2)):
        pose = common_tilt_head_pose(tilt, vl, vr, degrees=True)
        assert axis_set.contains(pose.head_rotation, atol=1e-12)
        angle = np.degrees(2 * np.arccos(min(abs(pose.head_rotation[0]), 1.0)))
        assert angle == pytest.approx(abs(vr - vl), abs=1e-9)


def test_common_tilt_head_breaks_listings_law():
    """Tilted and verged cameras have false torsion: Listing's law does not describe them, and their
    relative rotation generally leaves the Listing head's plane."""
    pose = common_tilt_head_pose(25.0, 20.0, -15.0, degrees=True)
    assert abs(listing_torsion(pose.left, degrees=True)) > 1.0
    gaze_left = Rotation.from_quat(pose.left, scalar_first=True).apply([1.0, 0, 0])
    assert not listing_head_rotations(gaze_left).contains(pose.head_rotation, atol=1e-3)
    # without tilt (or without vergence) the two heads agree
    flat = common_tilt_head_pose(0.0, 20.0, -15.0, degrees=True)
    assert abs(listing_torsion(flat.left)) < 1e-12
