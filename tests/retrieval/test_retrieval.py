"""Retrieval robust to sampling (issue 13 part 1): re-meshed and point-sampled copies of five shapes,
rotoreflected, scaled and moved, are found first by the robust distance; a point-cloud query works
against a surface index through the CLI."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import trimesh

from invpose.retrieval.batch import BatchOptions, run_batch
from invpose.errors import InputError
from invpose.objects3d.invariants import block_index, block_layout, compute_invariants
from invpose.rotations import random_rotoreflection
from invpose.retrieval.search import Index, Metric, distances_to, robust_distances, search

ORDER = 6


def _shapes() -> dict[str, trimesh.Trimesh]:
    """Five watertight, asymmetric, finely meshed shapes: bumpy spheres and a stretched capsule."""
    rng = np.random.default_rng(13)
    out = {}
    for i in range(4):
        s = trimesh.creation.icosphere(subdivisions=3)
        c = rng.normal(size=(3, 3))
        c /= np.linalg.norm(c, axis=1, keepdims=True)
        bump = sum(rng.uniform(0.15, 0.35) * np.exp(-6 * np.sum((s.vertices - ci) ** 2, axis=1)) for ci in c)
        out[f"bumpy{i}"] = trimesh.Trimesh(s.vertices * (1 + bump)[:, None] * rng.uniform(0.7, 1.3, size=3), s.faces)
    cap = trimesh.creation.capsule(height=2.0, radius=0.6, count=[16, 16])
    cap.vertices[cap.vertices[:, 2] > 0] *= [1.3, 0.8, 1.0]
    out["capsule"] = cap
    return out


def _moved(x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    return x @ (random_rotoreflection(rng) * rng.uniform(0.3, 3.0)).T + rng.uniform(-50, 50, size=3)


def _query(mesh: trimesh.Trimesh, kind: str, rng: np.random.Generator):
    if kind == "remesh":
        v, f = trimesh.remesh.subdivide_loop(mesh.vertices, mesh.faces, iterations=1)
        return trimesh.Trimesh(_moved(v, rng), f, process=False)
    pts, _ = trimesh.sample.sample_surface(mesh, 3000, seed=int(rng.integers(1 << 30)))
    return _moved(np.asarray(pts), rng)


def _inv(obj):
    return compute_invariants(obj, ORDER, reflection_invariant=True, scale_invariant=True, mode="surface")


@pytest.fixture(scope="module")
def shapes_index() -> tuple[dict[str, trimesh.Trimesh], Index]:
    shapes = _shapes()
    inv = [_inv(m) for m in shapes.values()]
    idx = Index(tuple(shapes), np.array([i.values for i in inv]), np.array([i.norms for i in inv]),
                np.array([i.degenerate for i in inv]), ORDER, "surface")
    return shapes, idx


@pytest.mark.parametrize("kind", ["remesh", "points"])
def test_resampled_copies_found_first(shapes_index, kind):
    shapes, idx = shapes_index
    rng = np.random.default_rng(5)
    for name, mesh in shapes.items():
        q = _inv(_query(mesh, kind, rng))
        d = distances_to(q.values, q.norms, q.degenerate, idx)
        ranked = [idx.files[i] for i in np.argsort(d)]
        assert ranked[0] == name, (kind, name, np.round(np.sort(d), 2))
        # in units of the sampling noise: the true match within a few (re-mesh ~1, 3000 points ~6), the
        # next shape well beyond it
        assert d[idx.files.index(name)] < 10 and np.sort(d)[1] > 2.5 * d[idx.files.index(name)]


def test_robust_distance_is_symmetric_and_zero_on_itself(shapes_index):
    _, idx = shapes_index
    for terms in ("norms", "complete", "both"):
        m = Metric(terms=terms)
        D = np.array([robust_distances(idx.values[i], idx.norms[i], False, idx, m) for i in range(len(idx.files))])
        np.testing.assert_allclose(D, D.T, rtol=1e-12, atol=1e-12)
        assert np.all(np.diag(D) == 0) and np.all(D[~np.eye(len(D), dtype=bool)] > 1)


def test_complete_terms_have_the_norms_as_their_length(shapes_index):
    # block_layout's weights make each subspace's entries a vector of length |F_nl| (Canterakis (1995), eq. 8-9)
    shapes, _ = shapes_index
    inv = _inv(shapes["bumpy0"])
    keys, w = block_layout(ORDER)
    bi = block_index(ORDER)
    lengths = np.array([np.linalg.norm((inv.values * w)[bi == b]) for b in range(len(keys))])
    np.testing.assert_allclose(lengths, inv.norms, rtol=1e-10)


def test_orders_and_terms_are_checked(shapes_index):
    _, idx = shapes_index
    with pytest.raises(InputError, match="terms"):
        Metric(terms="phases")
    with pytest.raises(InputError, match="no invariants of orders"):
        robust_distances(idx.values[0], idx.norms[0], False, idx, Metric(orders=(9,)))
    d_low = robust_distances(idx.values[0], idx.norms[0], False, idx, Metric(orders=(3, 4)))
    d_all = robust_distances(idx.values[0], idx.norms[0], False, idx)
    assert d_low[0] == 0 and not np.allclose(d_low, d_all)


def test_point_cloud_query_against_surface_index_cli(shapes_index, tmp_path):
    shapes, _ = shapes_index
    for name, mesh in shapes.items():
        mesh.export(tmp_path / f"{name}.ply")
    out = tmp_path / "index.csv"
    s = run_batch(str(tmp_path / "*.ply"), out, BatchOptions(invariants=ORDER, mode="surface"), progress=False)
    assert s.failed == 0 and s.processed == len(shapes)
    rng = np.random.default_rng(2)
    q = tmp_path / "query_cloud.ply"
    trimesh.PointCloud(_query(shapes["bumpy2"], "points", rng)).export(q)
    r = subprocess.run([sys.executable, "-m", "invpose", "search", str(q), "--index", str(out), "--mode",
                        "surface", "-k", "3", "--json"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert Path(res["results"][0]["file"]).name == "bumpy2.ply" and res["metric"] == "robust"
    # the API gives the same answer; the old plain distance is still there on request
    assert Path(search(q, out, k=1).hits[0].file).name == "bumpy2.ply"
    assert search(q, out, k=1, metric=Metric("euclidean")).hits[0].distance > 0
    r = subprocess.run([sys.executable, "-m", "invpose", "search", str(q), "--index", str(out), "--orders", "x"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "--orders" in r.stderr and "Traceback" not in r.stderr
