"""Figures: alignment (meshes, volumes), invariants by (n, l), batch distance matrix; CLI --plot."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")
from PIL import Image  # noqa: E402

from invpose import datasets, io  # noqa: E402
from invpose.retrieval.batch import BatchOptions, run_batch  # noqa: E402
from invpose.errors import InputError  # noqa: E402
from invpose.objects3d.invariants import compute_invariants  # noqa: E402
from invpose import align as invpose_align  # noqa: E402
from invpose._qc import checkerboard  # noqa: E402
from invpose.plot import alignment_planes, plot_alignment, plot_distance_matrix, plot_invariants  # noqa: E402
from invpose.rotations import random_rotoreflection  # noqa: E402


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "invpose", *args], capture_output=True, text=True, timeout=120)


def _rgb(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        assert im.format == "PNG"
        return np.asarray(im.convert("RGB")).astype(int)


def _red_only(img: np.ndarray) -> int:
    """Pixels where object a (red channel) shows and object b (green/blue) does not."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return int(np.count_nonzero((r > 90) & (g < 40) & (b < 40)))


def _corr(x: np.ndarray, y: np.ndarray) -> float:
    return float(np.corrcoef(x.ravel(), y.ravel())[0, 1])


def test_alignment_of_volumes_overlaps_after(tmp_path):
    va = datasets.sample_volume(shape=(40, 40, 40))
    R = random_rotoreflection(np.random.default_rng(4))
    c = datasets.volume_center(va.shape)
    vb = datasets.rotoreflected_volume(va, R, c - R @ c + [2.0, -3.0, 1.0])
    res = invpose_align(va, vb)
    before = alignment_planes(va, vb, np.eye(3), np.zeros(3))
    after = alignment_planes(va, vb, res.rotation, res.translation)
    assert [p.name for p in after] == ["axial", "coronal", "sagittal"]
    # b mapped onto a's planes: unrelated before the alignment, the same picture after it
    assert max(_corr(p.fixed, p.moving) for p in before) < 0.8
    assert min(_corr(p.fixed, p.moving) for p in after) > 0.97
    assert after[0].labels == ("-x", "+x", "-y", "+y")  # an array has no anatomy
    img = _rgb(plot_alignment(va, vb, tmp_path / "vol.png", alignment=res))
    assert img.shape[:2] == (1500, 1200)  # 4 rows (checkerboard, edges; before, after) x 3 planes


def test_volume_planes_of_a_scan_carry_anatomical_labels(tmp_path):
    import nibabel

    vol = datasets.sample_volume(shape=(24, 28, 20))
    nibabel.save(nibabel.Nifti1Image(np.asarray(vol.data, np.float32), np.diag([2.0, 2.0, 2.0, 1.0])),
                  tmp_path / "a.nii.gz")
    scan = io.load(tmp_path / "a.nii.gz")
    planes = {p.name: p for p in alignment_planes(scan, scan, np.eye(3), np.zeros(3))}
    assert planes["axial"].labels == ("L", "R", "P", "A")
    assert planes["coronal"].labels == ("L", "R", "I", "S")
    assert planes["sagittal"].labels == ("P", "A", "I", "S")
    assert np.allclose(planes["coronal"].fixed, planes["coronal"].moving)
    # the checkerboard alternates the two images tile by tile
    f, m = np.zeros((16, 16)), np.ones((16, 16))
    board = checkerboard(f, m, tiles=4)
    assert board[0, 0] == 0 and board[0, 4] == 1 and board[4, 4] == 0 and board.mean() == 0.5


def test_alignment_of_meshes_and_frames(tmp_path):
    a = datasets.sample_mesh()
    R = random_rotoreflection(np.random.default_rng(5), reflection=True)
    b = a.copy()
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [3.0, -1.0, 2.0]
    b.apply_transform(T)
    img = _rgb(plot_alignment(a, b, tmp_path / "mesh.png"))
    assert img.shape[0] == 800 and img.shape[1] == 1200
    assert img.std() > 5  # drawn, not blank


def test_invariants_and_distance_matrix(tmp_path, mesh_dir):
    inv = compute_invariants(datasets.sample_mesh(), 5, reflection_invariant=True, scale_invariant=True)
    assert _rgb(plot_invariants(inv, tmp_path / "inv.png")).std() > 5
    sphere = compute_invariants(io.load(mesh_dir / "unit_sphere.STL"), 4)
    assert sphere.degenerate and plot_invariants(sphere, tmp_path / "deg.png").exists()
    table = tmp_path / "t.csv"
    run_batch(str(mesh_dir), table, BatchOptions(mode="surface"), progress=False)
    img = _rgb(plot_distance_matrix(table, tmp_path / "d.png"))
    assert img.std() > 5
    with pytest.raises(InputError, match="PNG"):
        plot_invariants(inv, tmp_path / "inv.jpg")


def test_cli_plot_options(tmp_path, mesh_dir):
    r = _cli("align", "--seed", "1", "--plot", str(tmp_path / "a.png"), "--json")
    assert r.returncode == 0, r.stderr
    assert Path(json.loads(r.stdout)["plot"]).stat().st_size > 10_000
    r = _cli("invariants", str(mesh_dir / "bunny.ply"), "--mode", "surface", "--plot", str(tmp_path / "i.png"),
             "--json")
    assert r.returncode == 0 and Path(json.loads(r.stdout)["plot"]).exists()
    r = _cli("batch", str(mesh_dir), "--mode", "surface", "--out", str(tmp_path / "b.csv"), "--plot",
             str(tmp_path / "m.png"), "--json", "--no-progress")
    assert r.returncode == 0 and Path(json.loads(r.stdout)["plot"]).exists()
    # never over an input file
    src = tmp_path / "in.ply"
    src.write_bytes((mesh_dir / "bunny.ply").read_bytes())
    r = _cli("invariants", str(src), "--mode", "surface", "--plot", str(src))
    assert r.returncode == 2 and "input file" in r.stderr
    assert src.read_bytes() == (mesh_dir / "bunny.ply").read_bytes()
