"""The intensity finish (SimpleITK Mattes MI), ITK/FSL transform files, resampling into A's grid."""

from __future__ import annotations

import sys

import nibabel as nib
import numpy as np
import pytest
from scipy import ndimage
from scipy.spatial.transform import Rotation

from invpose.datasets import GaussianBlobs
from invpose.density import Volume
from invpose.errors import InputError
from invpose.objects3d import intensity
from invpose.objects3d._itk import image_from_volume
from invpose.objects3d.intensity import (
    RAS_TO_LPS,
    refine_intensity,
    resample_into,
    save_transform,
    write_nifti,
)

sitk = pytest.importorskip("SimpleITK")

SHAPE = (48, 48, 48)


def _phantom() -> GaussianBlobs:
    """Eight anisotropic Gaussian blobs 4-10 mm wide in a 96 mm cube: an asymmetric object with
    grey-level structure (the built-in sample blobs are a few voxels wide at 48^3, too little for MI)."""
    rng = np.random.default_rng(0)
    rots = Rotation.random(8, random_state=1).as_matrix()
    sig = rng.uniform(4.0, 10.0, (8, 3))
    cov = np.einsum("kij,kj,klj->kil", rots, sig**2, rots)
    return GaussianBlobs(rng.uniform(-22, 22, (8, 3)), cov, rng.uniform(0.3, 1.0, 8))


def _grid(spacing: float, origin, direction=None) -> np.ndarray:
    aff = np.eye(4)
    aff[:3, :3] = np.asarray(np.eye(3) if direction is None else direction) * spacing
    aff[:3, 3] = origin
    return aff


#: A mirrored (det < 0), oblique grid: the moving image's axes are neither the world's nor right-handed.
OBLIQUE = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix() @ np.diag([1.0, -1.0, 1.0])


def _errors(r, t, r_true, t_true, centre):
    deg = np.degrees(Rotation.from_matrix(r @ r_true.T).magnitude())
    return deg, float(np.linalg.norm(r @ centre + t - (r_true @ centre + t_true)))


@pytest.fixture(scope="module")
def pair():
    """A on an axis-aligned 2 mm grid, B = A moved by 40 deg / 4 mm, sampled exactly on an oblique,
    mirrored 2.1 mm grid; and B' = A carried by a rotoreflection onto the same grid."""
    blobs = _phantom()
    axis = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    r_true = Rotation.from_rotvec(np.radians(40) * axis).as_matrix()
    t_true = np.array([3.0, -2.0, 1.0])
    aff_a = _grid(2.0, [-47.0, -47.0, -47.0])
    aff_b = _grid(2.1, OBLIQUE @ np.full(3, -49.35) + t_true, OBLIQUE)
    a = blobs.sample(SHAPE, aff_a, np.float32)
    b = blobs.moved(r_true, t_true).sample(SHAPE, aff_b, np.float32)
    mirrored = r_true @ np.diag([1.0, -1.0, 1.0])  # a start that is a reflection stays one
    b_mirror = blobs.moved(mirrored, t_true).sample(SHAPE, aff_b, np.float32)
    return a, b, r_true, t_true, b_mirror, mirrored


def test_image_has_the_volume_geometry():
    """Index -> physical point and the voxel values of the SimpleITK image match the Volume's affine."""
    rng = np.random.default_rng(3)
    data = rng.random((5, 6, 7)).astype(np.float32)
    aff = _grid(1.5, [10.0, -3.0, 2.0], OBLIQUE) @ np.diag([1.0, 0.8, 1.2, 1.0])
    img = image_from_volume(Volume(data, affine=aff))
    for idx in [(0, 0, 0), (4, 1, 6), (2, 5, 3)]:
        assert np.allclose(img.TransformIndexToPhysicalPoint(idx), (aff @ [*idx, 1.0])[:3], atol=1e-9)
        assert img.GetPixel(idx) == data[idx]


def test_sheared_affine_is_an_input_error():
    aff = np.eye(4)
    aff[0, 1] = 0.5
    with pytest.raises(InputError, match="sheared"):
        image_from_volume(Volume(np.ones((4, 4, 4)), affine=aff))


