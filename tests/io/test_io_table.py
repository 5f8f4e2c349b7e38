"""The reader table (``invpose.io.READERS``): every row reads a tiny file of its own through its own reader
(eager and lazy), ``batch`` collects exactly the table's one-object suffixes, the help lists the table;
the invariant layout and labels are pure functions that agree with computed invariants."""

from __future__ import annotations

import locale
from pathlib import Path

import nibabel as nib
import numpy as np
import pytest
import tifffile
import trimesh

from invpose import io
from invpose.retrieval.batch import expand_inputs
from invpose.retrieval.batch import invariant_labels as batch_labels
from invpose.cli import main
from invpose.datasets import sample_points
from invpose.density import Mesh, PointSet, Volume
from invpose.errors import InputError
from invpose.objects3d import block_layout, compute_invariants, invariant_labels, invariant_layout
from helpers import write_dicom_series

VOL = np.random.default_rng(3).integers(1, 200, size=(5, 4, 6)).astype(np.uint16)  # index (i, j, k)
BOX = trimesh.creation.box(extents=(1.0, 2.0, 3.0))  # volume 6
PTS = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0], [1.0, 1.0, 1.0]])
IMG = np.random.default_rng(4).integers(0, 255, size=(6, 7)).astype(np.uint8)


def _sitk_write(arr_ijk: np.ndarray, path: Path) -> None:
    sitk = pytest.importorskip("SimpleITK")
    saved = locale.setlocale(locale.LC_ALL)  # GDCM's DICOM writer sets the process locale to "C"
    try:
        sitk.WriteImage(sitk.GetImageFromArray(np.ascontiguousarray(arr_ijk.T)), str(path))  # ITK arrays are (k, j, i)
    finally:
        locale.setlocale(locale.LC_ALL, saved)


def _gifti(path: Path) -> None:
    arrays = [nib.gifti.GiftiDataArray(BOX.vertices.astype(np.float32), intent="NIFTI_INTENT_POINTSET",
                                       datatype="NIFTI_TYPE_FLOAT32"),
              nib.gifti.GiftiDataArray(BOX.faces.astype(np.int32), intent="NIFTI_INTENT_TRIANGLE",
                                       datatype="NIFTI_TYPE_INT32")]
    nib.save(nib.gifti.GiftiImage(darrays=arrays), path)


def _mesh(path: Path) -> None:
    """BOX in the format of the suffix (a .gltf with its buffer files beside it)."""
    files = BOX.export(file_type=path.suffix[1:])
    files = {path.name: files} if not isinstance(files, dict) else {path.name: files.pop("model.gltf"), **files}
    for name, data in files.items():
        (path.parent / name).write_bytes(data.encode() if isinstance(data, str) else data)


def _dicom_dir(path: Path) -> None:
    sitk = pytest.importorskip("SimpleITK")
    write_dicom_series(sitk.GetImageFromArray(np.ascontiguousarray(VOL.astype(np.int16).T)), path)


def _pcd(path: Path) -> None:
    pytest.importorskip("pypcd4").PointCloud.from_xyz_points(PTS.astype(np.float32)).save(path)


def _las(path: Path) -> None:
    laspy = pytest.importorskip("laspy")
    las = laspy.LasData(laspy.LasHeader(point_format=3, version="1.2"))  # scale 0.01: PTS exactly
    las.x, las.y, las.z = PTS.T
    las.write(path)


def _e57(path: Path) -> None:
    e57 = pytest.importorskip("pye57").E57(str(path), mode="w")
    e57.write_scan_raw({"cartesianX": PTS[:, 0], "cartesianY": PTS[:, 1], "cartesianZ": PTS[:, 2]})
    e57.close()


