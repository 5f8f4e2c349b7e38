"""Transform files (issue 23): written by invpose, read back by each format's own reader.

The world map is ``x_b = M x_a`` (A the reference/fixed image, B the moving one, RAS mm). Each format is
written with :func:`invpose.io._transforms.write_transform` and read by the tool that defines it:
SimpleITK's ``ReadTransform`` (ITK text, HDF5 and MATLAB binary; ANTs reads the same files), fslpy's
``fromFlirt`` (FSL), nitransforms (AFNI, FreeSurfer LTA, X5). Grids: RAS, flipped-axis (LAS) and oblique.
"""

from __future__ import annotations

import sys

import nibabel as nib
import numpy as np
import pytest
from scipy import ndimage
from scipy.spatial.transform import Rotation

from invpose.density import Volume
from invpose.errors import InputError
from invpose.io._transforms import Grid, read_transform, transform_difference, transform_format, write_transform

F = np.diag([-1.0, -1.0, 1.0])
DEG, MM = 1e-6, 1e-4  # the targets


def _affine(zoom: float, origin, direction=None) -> np.ndarray:
    a = np.eye(4)
    a[:3, :3], a[:3, 3] = (np.eye(3) if direction is None else np.asarray(direction)) * zoom, origin
    return a


OBLIQUE = Rotation.from_rotvec([0.12, -0.2, 0.15]).as_matrix()
GRIDS = {  # (reference A, moving B)
    "ras": (Grid(_affine(2.0, [-20.0, -24.0, -18.0]), (20, 24, 18)),
            Grid(_affine(1.5, [30.0, -15.0, 10.0]), (30, 22, 26))),
    "las": (Grid(_affine(2.0, [20.0, -24.0, -18.0], np.diag([-1.0, 1.0, 1.0])), (20, 24, 18)),
            Grid(_affine(1.5, [30.0, -15.0, 10.0], np.diag([-1.0, 1.0, 1.0])), (30, 22, 26))),
    "oblique": (Grid(_affine(2.0, [-20.0, -24.0, -18.0], OBLIQUE), (20, 24, 18)),
                Grid(_affine(1.5, [30.0, -15.0, 10.0], OBLIQUE.T @ np.diag([-1.0, 1.0, 1.0])), (30, 22, 26))),
}


def _motion(seed: int) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = Rotation.random(random_state=seed).as_matrix()
    m[:3, 3] = np.random.default_rng(seed).normal(0, 60, 3)
    return m


def _close(m1: np.ndarray, m2: np.ndarray, ref: Grid, deg: float = DEG, mm: float = MM) -> None:
    d = transform_difference(m1, m2, ref)
    assert d["rotation_deg"] <= deg and d["displacement"]["max"] <= mm, d


def _sitk_matrix(sitk, path) -> np.ndarray:
    """SimpleITK's reading of an ITK file as a RAS world 4x4 (TransformPoint on LPS points)."""
    tx = sitk.ReadTransform(str(path))
    pts = np.vstack([np.zeros(3), 50.0 * np.eye(3)])
    y = np.array([F @ np.array(tx.TransformPoint((F @ p).tolist())) for p in pts])
    m = np.eye(4)
    m[:3, 3], m[:3, :3] = y[0], (y[1:] - y[0]).T / 50.0
    return m


@pytest.mark.parametrize("grids", list(GRIDS))
@pytest.mark.parametrize("name,fmt", [("a_to_b.tfm", None), ("a_to_b.txt", None), ("a_to_b.h5", None),
                                      ("a_to_b.mat", "itk"), ("a_to_b_ants.mat", "ants")])
def test_itk_files_read_by_simpleitk(tmp_path, grids, name, fmt):
    sitk = pytest.importorskip("SimpleITK")
    ref, mov = GRIDS[grids]
    m = _motion(3)
    out = write_transform(tmp_path / name, m, format=fmt, reference=ref, moving=mov)
    _close(_sitk_matrix(sitk, out), m, ref)
    _close(read_transform(out, format=fmt, reference=ref, moving=mov), m, ref)
    assert [p.name for p in tmp_path.iterdir()] == [name]  # no temporary left


