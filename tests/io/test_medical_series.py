"""DICOM series that GDCM would read wrong are refused before their voxels are read: a PixelData shorter
than Rows x Columns x bits/8 (read as uninitialised memory), and damaged geometry (all slices at one
position, an all-zero orientation, zero pixel spacing, a NaN position); by every reader path (pydicom
headers, SimpleITK headers without pydicom, the pydicom fallback without SimpleITK)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from invpose import io
from invpose.cli import main
from invpose.errors import InputError
from helpers import write_dicom_series

sitk = pytest.importorskip("SimpleITK")
pydicom = pytest.importorskip("pydicom")


@pytest.fixture(scope="module")
def clean(tmp_path_factory) -> Path:
    arr = np.random.default_rng(3).integers(1, 1000, size=(6, 12, 10)).astype(np.int16)
    img = sitk.GetImageFromArray(arr)
    img.SetSpacing((0.8, 1.2, 2.0))
    folder = tmp_path_factory.mktemp("dcm") / "ok"
    write_dicom_series(img, folder)
    return folder


def _copy(clean: Path, dest: Path, damage) -> Path:
    dest.mkdir()
    for k, f in enumerate(sorted(clean.iterdir())):
        ds = pydicom.dcmread(f)
        damage(ds, k)
        ds.save_as(dest / f.name)
    return dest


def _short_pixels(ds, k):
    if k == 2:
        ds.PixelData = ds.PixelData[:100]


def _one_position(ds, k):
    ds.ImagePositionPatient = [1.0, 2.0, 3.0]


def _zero_orientation(ds, k):
    ds.ImageOrientationPatient = [0.0] * 6


def _zero_spacing(ds, k):
    ds.PixelSpacing = [0.0, 0.0]


def _nan_position(ds, k):
    if k == 4:
        ds.ImagePositionPatient = ["NaN", 0.0, 0.0]


def _far_position(ds, k):
    if k == 0:
        ds.ImagePositionPatient = [1e300, 0.0, 0.0]


DAMAGE = {"short": (_short_pixels, "PixelData holds 100 bytes, fewer than the 240"),
          "one position": (_one_position, "every slice lies at one position"),
          "zero orientation": (_zero_orientation, "ImageOrientationPatient .* not two orthogonal unit vectors"),
          "zero spacing": (_zero_spacing, "PixelSpacing .* not positive"),
          "nan position": (_nan_position, "ImagePositionPatient .*nan.* not finite"),
          "far position": (_far_position, "ImagePositionPatient .*1e.300.* beyond 1e.07 mm")}
READERS = {"simpleitk+pydicom": (), "simpleitk only": ("pydicom",), "pydicom only": ("SimpleITK",)}


@pytest.mark.filterwarnings("ignore::UserWarning")  # pydicom warns when the test writes "NaN" into a DS tag
@pytest.mark.parametrize("reader", READERS)
@pytest.mark.parametrize("kind", DAMAGE)
def test_damaged_series_are_refused_by_every_reader(clean, tmp_path, monkeypatch, capfd, kind, reader):
    damage, match = DAMAGE[kind]
    if kind == "short" and reader == "simpleitk only":
        pytest.skip("without pydicom only a file shorter than its declared pixels is seen (the file-size bound)")
    folder = _copy(clean, tmp_path / "bad", damage)
    capfd.readouterr()
    ref = io.load(clean)
    for name in READERS[reader]:
        monkeypatch.setitem(sys.modules, name, None)
    assert np.array_equal(io.load(clean).data, ref.data)  # this reader path reads the clean series
    with pytest.raises(InputError, match=match) as e:
        io.load(folder)
    assert "\n" not in str(e.value) and str(e.value).startswith(str(folder))
    assert main(["moments", str(folder), "--order", "0", "--json"]) == 2
    out, err = capfd.readouterr()
    assert out == "" and err.count("\n") == 1 and str(folder) in err, err


def test_a_truncated_slice_file_is_refused_or_left_out_with_a_note(clean, tmp_path, monkeypatch):
    """A file cut inside its PixelData (the element's length says more than the file holds): GDCM leaves
    it out of the series (the gap is a note); the pydicom reader, which keeps it, refuses it."""
    folder = tmp_path / "cut"
    folder.mkdir()
    for k, f in enumerate(sorted(clean.iterdir())):
        data = f.read_bytes()
        (folder / f.name).write_bytes(data[:-50] if k == 1 else data)
    vol = io.load(folder)
    assert vol.shape[2] == 5 and any("missing slices" in n for n in vol.notes)
    monkeypatch.setitem(sys.modules, "SimpleITK", None)
    with pytest.raises(InputError, match="001.dcm: its PixelData holds 190 bytes"):
        io.load(folder)