#: key of a row -> (file name, writer): a tiny file of that format holding VOL, BOX, PTS or IMG.
WRITERS = {
    ".nii": ("v.nii", lambda p: nib.save(nib.Nifti1Image(VOL, np.eye(4)), p)),
    ".nii.gz": ("v.nii.gz", lambda p: nib.save(nib.Nifti1Image(VOL, np.eye(4)), p)),
    ".mgz": ("v.mgz", lambda p: nib.save(nib.MGHImage(VOL.astype(np.int16), np.eye(4)), p)),
    ".mgh": ("v.mgh", lambda p: nib.save(nib.MGHImage(VOL.astype(np.int16), np.eye(4)), p)),
    ".dcm": ("v.dcm", lambda p: _sitk_write(VOL, p)),
    ".mha": ("v.mha", lambda p: _sitk_write(VOL, p)),
    ".mhd": ("v.mhd", lambda p: _sitk_write(VOL, p)),
    ".nrrd": ("v.nrrd", lambda p: _sitk_write(VOL, p)),
    ".nhdr": ("v.nhdr", lambda p: _sitk_write(VOL, p)),
    ".npy": ("v.npy", lambda p: np.save(p, VOL)),
    ".npz": ("v.npz", lambda p: np.savez(p, volume=VOL)),
    ".tif": ("v.tif", lambda p: tifffile.imwrite(p, VOL)),
    ".tiff": ("v.tiff", lambda p: tifffile.imwrite(p, VOL)),
    "(directory)": ("series", _dicom_dir),
    **{s: (f"m{s}", lambda p: _mesh(p)) for s in (".stl", ".ply", ".obj", ".off", ".glb", ".gltf")},
    ".gii": ("s.gii", _gifti),
    ".gii.gz": ("s.gii.gz", _gifti),
    "lh.pial, rh.white, ...": ("lh.pial", lambda p: nib.freesurfer.write_geometry(str(p), BOX.vertices, BOX.faces)),
    ".xyz": ("p.xyz", lambda p: np.savetxt(p, PTS)),
    ".csv": ("p.csv", lambda p: np.savetxt(p, PTS, delimiter=",", header="x,y,z", comments="")),
    ".pcd": ("p.pcd", _pcd),
    ".las": ("p.las", _las),
    ".laz": ("p.laz", _las),
    ".e57": ("p.e57", _e57),
}
IMAGE_WRITERS = {".tif": tifffile.imwrite, ".tiff": tifffile.imwrite}


def _rows(*kinds: str) -> list[io.Reader]:
    return [r for r in io.READERS if r.kind in kinds]


def _row_id(r: io.Reader) -> str:
    return f"{r.kind}:{r.key}"


def test_every_object_row_has_a_tiny_file_here():
    assert set(WRITERS) == {r.key for r in _rows("volume", "mesh", "surface", "points")}


@pytest.mark.parametrize("row", _rows("volume", "mesh", "surface", "points"), ids=_row_id)
def test_every_row_reads_its_tiny_file_through_its_reader(row, tmp_path):
    name, write = WRITERS[row.key]
    path = tmp_path / name
    write(path)
    assert io.reader_for(path) is row and io.is_object_path(path) == (row.single or row.by == "directory")
    obj = io.load(path)
    direct = row.read(path, mode="auto", spacing=None, force=False, signed=False)  # the row's own reader
    assert type(obj) is type(direct)
    if row.kind == "volume":
        assert isinstance(obj, Volume)
        np.testing.assert_array_equal(np.asarray(obj.data), VOL)
        np.testing.assert_array_equal(np.asarray(direct.data), VOL)
        if row.lazy is not None:
            lazy = io.load(path, lazy=True)
            assert hasattr(lazy.data, "dask") and lazy.scan == obj.scan
            np.testing.assert_array_equal(np.asarray(lazy.data.compute()), VOL)
            np.testing.assert_array_equal(lazy.affine, obj.affine)
    elif row.kind in ("mesh", "surface"):
        assert isinstance(obj, Mesh) and obj.mode == "solid"
        assert len(obj.faces) == len(BOX.faces) == len(direct.faces)
        assert abs(trimesh.Trimesh(obj.vertices, obj.faces).volume - 6.0) < 1e-5
    else:
        assert isinstance(obj, PointSet)
        np.testing.assert_array_equal(obj.points, PTS)