@pytest.mark.parametrize("name", ["a_to_b.tfm", "a_to_b.h5"])
def test_itk_files_without_simpleitk_read_by_nitransforms(tmp_path, monkeypatch, name):
    """The core install (no SimpleITK): nitransforms reads ITK text as float32 (measured 1.5e-6 deg)."""
    monkeypatch.setitem(sys.modules, "SimpleITK", None)
    ref, mov = GRIDS["oblique"]
    m = _motion(4)
    out = write_transform(tmp_path / name, m, reference=ref, moving=mov)
    _close(read_transform(out, reference=ref), m, ref, deg=1e-5 if name.endswith(".tfm") else DEG)


@pytest.mark.parametrize("grids", list(GRIDS))
def test_fsl_mat_read_by_fslpy(tmp_path, grids):
    """fslpy's fromFlirt of the .mat (B the -in, A the -ref) is the world map B -> A, M^-1."""
    flirt = pytest.importorskip("fsl.transform.flirt")
    fsl_image = pytest.importorskip("fsl.data.image")
    ref, mov = GRIDS[grids]
    m = _motion(5)
    out = write_transform(tmp_path / "b_to_a.mat", m, reference=ref, moving=mov)
    src, dst = (fsl_image.Image(nib.Nifti1Image(np.zeros(g.shape, np.float32), g.affine)) for g in (mov, ref))
    world = flirt.fromFlirt(np.loadtxt(out), src, dst, from_="world", to="world")
    _close(np.linalg.inv(world), m, ref)
    _close(read_transform(out, reference=ref, moving=mov), m, ref)


@pytest.mark.parametrize("grids", list(GRIDS))
def test_afni_lta_x5_read_by_nitransforms(tmp_path, grids):
    nt = pytest.importorskip("nitransforms.linear")
    ref, mov = GRIDS[grids]
    m = _motion(6)
    for name, fmt in (("a_to_b.aff12.1D", "afni"), ("a_to_b.x5", "X5")):
        out = write_transform(tmp_path / name, m, reference=ref, moving=mov)
        xfm = nt.Affine.from_filename(str(out), fmt=fmt, reference=ref, moving=mov)
        _close(xfm.matrix, m, ref)
        _close(read_transform(out, reference=ref, moving=mov), m, ref)
    out = write_transform(tmp_path / "a_to_b.lta", m, reference=ref, moving=mov)
    # nitransforms reads the LTA matrix as float32 (measured 1.5e-6 deg); the file holds 16 digits
    _close(nt.load(str(out), fmt="lta").matrix, m, ref, deg=1e-5)
    lines = out.read_text().splitlines()
    i = lines.index("1 4 4")
    assert np.allclose(np.loadtxt(lines[i + 1:i + 5]), np.linalg.inv(m), rtol=0, atol=1e-12)  # src RAS -> dst RAS
    src = lines.index("src volume info")  # FreeSurfer: src = the moving image (--mov), dst the reference
    assert lines[src + 3].split("=")[1].split() == [str(n) for n in mov.shape]


def test_mat_by_content_and_format_names(tmp_path):
    ref, mov = GRIDS["ras"]
    m = _motion(7)
    fsl = write_transform(tmp_path / "fsl.mat", m, reference=ref, moving=mov)
    itk = write_transform(tmp_path / "itk.mat", m, format="ants", reference=ref, moving=mov)
    _close(read_transform(fsl, reference=ref, moving=mov), m, ref)
    _close(read_transform(itk, reference=ref), m, ref)  # ITK binary: no grids needed
    assert transform_format("x.mat") == "fsl" and transform_format("x.mat", "ANTs") == "itk"
    with pytest.raises(InputError, match="both volumes"):
        write_transform(tmp_path / "x.mat", m)
    with pytest.raises(InputError, match="cannot tell the transform format"):
        write_transform(tmp_path / "x.xfm", m)
    with pytest.raises(InputError, match="unknown transform format"):
        write_transform(tmp_path / "x.tfm", m, format="spm")
    with pytest.raises(InputError, match="input file"):
        write_transform(fsl, m, reference=ref, moving=mov, inputs=[fsl])
    bad = tmp_path / "bad.lta"
    bad.write_text("not a transform\n")
    with pytest.raises(InputError, match="cannot read bad.lta"):
        read_transform(bad)
    with pytest.raises(InputError, match="4x4"):
        write_transform(tmp_path / "y.tfm", np.eye(3))


