"""Medical formats: DICOM series (LPS -> RAS), GIfTI and FreeSurfer surfaces, nibabel/SimpleITK objects,
the scanner flag, ``as_object`` and ``units_of`` (small generated data only)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import nibabel as nib
import numpy as np
import pytest
import tifffile
import trimesh
from nibabel.freesurfer import write_geometry
from scipy.spatial.transform import Rotation

from invpose import datasets, io
from invpose.retrieval.batch import BatchOptions, expand_inputs, process_file
from invpose.cli import main
from invpose.density import Mesh, PointSet, Volume
from invpose.errors import InputError
from helpers import write_dicom_series

sitk = pytest.importorskip("SimpleITK")

FLIP = np.diag([-1.0, -1.0, 1.0])
FSAVERAGE5 = Path(nib.__file__).parents[1] / "nilearn" / "datasets" / "data" / "fsaverage5"


def assert_one_line_error(excinfo: pytest.ExceptionInfo, path: Path | str) -> None:
    msg = str(excinfo.value)
    assert "\n" not in msg and msg.startswith(str(path)), msg


def oblique_image(shape_kji=(16, 16, 16), seed=0) -> sitk.Image:
    """An int16 ITK image with an oblique direction, anisotropic spacing and an offset origin (LPS)."""
    arr = np.random.default_rng(seed).integers(0, 1000, size=shape_kji).astype(np.int16)
    img = sitk.GetImageFromArray(arr)
    img.SetSpacing((0.9, 1.1, 2.5))
    img.SetOrigin((-10.0, 20.0, 5.0))
    img.SetDirection(Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix().ravel().tolist())
    return img


@pytest.fixture(scope="module")
def series(tmp_path_factory) -> tuple[sitk.Image, Path, Path]:
    d = tmp_path_factory.mktemp("dicom")
    img = oblique_image()
    write_dicom_series(img, d / "ct")
    sitk.WriteImage(img, str(d / "ct.nii.gz"))
    return img, d / "ct", d / "ct.nii.gz"


# ----------------------------------------------------------------------------------------- DICOM


def test_dicom_series_and_its_nifti_agree_in_ras(series):
    img, folder, nifti = series
    dcm, nii = io.load(folder), io.load(nifti)
    assert isinstance(dcm, Volume) and dcm.scan and nii.scan and io.units_of(dcm) == io.units_of(nii) == "mm"
    assert np.array_equal(dcm.data, nii.data) and dcm.data.shape == (16, 16, 16)
    np.testing.assert_allclose(dcm.affine, nii.affine, atol=1e-5)  # NIfTI stores float32 affines
    np.testing.assert_array_equal(nii.affine, nib.load(nifti).affine)
    np.testing.assert_array_equal(nii.data, np.asanyarray(nib.load(nifti).dataobj))
    # data[i, j, k] is ITK's pixel (i, j, k); world = diag(-1, -1, 1) * ITK's LPS physical point
    for ijk in [(0, 0, 0), (3, 7, 11), (15, 2, 9)]:
        assert dcm.data[ijk] == img.GetPixel(*ijk)
        lps = np.array(img.TransformIndexToPhysicalPoint(ijk))
        np.testing.assert_allclose(dcm.affine @ [*ijk, 1], [*(FLIP @ lps), 1], atol=1e-5)
    mem = io.as_object(img)
    assert mem.scan and mem.units == "mm" and np.array_equal(mem.data, dcm.data)
    assert not mem.data.flags.owndata  # SimpleITK's (k, j, i) array transposed as a view
    np.testing.assert_allclose(mem.affine, dcm.affine, atol=1e-5)


def test_dicom_series_without_simpleitk_reads_with_pydicom(series, monkeypatch, tmp_path):
    pytest.importorskip("pydicom")
    _, folder, _ = series
    ref = io.load(folder)
    monkeypatch.setitem(sys.modules, "SimpleITK", None)
    vol = io.load(folder)
    assert vol.scan and np.array_equal(vol.data, ref.data) and ref.notes == ()
    np.testing.assert_allclose(vol.affine, ref.affine, atol=1e-9)
    assert vol.notes == ()
    gap = tmp_path / "gap"
    gap.mkdir()
    for f in sorted(folder.iterdir())[:6] + sorted(folder.iterdir())[7:]:  # slice 6 missing
        (gap / f.name).write_bytes(f.read_bytes())
    with_gap = io.load(gap)
    assert any("not uniform" in n for n in with_gap.notes)
    monkeypatch.undo()  # and SimpleITK says the same, through ITK's metadata
    assert any("not uniform" in n for n in io.load(gap).notes)
    np.testing.assert_allclose(io.load(gap).affine, with_gap.affine, atol=1e-9)
    monkeypatch.setitem(sys.modules, "SimpleITK", None)
    monkeypatch.setitem(sys.modules, "pydicom", None)
    with pytest.raises(InputError, match=r"invpose\[medical\]") as e:
        io.load(folder)
    assert_one_line_error(e, folder)


def test_several_series_in_one_directory(tmp_path):
    write_dicom_series(oblique_image((12, 16, 16)), tmp_path, uid="1.2.3.4.100", prefix="a")
    write_dicom_series(oblique_image((5, 16, 16), seed=1), tmp_path, uid="1.2.3.4.200", prefix="b")
    vol = io.load(tmp_path)
    assert vol.shape == (16, 16, 12)
    assert any("2 DICOM series" in n and "1.2.3.4.100" in n and "1.2.3.4.200" in n for n in vol.notes)
    tie = tmp_path / "tie"
    write_dicom_series(oblique_image((4, 16, 16)), tie, uid="1.2.3.4.300", prefix="a")
    write_dicom_series(oblique_image((4, 16, 16)), tie, uid="1.2.3.4.400", prefix="b")
    with pytest.raises(InputError, match="1.2.3.4.300.*1.2.3.4.400|1.2.3.4.400.*1.2.3.4.300") as e:
        io.load(tie)
    assert_one_line_error(e, tie)


def test_bad_directories_are_one_line_errors(tmp_path, capfd):
    empty = tmp_path / "empty"
    empty.mkdir()
    junk = tmp_path / "junk"
    junk.mkdir()
    (junk / "readme.txt").write_text("not DICOM")
    (junk / "x.bin").write_bytes(b"\0" * 300)
    for folder, what in ((empty, "empty"), (junk, "2 files")):
        with pytest.raises(InputError, match=f"no DICOM series.*{what}") as e:
            io.load(folder)
        assert_one_line_error(e, folder)
    assert capfd.readouterr().err == ""  # GDCM's own "No Series were found" warning is silenced
    with pytest.raises(InputError, match="not a regular file") as e:
        io.load(empty, format="gifti")
    assert_one_line_error(e, empty)


def test_one_dicom_slice_points_to_its_series_and_itk_files_are_volumes(series, tmp_path):
    img, folder, _ = series
    one = folder / "005.dcm"
    with pytest.raises(InputError, match=f"one DICOM slice.*{folder}") as e:
        io.load(one)
    assert_one_line_error(e, one)
    assert not io.is_object_path(one) and io.is_object_path(folder) and io.units_of(folder) == "mm"
    ref = io.load(folder)
    for name in ("vol.mha", "vol.nrrd"):  # 3-D files SimpleITK reads: the same LPS -> RAS volume
        sitk.WriteImage(img, str(tmp_path / name))
        vol = io.load(tmp_path / name)
        assert vol.scan and io.units_of(vol) == "mm" and np.array_equal(vol.data, ref.data)
        np.testing.assert_allclose(vol.affine, ref.affine, atol=1e-5)
    sitk.WriteImage(img[:, :, 3], str(tmp_path / "slice.nrrd"))
    with pytest.raises(InputError, match="2-D image") as e:
        io.load(tmp_path / "slice.nrrd")
    assert_one_line_error(e, tmp_path / "slice.nrrd")


def test_batch_takes_each_dicom_directory_as_one_object(series, tmp_path):
    _, folder, _ = series
    root = tmp_path / "study"
    root.mkdir()
    write_dicom_series(oblique_image((6, 8, 8)), root / "p1")
    (root / "p2").mkdir()  # not DICOM: ignored
    datasets.sample_mesh().export(root / "m.stl")
    assert [p.name for p in expand_inputs(str(root))] == ["m.stl", "p1"]
    assert expand_inputs(str(folder)) == [folder.resolve()]
    assert expand_inputs(str(root / "p*")) == [(root / "p1").resolve()]
    row = process_file(folder, BatchOptions(invariants=3))
    assert row["ok"] and row["density"] == "volume" and row["mass"] > 0, row["error"]


# ------------------------------------------------------------------------------------- surfaces


def _rotated_sample() -> tuple[np.ndarray, np.ndarray]:
    mesh = datasets.sample_mesh()
    R = Rotation.from_rotvec([0.4, 1.1, -0.7]).as_matrix()
    return (mesh.vertices @ R.T + [3.0, -1.0, 2.0]).astype(np.float32), np.asarray(mesh.faces, dtype=np.int32)


def _gifti(vertices: np.ndarray, faces: np.ndarray | None) -> nib.gifti.GiftiImage:
    arrays = [nib.gifti.GiftiDataArray(vertices, intent="NIFTI_INTENT_POINTSET", datatype="NIFTI_TYPE_FLOAT32")]
    if faces is not None:
        arrays.append(nib.gifti.GiftiDataArray(faces, intent="NIFTI_INTENT_TRIANGLE", datatype="NIFTI_TYPE_INT32"))
    return nib.gifti.GiftiImage(darrays=arrays)


@pytest.mark.parametrize("name", ["moved.gii", "moved.surf.gii.gz", "MOVED.GII"])
def test_rotated_gifti_loads_with_its_vertices_exactly(tmp_path, name):
    v, f = _rotated_sample()
    path = tmp_path / name
    nib.save(_gifti(v, f), path)
    mesh = io.load(path)
    assert isinstance(mesh, Mesh) and mesh.watertight and mesh.mode == "solid" and io.units_of(mesh) == "mm"
    np.testing.assert_array_equal(mesh.vertices, v.astype(float))
    np.testing.assert_array_equal(mesh.faces, f)
    assert io.load(path, mode="surface").mode == "surface"
    pts = io.load(path, mode="points")
    assert isinstance(pts, PointSet) and pts.units == "mm" and len(pts.points) == len(v)
    same = io.as_object(nib.load(path))
    assert isinstance(same, Mesh) and np.array_equal(same.vertices, mesh.vertices)


def test_open_gifti_is_a_surface_and_points_only_gifti_a_point_set(tmp_path):
    v, f = _rotated_sample()
    nib.save(_gifti(v, f[:-40]), tmp_path / "open.gii")
    nib.save(_gifti(v, None), tmp_path / "cloud.gii")
    assert io.load(tmp_path / "open.gii").mode == "surface"
    with pytest.raises(InputError, match="watertight"):
        io.load(tmp_path / "open.gii", mode="solid")
    cloud = io.load(tmp_path / "cloud.gii")
    assert isinstance(cloud, PointSet) and io.units_of(cloud) == "mm"


def test_bad_gifti_files_are_one_line_errors(tmp_path):
    v, f = _rotated_sample()
    good = tmp_path / "good.gii"
    nib.save(_gifti(v, f), good)
    cut = tmp_path / "cut.gii"
    cut.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    data_only = tmp_path / "thickness.gii"
    nib.save(nib.gifti.GiftiImage(darrays=[nib.gifti.GiftiDataArray(v[:, 0], intent="NIFTI_INTENT_SHAPE")]), data_only)
    for path, match in ((cut, "cannot read as GII"), (data_only, "expected a surface.*shape")):
        with pytest.raises(InputError, match=match) as e:
            io.load(path)
        assert_one_line_error(e, path)


@pytest.mark.skipif(not (FSAVERAGE5 / "pial_left.gii.gz").exists(), reason="nilearn's fsaverage5 not installed")
def test_fsaverage5_pial_is_a_closed_solid_in_mm():
    pial = io.load(FSAVERAGE5 / "pial_left.gii.gz")
    assert isinstance(pial, Mesh) and pial.watertight and pial.mode == "solid"
    assert pial.vertices.shape == (10242, 3) and pial.faces.shape == (20480, 3)
    assert 50 < np.ptp(pial.vertices[:, 1]) < 250  # a hemisphere in millimetres, front to back


def test_freesurfer_surfaces_by_name_and_by_format(tmp_path, capsys):
    v, f = _rotated_sample()
    for name in ("lh.pial", "rh.white", "lh.sphere.reg", "rh.smoothwm", "lh.inflated_pre"):
        write_geometry(str(tmp_path / name), v.astype(float), f)
        mesh = io.load(tmp_path / name)
        assert isinstance(mesh, Mesh) and mesh.mode == "solid" and io.units_of(mesh) == "mm", name
        np.testing.assert_allclose(mesh.vertices, v, rtol=0, atol=0)  # FreeSurfer stores float32 too
    write_geometry(str(tmp_path / "brain_surface"), v.astype(float), f)
    with pytest.raises(InputError, match="unknown file type.*freesurfer") as e:
        io.load(tmp_path / "brain_surface")
    assert_one_line_error(e, tmp_path / "brain_surface")
    assert np.array_equal(io.load(tmp_path / "brain_surface", format="freesurfer").vertices, v.astype(float))
    (tmp_path / "lh.thickness").write_bytes(b"\xff\xff\xff" + b"\0" * 64)  # morphometry, not a surface
    with pytest.raises(InputError, match="unknown file type"):
        io.load(tmp_path / "lh.thickness")
    with pytest.raises(InputError, match="surface is empty") as e:
        io.load(tmp_path / "lh.thickness", format="freesurfer")
    assert_one_line_error(e, tmp_path / "lh.thickness")
    assert main(["moments", str(tmp_path / "brain_surface"), "--format", "freesurfer", "--order", "0", "--json"]) == 0
    m0 = json.loads(capsys.readouterr().out)["moments"][0][0][0]
    assert m0 == pytest.approx(trimesh.Trimesh(v, f).volume, rel=1e-9)
    assert main(["moments", str(tmp_path / "brain_surface"), "--order", "0"]) == 2
    assert "freesurfer" in capsys.readouterr().err


# ------------------------------------------------------------------------ scanner flag, as_object, units


def test_scan_flag_by_format(tmp_path):
    arr = datasets.sample_volume(shape=(12, 12, 12)).data.astype(np.float32)
    nib.save(nib.Nifti1Image(arr, np.diag([2.0, 2.0, 2.0, 1.0])), tmp_path / "v.nii")
    tifffile.imwrite(tmp_path / "v.tif", arr)
    np.save(tmp_path / "v.npy", arr)
    np.savez(tmp_path / "v.npz", volume=arr, spacing=[2.0, 2.0, 2.0])
    scan = {p: io.load(tmp_path / p).scan for p in ("v.nii", "v.tif", "v.npy", "v.npz")}
    assert scan == {"v.nii": True, "v.tif": True, "v.npy": False, "v.npz": False}
    pytest.importorskip("dask")
    lazy = {p: io.load(tmp_path / p, lazy=True) for p in ("v.nii", "v.tif", "v.npy")}
    assert {p: v.scan for p, v in lazy.items()} == {"v.nii": True, "v.tif": True, "v.npy": False}
    assert [io.units_of(lazy[p]) for p in ("v.nii", "v.tif", "v.npy")] == ["mm", "voxel", "voxel"]
    assert io.units_of(io.load(tmp_path / "v.npz")) == "mesh"  # a spacing in the file's own units


def test_as_object_takes_what_users_hold(tmp_path):
    arr = datasets.sample_volume(shape=(10, 11, 12)).data
    aff = np.array([[0, 0, 2.0, 5], [0, -1.5, 0, 1], [1.0, 0, 0, -3], [0, 0, 0, 1]])
    nii = nib.Nifti1Image(arr.astype(np.float32), aff)
    nib.save(nii, tmp_path / "a.nii.gz")
    from_img, from_file = io.as_object(nii), io.as_object(tmp_path / "a.nii.gz")
    assert from_img.scan and np.array_equal(from_img.data, from_file.data)
    np.testing.assert_array_equal(from_img.affine, from_file.affine)
    plain = io.as_object(arr)
    assert not plain.scan and io.units_of(plain) == "voxel" and io.units_of(io.as_object(arr, spacing=0.5)) == "mesh"
    tm = datasets.sample_mesh()
    assert io.as_object(tm).mode == "solid" and io.units_of(tm) == "mesh"
    pts4 = np.column_stack([np.eye(3), [1.0, 2.0, 3.0]])
    ps = io.as_object(pts4)
    assert isinstance(ps, PointSet) and np.array_equal(ps.weights, [1.0, 2.0, 3.0])
    cloud = io.as_object(trimesh.PointCloud(np.eye(3)))
    assert isinstance(cloud, PointSet) and cloud.weights is None
    assert io.as_object(ps) is ps
    da = pytest.importorskip("dask.array")
    lazy = io.as_object(da.from_array(arr, chunks=5))
    assert isinstance(lazy, Volume) and not lazy.scan
    for bad in ({"a": 1}, "nope.xyz", np.array(["a", "b"]), np.ones(4)):
        with pytest.raises(InputError) as e:
            io.as_object(bad)
        msg = str(e.value)
        assert "\n" not in msg and ("invpose takes" in msg or msg.startswith("nope.xyz")), msg
    with pytest.raises(InputError, match="own geometry"):
        io.as_object(nii, spacing=1.0)
    with pytest.raises(InputError, match="applies to file paths"):
        io.as_object(arr, format="freesurfer")


def test_sitk_images_that_are_not_3d_scalar_volumes_are_refused():
    for img, match in ((sitk.Image(8, 8, sitk.sitkFloat32), "3-D"),
                       (sitk.Image([4, 4, 4], sitk.sitkVectorFloat32, 3), "components")):
        with pytest.raises(InputError, match=match):
            io.as_object(img)


def test_dicom_series_size_is_checked_before_it_is_read(series):
    """The series' size (one slice's header x the file count) against the voxel limit, before reading."""
    from invpose import _files

    _, folder, _ = series
    with _files.limits(max_voxels=100):
        with pytest.raises(InputError, match="DICOM series declares .* voxels, more than the limit"):
            io.load(folder)
    assert io.load(folder).data.size > 100  # the default limit reads it


def _small_gifti(path):
    from nibabel.gifti import GiftiDataArray, GiftiImage

    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], np.float32)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], np.int32)
    nib.save(GiftiImage(darrays=[GiftiDataArray(v, intent="NIFTI_INTENT_POINTSET"),
                                 GiftiDataArray(f, intent="NIFTI_INTENT_TRIANGLE")]), path)


def test_a_gifti_whose_dimensions_outgrow_its_data_is_refused_before_decoding(tmp_path):
    _small_gifti(tmp_path / "ok.gii")
    assert io.load(tmp_path / "ok.gii") is not None
    text = (tmp_path / "ok.gii").read_text().replace('Dim0="4"', 'Dim0="20000000"', 1)
    (tmp_path / "big.gii").write_text(text)
    with pytest.raises(InputError, match="do not match its data"):
        io.load(tmp_path / "big.gii")


def test_a_gzipped_gifti_bomb_is_refused(tmp_path):
    import gzip

    with gzip.open(tmp_path / "bomb.gii.gz", "wb") as fh:
        for _ in range(260):
            fh.write(b" " * (1 << 20))
    with pytest.raises(InputError, match="compression bomb"):
        io.load(tmp_path / "bomb.gii.gz")
