"""Test helpers: a deliberately naive reference for point-set moments, moved copies of meshes."""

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


def moved_mesh(mesh, R: np.ndarray, t: np.ndarray):
    """A copy of a trimesh mesh carried by x -> R x + t (trimesh flips the winding when det R < 0)."""
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    out = mesh.copy()
    out.apply_transform(T)
    return out