def test_arrays_have_no_patient_frame(tmp_path):
    """A grid without mm units (a bare array) writes ITK files unflipped, as before (lps=False)."""
    sitk = pytest.importorskip("SimpleITK")
    g = Grid.of(np.zeros((8, 9, 10)))
    assert not g.lps and Grid.of(Volume(np.ones((4, 4, 4)), units="mm")).lps
    m = _motion(8)
    out = write_transform(tmp_path / "a.tfm", m, reference=g, moving=g)
    tx = sitk.ReadTransform(str(out))
    assert np.allclose(tx.TransformPoint([1.0, 2.0, 3.0]), m[:3, :3] @ [1.0, 2.0, 3.0] + m[:3, 3], atol=1e-9)
    _close(read_transform(out, reference=g), m, g)


def test_difference_at_centre_and_corners():
    ref = GRIDS["ras"][0]
    a, b = np.eye(4), np.eye(4)
    b[:3, :3] = Rotation.from_rotvec([0.0, 0.0, np.radians(2.0)]).as_matrix()
    d = transform_difference(a, b, ref)
    centre = ref.affine[:3, :3] @ ((np.array(ref.shape) - 1) / 2) + ref.affine[:3, 3]
    assert d["points"] == 9 and abs(d["rotation_deg"] - 2.0) < 1e-9
    assert np.isclose(d["displacement"]["centre"], np.linalg.norm((b[:3, :3] - np.eye(3)) @ centre))
    assert d["displacement"]["max"] >= d["displacement"]["mean"] >= d["displacement"]["centre"]


def _mni():
    datasets = pytest.importorskip("nilearn.datasets")
    img = datasets.load_mni152_template(resolution=2)
    return Volume(np.asarray(img.get_fdata(), np.float32), affine=img.affine, units="mm")


@pytest.mark.parametrize("name,fmt", [("t.tfm", None), ("t.h5", None), ("t.mat", "ants"), ("t.mat", None),
                                      ("t.aff12.1D", None), ("t.lta", None), ("t.x5", None)])
def test_moved_template_resamples_back(tmp_path, name, fmt):
    """The MNI152 template moved onto an oblique LAS grid; each file resamples it back (corr >= 0.99)
    with its own reader's matrix (SimpleITK's Resample for ITK) and with invpose's resampler. Correlation
    over the whole grid (inside the head alone two trilinear passes of the sharp 2 mm template give 0.95)."""
    from invpose.objects3d.intensity import resample_matrix

    a = _mni()
    m = np.eye(4)
    m[:3, :3] = Rotation.from_rotvec([0.2, -0.15, 0.3]).as_matrix()
    centre = a.affine[:3, :3] @ ((np.array(a.shape) - 1) / 2) + a.affine[:3, 3]
    m[:3, 3] = centre - m[:3, :3] @ centre + [4.0, -3.0, 2.0]
    grid_b = _affine(2.2, [0.0, 0.0, 0.0], OBLIQUE @ np.diag([-1.0, 1.0, 1.0]))
    grid_b[:3, 3] = m[:3, :3] @ centre + m[:3, 3] - grid_b[:3, :3] @ np.array([59.5, 64.5, 59.5])
    moved = resample_matrix(a, Grid(grid_b, (120, 130, 120)), np.linalg.inv(m))  # b(x_b) = a(M^-1 x_b)
    b = Volume(moved.astype(np.float32), affine=grid_b, units="mm")
    out = write_transform(tmp_path / name, m, format=fmt, reference=a, moving=b)
    back = resample_matrix(b, a, read_transform(out, format=fmt, reference=a, moving=b))
    corr = np.corrcoef(back.ravel(), a.data.ravel())[0, 1]  # whole grid; two trilinear passes
    assert corr >= 0.99
    if out.suffix in (".tfm", ".h5") or fmt == "ants":
        sitk = pytest.importorskip("SimpleITK")
        img_a, img_b = (sitk.ReadImage(str(p), sitk.sitkFloat32) for p in (
            _nifti(tmp_path / "a.nii.gz", a), _nifti(tmp_path / "b.nii.gz", b)))
        itk = sitk.GetArrayFromImage(sitk.Resample(img_b, img_a, sitk.ReadTransform(str(out)), sitk.sitkLinear))
        assert np.corrcoef(itk.transpose(2, 1, 0).ravel(), a.data.ravel())[0, 1] >= 0.99
        assert np.allclose(itk.transpose(2, 1, 0), back, atol=1e-3 * a.data.max())  # agrees with invpose's


