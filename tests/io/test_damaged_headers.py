"""Headers that promise what the file does not hold are refused with one line naming the file (exit 2):
PLY/OFF counts beyond what was read, FreeSurfer counts that are negative or outgrow the file, a
``.nii.gz`` whose gzip trailer (CRC-32, length) is damaged or missing, a NIfTI ``sizeof_hdr`` that is
neither 348 nor 540."""

from __future__ import annotations

import gzip
import re
import struct

import nibabel as nib
import numpy as np
import pytest
import trimesh
from hypothesis import given, settings, strategies as st
from nibabel.freesurfer import write_geometry

from invpose import geometric_moments, io
from invpose.cli import main
from invpose.errors import InputError

SPHERE = trimesh.creation.icosphere(2)  # 162 vertices, 320 faces


def _refused(path, match, capfd):
    with pytest.raises(InputError, match=match) as e:
        io.load(path)
    assert "\n" not in str(e.value) and str(e.value).startswith(str(path)), e.value
    capfd.readouterr()
    assert main(["moments", str(path), "--order", "0", "--json"]) == 2
    out, err = capfd.readouterr()
    assert out == "" and err.count("\n") == 1 and str(path) in err, err


def _ply(tmp_path, vertices: str, faces: str):
    text = SPHERE.export(file_type="ply", encoding="ascii").decode()
    text = text.replace("element vertex 162", f"element vertex {vertices}").replace("element face 320",
                                                                                  f"element face {faces}")
    (tmp_path / "m.ply").write_text(text)
    return tmp_path / "m.ply"


def _off(tmp_path, vertices: str, faces: str):
    lines = SPHERE.export(file_type="off").splitlines()
    i = next(k for k, line in enumerate(lines) if re.fullmatch(r"\s*162\s+320(\s+\d+)?\s*", line))
    lines[i] = f"{vertices} {faces} 0"
    (tmp_path / "m.off").write_text("\n".join(lines) + "\n")
    return tmp_path / "m.off"


@pytest.mark.parametrize("write", [_ply, _off], ids=["ply", "off"])
def test_true_counts_read_and_the_solid_is_right(tmp_path, write):
    obj = io.load(write(tmp_path, "162", "320"))
    assert abs(geometric_moments(obj, 0)[0, 0, 0] - SPHERE.volume) < 1e-6 * SPHERE.volume  # ASCII: 8 digits


@settings(max_examples=25, deadline=None)
@given(nv=st.integers(0, 10**9), nf=st.integers(0, 10**9), fmt=st.sampled_from(["ply", "off"]))
def test_any_count_that_differs_from_the_file_is_refused(tmp_path_factory, nv, nf, fmt):
    """Vertices: exactly what was read; faces: at least one triangle each (a PLY 1e9 faces, 320 held)."""
    if nv == 162 and nf <= 320:
        nv += 1
    tmp = tmp_path_factory.mktemp(fmt)
    path = (_ply if fmt == "ply" else _off)(tmp, str(nv), str(nf))
    with pytest.raises(InputError, match=r"declares|cannot read|faces|vertices") as e:
        io.load(path)
    assert "\n" not in str(e.value) and str(e.value).startswith(str(path))


def test_a_ply_and_off_claiming_1e9_faces_are_refused(tmp_path, capfd):
    _refused(_ply(tmp_path, "162", "1000000000"), "declares 1000000000 faces, the file holds 320", capfd)
    _refused(_off(tmp_path, "162", "1000000000"), "declares 1000000000 faces, the file holds 320", capfd)


@pytest.mark.parametrize("nv,nf,match", [(162, -5, "162 vertices and -5 faces"), (-1, 320, "-1 vertices"),
                                         (162, 100000, "100000 faces, .* bytes, but the file holds")])
def test_freesurfer_counts_must_be_positive_and_within_the_file(tmp_path, capfd, nv, nf, match):
    write_geometry(tmp_path / "lh.pial", SPHERE.vertices, SPHERE.faces)
    assert abs(geometric_moments(io.load(tmp_path / "lh.pial"), 0)[0, 0, 0] - SPHERE.volume) < 1e-5
    data = bytearray((tmp_path / "lh.pial").read_bytes())
    i = data.find(struct.pack(">ii", 162, 320))
    data[i:i + 8] = struct.pack(">ii", nv, nf)
    (tmp_path / "lh.white").write_bytes(bytes(data))
    _refused(tmp_path / "lh.white", match, capfd)


