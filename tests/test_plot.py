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
from invpose.plot import plot_alignment, plot_distance_matrix, plot_invariants  # noqa: E402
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


def test_alignment_of_volumes_overlaps_after(tmp_path):
    va = datasets.sample_volume(shape=(40, 40, 40))
    R = random_rotoreflection(np.random.default_rng(4))
    c = datasets.volume_center(va.shape)
    vb = datasets.rotoreflected_volume(va, R, c - R @ c + [2.0, -3.0, 1.0])
    img = _rgb(plot_alignment(va, vb, tmp_path / "vol.png"))
    h = img.shape[0] // 2
    before, after = _red_only(img[:h]), _red_only(img[h:])
    # before: a (red) and b (cyan) apart; after R a + t: they coincide (grey/white), little red alone
    assert before > 500 and after < 0.1 * before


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
