"""The point-cloud path's numeric helpers (invpose._accel, invpose.objects3d.icp.spatial_order) against
numpy's own results: the faster forms must give the same numbers."""

from __future__ import annotations

import numpy as np

from invpose._accel import column_bounds, column_mean, neighbourhood_scatter, smallest_eigen
from invpose.objects3d.icp import spatial_order


def test_column_reductions_match_numpy(rng):
    x = rng.normal(size=(5000, 3)) * [1.0, 10.0, 0.1] + [1e3, -2e3, 5.0]
    lo, hi = column_bounds(x)
    assert np.array_equal(lo, x.min(axis=0)) and np.array_equal(hi, x.max(axis=0))
    assert np.allclose(column_mean(x), x.mean(axis=0), rtol=0, atol=1e-12 * 2e3)


def test_neighbourhood_scatter_matches_the_gathered_form_far_from_the_origin(rng):
    """Each neighbourhood centred on its own mean: no loss to cancellation at coordinates of 1e4."""
    x = rng.normal(size=(400, 3)) * 0.01 + 1e4
    idx = rng.integers(0, 400, size=(400, 7))
    nb = x[idx] - x[idx].mean(axis=1, keepdims=True)
    ref = np.einsum("nki,nkj->nij", nb, nb)
    assert np.allclose(neighbourhood_scatter(x, idx), ref, rtol=1e-9, atol=1e-12 * np.abs(ref).max())


def test_smallest_eigen_matches_eigh(rng):
    A = rng.normal(size=(300, 3, 3))
    S = A @ A.transpose(0, 2, 1)
    low, v = smallest_eigen(S)
    w, V = np.linalg.eigh(S)
    assert np.allclose(low, w[:, 0], atol=1e-10 * w[:, 2].max())
    assert np.allclose(np.abs(np.einsum("ni,ni->n", v, V[:, :, 0])), 1.0, atol=1e-8)


def test_spatial_order_is_a_permutation_that_keeps_neighbours_near(rng):
    """A permutation of all points; in its order consecutive points are far closer than in a random one."""
    x = rng.random((4000, 3))
    order = spatial_order(x)
    assert np.array_equal(np.sort(order), np.arange(4000))
    step = np.median(np.linalg.norm(np.diff(x[order], axis=0), axis=1))
    assert step < 0.25 * np.median(np.linalg.norm(np.diff(x, axis=0), axis=1))
    assert spatial_order(np.zeros((0, 3))).shape == (0,)
