"""The calibrated uncertainty of an ICP pose (invpose.objects3d._icp_uncertainty), on both k-d tree engines."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest
import trimesh

import invpose
from invpose import datasets
from invpose.objects3d.icp import Cloud
from invpose.objects3d._icp_uncertainty import icp_uncertainty
from invpose.rotations import angle_between, matrix_from_rotvec

#: The scipy path always (``Cloud(points, "scipy")``), small_gicp's where it is installed.
ENGINES = ["scipy"] + (["small_gicp"] if importlib.util.find_spec("small_gicp") else [])


@pytest.fixture(scope="module")
def mesh():
    return datasets.sample_mesh()


def _pair(mesh, noise: float, n: int = 3000, seed: int = 0):
    """Two independent samplings of the sample mesh (noise: that fraction of the diagonal on both), b moved."""
    rng = np.random.default_rng(seed)
    a = np.asarray(trimesh.sample.sample_surface(mesh, n, seed=seed)[0])
    b = np.asarray(trimesh.sample.sample_surface(mesh, n, seed=seed + 100)[0])
    diag = float(np.linalg.norm(np.ptp(a, axis=0)))
    a = a + rng.normal(scale=noise * diag, size=a.shape)
    b = b + rng.normal(scale=noise * diag, size=b.shape)
    R = matrix_from_rotvec([0.4, -1.1, 0.7])
    t = np.array([0.3, -0.2, 0.5])
    return a, b @ R.T + t, R, t


def _uncertainty(a, b, R, t, engine):
    """The uncertainty of the pose (R, t) of a onto b, pairs within 3 median distances or 3 sampling distances."""
    target = Cloud(b, engine)
    reach = max(3 * float(np.median(target.nearest(a @ R.T + t))), 3 * max(Cloud(a, engine).spacing(),
                                                                             target.spacing()))
    return icp_uncertainty(a, target, R, t, reach)


@pytest.mark.parametrize("engine", ENGINES)
def test_positive_finite_and_the_same_on_both_engines(mesh, engine):
    a, b, R, t = _pair(mesh, 0.0)
    u = _uncertainty(a, b, R, t, engine)
    assert 0 < u["rotation_deg"] < 1 and np.isfinite(u["rotation_deg"])
    assert 0 < u["translation"] < 0.01 and np.isfinite(u["translation"])
    ref = _uncertainty(a, b, R, t, "scipy")  # the same neighbours, the same numbers
    assert u["rotation_deg"] == pytest.approx(ref["rotation_deg"], rel=1e-6)
    assert u["translation"] == pytest.approx(ref["translation"], rel=1e-6)


@pytest.mark.parametrize("engine", ENGINES)
def test_noise_raises_the_uncertainty(mesh, engine):
    """1% noise on both sides: a real factor above the clean pair's (measured ~13x at 3000 points)."""
    clean = _uncertainty(*_pair(mesh, 0.0), engine)
    noisy = _uncertainty(*_pair(mesh, 0.01), engine)
    assert noisy["rotation_deg"] > 5 * clean["rotation_deg"]
    assert noisy["translation"] > 5 * clean["translation"]


@pytest.mark.parametrize("engine", ENGINES)
def test_covers_the_error_of_an_icp_result(mesh, engine):
    """At the pose invpose.align's ICP finish ends at: the true error within 2x the reported value, and the
    reported value not wildly pessimistic (within 10x of the error)."""
    for seed in (0, 1):
        a, b, R, t = _pair(mesh, 0.0, seed=seed)
        res = invpose.align(a, b)
        assert res.refine["method"] == "icp" and not res.degenerate
        err = angle_between(res.rotation, R)
        rep = _uncertainty(a, b, res.rotation, res.translation, engine)["rotation_deg"]
        assert err <= 2 * rep <= 20 * err


@pytest.mark.parametrize("engine", ENGINES)
def test_quartering_the_points(mesh, engine):
    """A quarter of the points: with noise (the residuals set by the noise, not the sampling) about 2x
    (1/sqrt(n)); clean, at least that (the sampling's residuals grow as the points thin out too)."""
    for noise, low, high in ((0.01, 1.3, 3.5), (0.0, 2.0, 20.0)):
        a, b, R, t = _pair(mesh, noise)
        full = _uncertainty(a, b, R, t, engine)["rotation_deg"]
        quarter = _uncertainty(a[::4], b[::4], R, t, engine)["rotation_deg"]
        assert low < quarter / full < high, (noise, quarter / full)


def test_no_pair_within_reach_gives_nan(mesh):
    a, b, R, t = _pair(mesh, 0.0)
    u = icp_uncertainty(a, Cloud(b, "scipy"), R, t + 10.0, reach=0.01)
    assert np.isnan(u["rotation_deg"]) and np.isnan(u["translation"])


def test_align_reports_the_icp_uncertainty(mesh):
    """invpose.align's ICP finish reports this uncertainty, not the moment start's: it covers the true error
    within 2x and is far below the moment pose's own (about a degree on two samplings)."""
    a, b, R, t = _pair(mesh, 0.0, seed=2)
    res = invpose.align(a, b)
    moments = invpose.align(a, b, refine="moments")
    assert res.refine["method"] == "icp" and not res.degenerate
    err = angle_between(res.rotation, R)
    rep = res.uncertainty["rotation_deg"]
    assert err <= 2 * rep and rep < 0.2 * moments.uncertainty["rotation_deg"]
    assert 0 < res.uncertainty["translation"] < moments.uncertainty["translation"]
