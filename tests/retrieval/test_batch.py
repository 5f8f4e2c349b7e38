"""``invpose batch``: one row per file, bad files as rows, pose columns, resume, CSV/Parquet, dask cluster."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from invpose import datasets
from invpose.retrieval.batch import BatchOptions, columns, invariant_labels, read_table, run_batch
from invpose.errors import InputError
from invpose.rotations import angle_between, random_rotoreflection


def _cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "invpose", *args], capture_output=True, text=True, timeout=timeout)


def _rotation(row: dict) -> np.ndarray:
    return np.array([[row[f"R_{i}{j}"] for j in range(3)] for i in range(3)])


@pytest.fixture(scope="module")
def objects(tmp_path_factory) -> tuple[Path, np.ndarray]:
    """A directory with a mesh, a rotoreflected copy (true R returned), a volume, points and bad files."""
    d = tmp_path_factory.mktemp("objs")
    mesh = datasets.sample_mesh()
    R = random_rotoreflection(np.random.default_rng(3), reflection=True)
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, [1.0, -2.0, 0.5]
    mesh.export(d / "a.stl")
    moved = mesh.copy()
    moved.apply_transform(T)
    moved.export(d / "b.ply")
    vol = datasets.sample_volume(shape=(24, 26, 28))
    np.save(d / "vol.npy", np.asarray(vol.data, dtype=np.float32))
    pts, w = datasets.sample_points(n=300)
    np.savetxt(d / "pts.csv", np.column_stack([pts, w]), delimiter=",", header="x,y,z,w", comments="")
    (d / "garbage.stl").write_bytes(b"this is not a mesh at all")
    nan = np.ones((5, 5, 5))
    nan[2, 2, 2] = np.nan
    np.save(d / "nan.npy", nan)
    (d / "empty.obj").write_bytes(b"")
    (d / "notes.txt").write_text("not an object file: ignored in a directory")
    return d, R


def test_batch_cli_rows_errors_and_pose(objects, tmp_path):
    d, R = objects
    out = tmp_path / "res.csv"
    r = _cli("batch", str(d), "--out", str(out), "--pose", "--invariants", "5", "--json")
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)
    assert summary["total"] == 7 and summary["processed"] == 7 and summary["failed"] == 3
    assert "7/7" in r.stderr  # the progress bar (stderr; stdout holds the one JSON object)
    rows = {Path(x["file"]).name: x for x in read_table(out)}
    assert set(rows) == {"a.stl", "b.ply", "vol.npy", "pts.csv", "garbage.stl", "nan.npy", "empty.obj"}
    assert list(read_table(out)[0].keys()) == columns(BatchOptions(invariants=5, pose=True))
    for bad, words in (("garbage.stl", "garbage.stl"), ("nan.npy", "NaN"), ("empty.obj", "empty")):
        assert rows[bad]["ok"] is False and words in rows[bad]["error"]
        assert math.isnan(rows[bad]["inv_0"])
    for good in ("a.stl", "b.ply", "vol.npy", "pts.csv"):
        assert rows[good]["ok"] and rows[good]["error"] == "" and not rows[good]["degenerate"]
    assert rows["a.stl"]["density"] == "solid" and rows["pts.csv"]["density"] == "pointset"
    # the pose columns: x_world = R x_normal + t, so R_b R_a^T is the rotoreflection between the copies
    # (to 1e-4 degrees: STL stores float32 vertices, measured 9e-6 degrees; a wrong R is off by degrees)
    Ra, Rb = _rotation(rows["a.stl"]), _rotation(rows["b.ply"])
    assert angle_between(Rb @ Ra.T, R) < 1e-4
    assert rows["b.ply"]["reflection"] != rows["a.stl"]["reflection"]  # R is a rotoreflection
    ta = np.array([rows["a.stl"][k] for k in ("t_x", "t_y", "t_z")])
    tb = np.array([rows["b.ply"][k] for k in ("t_x", "t_y", "t_z")])
    np.testing.assert_allclose(tb, R @ ta + [1.0, -2.0, 0.5], atol=1e-5)
    # O(3), scale-invariant: equal for the mirrored/rotated copy; labels documented per column
    n_inv = len(invariant_labels(5)[0])
    va = np.array([rows["a.stl"][f"inv_{i}"] for i in range(n_inv)])
    vb = np.array([rows["b.ply"][f"inv_{i}"] for i in range(n_inv)])
    np.testing.assert_allclose(vb, va, atol=1e-6)
    assert va[0] == pytest.approx(1.0)  # scale-invariant: the mass entry is 1
    assert np.linalg.norm(va - np.array([rows["vol.npy"][f"inv_{i}"] for i in range(n_inv)])) > 0.05


def test_batch_resumes_and_keeps_rows(objects, tmp_path):
    d, _ = objects
    src = tmp_path / "in"
    src.mkdir()
    for name in ("a.stl", "vol.npy"):
        shutil.copy(d / name, src / name)
    out = tmp_path / "res.csv"
    opts = BatchOptions(invariants=4)
    s1 = run_batch(str(src), out, opts, progress=False)
    assert (s1.processed, s1.skipped) == (2, 0)
    first = out.read_text()
    s2 = run_batch(str(src), out, opts, progress=False)
    assert (s2.processed, s2.skipped) == (0, 2) and out.read_text() == first
    shutil.copy(d / "pts.csv", src / "pts.csv")
    shutil.copy(d / "nan.npy", src / "nan.npy")
    s3 = run_batch(str(src), out, opts, progress=False)
    assert (s3.processed, s3.skipped, s3.failed) == (2, 2, 1)
    assert out.read_text().startswith(first)  # earlier rows untouched
    # an interrupted write (a cut last line) is read without that row, which is measured again
    text = out.read_text()
    out.write_text(text[: len(text) - 15])
    s4 = run_batch(str(src), out, opts, progress=False)
    assert s4.processed == 1 and len(read_table(out)) == 4
    # the failed row is kept unless asked to retry it
    assert run_batch(str(src), out, opts, progress=False, retry_failed=True).processed == 1
    # other options than the table was made with: refused, not mixed
    with pytest.raises(InputError, match="other options"):
        run_batch(str(src), out, BatchOptions(invariants=6), progress=False)


def test_batch_parquet_equals_csv(objects, tmp_path):
    d, _ = objects
    opts = BatchOptions(invariants=4, pose=True)
    run_batch(str(d / "*.stl"), tmp_path / "r.csv", opts, progress=False)
    run_batch([str(d / "a.stl"), str(d / "garbage.stl")], tmp_path / "r.parquet", opts, progress=False)
    a, b = read_table(tmp_path / "r.csv"), read_table(tmp_path / "r.parquet")
    assert [r["file"] for r in a] == [r["file"] for r in b]
    for ra, rb in zip(a, b):
        for k in columns(opts):
            if k == "seconds":
                continue
            va, vb = ra[k], rb[k]
            assert (isinstance(va, float) and math.isnan(va) and math.isnan(vb)) or va == vb, k
    import pyarrow.parquet as pq

    meta = json.loads(pq.read_schema(tmp_path / "r.parquet").metadata[b"invpose"])
    assert meta["inv_labels"] == list(invariant_labels(4)[0])


def test_batch_bad_usage(objects, tmp_path):
    d, _ = objects
    assert _cli("batch", str(d / "nothing-*.stl"), "--out", str(tmp_path / "r.csv")).returncode == 2
    r = _cli("batch", str(d), "--out", str(tmp_path / "r.txt"))
    assert r.returncode == 2 and ".csv or .parquet" in r.stderr and r.stdout == ""
    assert _cli("batch", str(d), "--out", str(tmp_path / "r.csv"), "--invariants", "2").returncode == 2
    # the output table is never taken as an input, even when the glob matches it
    out = tmp_path / "pts.csv"
    shutil.copy(d / "pts.csv", tmp_path / "in.csv")
    s = run_batch(str(tmp_path / "*.csv"), out, BatchOptions(), progress=False)
    assert [Path(r["file"]).name for r in read_table(out)] == ["in.csv"] and s.failed == 0


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp",
                                  host="127.0.0.1", dashboard_address=None) as c:
        yield c


def test_batch_on_a_dask_cluster(objects, tmp_path, cluster):
    d, _ = objects
    opts = BatchOptions(invariants=4, pose=True)
    local = {r["file"]: r for r in read_table(run_batch(str(d), tmp_path / "l.csv", opts, progress=False).out)}
    s = run_batch(str(d), tmp_path / "c.parquet", opts, scheduler=cluster.scheduler_address, progress=False)
    assert (s.total, s.processed, s.failed) == (7, 7, 3)
    remote = {r["file"]: r for r in read_table(tmp_path / "c.parquet")}
    assert remote.keys() == local.keys()
    for f, r in remote.items():
        assert r["ok"] == local[f]["ok"] and r["error"] == local[f]["error"]
        if r["ok"]:
            np.testing.assert_allclose(_rotation(r), _rotation(local[f]), atol=1e-12)
            assert r["inv_3"] == pytest.approx(local[f]["inv_3"], rel=1e-12, abs=1e-15)
    # the CLI, from another process, on the same cluster
    r = _cli("batch", str(d / "*.stl"), "--out", str(tmp_path / "cli.csv"), "--scheduler", cluster.scheduler_address,
             "--json", "--no-progress")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["processed"] == 2


def test_chunked_moments_on_the_cluster(cluster, tmp_path):
    distributed = pytest.importorskip("distributed")
    from invpose import geometric_moments, io

    v = np.random.default_rng(0).random((30, 20, 18)).astype(np.float32)
    np.save(tmp_path / "v.npy", v)
    with distributed.Client(cluster.scheduler_address, timeout="10s"):
        M = geometric_moments(io.load(tmp_path / "v.npy", lazy=True), 4)  # workers read their own slabs
    ref = geometric_moments(v.astype(np.float64), 4)
    assert np.abs(M - ref).max() <= 1e-12 * np.abs(ref).max()


def test_local_pools_give_the_same_rows(objects, tmp_path):
    d, _ = objects
    opts = BatchOptions(invariants=4)
    base = {r["file"]: r["inv_4"] for r in read_table(run_batch(str(d), tmp_path / "s.csv", opts, progress=False).out)}
    for sched in ("threads", "processes"):
        out = run_batch(str(d), tmp_path / f"{sched}.csv", opts, scheduler=sched, workers=2, progress=False).out
        got = {r["file"]: r["inv_4"] for r in read_table(out)}
        assert got.keys() == base.keys()
        assert all((math.isnan(base[f]) and math.isnan(got[f])) or got[f] == base[f] for f in base)