@pytest.mark.parametrize("offset_deg, offset_mm, reflection", [(3.0, 2.0, False), (-2.5, 1.5, True)])
def test_finish_recovers_the_true_pose(pair, offset_deg, offset_mm, reflection):
    """From a start 2.5-3 deg and 1.5-2 mm off the truth to < 0.2 deg and < 0.3 mm; the metric improves."""
    a, b, r_true, t_true = pair[:4]
    if reflection:
        b, r_true = pair[4], pair[5]
    centre = np.zeros(3)  # the phantom's frame centre; the finish rotates about A's centroid
    axis = np.array([1.0, -1.0, 1.0]) / np.sqrt(3)
    r0 = Rotation.from_rotvec(np.radians(offset_deg) * axis).as_matrix() @ r_true
    t0 = t_true + (r_true - r0) @ centre + np.array([offset_mm, 0.0, 0.0])
    assert _errors(r0, t0, r_true, t_true, centre) == pytest.approx((abs(offset_deg), offset_mm))
    res = refine_intensity(a, b, r0, t0)
    deg, mm = _errors(res.rotation, res.translation, r_true, t_true, centre)
    assert deg < 0.2 and mm < 0.3, (deg, mm)
    assert res.improved and res.metric_after < res.metric_before < 0
    assert res.moved_deg == pytest.approx(abs(offset_deg), abs=0.2)
    assert res.iterations > 0 and np.linalg.det(res.rotation) == pytest.approx(-1.0 if reflection else 1.0)
    c_a = a.data.reshape(-1) @ np.stack(np.indices(SHAPE), -1).reshape(-1, 3) / a.data.sum() * 2.0 - 47.0
    assert np.allclose(res.centre, c_a, atol=1e-3)  # default centre: A's intensity centroid


def test_finish_is_reproducible(pair):
    a, b, r_true, t_true = pair[:4]
    r0 = Rotation.from_rotvec([0.03, 0.0, -0.02]).as_matrix() @ r_true
    one, two = (refine_intensity(a, b, r0, t_true, shrink_factors=(4,), smoothing_sigmas=(2.0,)) for _ in range(2))
    # equal up to the order of ITK's threaded sums (a wall-clock seed differs by ~0.05 deg here)
    assert np.allclose(one.rotation, two.rotation, atol=1e-12)
    assert np.allclose(one.translation, two.translation, atol=1e-9)


def test_a_worse_finish_keeps_the_start(pair, monkeypatch):
    """When the metric did not improve, the start pose comes back with improved=False."""
    a, b, r_true, t_true = pair[:4]
    values = iter([-1.0, -0.5])  # before, after: the finish made the metric worse
    monkeypatch.setattr(intensity, "_evaluate", lambda *args: next(values))
    r0 = Rotation.from_rotvec([0.05, 0.0, 0.0]).as_matrix() @ r_true
    res = refine_intensity(a, b, r0, t_true, shrink_factors=(4,), smoothing_sigmas=(2.0,), iterations=5)
    assert not res.improved
    assert np.array_equal(res.rotation, r0) and np.array_equal(res.translation, t_true)
    assert res.metric_after == res.metric_before == -1.0 and res.moved_deg == 0.0 and res.moved_mm == 0.0


def test_background_and_mask_are_applied(pair):
    """The density fed to ITK is max(data - level, 0) * mask."""
    a = pair[0]
    mask = np.zeros(SHAPE, bool)
    mask[:30] = True
    v = Volume(a.data, affine=a.affine, background=0.1, mask=mask)
    arr = sitk.GetArrayFromImage(image_from_volume(v)).transpose(2, 1, 0)
    assert np.array_equal(arr, np.where(mask, np.maximum(a.data - np.float32(0.1), 0), 0))


def test_bad_inputs_are_input_errors(pair):
    a, b, r_true, t_true = pair[:4]
    with pytest.raises(InputError, match="two volumes"):
        refine_intensity(a, np.zeros((5, 3)), r_true, t_true)
    with pytest.raises(InputError, match="orthogonal"):
        refine_intensity(a, b, 2 * r_true, t_true)
    with pytest.raises(InputError, match="wall clock"):
        refine_intensity(a, b, r_true, t_true, seed=0)
    with pytest.raises(InputError, match="cannot start from this pose: All samples map outside"):
        refine_intensity(a, b, r_true, t_true + 1000.0)  # no overlap


