"""The numba kernel of the background model's histogram against numpy's counts (issue 12)."""

from __future__ import annotations

import numpy as np

from invpose import _kernels, background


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
