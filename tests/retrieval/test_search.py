"""``invpose search``: rotoreflected, scaled, moved copies of the shared meshes find their originals first."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from invpose.retrieval.batch import BatchOptions, run_batch
from invpose.retrieval.search import distance_matrix, load_index, search
from invpose.errors import InputError
from invpose.rotations import random_rotoreflection

SYMMETRIC = "unit_sphere.STL"  # centrally symmetric: its normal form (odd moments) is undetermined


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "invpose", *args], capture_output=True, text=True, timeout=120)


def _meshes(mesh_dir: Path) -> list[Path]:
    return sorted(p for p in mesh_dir.iterdir() if p.suffix.lower() in (".stl", ".ply", ".obj"))


def _moved_copy(src: Path, dst: Path, rng: np.random.Generator) -> None:
    """A randomly rotoreflected, scaled (0.3..3) and translated copy of a mesh file."""
    m = trimesh.load(src, force="mesh")
    T = np.eye(4)
    T[:3, :3] = random_rotoreflection(rng) * rng.uniform(0.3, 3.0)
    T[:3, 3] = rng.uniform(-50, 50, size=3)
    m.apply_transform(T)
    m.export(dst)


@pytest.fixture(scope="module")
def index(mesh_dir, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("index") / "meshes.parquet"
    s = run_batch(str(mesh_dir), out, BatchOptions(invariants=4, mode="surface"), progress=False)
    assert s.failed == 0 and s.processed == len(_meshes(mesh_dir))
    return out


def test_copies_find_their_originals_first(mesh_dir, index, tmp_path):
    rng = np.random.default_rng(20261214)
    idx = load_index(index)
    assert idx.mode == "surface" and idx.order == 4
    checked = 0
    for src in _meshes(mesh_dir):
        if src.name == SYMMETRIC:
            continue
        for copy in range(2):
            dst = tmp_path / f"{src.stem}_{copy}.ply"
            _moved_copy(src, dst, rng)
            res = search(dst, idx, k=3)
            assert not res.degenerate
            assert Path(res.hits[0].file).name == src.name, (src.name, res.hits)
            d = [h.distance for h in res.hits]
            assert d == sorted(d)
            # the original at (float32 vertex rounding) zero distance, the next object far beyond the
            # sampling noise (the distance's unit)
            assert d[0] < 1e-2 and d[1] > 100 * d[0] and d[1] > 3
            checked += 1
    assert checked == 2 * (len(_meshes(mesh_dir)) - 1)


def test_search_cli_json(mesh_dir, index, tmp_path):
    rng = np.random.default_rng(7)
    q = tmp_path / "bunny_copy.stl"
    _moved_copy(mesh_dir / "bunny.ply", q, rng)
    r = _cli("search", str(q), "--index", str(index), "-k", "2", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert [Path(h["file"]).name for h in out["results"]][:1] == ["bunny.ply"] and len(out["results"]) == 2
    assert out["results"][0]["distance"] <= out["results"][1]["distance"]
    assert out["degenerate"] is False and out["group"] == "O(3)" and out["scale_invariant"] is True


def test_degenerate_query_is_reported(mesh_dir, index, tmp_path):
    q = tmp_path / "sphere_copy.ply"
    _moved_copy(mesh_dir / SYMMETRIC, q, np.random.default_rng(1))
    r = _cli("search", str(q), "--index", str(index), "--json")
    assert r.returncode == 3
    out = json.loads(r.stdout)
    assert out["degenerate"] is True and out["reason"]
    # compared by the classical norms |F_nl| (rotation and scale invariant): the sphere is still first
    assert Path(out["results"][0]["file"]).name == SYMMETRIC and out["results"][0]["distance"] < 1e-2


def test_distance_matrix_is_a_metric_table(index):
    files, D = distance_matrix(index)
    assert D.shape == (len(files), len(files))
    np.testing.assert_array_equal(D, D.T)
    assert np.all(np.diag(D) == 0) and np.all(D[~np.eye(len(files), dtype=bool)] > 3)


def test_search_bad_input(mesh_dir, index, tmp_path):
    with pytest.raises(InputError, match="-k"):
        search(mesh_dir / "bunny.ply", index, k=0)
    no_inv = tmp_path / "pose_only.csv"
    run_batch(str(mesh_dir / "bunny.ply"), no_inv, BatchOptions(invariants=0, pose=True, mode="surface"),
              progress=False)
    r = _cli("search", str(mesh_dir / "bunny.ply"), "--index", str(no_inv))
    assert r.returncode == 2 and "no objects with invariants" in r.stderr
    r = _cli("search", str(tmp_path / "missing.stl"), "--index", str(index))
    assert r.returncode == 2 and "no such file" in r.stderr
