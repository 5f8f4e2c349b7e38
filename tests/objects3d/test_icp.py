"""refine="icp": the ICP finish on meshes and point sets (invpose.objects3d.icp), its backends, its errors."""

from __future__ import annotations

import sys

import numpy as np
import pytest
import trimesh

import invpose
from invpose import datasets
from invpose.errors import InputError
from invpose.objects3d import _icp_threads as thr
from invpose.objects3d import icp
from invpose.rotations import angle_between, random_rotoreflection


@pytest.fixture(scope="module")
def bunny(mesh_dir):
    return trimesh.load(mesh_dir / "bunny.ply", force="mesh")


def _samples(mesh, n, seed):
    return np.asarray(trimesh.sample.sample_surface(mesh, n, seed=seed)[0])


def test_exact_copy_of_a_point_set_is_recovered_exactly(bunny, rng):
    """A moved copy of the same points: ICP from the moment pose keeps it exact (rounding)."""
    x = _samples(bunny, 4000, 1)
    R = random_rotoreflection(rng, False)
    res = invpose.align(x, x @ R.T + [0.1, -0.2, 0.3], refine="icp")
    assert angle_between(res.rotation, R) < 1e-8
    assert np.allclose(res.translation, [0.1, -0.2, 0.3], atol=1e-9)
    assert res.refine["method"] == "icp" and res.method.endswith("+icp") and not res.degenerate


def test_exact_copy_of_a_mesh_is_recovered_exactly(rng):
    """A mesh and its moved copy: the same surface samples on both (fixed seed), exact to rounding."""
    mesh = datasets.sample_mesh()
    R = random_rotoreflection(rng, False)
    moved = mesh.copy()
    moved.apply_transform(np.block([[R, np.array([[1.0], [2.0], [3.0]])], [np.zeros((1, 3)), np.ones((1, 1))]]))
    res = invpose.align(mesh, moved, refine="icp")
    assert angle_between(res.rotation, R) < 1e-8 and np.allclose(res.translation, [1.0, 2.0, 3.0], atol=1e-8)


def test_icp_beats_the_moment_floor_on_independent_samplings(bunny, rng):
    """Two independent samplings of the bunny: the moments stop near their sampling floor (about a
    degree at 5k points), ICP goes to a small fraction of it."""
    a, b0 = _samples(bunny, 5000, 2), _samples(bunny, 5000, 3)
    R = random_rotoreflection(rng, False)
    b = b0 @ R.T + 0.05
    moments = invpose.align(a, b, refine="moments")
    fine = invpose.align(a, b, refine="icp")
    assert angle_between(fine.rotation, R) < 0.1 < angle_between(moments.rotation, R)
    assert fine.refine["metric_after"] < fine.refine["metric_before"]


def test_without_small_gicp_the_scipy_loop_finishes(bunny, rng, monkeypatch):
    """small_gicp missing (the import fails): the point-to-plane loop on scipy's k-d tree takes over,
    says so in refine["backend"], and gets the same answer."""
    monkeypatch.setitem(sys.modules, "small_gicp", None)
    assert icp.backend() == "scipy"
    a, b0 = _samples(bunny, 3000, 4), _samples(bunny, 3000, 5)
    R = random_rotoreflection(rng, False)
    res = invpose.align(a, b0 @ R.T, refine="icp")
    assert res.refine["backend"] == "scipy" and angle_between(res.rotation, R) < 0.2


def test_the_library_backend_is_named_when_installed(bunny):
    pytest.importorskip("small_gicp")
    x = _samples(bunny, 2000, 6)
    assert invpose.align(x, x + 1.0, refine="icp").refine["backend"] == "small_gicp"


def test_icp_needs_surfaces_or_points():
    v = datasets.sample_volume(shape=(16, 16, 16))
    with pytest.raises(InputError, match="meshes or point sets"):
        invpose.align(v, v, refine="icp")
    with pytest.raises(InputError, match="at least"):
        icp.Cloud(np.zeros((3, 3)))


