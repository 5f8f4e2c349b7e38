"""Scans that cover different parts of one object: the pose from the moments of the part both fields of
view see (pose -> restriction -> moments -> pose), from the moment pose or a signed frame permutation."""

from __future__ import annotations

import numpy as np
import pytest

import invpose
from invpose.datasets import rotoreflected_volume, sample_blobs, volume_center
from invpose.density import Volume
from invpose.objects3d import align_moments
from invpose.objects3d.overlap import field_of_view_mask, overlap_iterated
from invpose.rotations import angle_between, matrix_from_rotvec

SHAPE = (48, 48, 48)


def _blobs():
    return sample_blobs("asymmetric", SHAPE, 1.0)


def test_field_of_view_mask_of_a_turned_grid():
    a, b = Volume(np.ones((9, 9, 9))), Volume(np.ones((9, 9, 9)))
    c = volume_center((9, 9, 9))
    R = matrix_from_rotvec([0.0, 0.0, np.radians(45.0)])
    m = field_of_view_mask(a, b, R, c - R @ c)  # b's grid turned by 45 deg about the common centre
    assert m[4, 4, :].all() and not m[0, 0, 0] and not m[8, 8, 8]  # the centre line in, corners out
    assert 0.7 < m.mean() < 0.9  # an octagonal prism of the square: 1 - 4 corners of (2 - sqrt 2)^2 / 4


def _grid(lo, step: float = 0.3) -> np.ndarray:
    """The affine of a grid of voxels of ``step`` from world ``lo`` (the object spans about 18..30)."""
    aff = np.diag([step, step, step, 1.0])
    aff[:3, 3] = lo
    return aff


@pytest.mark.parametrize("deg", [30.0, 120.0])
def test_crops_that_cut_the_object_differently_align_on_their_common_part(deg):
    """a's grid cuts off the object's top, b's (the moved object) its bottom in b's frame: the
    whole-object moments differ; the answer is within 1.5 deg, or reported as undetermined."""
    blobs = _blobs()
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    R = matrix_from_rotvec(np.radians(deg) * axis)
    c = np.full(3, 24.0)
    t = c - R @ c + np.array([1.0, -0.5, 0.5])
    a = blobs.sample((40, 40, 40), _grid(16.5), np.float64)
    b = rotoreflected_volume(blobs, R, t, (40, 40, 40), affine=_grid(R @ c + t - 4.5))  # from 19.5 in b's frame
    whole = invpose.align(blobs.sample((48, 48, 48), _grid(12.0, 0.5), np.float64),
                          rotoreflected_volume(blobs, R, t, (48, 48, 48), affine=_grid(12.0, 0.5)))
    assert angle_between(whole.rotation, R) < 0.5  # the whole object aligns
    res = invpose.align(a, b)
    err = angle_between(res.rotation, R)
    assert res.degenerate or err < 1.5, (err, res.method, res.verification)
    assert "field-of-view" in res.method  # the cut fields of view were seen
    if not res.degenerate:
        fov = res.verification["field_of_view"]
        assert fov["remaining_deg"] <= 3.0 and all(0.0 < k <= 1.0 for k in fov["kept_fraction"])
        assert res.uncertainty["rotation_deg"] >= fov["remaining_deg"]


def test_a_slab_from_the_right_start_stays_right():
    """From the true pose the restriction is exact: the iteration stays there (a fixed point)."""
    blobs = _blobs()
    a = blobs.sample(SHAPE, np.eye(4), np.float64)
    slab = Volume(np.ascontiguousarray(a.data[:, :, :24]))
    r = overlap_iterated(a, {}, slab, {}, np.eye(3), np.zeros(3), align_moments)
    assert r.converged and angle_between(r.rotation, np.eye(3)) < 1e-6
    assert r.kept_b == pytest.approx(1.0) and 0.3 < r.kept_a < 0.8