@pytest.mark.parametrize("row", _rows("image"), ids=_row_id)
def test_every_image_row_reads_its_tiny_image(row, tmp_path):
    import imageio.v3 as iio

    path = tmp_path / f"i{row.key}"
    IMAGE_WRITERS.get(row.key, iio.imwrite)(path, IMG)
    img = io.load_image(path)
    assert img.shape == IMG.shape and img.dtype == np.float64
    if row.key not in (".jpg", ".jpeg"):  # lossless formats keep every value
        np.testing.assert_array_equal(img, IMG)
    else:
        assert np.abs(img - IMG).mean() < 20
    np.testing.assert_array_equal(row.read(path).astype(float), img)


def test_batch_collects_exactly_the_table_object_suffixes(tmp_path):
    names = [f"f{r.key}" for r in io.READERS if r.by == "suffix"] + ["lh.white", "notes.txt", "raw.bin", "x.nii.bak"]
    names.remove("f.dcm")  # a folder with a .dcm file is a DICOM series: one object, the folder
    for n in names:
        (tmp_path / n).write_bytes(b"x")  # names decide: nothing is read
    found = {p.name for p in expand_inputs(str(tmp_path))}
    assert found == {f"f{s}" for s in io.OBJECT_SUFFIXES} | {"lh.white"}
    assert "f.png" not in found and "f.tif" in found
    (tmp_path / "series").mkdir()
    (tmp_path / "series" / "f.dcm").write_bytes(b"x")
    assert {p.name for p in expand_inputs(str(tmp_path))} == found | {"series"}
    assert not io.is_object_path(tmp_path / "series" / "f.dcm") and io.is_object_path(tmp_path / "series")
    assert set(io.OBJECT_SUFFIXES) == {r.key for r in io.READERS if r.by == "suffix" and r.kind != "image"} - {".dcm"}


def test_unknown_suffix_lists_the_table(tmp_path):
    path = tmp_path / "x.vtk"
    path.write_bytes(b"x")
    with pytest.raises(InputError, match="unknown file type '.vtk'") as e:
        io.load(path)
    assert all(s in str(e.value) for s in io.OBJECT_SUFFIXES)
    assert io.reader_for(path) is None and not io.is_object_path(path)


def test_help_text_lists_every_object_format():
    text = io.supported_formats()
    assert [line.split()[0] for line in text.splitlines()] == [
        r.key.split()[0] for r in _rows("volume", "mesh", "surface", "points")]
    assert all(r.description in text for r in _rows("volume", "mesh", "surface", "points")) and ".png" not in text
    images = io.supported_formats("image")
    assert [line.split()[0] for line in images.splitlines()] == list(io.IMAGE_SUFFIXES)


@pytest.mark.parametrize("command", ["batch", "search"])
def test_batch_and_search_help_list_the_table(command, capsys):
    with pytest.raises(SystemExit) as e:
        main([command, "--help"])
    out = capsys.readouterr().out
    assert e.value.code == 0 and out.rstrip().endswith(io.supported_formats().rstrip())


# ------------------------------------------------------------------------------- invariant layout


@pytest.mark.parametrize("order", range(3, 9))
def test_invariant_labels_are_those_of_computed_invariants(order):
    pts, w = sample_points(n=300)
    inv = compute_invariants(pts, order, weights=w)
    assert not inv.degenerate and invariant_labels(order) == inv.labels and len(inv.values) == len(inv.labels)
    keys = invariant_layout(order)
    assert keys == block_layout(order)[0] and len(keys) == len(inv.norms)
    assert len(inv.labels) == 1 + sum(2 * l + 1 for _, l in keys)
    blocks = [tuple(int(x) for x in lab.split("^")[0][2:].split(",")) for lab in inv.labels[1:]]
    assert list(dict.fromkeys(blocks)) == list(keys)  # the labels run through the layout in its order
    assert batch_labels(order) == (inv.labels, tuple(f"|F_{n},{l}|" for n, l in keys))


@pytest.mark.parametrize("order", [2, 0, -1, 3.0, True])
def test_invariant_layout_refuses_orders_below_three(order):
    with pytest.raises(InputError, match="order >= 3"):
        invariant_layout(order)