def test_missing_simpleitk_names_the_extra(pair, monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "SimpleITK", None)  # import SimpleITK -> ImportError
    a, b, r_true, t_true = pair[:4]
    with pytest.raises(InputError, match=r"pip install 'invpose\[medical\]'"):  # quoted: zsh globs [..]
        refine_intensity(a, b, r_true, t_true)
    # transform files need no SimpleITK any more (nitransforms, a core dependency): issue 23
    out = save_transform(tmp_path / "t.tfm", r_true, t_true, lps=True)
    assert out.read_text().splitlines()[2] == "Transform: AffineTransform_double_3_3"


def _random_motion(seed: int, proper: bool = True):
    rng = np.random.default_rng(seed)
    r = Rotation.random(random_state=seed).as_matrix()
    if not proper:
        r = r @ np.diag([1.0, 1.0, -1.0])
    return r, rng.normal(0, 20, 3), rng.normal(0, 50, (5, 3))


@pytest.mark.parametrize("suffix", [".tfm", ".txt"])
@pytest.mark.parametrize("lps", [True, False])
@pytest.mark.parametrize("proper", [True, False])
def test_itk_transform_round_trip(tmp_path, suffix, lps, proper):
    """ReadTransform(file).TransformPoint maps A points to B points (in LPS: F x_a -> F (R x_a + t))."""
    r, t, x_a = _random_motion(7, proper)
    out = save_transform(tmp_path / f"a_to_b{suffix}", r, t, lps=lps)
    assert out.read_text().startswith("#Insight Transform File V1.0")
    tx = sitk.ReadTransform(str(out))
    f = RAS_TO_LPS if lps else np.eye(3)
    for x in x_a:
        assert np.allclose(tx.TransformPoint(f @ x), f @ (r @ x + t), atol=1e-9)
    assert sorted(p.name for p in tmp_path.iterdir()) == [out.name]  # no temporary left behind


def _nifti_pair():
    a = Volume(np.ones((20, 24, 18), np.float32), affine=_grid(2.0, [-20.0, -24.0, -18.0]))  # det > 0
    b = Volume(np.ones((30, 22, 26), np.float32), affine=_grid(1.5, [30.0, -15.0, 10.0], OBLIQUE))  # det < 0
    return a, b


def test_flirt_matrix_matches_fslpy(tmp_path):
    """The .mat is fslpy's toFlirt of the world map B -> A, with B the input and A the reference."""
    flirt = pytest.importorskip("fsl.transform.flirt")
    fsl_image = pytest.importorskip("fsl.data.image")
    a, b = _nifti_pair()
    r, t, _ = _random_motion(11)
    out = save_transform(tmp_path / "b_to_a.mat", r, t, lps=True, fixed=a, moving=b)
    ref, src = (fsl_image.Image(nib.Nifti1Image(v.data, v.affine)) for v in (a, b))
    w = np.eye(4)
    w[:3, :3], w[:3, 3] = r.T, -r.T @ t  # x_a = R^T (x_b - t)
    expected = flirt.toFlirt(w, src, ref, from_="world", to="world")
    assert np.allclose(np.loadtxt(out), expected, atol=1e-9)
    # and back: FLIRT's matrix carries B's voxel 0 onto A's world point R^T (x_b - t)
    back = flirt.fromFlirt(np.loadtxt(out), src, ref, from_="voxel", to="world")
    assert np.allclose(back[:3, 3], r.T @ (b.affine[:3, 3] - t), atol=1e-9)


def test_mat_needs_both_grids(tmp_path):
    with pytest.raises(InputError, match="both volumes"):
        save_transform(tmp_path / "x.mat", np.eye(3), np.zeros(3), lps=True)
    with pytest.raises(InputError, match="must end in"):
        save_transform(tmp_path / "x.xfm", np.eye(3), np.zeros(3), lps=True)


