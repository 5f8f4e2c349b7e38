"""align(a, b): x_b = R x_a + t without correspondences, on exact and on resampled data."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

import invpose
from invpose import datasets
from invpose.rotations import angle_between, random_rotoreflection
from helpers import moved_mesh

MESHES = ["bunny.ply", "rabbit.obj", "chair_model.obj", "20mm-xyz-cube.stl", "soup.stl"]



@pytest.mark.parametrize("name", MESHES)
def test_shared_meshes_exact(mesh_dir, rng, name):
    """Exact mesh moments: relative rotation to 1e-6 degrees; solid mode only for watertight meshes."""
    mesh = trimesh.load(mesh_dir / name, force="mesh")
    modes = ["surface"] + (["solid"] if mesh.is_watertight else [])
    for mode in modes:
        R = random_rotoreflection(rng)
        t = rng.uniform(-2, 2, 3)
        res = invpose.align(mesh, moved_mesh(mesh, R, t), mode=mode, allow_reflection=True)
        assert not res.degenerate, res.reason
        assert angle_between(R, res.rotation) < 1e-6
        assert np.allclose(res.translation, t, atol=1e-9 * (1 + np.abs(t).max()))
        assert res.reflection == (np.linalg.det(R) < 0)
        assert res.invariant_distance < 1e-8


def test_open_mesh_in_solid_mode_is_refused(mesh_dir):
    mesh = trimesh.load(mesh_dir / "bunny.ply")
    with pytest.raises(invpose.InputError, match="watertight"):
        invpose.align(mesh, mesh, mode="solid")


@pytest.mark.parametrize("kind", ["asymmetric", "isotropic"])
def test_resampled_volumes(rng, kind):
    """A smooth asymmetric 96^3 object resampled (trilinear) after a random rotoreflection: <= 0.5 deg."""
    shape = (96, 96, 96)
    va = datasets.sample_volume(kind, shape)
    c = datasets.volume_center(shape)
    for _ in range(2):
        R = random_rotoreflection(rng)
        vb = datasets.rotoreflected_volume(va, R, c - R @ c, order=1)
        res = invpose.align(va, vb, allow_reflection=True)
        assert not res.degenerate
        assert angle_between(R, res.rotation) < 0.5
        assert np.linalg.norm(res.translation - (c - R @ c)) < 0.5  # voxels


def test_isotropic_volume_with_spacing_and_exact_voxels(rng):
    """Anisotropic voxels (world = index * spacing) and the exact cube integration path."""
    shape = (48, 64, 40)
    spacing = (1.5, 1.0, 1.8)
    blobs = datasets.sample_blobs("isotropic", shape, spacing)
    aff = np.diag([*spacing, 1.0])
    va = blobs.sample(shape, aff)
    c = datasets.volume_center(shape, aff)
    R = random_rotoreflection(rng)
    vb = datasets.rotoreflected_volume(blobs, R, c - R @ c, shape, affine=aff)  # analytic resampling
    res = invpose.align(va, vb, exact=True, allow_reflection=True)
    assert angle_between(R, res.rotation) < 0.2


def test_rigid_by_default_on_mirror_copy_warns_and_allow_reflection_recovers_it(rng):
    """Default: a proper rotation even for a mirrored copy, with a warning that the mirror fits much
    better (a flipped header); allow_reflection=True recovers the rotoreflection exactly."""
    mesh = datasets.sample_mesh()
    R = random_rotoreflection(rng, True)
    moved = moved_mesh(mesh, R, np.zeros(3))
    for res in (invpose.align(mesh, moved), invpose.align(mesh, moved, proper_only=True)):
        assert np.linalg.det(res.rotation) > 0 and not res.reflection
        assert any("mirrored alignment fits much better" in w for w in res.warnings)
    full = invpose.align(mesh, moved, allow_reflection=True)
    assert full.reflection and angle_between(R, full.rotation) < 1e-6


def test_proper_copy_gives_no_mirror_warning(rng):
    mesh = datasets.sample_mesh()
    res = invpose.align(mesh, moved_mesh(mesh, random_rotoreflection(rng, False), np.ones(3)))
    assert not any("mirrored" in w for w in res.warnings)


def test_degenerate_alignment_reports_reason(mesh_dir):
    sphere = trimesh.load(mesh_dir / "unit_sphere.STL")
    res = invpose.align(sphere, sphere)
    assert res.degenerate and res.reason
    assert np.all(np.isnan(res.rotation))


def test_different_objects_have_large_invariant_distance():
    res = invpose.align(datasets.sample_mesh("asymmetric"), datasets.sample_mesh("isotropic"))
    assert res.invariant_distance > 1e-2
    assert any("congruent" in w for w in res.warnings)


@pytest.mark.parametrize("name", ["bunny.ply", "chair_model.obj", "rabbit.obj"])
def test_resliced_masks_of_nearly_symmetric_shapes_are_never_confidently_wrong(mesh_dir, rng, name):
    """Binary masks (40 voxels across) resliced with nearest neighbour: third-order signs and parity
    are fragile there (closed forms alone were off by 180 degrees); the hypothesis test on the moment
    residual must either land within 2 degrees or report the alignment as degenerate."""
    mesh = trimesh.load(mesh_dir / name, force="mesh")
    va = invpose.Volume(np.pad(mesh.voxelized(mesh.extents.max() / 40).matrix.astype(np.float32), 15))
    c = datasets.volume_center(va.shape)
    for _ in range(3):
        R = random_rotoreflection(rng)
        vb = datasets.rotoreflected_volume(va, R, c - R @ c, order=0)
        res = invpose.align(va, vb, allow_reflection=True)
        assert res.degenerate or angle_between(R, res.rotation) < 2.0, (res.method, res.ambiguity)


def test_different_objects_are_aligned_with_warnings_not_called_symmetric(mesh_dir):
    """Non-congruent inputs (a template and another shape): a best fit with warnings, exit 0 in the CLI."""
    a = trimesh.load(mesh_dir / "chair_model.obj", force="mesh")
    b = trimesh.load(mesh_dir / "rabbit.obj", force="mesh")
    res = invpose.align(a, b)
    assert not res.degenerate
    assert res.invariant_distance > 0.05 and any("congruent" in w for w in res.warnings)


def test_mirror_check_refines_only_when_a_mirrored_start_is_close(rng, monkeypatch):
    """A clear rigid fit of a chiral object (noisy points) skips refining the mirrored candidates; a
    mirrored copy still refines them and warns (the gate is on the closed-form starts)."""
    import importlib

    align_mod = importlib.import_module("invpose.objects3d.align")
    refined = []  # per hypothesis search: did it refine anything (None: every start was above its bound)
    real = align_mod.best_hypothesis
    monkeypatch.setattr(align_mod, "best_hypothesis",
                        lambda *a, **k: refined.append(real(*a, **k)) or refined[-1])
    X, _ = datasets.sample_points("asymmetric", 400, seed=3)
    R = random_rotoreflection(rng, False)
    noisy = X @ R.T + 1.0 + rng.normal(0, 0.01, X.shape)
    res = invpose.align(X, noisy)
    assert angle_between(res.rotation, R) < 1.0
    assert len(refined) == 2 and refined[0] is not None and refined[1] is None  # the rigid search only
    refined.clear()
    mirrored = (X * [-1.0, 1.0, 1.0]) @ R.T + rng.normal(0, 0.01, X.shape)
    res = invpose.align(X, mirrored)
    assert len(refined) == 2 and None not in refined
    assert any("mirrored alignment fits much better" in w for w in res.warnings)
