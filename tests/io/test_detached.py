"""A header that names another file (MetaImage, NRRD, glTF) is followed only to a regular file in its
own folder: never to any file of the machine, never to a FIFO."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

HEADER = ("ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\nElementSpacing = 1 1 1\n"
          "ElementDataFile = {}\n")


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "sub").mkdir()
    np.arange(64, dtype=np.uint8).tofile(tmp_path / "sub" / "ok.raw")
    (tmp_path.parent / f"{tmp_path.name}_secret.bin").write_bytes(bytes(range(64)))
    return tmp_path


def _moments(path):
    return subprocess.run([sys.executable, "-m", "invpose", "moments", str(path), "--order", "1", "--json"],
                          capture_output=True, text=True, timeout=60)


def test_a_data_file_beside_the_header_is_read(folder):
    (folder / "ok.mhd").write_text(HEADER.format("sub/ok.raw"))
    p = _moments(folder / "ok.mhd")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["moments"][0][0][0] == pytest.approx(np.arange(64).sum())


@pytest.mark.parametrize("name", ["ABSOLUTE", "../{}_secret.bin"])
def test_a_data_file_outside_the_folder_is_refused(folder, name):
    target = str(folder.parent / f"{folder.name}_secret.bin") if name == "ABSOLUTE" else name.format(folder.name)
    (folder / "far.mhd").write_text(HEADER.format(target))
    p = _moments(folder / "far.mhd")
    assert p.returncode == 2 and "outside the header's folder" in p.stderr and p.stdout == ""
    nrrd = f"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: {target}\n\n"
    (folder / "far.nhdr").write_text(nrrd)
    p = _moments(folder / "far.nhdr")
    assert p.returncode == 2 and "outside the header's folder" in p.stderr


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_fifo_named_by_a_header_is_refused_without_hanging(folder):
    os.mkfifo(folder / "pipe.raw")
    (folder / "pipe.mhd").write_text(HEADER.format("pipe.raw"))
    p = _moments(folder / "pipe.mhd")
    assert p.returncode == 2 and "pipe.mhd" in p.stderr and "FIFO" in p.stderr


def test_a_gltf_buffer_outside_the_folder_is_refused(folder):
    doc = {"asset": {"version": "2.0"}, "buffers": [{"uri": f"../{folder.name}_secret.bin", "byteLength": 64}]}
    (folder / "scene.gltf").write_text(json.dumps(doc))
    p = _moments(folder / "scene.gltf")
    assert p.returncode == 2 and "outside the header's folder" in p.stderr