def test_register_recovers_a_small_motion_on_both_backends(bunny):
    """One ICP run (:func:`register`) from the identity, both backends, to the same motion."""
    from invpose.rotations import matrix_from_rotvec

    x = _samples(bunny, 3000, 7)
    R = matrix_from_rotvec([0.03, -0.02, 0.04])
    engines = ["scipy"] + (["small_gicp"] if icp.backend() == "small_gicp" else [])
    for engine in engines:
        step = icp.register(icp.Cloud(x, engine), icp.Cloud(x @ R.T, engine), np.eye(3), np.zeros(3),
                            max_distance=0.02)
        assert angle_between(step.rotation, R) < 1e-4 and step.engine == engine


def test_cli_refine_icp_on_volumes_is_bad_input(tmp_path, capsys):
    from invpose.cli import main

    v = datasets.sample_volume(shape=(16, 16, 16))
    f = tmp_path / "v.npy"
    np.save(f, np.asarray(v.data))
    assert main(["align", str(f), str(f), "--refine", "icp"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "meshes or point sets" in err[0]


def _paced(monkeypatch, one: float, many: float) -> tuple[int, int, int, tuple[int, int]]:
    """The Pacer's choice where a call takes ``one`` s on one thread and ``many`` s on two (a fake clock)."""
    clock = {"t": 0.0}
    monkeypatch.setattr(thr, "THREADS", 2)
    monkeypatch.setattr(thr.time, "perf_counter", lambda: clock["t"])

    def call(n):
        clock["t"] += one if n == 1 else many
        return n

    with thr.Pacer() as pace:
        used = [pace.run(call) for _ in range(4)]
        inside = (thr.threads(1000), thr.threads(thr.THREADED))
    return used[0], used[1], used[3], inside


def test_pacer_takes_two_threads_where_they_pay(monkeypatch):
    first, second, later, inside = _paced(monkeypatch, one=1.0, many=0.55)
    assert (first, second, later, inside) == (1, 2, 2, (2, 2))
    assert thr.threads(1000) == 1  # the choice ends with the block
    assert thr.threads(thr.THREADED) == 2


def test_pacer_stays_on_one_thread_where_two_wait_for_each_other(monkeypatch):
    first, second, later, inside = _paced(monkeypatch, one=1.0, many=3.0)  # a loaded machine
    assert (first, second, later, inside) == (1, 2, 1, (1, 1))  # large clouds too
    assert thr.threads(thr.THREADED) == 2  # outside the block as before


def test_pacer_keeps_one_thread_on_a_one_core_machine(monkeypatch):
    monkeypatch.setattr(thr, "THREADS", 1)
    with thr.Pacer() as pace:
        assert [pace.run(lambda n: n) for _ in range(3)] == [1, 1, 1]


def test_smoothing_is_the_mean_of_the_neighbours(rng):
    x = rng.normal(size=(3000, 3))
    x /= np.linalg.norm(x, axis=1, keepdims=True)
    c = icp.Cloud(x + rng.normal(scale=0.01, size=x.shape))
    idx = c.knn(c.points, 12)[0]
    ref = c.points[idx].mean(axis=1)
    ref = ref[idx].mean(axis=1)  # twice over the same neighbours
    out = c.smoothed(12, 2)
    assert np.abs(out.points - ref).max() < 1e-12
    assert np.abs(c.smoothed(12, 1).points - c.points[idx].mean(axis=1)).max() < 1e-12


def test_pacer_outside_a_block_leaves_the_threads_alone(monkeypatch):
    clock = {"t": 0.0}
    monkeypatch.setattr(thr, "THREADS", 2)
    monkeypatch.setattr(thr.time, "perf_counter", lambda: clock["t"])

    def call(n):
        clock["t"] += 1.0 if n == 1 else 0.5
        return n

    pace = thr.Pacer()  # not entered: its choice is its own, no cloud of the caller takes it
    assert [pace.run(call) for _ in range(3)] == [1, 2, 2]
    assert thr.threads(1000) == 1 and thr.threads(thr.THREADED) == 2