def _nifti(path, vol):
    nib.save(nib.Nifti1Image(vol.data, vol.affine), path)
    return path


def test_dicom_inputs_write_lps_files_simpleitk_resamples_with(tmp_path):
    """A DICOM series (read into RAS by invpose) as the moving image and a NIfTI reference: the .tfm
    written from invpose's grids resamples the DICOM series in SimpleITK exactly as invpose does."""
    sitk = pytest.importorskip("SimpleITK")
    pytest.importorskip("pydicom")
    from helpers import write_dicom_series

    from invpose import io
    from invpose.objects3d.intensity import resample_matrix

    rng = np.random.default_rng(1)
    img = sitk.GetImageFromArray((1000 * ndimage.gaussian_filter(rng.random((18, 20, 22)), 2.0)).astype(np.int16))
    img.SetSpacing((1.2, 1.1, 1.5))
    img.SetOrigin((-10.0, 20.0, 5.0))
    img.SetDirection(Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix().ravel().tolist())
    write_dicom_series(img, tmp_path / "ct")
    b = io.load(tmp_path / "ct")
    assert io.units_of(b) == "mm" and Grid.of(b).lps
    centre_b = b.affine[:3, :3] @ ((np.array(b.shape) - 1) / 2) + b.affine[:3, 3]
    a = Grid(_affine(1.3, centre_b - 1.3 * np.array([10.0, 10.0, 10.0])), (21, 21, 21))
    m = np.eye(4)
    m[:3, :3] = Rotation.from_rotvec([0.1, 0.05, -0.2]).as_matrix()
    m[:3, 3] = centre_b - m[:3, :3] @ centre_b + [1.0, -0.5, 0.3]
    out = write_transform(tmp_path / "a_to_b.tfm", m, reference=a, moving=b)
    ref_img = sitk.Image([21, 21, 21], sitk.sitkFloat32)  # A's grid in ITK's LPS
    ref_img.SetSpacing([1.3] * 3)
    ref_img.SetOrigin((F @ a.affine[:3, 3]).tolist())
    ref_img.SetDirection(np.diag([-1.0, -1.0, 1.0]).ravel().tolist())
    series = sitk.ImageSeriesReader()
    series.SetFileNames(series.GetGDCMSeriesFileNames(str(tmp_path / "ct")))
    moving = sitk.Cast(series.Execute(), sitk.sitkFloat32)
    itk = sitk.GetArrayFromImage(sitk.Resample(moving, ref_img, sitk.ReadTransform(str(out)), sitk.sitkLinear, -1.0))
    ours = resample_matrix(b, a, m, cval=-1.0)
    both = (itk.transpose(2, 1, 0) != -1.0) & (ours != -1.0)
    assert both.mean() > 0.5
    assert np.allclose(itk.transpose(2, 1, 0)[both], ours[both], atol=1e-2)
