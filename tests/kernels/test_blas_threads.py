"""The one-BLAS-thread block of the point-set finish (invpose._accel.blas_threads)."""

import numpy as np
import pytest

import invpose
from invpose import _accel

threadpoolctl = pytest.importorskip("threadpoolctl")


def _blas_threads() -> list[int]:
    return [i["num_threads"] for i in threadpoolctl.threadpool_info() if i["user_api"] == "blas"]


def test_limit_inside_and_lifted_after():
    before = _blas_threads()
    with _accel.blas_threads(1):
        assert _blas_threads() and all(n == 1 for n in _blas_threads())
    assert _blas_threads() == before


def test_none_leaves_blas_alone():
    before = _blas_threads()
    with _accel.blas_threads(None):
        assert _blas_threads() == before


def test_align_of_point_sets_runs_on_one_blas_thread(monkeypatch):
    seen = []
    from invpose.objects3d import _clouds

    finish = _clouds.finish_by_icp

    def spy(*args, **kwargs):
        seen.append(_blas_threads())
        return finish(*args, **kwargs)

    monkeypatch.setattr(_clouds, "finish_by_icp", spy)
    before = _blas_threads()
    x = np.random.default_rng(0).normal(size=(600, 3)) * [3.0, 2.0, 1.0]
    res = invpose.align(x, x + [1.0, 0.0, 0.0])
    assert np.allclose(res.translation, [1.0, 0.0, 0.0], atol=1e-6)
    assert seen and all(n == 1 for n in seen[0])
    assert _blas_threads() == before
