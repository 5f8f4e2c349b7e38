"""align on data as scanners give it: background noise, other fields of view, intensity scales, negative
values, masks, rigid by default, one density mode for both inputs, rotation-invariant classical norms.

Small generated data only: an analytic asymmetric blob object (datasets.sample_blobs) sampled on two
different grids, with Rician background noise, written as NIfTI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import nibabel
import numpy as np
import pytest
import trimesh

import invpose
from invpose import datasets
from invpose.errors import InputError
from invpose.moments.spherical import invariant_norm, spherical_moment_set, transform_moment_set
from invpose.objects3d.invariants import compute_invariants
from invpose.rotations import angle_between, random_rotoreflection

from helpers import moved_mesh, phantom


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "invpose", *args], capture_output=True, text=True, timeout=300)


def _rician(x: np.ndarray, sigma: float, rng: np.random.Generator) -> np.ndarray:
    return np.hypot(x + rng.normal(0, sigma, x.shape), rng.normal(0, sigma, x.shape)).astype(np.float32)


def _grid(shape: tuple[int, int, int], affine: np.ndarray) -> np.ndarray:
    ijk = np.stack(np.indices(shape, dtype=float), -1)
    return ijk @ affine[:3, :3].T + affine[:3, 3]


@pytest.fixture(scope="module")
def scan_pair(tmp_path_factory) -> tuple[Path, Path, np.ndarray, np.ndarray, np.ndarray]:
    """A: 40^3 at 2 mm; B: the phantom moved by 100 deg about a tilted axis, on a 2.5 mm grid with a
    wider field of view on one side; Rician background noise (3% of the peak), B's intensity x40."""
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(11)
    shape_a, aff_a = (40, 40, 40), np.diag([2.0, 2.0, 2.0, 1.0])
    c = np.array([39.0, 39.0, 39.0])
    axis = np.array([1.0, 2.0, -0.5]) / np.linalg.norm([1.0, 2.0, -0.5])
    R = Rotation.from_rotvec(np.radians(100) * axis).as_matrix()
    t = c - R @ c + np.array([6.0, -4.0, 3.0])
    aff_b = np.diag([2.5, 2.5, 2.5, 1.0])
    aff_b[:3, 3] = R @ c + t - 2.5 * np.array([20.0, 20.0, 20.0])
    shape_b = (52, 40, 40)
    a = phantom(_grid(shape_a, aff_a))
    b = phantom((_grid(shape_b, aff_b) - t) @ R)  # b(x) = a(R^T (x - t))
    folder = tmp_path_factory.mktemp("scans")
    pa, pb = folder / "a.nii.gz", folder / "b.nii.gz"
    nibabel.save(nibabel.Nifti1Image(_rician(a, 0.03, rng), aff_a), pa)
    nibabel.save(nibabel.Nifti1Image(40.0 * _rician(b, 0.03, rng), aff_b), pb)
    return pa, pb, R, t, c


def _err(res, R, t, c) -> tuple[float, float]:
    return angle_between(R, res.rotation), float(np.linalg.norm(res.rotation @ c + res.translation - (R @ c + t)))


def test_noisy_scans_with_other_field_of_view_align_by_default(scan_pair):
    """The background model is on for NIfTI files: within 1.5 deg / 1.5 mm. On raw values the noise box
    dominates the moments; the answer is then checked against the images, and is either still within
    3 deg or reported as undetermined, never confidently wrong."""
    pa, pb, R, t, c = scan_pair
    res = invpose.align(str(pa), str(pb))
    deg, mm = _err(res, R, t, c)
    assert deg < 1.5 and mm < 1.5, (deg, mm)
    assert all(i["background"] is not None and 0 < i["background"]["kept_fraction"] < 0.7 for i in res.inputs)
    raw = invpose.align(str(pa), str(pb), background=None)
    assert raw.degenerate or _err(raw, R, t, c)[0] < 3.0, (_err(raw, R, t, c), raw.verification)


