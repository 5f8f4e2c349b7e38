"""Every volume alignment is checked against the images: the chosen pose must explain them better than
the other signed permutations of the principal frames, or the answer is reported as undetermined."""

from __future__ import annotations

import numpy as np
import pytest

import invpose
from invpose.datasets import rotoreflected_volume, sample_blobs, volume_center
from invpose.density import Volume
from invpose.objects3d.verify import frame_candidates, image_samples, nmi_score, verify_alignment
from invpose.rotations import angle_between, matrix_from_rotvec

SHAPE = (40, 40, 40)


@pytest.fixture(scope="module")
def head() -> tuple[Volume, np.ndarray, np.ndarray, Volume]:
    """An asymmetric object and a copy moved by 50 deg about an oblique axis, both on 40^3 grids."""
    blobs = sample_blobs("asymmetric", SHAPE, 1.0)
    a = blobs.sample(SHAPE, np.eye(4), np.float64)
    R = matrix_from_rotvec(np.radians(50.0) * np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8]))
    c = volume_center(SHAPE)
    t = c - R @ c + np.array([1.5, -1.0, 2.0])
    b = rotoreflected_volume(blobs, R, t, SHAPE)
    return a, R, t, b


def test_a_moved_copy_is_confirmed_by_the_images(head):
    a, R, t, b = head
    res = invpose.align(a, b)
    assert angle_between(res.rotation, R) < 0.5 and not res.degenerate
    v = res.verification
    assert v is not None and not v["ambiguous"] and v["metric"] == "nmi"
    assert v["score"] > v["runner_up"] and v["contrast"] > 0.5 and v["overlap"] > 0.9
    assert v["n_candidates"] == 25


def test_a_slab_is_either_aligned_or_reported_undetermined(head):
    """The moved copy keeps only its lower half in z (a slab scan): never a wrong pose with exit 0."""
    a, R, t, b = head
    slab = Volume(np.ascontiguousarray(b.data[:, :, : SHAPE[2] // 2]), b.affine)
    res = invpose.align(a, slab)
    err = angle_between(res.rotation, R)
    assert res.degenerate or err < 3.0, (err, res.verification)
    if res.degenerate:  # the images cannot tell, or the shared part (24% of a) fixes the pose too loosely
        assert "images do not" in res.reason or "only to about" in res.reason, res.reason


def test_mutual_information_survives_a_change_of_contrast(head):
    """T2-like remapping (bright becomes dark, not linearly): the right pose still scores highest."""
    a, R, t, b = head
    inverted = Volume(np.where(b.data > 1e-3, 1.5 - np.sqrt(b.data / b.data.max()), 0.0), b.affine)
    s = image_samples(a)
    right, overlap = nmi_score(s, inverted, R, t)
    wrong = [nmi_score(s, inverted, Ra, ta)[0] for Ra, ta in frame_candidates(np.eye(3), volume_center(SHAPE),
                                                                                  R, R @ volume_center(SHAPE) + t)
             if angle_between(Ra, R) > 10]
    assert overlap > 0.9 and right > max(wrong) + 0.05


def test_no_overlap_is_not_a_confirmation(head):
    a, R, t, b = head
    check = verify_alignment(a, b, R, t + 100.0, [])
    assert check.ambiguous and check.score == 0.0 and "field of view" in check.reason


def test_meshes_and_points_carry_no_image_verification():
    pts, _ = invpose.datasets.sample_points(n=300)
    assert invpose.align(pts, pts + 1.0).verification is None


@pytest.mark.parametrize("deg", [20.0, 120.0, 170.0])
def test_a_slab_of_sixty_percent_is_aligned_by_default(deg):
    """The moved copy keeps the lower 60% of its grid in z: the frames of the slab and of the whole share
    nothing, the part the slab saw gives the start (objects3d/_cut.py), and the default aligns it."""
    blobs = sample_blobs("asymmetric", SHAPE, 1.0)
    a = blobs.sample(SHAPE, np.eye(4), np.float64)
    R = matrix_from_rotvec(np.radians(deg) * np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8]))
    c = volume_center(SHAPE)
    t = c - R @ c + np.array([1.5, -1.0, 2.0])
    b = rotoreflected_volume(blobs, R, t, SHAPE)
    slab = Volume(np.ascontiguousarray(b.data[:, :, : int(0.6 * SHAPE[2])]), b.affine)
    res = invpose.align(a, slab)
    assert not res.degenerate, res.reason
    assert angle_between(res.rotation, R) < 1.5
    assert np.linalg.norm(res.rotation @ c + res.translation - (R @ c + t)) < 1.0  # voxels at the centre
    assert "field-of-view" in res.method


def test_the_cut_part_gives_a_start_near_the_truth():
    from invpose.objects3d._cut import cut_candidates

    blobs = sample_blobs("asymmetric", SHAPE, 1.0)
    dens = blobs.sample(SHAPE, np.eye(4), np.float64).data
    full = Volume((dens > 1e-3 * dens.max()).astype(np.float32))
    R = np.eye(3)
    for keep in (0.5, 0.6):
        cut = Volume(np.ascontiguousarray(full.data[:, :, : int(keep * SHAPE[2])]))
        cands = cut_candidates(full, cut)
        assert cands and min(angle_between(Rc, R) for Rc, _ in cands) < 8.0
        # the same with the roles swapped: the partial scan is a (the pose is inverted)
        back = cut_candidates(cut, full)
        assert min(angle_between(Rc, R) for Rc, _ in back) < 8.0
    assert cut_candidates(full, full) == []  # nothing is cut
