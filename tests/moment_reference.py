"""An independent, deliberately naive reference for point-set moments (used by several tests)."""

from __future__ import annotations

import numpy as np


def naive_point_moments(points: np.ndarray, weights: np.ndarray | None, order: int) -> np.ndarray:
    """``M[p, q, r] = sum_i w_i x_i^p y_i^q z_i^r`` by explicit loops over (p, q, r)."""
    w = np.ones(len(points)) if weights is None else weights
    M = np.zeros((order + 1,) * 3)
    x, y, z = points.T
    for p in range(order + 1):
        for q in range(order + 1 - p):
            for r in range(order + 1 - p - q):
                M[p, q, r] = np.sum(w * x**p * y**q * z**r)
    return M