def test_cli_json_reports_inputs_refine_uncertainty_and_matrix(scan_pair):
    pa, pb, R, t, _ = scan_pair
    p = run("align", str(pa), str(pb), "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["units"] == "mm"
    assert [i["mode"] for i in out["inputs"]] == ["volume", "volume"]
    assert all(set(i["background"]) >= {"level", "kept_fraction"} and i["mask"] is None for i in out["inputs"])
    assert out["refine"]["method"] == "moments" and out["refine"]["metric_after"] <= out["refine"]["metric_before"]
    assert out["uncertainty"]["rotation_deg"] > 0 and out["uncertainty"]["translation"] > 0
    M = np.array(out["matrix"])
    assert np.allclose(M[:3, :3], out["rotation"]) and np.allclose(M[:3, 3], out["translation"])
    assert np.allclose(M[3], [0, 0, 0, 1])
    assert np.linalg.det(M[:3, :3]) > 0 and out["reflection"] is False


def test_intensity_scale_does_not_change_the_answer(scan_pair, tmp_path):
    """B x0.5, x2 and x1000 stored as int16: answers within 0.05 deg of x1 (each input normalized by its own mass)."""
    pa, pb, *_ = scan_pair
    img = nibabel.load(pb)
    data = np.asarray(img.dataobj, dtype=np.float32)
    base = invpose.align(str(pa), str(pb))
    scaled = {"half": data * 0.5, "double": data * 2.0, "int16": np.round(data * (1000.0 / 40.0)).astype(np.int16)}
    for name, arr in scaled.items():
        f = tmp_path / f"{name}.nii.gz"
        nibabel.save(nibabel.Nifti1Image(arr, img.affine), f)
        r = invpose.align(str(pa), str(f))
        assert angle_between(base.rotation, r.rotation) < 0.05, name


def test_arrays_use_raw_values_and_scanner_volumes_the_background_model(scan_pair):
    pa, *_ = scan_pair
    vol = invpose.io.load(pa)
    data = np.asarray(vol.data)
    auto = invpose.pose(pa)
    raw = invpose.pose(data, affine=vol.affine)
    assert not np.allclose(auto.translation, raw.translation, atol=1e-3)
    moved = invpose.pose(data, affine=vol.affine, background="auto")
    assert np.allclose(moved.translation, auto.translation, atol=1e-9)


def test_small_negative_mass_is_kept_with_a_warning_large_is_refused(tmp_path):
    v = phantom(_grid((24, 24, 24), np.diag([3.3, 3.3, 3.3, 1.0])))
    small, large = v.copy(), v.copy()
    small[0, 0, :4] = -0.01
    large[10:14, 6:10, 10:14] = -1.5  # ~9% of the positive mass, inside the object
    np.save(tmp_path / "small.npy", small)
    np.save(tmp_path / "large.npy", large)
    res = invpose.align(tmp_path / "small.npy", tmp_path / "small.npy")
    assert any("negative voxel values" in w for w in res.warnings)
    p = run("align", str(tmp_path / "large.npy"), str(tmp_path / "large.npy"))
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1
    assert "--signed" in p.stderr and "--background" in p.stderr
    assert run("align", str(tmp_path / "large.npy"), str(tmp_path / "large.npy"), "--signed").returncode in (0, 3)
    large = str(tmp_path / "large.npy")
    assert run("align", large, large, "--background", "auto").returncode in (0, 3)


def test_spline_resampled_scanner_volume_with_negative_values_works_by_default(tmp_path):
    """B: A's noisy scan resliced by a cubic spline (undershoot kept) plus Gaussian noise: negative
    values, accepted by default for a NIfTI file (they fall below the background level)."""
    rng = np.random.default_rng(3)
    aff = np.diag([2.0, 2.0, 2.0, 1.0])
    a = _rician(phantom(_grid((40, 40, 40), aff)), 0.02, rng)
    R = random_rotoreflection(np.random.default_rng(2), False)
    c = np.array([39.0, 39.0, 39.0])
    b = datasets.rotoreflected_volume(invpose.Volume(a, aff, signed=True), R, c - R @ c, order=3).data
    b = (b + rng.normal(0, 0.02, b.shape)).astype(np.float32)
    assert (-b[b < 0].sum()) / b[b > 0].sum() > 0.01  # more than the raw-value tolerance
    nibabel.save(nibabel.Nifti1Image(a, aff), tmp_path / "a.nii")
    nibabel.save(nibabel.Nifti1Image(b, aff), tmp_path / "b.nii")
    p = run("align", str(tmp_path / "a.nii"), str(tmp_path / "b.nii"), "--json")
    assert p.returncode == 0, p.stderr
    assert angle_between(R, np.array(json.loads(p.stdout)["rotation"])) < 1.0


def test_mask_restricts_and_bad_masks_are_one_line_exit_2(scan_pair, tmp_path):
    pa, pb, R, t, c = scan_pair
    img = nibabel.load(pa)
    m = np.zeros(img.shape, np.uint8)
    m[2:38, 2:38, 2:38] = 1
    nibabel.save(nibabel.Nifti1Image(m, img.affine), tmp_path / "mask_a.nii.gz")
    p = run("align", str(pa), str(pb), "--mask", str(tmp_path / "mask_a.nii.gz"), "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["inputs"][0]["mask"].endswith("mask_a.nii.gz") and out["inputs"][1]["mask"] is None
    bad = tmp_path / "bad_mask.nii.gz"
    nibabel.save(nibabel.Nifti1Image(np.ones((7, 8, 9), np.uint8), img.affine), bad)
    empty = tmp_path / "empty_mask.nii.gz"
    nibabel.save(nibabel.Nifti1Image(np.zeros(img.shape, np.uint8), img.affine), empty)
    for args in (["--mask", str(bad)], ["--mask", str(empty)], ["--background", "1e9"], ["--background", "nan"],
                 ["--background", "auto,auto,auto"]):
        q = run("align", str(pa), str(pb), *args)
        assert q.returncode == 2, (args, q.stderr)
        assert len(q.stderr.strip().splitlines()) == 1 and "Traceback" not in q.stderr


def test_rigid_by_default_on_a_mirror_symmetric_object(rng):
    """A left-right symmetric object turned by a known rotation: with reflections allowed the parity is
    undetermined (degenerate); the default rigid alignment is well determined and right."""
    X, w = datasets.sample_points("asymmetric", 400, seed=4)
    X = np.vstack([X, X * [-1.0, 1.0, 1.0]])
    w = np.concatenate([w, w])
    R = random_rotoreflection(rng, False)
    Y = X @ R.T + [1.0, 2.0, 3.0]
    res = invpose.align(X, Y, weights=w)
    assert not res.degenerate and angle_between(R, res.rotation) < 1e-6 and not res.reflection
    full = invpose.align(X, Y, weights=w, allow_reflection=True)
    assert full.degenerate


def test_one_density_mode_for_both_meshes(mesh_dir, rng):
    """An open mesh against its watertight re-export: both measured as surfaces, <= 0.01 deg."""
    mesh = trimesh.load(mesh_dir / "rabbit.obj", force="mesh")
    R = random_rotoreflection(rng, False)
    copy = moved_mesh(mesh, R, rng.uniform(-1, 1, 3))
    copy.merge_vertices()
    if not (copy.is_watertight and not mesh.is_watertight):
        pytest.skip("the re-export is not watertight here: nothing to decide")
    res = invpose.align(mesh, copy)
    assert [i["mode"] for i in res.inputs] == ["surface", "surface"]
    assert angle_between(R, res.rotation) < 0.01


def test_classical_norms_are_rotation_invariant(mesh_dir, rng):
    mesh = trimesh.load(mesh_dir / "bunny.ply", force="mesh")
    a = compute_invariants(mesh, 6, mode="surface")
    b = compute_invariants(moved_mesh(mesh, random_rotoreflection(rng), rng.normal(size=3)), 6, mode="surface")
    assert np.allclose(a.norms, b.norms, rtol=1e-10)
    X = rng.normal(size=(50, 3)) * [1, 2, 3]
    F = spherical_moment_set(invpose.central_moments(X, order=5), 5)
    G = transform_moment_set(F, random_rotoreflection(rng))
    for k in F:
        assert invariant_norm(G[k]) == pytest.approx(invariant_norm(F[k]), rel=1e-12, abs=1e-12)


def test_demo_moves_by_a_proper_rotation_unless_reflections_are_allowed():
    out = json.loads(run("align", "--json", "--seed", "3").stdout)
    assert out["demo"]["true_reflection"] is False and out["reflection"] is False
    flips = [json.loads(run("align", "--json", "--seed", str(s), "--allow-reflection").stdout)["demo"][
                 "true_reflection"]
             for s in range(6)]
    assert any(flips)


def test_intensity_finish_needs_volumes_and_simpleitk(mesh_dir, monkeypatch):
    mesh = datasets.sample_mesh()
    with pytest.raises(InputError, match="two volumes"):
        invpose.align(mesh, mesh, refine="intensity")
    with pytest.raises(InputError, match="refine must be"):
        invpose.align(mesh, mesh, refine="bogus")
    monkeypatch.setitem(sys.modules, "SimpleITK", None)  # import SimpleITK -> ImportError, as if not installed
    v = datasets.sample_volume(shape=(20, 20, 20))
    with pytest.raises(InputError, match=r"invpose\[medical\]"):
        invpose.align(v, v, refine="intensity")


def test_misspelt_options_are_type_errors():
    v = datasets.sample_volume(shape=(16, 16, 16))
    with pytest.raises(TypeError):
        invpose.pose(v, spacings=(2, 2, 2))
    with pytest.raises(TypeError):
        invpose.align(v, v, backgrond="auto")


def test_save_transform_and_resample_from_the_cli(scan_pair, tmp_path):
    """--save-transform writes an ITK transform SimpleITK reads (A fixed, B moving, LPS for NIfTI):
    it maps A's points (LPS) to B's; --resample writes B on A's grid; neither may overwrite an input."""
    sitk = pytest.importorskip("SimpleITK")
    pa, pb, R, t, c = scan_pair
    tfm, res_file = tmp_path / "a_to_b.tfm", tmp_path / "b_in_a.nii.gz"
    p = run("align", str(pa), str(pb), "--save-transform", str(tfm), "--resample", str(res_file), "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    tx = sitk.ReadTransform(str(tfm))
    F = np.diag([-1.0, -1.0, 1.0])
    x_a = c + np.array([10.0, -5.0, 3.0])
    x_b = np.array(out["rotation"]) @ x_a + np.array(out["translation"])
    assert np.allclose(tx.TransformPoint((F @ x_a).tolist()), F @ x_b, atol=1e-6)
    img = nibabel.load(res_file)
    assert img.shape == nibabel.load(pa).shape and np.allclose(img.affine, nibabel.load(pa).affine)
    for target in (pa, pb):
        q = run("align", str(pa), str(pb), "--resample", str(target))
        assert q.returncode == 2 and len(q.stderr.strip().splitlines()) == 1


def _ball(centre: np.ndarray, radius: float = 9.0, n: int = 32, ss: int = 4) -> np.ndarray:
    """An anti-aliased voxel ball (ss^3 supersampling): isotropic up to its sampling noise."""
    g = (np.arange(n * ss) + 0.5) / ss - 0.5
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")
    m = ((X - centre[0]) ** 2 + (Y - centre[1]) ** 2 + (Z - centre[2]) ** 2 <= radius**2).astype(np.float32)
    return m.reshape(n, ss, n, ss, n, ss).mean(axis=(1, 3, 5))


def test_isotropic_voxel_balls_are_undetermined_not_confidently_wrong():
    """Two anti-aliased balls at off-grid centres: whatever the sampling noise, exit 3 (before: 109-174 deg, exit 0)."""
    rng = np.random.default_rng(8)
    for _ in range(4):
        res = invpose.align(_ball(15.5 + rng.uniform(-1, 1, 3)), _ball(15.5 + rng.uniform(-1, 1, 3)))
        assert res.degenerate and "isotropic" in res.reason
    # the hardening sweep's case that fitted well by chance (116 deg, residual 0.08, uncertainty 1 deg)
    g = np.arange(32.0)
    X, Y, Z = np.meshgrid(g, g, g, indexing="ij")

    def soft(c: list[float]) -> np.ndarray:
        return np.clip(9.5 - np.sqrt((X - c[0]) ** 2 + (Y - c[1]) ** 2 + (Z - c[2]) ** 2), 0, 1).astype(np.float32)

    res = invpose.align(soft([15.01, 15.39, 15.509]), soft([15.607, 16.491, 16.085]))
    assert res.degenerate and "isotropic within its sampling noise" in res.reason
