"""The background model's fast paths (issue 12): the same numbers as the plain computations.

Its compiled histogram is checked in ``tests/kernels/test_histogram_numba.py``, the moment pass with a
background level in ``tests/moments/test_volume.py``."""

from __future__ import annotations

import numpy as np
import pytest

from invpose import background


@pytest.mark.parametrize("kind", ["normal", "heavy tail", "integers", "sorted"])
def test_upper_percentile_is_numpys_percentile(kind):
    rng = np.random.default_rng(len(kind))
    for n in (50, 5_000, 300_000):
        v = {"normal": rng.normal(size=n), "heavy tail": np.abs(rng.normal(size=n)) ** 3,
             "integers": rng.integers(0, 5, n).astype(float), "sorted": np.sort(rng.random(n))}[kind]
        for q in (99.9, 99.0, 90.0, 50.0):
            assert background.upper_percentile(v, q) == float(np.percentile(v, q))


def test_histogram_without_range_tests_counts_as_with_them():
    """Where the caller knows the values lie in [lo, hi] (Otsu's histogram on min..max), skipping the
    range tests gives the same counts."""
    v = np.abs(np.random.default_rng(3).normal(0, 1, 200_000))
    fast = background._histogram(v, v.min(), v.max(), 1024, below=False, above=False)[0]
    assert np.array_equal(fast, background._histogram(v, v.min(), v.max(), 1024)[0])
    assert fast.sum() == v.size