def test_resample_into_a_linear_field_is_exact():
    """Trilinear interpolation of a linear function is exact: out(x_a) = w . (R x_a + t) + c inside B."""
    a, b_empty = _nifti_pair()
    w, c0 = np.array([0.3, -1.2, 0.7]), 5.0
    ijk = np.stack(np.indices(b_empty.shape), -1).astype(float)
    b = Volume(ijk @ b_empty.affine[:3, :3].T @ w + b_empty.affine[:3, 3] @ w + c0, affine=b_empty.affine, signed=True)
    r = Rotation.from_rotvec([0.2, 0.1, -0.3]).as_matrix()
    centre = [(v.affine @ [*((np.array(v.shape) - 1) / 2), 1.0])[:3] for v in (a, b)]
    t = centre[1] - r @ centre[0] + [2.0, -1.0, 3.0]  # A's grid centre near B's
    out = resample_into(b, a, r, t, order=1, cval=-999.0)
    assert out.shape == a.shape and out.dtype == np.float64
    x_a = np.stack(np.indices(a.shape), -1) @ a.affine[:3, :3].T + a.affine[:3, 3]
    x_b = x_a @ r.T + t
    idx_b = (x_b - b.affine[:3, 3]) @ np.linalg.inv(b.affine[:3, :3]).T
    inside = np.all((idx_b >= 0) & (idx_b <= np.array(b.shape) - 1), axis=-1)
    outside = np.any((idx_b < -1) | (idx_b > np.array(b.shape)), axis=-1)
    assert inside.mean() > 0.1 and outside.any()
    assert np.allclose(out[inside], x_b[inside] @ w + c0, atol=1e-9)
    assert np.all(out[outside] == -999.0)


def test_write_nifti_round_trip_and_refusals(tmp_path):
    a, _ = _nifti_pair()
    data = np.arange(np.prod(a.shape), dtype=np.float32).reshape(a.shape)
    out = write_nifti(tmp_path / "b_in_a.nii.gz", data, a.affine)
    img = nib.load(out)
    assert np.array_equal(np.asarray(img.dataobj), data) and np.allclose(img.affine, a.affine)
    assert int(img.header["qform_code"]) == 2 and int(img.header["sform_code"]) == 2
    src = tmp_path / "input.nii"
    src.write_bytes(b"original")
    with pytest.raises(InputError, match="input file"):
        write_nifti(src, data, a.affine, inputs=[tmp_path / "other.nii", src])
    with pytest.raises(InputError, match="input file"):
        save_transform(src.with_suffix(".txt"), np.eye(3), np.zeros(3), lps=False, inputs=[src.with_suffix(".txt")])
    assert src.read_bytes() == b"original"
    with pytest.raises(InputError, match="must end in"):
        write_nifti(tmp_path / "x.img", data, a.affine)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b_in_a.nii.gz", "input.nii"]


def test_lps_file_resamples_like_resample_into(tmp_path):
    """End to end: SimpleITK reads the NIfTI files (in LPS) and the LPS .tfm; Resample(B, A, T) equals
    resample_into(b, a, R, t) (both trilinear)."""
    rng = np.random.default_rng(5)
    a = Volume(rng.random((16, 18, 14)).astype(np.float32), affine=_grid(2.0, [-16.0, -18.0, -14.0]))
    data = ndimage.gaussian_filter(rng.random((20, 17, 19)), 1.0).astype(np.float32)
    b = Volume(data, affine=_grid(1.8, [-10.0, 12.0, -15.0], OBLIQUE))
    r = Rotation.from_rotvec([0.15, -0.1, 0.25]).as_matrix()
    centre = [(v.affine @ [*((np.array(v.shape) - 1) / 2), 1.0])[:3] for v in (a, b)]
    t = centre[1] - r @ centre[0]
    paths = [write_nifti(tmp_path / f"{n}.nii", v.data, v.affine) for n, v in (("a", a), ("b", b))]
    tfm = save_transform(tmp_path / "a_to_b.tfm", r, t, lps=True, inputs=paths)
    img_a, img_b = (sitk.ReadImage(str(p), sitk.sitkFloat32) for p in paths)
    itk = sitk.GetArrayFromImage(sitk.Resample(img_b, img_a, sitk.ReadTransform(str(tfm)), sitk.sitkLinear, -1.0))
    ours = resample_into(b, a, r, t, order=1, cval=-1.0)
    both = (itk.transpose(2, 1, 0) != -1.0) & (ours != -1.0)
    assert both.mean() > 0.3
    assert np.allclose(itk.transpose(2, 1, 0)[both], ours[both], atol=1e-5)

