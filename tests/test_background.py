"""The background model's fast paths (issue 12): the same numbers as the plain computations."""

from __future__ import annotations

import numpy as np

from invpose import _kernels
import pytest

from invpose import background
from invpose.moments import _volume


@pytest.mark.parametrize("kind", ["normal", "heavy tail", "integers", "sorted"])
def test_upper_percentile_is_numpys_percentile(kind):
    rng = np.random.default_rng(len(kind))
    for n in (50, 5_000, 300_000):
        v = {"normal": rng.normal(size=n), "heavy tail": np.abs(rng.normal(size=n)) ** 3,
             "integers": rng.integers(0, 5, n).astype(float), "sorted": np.sort(rng.random(n))}[kind]
        for q in (99.9, 99.0, 90.0, 50.0):
            assert background.upper_percentile(v, q) == float(np.percentile(v, q))


def test_histogram_kernel_counts_as_numpy(monkeypatch):
    rng = np.random.default_rng(3)
    v = np.concatenate([np.abs(rng.normal(0, 1, 200_000)), rng.normal(50, 5, 20_000)])
    cases = [(v.min(), v.max(), False, False), (v.min(), float(np.percentile(v, 99.9)), False, True),
             (1.0, 40.0, True, True)]
    fast = [background._histogram(v, lo, hi, 1024, below=b, above=a)[0] for lo, hi, b, a in cases]
    monkeypatch.setattr(_kernels, "kernel", lambda *args: None)
    slow = [background._histogram(v, lo, hi, 1024, below=b, above=a)[0] for lo, hi, b, a in cases]
    for f, s in zip(fast, slow):
        assert np.array_equal(f, s)


def test_histogram_without_range_tests_counts_as_with_them():
    """Where the caller knows the values lie in [lo, hi] (Otsu's histogram on min..max), skipping the
    range tests gives the same counts."""
    v = np.abs(np.random.default_rng(3).normal(0, 1, 200_000))
    fast = background._histogram(v, v.min(), v.max(), 1024, below=False, above=False)[0]
    assert np.array_equal(fast, background._histogram(v, v.min(), v.max(), 1024)[0])
    assert fast.sum() == v.size


@pytest.mark.parametrize("dtype", [np.float32, np.int16, np.float64])
def test_moment_pass_with_a_level_matches_the_numpy_path(dtype, monkeypatch):
    """max(f - level, 0) in the compiled row kernel = the numpy path's _weighted chunks (float32 rounding)."""
    rng = np.random.default_rng(7)
    x = (rng.random((40, 50, 60)) * 100).astype(dtype)
    fast = _volume.volume_index_moments(x, 4, level=30.0)
    monkeypatch.setattr(_volume, "_compiled_kernel", lambda *args: None)
    slow = _volume.volume_index_moments(x, 4, level=30.0)
    tol = 1e-12 if dtype == np.float64 else 1e-7
    assert np.abs(fast - slow).max() <= tol * np.abs(slow).max()
    y = x.astype(float)
    y[3, 4, 5] = np.nan
    assert np.isnan(_volume.volume_index_moments(y, 2, level=30.0)[0, 0, 0])  # NaN is not hidden by the level
