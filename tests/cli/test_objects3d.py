"""The CLI contract of ARCHITECTURE.md for align / invariants / moments, through a subprocess."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from invpose import datasets
from invpose.rotations import angle_between, random_rotoreflection


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "invpose", *args], capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("sample", ["asymmetric", "isotropic"])
def test_align_demo_json(sample):
    p = run("align", "--json", "--seed", "7", "--sample", sample)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    keys = ("rotation", "translation", "reflection", "degenerate", "conditioning", "invariant_distance", "warnings")
    for key in keys:
        assert key in out
    assert out["degenerate"] is False
    assert out["demo"]["rotation_error_deg"] < 1e-6
    assert angle_between(np.array(out["rotation"]), np.array(out["demo"]["true_rotation"])) < 1e-6
    assert out["reflection"] == out["demo"]["true_reflection"]


def test_align_demo_text():
    p = run("align", "--seed", "1")
    assert p.returncode == 0, p.stderr
    assert "recovered rotation" in p.stdout and "error: rotation" in p.stdout


def test_align_two_files_and_inputs_untouched(tmp_path: Path, rng):
    mesh = datasets.sample_mesh()
    R = random_rotoreflection(rng, True)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [1.0, -2.0, 0.5]
    moved = mesh.copy()
    moved.apply_transform(T)
    a, b = tmp_path / "a.stl", tmp_path / "b.ply"
    mesh.export(a)
    moved.export(b)
    digest = {f: hashlib.sha256(f.read_bytes()).hexdigest() for f in (a, b)}
    p = run("align", str(a), str(b), "--json", "--mode", "solid", "--allow-reflection")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert angle_between(np.array(out["rotation"]), R) < 1e-4  # STL stores float32 vertices
    assert np.allclose(out["translation"], [1.0, -2.0, 0.5], atol=1e-4)
    assert out["reflection"] is True
    assert {f: hashlib.sha256(f.read_bytes()).hexdigest() for f in (a, b)} == digest


def test_align_symmetric_object_exits_3(mesh_dir):
    f = str(mesh_dir / "unit_sphere.STL")
    p = run("align", f, f, "--json")
    assert p.returncode == 3
    out = json.loads(p.stdout)
    assert out["degenerate"] is True and out["reason"]


def test_invariants_json(mesh_dir):
    p = run("invariants", str(mesh_dir / "bunny.ply"), "--order", "5", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["order"] == 5 and out["degenerate"] is False
    assert len(out["invariants"]) == len(out["labels"]) > 20
    q = run("invariants", str(mesh_dir / "unit_sphere.STL"), "--json")
    assert q.returncode == 3 and json.loads(q.stdout)["degenerate"] is True


def test_moments_json(tmp_path: Path, rng):
    pts = rng.normal(size=(20, 3))
    f = tmp_path / "p.npy"
    np.save(f, pts)
    p = run("moments", str(f), "--order", "3", "--json")
    assert p.returncode == 0, p.stderr
    M = np.array(json.loads(p.stdout)["moments"])
    assert M.shape == (4, 4, 4)
    assert np.isclose(M[0, 0, 0], 20) and np.isclose(M[1, 0, 0], pts[:, 0].sum())
    assert M[3, 1, 0] == 0.0
    c = run("moments", str(f), "--order", "2", "--central", "--json")
    Mc = np.array(json.loads(c.stdout)["moments"])
    assert abs(Mc[1, 0, 0]) < 1e-12


@pytest.mark.parametrize(
    "make, args",
    [
        (None, ["align", "/nonexistent/a.nii.gz", "/nonexistent/b.nii.gz"]),
        ("nan", ["invariants", "{f}"]),
        ("flat", ["moments", "{f}"]),
        ("zeros", ["invariants", "{f}"]),
        (None, ["align", "only_one_file.stl"]),
        (None, ["invariants"]),
        ("points", ["invariants", "{f}", "--order", "2"]),
    ],
)
def test_bad_input_exits_2_with_one_line(tmp_path: Path, make, args):
    f = tmp_path / "x.npy"
    if make == "nan":
        a = np.ones((8, 8, 8))
        a[1, 2, 3] = np.nan
        np.save(f, a)
    elif make == "flat":
        np.save(f, np.ones((5, 5)))
    elif make == "zeros":
        np.save(f, np.zeros((4, 4, 4)))
    elif make == "points":
        np.save(f, np.random.default_rng(0).normal(size=(10, 3)))
    p = run(*[a.format(f=f) for a in args], "--json")
    assert p.returncode == 2
    assert p.stdout == ""
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr


def test_align_nifti_uses_the_affine_world_coordinates(tmp_path: Path, rng):
    """Same voxels, affine_b = [R t] @ affine_a (negative-determinant affine_a): align must return (R, t)
    in world mm, with no resampling involved."""
    import nibabel as nib

    vol = datasets.sample_volume("asymmetric", (40, 44, 36))
    aff_a = np.array([[0.0, 1.2, 0.0, -20.0], [-0.9, 0.0, 0.0, 15.0], [0.0, 0.0, 1.5, -7.0], [0, 0, 0, 1.0]])
    R = random_rotoreflection(rng, False)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [5.0, -3.0, 12.0]
    fa, fb = tmp_path / "a.nii.gz", tmp_path / "b.nii.gz"
    nib.save(nib.Nifti1Image(np.asarray(vol.data, dtype=np.float32), aff_a), fa)
    nib.save(nib.Nifti1Image(np.asarray(vol.data, dtype=np.float32), T @ aff_a), fb)
    # NIfTI stores the affine in float32: compare with the motion between the stored affines
    stored = np.linalg.solve(nib.load(fa).affine.T, nib.load(fb).affine.T).T  # affine_b @ inv(affine_a)
    assert angle_between(stored[:3, :3], R) < 1e-4
    p = run("align", str(fa), str(fb), "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    # the stored motion is orthogonal only to float32 rounding (~1e-7): 1e-5 deg is that, not noise
    assert angle_between(np.array(out["rotation"]), stored[:3, :3]) < 1e-5
    assert np.allclose(out["translation"], stored[:3, 3], atol=1e-6)
    assert out["reflection"] is False