@pytest.fixture
def nifti(tmp_path):
    arr = np.random.default_rng(0).random((6, 7, 8)).astype(np.float32)
    nib.save(nib.Nifti1Image(arr, np.eye(4)), tmp_path / "v.nii.gz")
    nib.save(nib.Nifti1Image(arr, np.eye(4)), tmp_path / "v.nii")
    return arr, tmp_path


@pytest.mark.parametrize("damage,match", [
    (lambda b: b[:-8] + bytes([b[-8] ^ 0xFF]) + b[-7:], "CRC check failed"),
    (lambda b: b[:-2] + bytes([b[-2] ^ 0xFF]) + b[-1:], "Incorrect length"),
    (lambda b: b[:-8], "ended before the end-of-stream"),
], ids=["crc", "size", "no trailer"])
def test_a_damaged_gzip_trailer_is_refused(nifti, capfd, damage, match):
    arr, tmp = nifti
    assert np.array_equal(io.load(tmp / "v.nii.gz").data, arr)
    bad = tmp / "bad.nii.gz"
    bad.write_bytes(damage((tmp / "v.nii.gz").read_bytes()))
    _refused(bad, match, capfd)


@pytest.mark.parametrize("size", [0, 347, 349, 1 << 20])
@pytest.mark.parametrize("name", ["h.nii", "h.nii.gz"])
def test_a_sizeof_hdr_that_is_not_348_or_540_is_refused(nifti, capfd, size, name):
    _, tmp = nifti
    raw = bytearray((tmp / "v.nii").read_bytes())
    raw[:4] = struct.pack("<i", size)
    if name.endswith(".gz"):
        with gzip.open(tmp / name, "wb") as fh:
            fh.write(bytes(raw))
    else:
        (tmp / name).write_bytes(bytes(raw))
    _refused(tmp / name, f"sizeof_hdr is {size}, not 348", capfd)
    if name == "h.nii":
        with pytest.raises(InputError, match="sizeof_hdr"):
            io.load(tmp / name, lazy=True)


def test_nifti2_and_big_endian_headers_still_read(nifti, tmp_path):
    arr, _ = nifti
    nib.save(nib.Nifti2Image(arr, np.eye(4)), tmp_path / "n2.nii.gz")
    big = nib.Nifti1Image(arr.astype(">f4"), np.eye(4))
    big.header.set_data_dtype(">f4")
    nib.save(big, tmp_path / "be.nii.gz")
    for name in ("n2.nii.gz", "be.nii.gz"):
        assert np.array_equal(io.load(tmp_path / name).data, arr)


@pytest.mark.parametrize("edit,match", [
    (lambda b: b.replace(b"DimSize = 8 7 6", b"DimSize = 8 7 600"), "data not read completely"),
    (lambda b: b[:len(b) // 2], "data not read completely"),
    (lambda b: b.replace(b"DimSize = 8 7 6", b"DimSize = 8 7 0"), "DimSize is 8 7 0: expected positive"),
    (lambda b: b.replace(b"NDims = 3", b"NDims = 255"), "NDims is 255: expected 1 to 4"),  # crashed MetaIO
    (lambda b: b.replace(b"NDims = 3", b"NDims = 4"), "dimsize holds 3 values; NDims = 4 needs 4"),
], ids=["dims", "cut", "zero", "ndims 255", "ndims 4"])
def test_itk_messages_join_the_one_line_error(tmp_path, capfd, edit, match):
    """MetaIO writes its reasons to stderr itself (C++): they are held and said in the one-line error."""
    sitk = pytest.importorskip("SimpleITK")
    arr = np.random.default_rng(0).random((6, 7, 8)).astype(np.float32)
    sitk.WriteImage(sitk.GetImageFromArray(arr), str(tmp_path / "ok.mha"))
    assert np.array_equal(io.load(tmp_path / "ok.mha").data, arr.transpose(2, 1, 0))
    (tmp_path / "bad.mha").write_bytes(edit((tmp_path / "ok.mha").read_bytes()))
    _refused(tmp_path / "bad.mha", match, capfd)


def test_an_unknown_itk_transform_names_itself(tmp_path):
    pytest.importorskip("SimpleITK")
    from invpose.io import read_transform

    (tmp_path / "bad.tfm").write_text("#Insight Transform File V1.0\n#Transform 0\nTransform: FooTransform_double_3_3\n"
                                      "Parameters: 1 0 0\nFixedParameters: 0 0 0\n")
    with pytest.raises(InputError, match='Could not create an instance of "FooTransform_double_3_3"'):
        read_transform(tmp_path / "bad.tfm")
