"""Shape retrieval over a batch table: the objects nearest to a query by invariant distance.

The index is a table written by :func:`invpose.batch.run_batch` (CSV or Parquet) with scale-invariant
O(3) invariants; :func:`search` measures the query exactly as the rows were measured and ranks the
rows by the Euclidean distance of the invariant vectors (the classical norms ``|F_nl|`` where an
object is degenerate, as :func:`invpose.objects3d.invariants.distance_between`). ``docs/scale.md``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from .batch import BatchOptions, invariant_labels, process_file, read_table
from .errors import InputError
from .objects3d.invariants import block_index, block_layout

__all__ = ["Index", "SearchHit", "SearchResult", "load_index", "search", "distance_matrix"]


@dataclass(frozen=True)
class Index:
    """The searchable part of a batch table: ``files`` (F,), ``values`` (F, K) invariants, ``norms``
    (F, B) classical norms, ``degenerate`` (F,), the invariants' ``order`` and the mesh ``mode``."""

    files: tuple[str, ...]
    values: np.ndarray
    norms: np.ndarray
    degenerate: np.ndarray
    order: int
    mode: str


def load_index(path: str | os.PathLike[str]) -> Index:
    """Read a batch table as an :class:`Index` (rows with ``ok`` and invariants only)."""
    rows = [r for r in read_table(path) if r.get("ok")]
    orders = {int(r.get("inv_order") or 0) for r in rows}
    if not rows or orders == {0}:
        raise InputError(f"{path}: no objects with invariants in this table (was it made with --invariants 0?)")
    if len(orders) != 1:
        raise InputError(f"{path}: rows of different invariant orders {sorted(orders)}")
    order = orders.pop()
    if not 3 <= order <= 12:
        raise InputError(f"{path}: inv_order {order} is outside 3..12 (an edited table?)")
    inv_labels, norm_labels = invariant_labels(order)
    try:
        vals = np.array([[r[f"inv_{i}"] for i in range(len(inv_labels))] for r in rows], dtype=float)
        norms = np.array([[r[f"norm_{j}"] for j in range(len(norm_labels))] for r in rows], dtype=float)
    except KeyError as exc:
        raise InputError(f"{path}: the table has no column {exc.args[0]!r} for order {order} (an edited table?)") from None
    modes = {r.get("mode", "auto") for r in rows}
    return Index(tuple(r["file"] for r in rows), vals, norms, np.array([bool(r["degenerate"]) for r in rows]),
                 order, modes.pop() if len(modes) == 1 else "auto")


def _distances(qv: np.ndarray, qn: np.ndarray, qdeg: bool, index: Index) -> np.ndarray:
    """Complete-invariant distance where both are determined, else the distance of the norms
    (as :func:`invpose.objects3d.invariants.distance_between`)."""
    d_norm = np.linalg.norm(index.norms - qn, axis=1)
    if qdeg:
        return d_norm
    d_full = np.linalg.norm(index.values - qv, axis=1)
    return np.where(index.degenerate | ~np.isfinite(d_full), d_norm, d_full)


def distances_to(qv: np.ndarray, qn: np.ndarray, qdeg: bool, index: Index, *, metric: str = "robust",
                 terms: str = "norms", orders: Any = None, noise: np.ndarray | None = None) -> np.ndarray:
    """Distances (F,) of one query's invariants ``qv`` (K,) and norms ``qn`` (B,) to every row of ``index``."""
    if metric == "euclidean":
        return _distances(qv, qn, qdeg, index)
    if metric == "norms":
        return np.linalg.norm(index.norms - qn, axis=1)
    return robust_distances(qv, qn, qdeg, index, terms=terms, orders=orders, noise=noise)


#: Sampling noise of the scale-invariant norms per order n = 2, 3, ... (placeholder, measured below).
SAMPLING_NOISE = np.ones(11)


def _block_noise(order: int, noise: Any) -> np.ndarray:
    keys, _ = block_layout(order)
    table = SAMPLING_NOISE if noise is None else np.asarray(noise, float)
    return np.array([table[min(n - 2, len(table) - 1)] for n, _ in keys])


def robust_distances(qv: np.ndarray, qn: np.ndarray, qdeg: bool, index: Index, *, terms: str = "norms",
                     orders: Any = None, noise: Any = None) -> np.ndarray:
    """Noise-weighted distances of one query to every row of ``index``."""
    keys, w = block_layout(index.order)
    bi = block_index(index.order)
    ns = np.array([n for n, _ in keys])
    ls = np.array([l for _, l in keys])
    sel = np.ones(len(keys), bool) if orders is None else np.isin(ns, list(orders))
    s = _block_noise(index.order, noise)
    d2n = np.mean(((index.norms - qn) / s)[:, sel] ** 2, axis=1)
    if terms == "norms" or qdeg:
        return np.sqrt(d2n)
    diff2 = ((index.values - qv) * w)[:, bi >= 0] ** 2
    M = np.zeros((diff2.shape[1], len(keys)))
    M[np.arange(diff2.shape[1]), bi[bi >= 0]] = 1.0
    d2c = np.mean(((diff2 @ M) / (2 * ls + 1) / s**2)[:, sel], axis=1)
    d2 = d2c if terms == "complete" else 0.5 * (d2c + d2n)
    return np.sqrt(np.where(index.degenerate | ~np.isfinite(d2), d2n, d2))


@dataclass(frozen=True)
class SearchHit:
    file: str
    distance: float


@dataclass(frozen=True)
class SearchResult:
    """Nearest objects first; ``degenerate`` when the query's invariants are undetermined (its
    classical norms were compared instead, an incomplete test)."""

    query: str
    hits: tuple[SearchHit, ...]
    order: int
    degenerate: bool
    reason: str


def search(query: str | os.PathLike[str], index: str | os.PathLike[str] | Index, k: int = 5, *,
           mode: str | None = None) -> SearchResult:
    """The ``k`` objects of ``index`` nearest to the object in file ``query`` by invariant distance.

    Parameters
    ----------
    query : path
        An object file; it is measured exactly as the index's rows were (order, O(3), scale-invariant).
    index : path or Index
        A batch table with invariants.
    k : int
    mode : str, optional
        Mesh density of the query; default the one the index was made with.

    Returns
    -------
    SearchResult
    """
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise InputError(f"-k must be a positive integer, got {k!r}")
    idx = index if isinstance(index, Index) else load_index(index)
    row = process_file(query, BatchOptions(invariants=idx.order, mode=mode or idx.mode))
    if not row["ok"]:
        raise InputError(row["error"])
    inv_labels, norm_labels = invariant_labels(idx.order)
    qv = np.array([row[f"inv_{i}"] for i in range(len(inv_labels))])
    qn = np.array([row[f"norm_{j}"] for j in range(len(norm_labels))])
    d = _distances(qv, qn, bool(row["degenerate"]), idx)
    order = np.argsort(d, kind="stable")[:k]
    hits = tuple(SearchHit(idx.files[i], float(d[i])) for i in order)
    return SearchResult(str(query), hits, idx.order, bool(row["degenerate"]), row["reason"])


def distance_matrix(index: str | os.PathLike[str] | Index) -> tuple[tuple[str, ...], np.ndarray]:
    """Pairwise invariant distances of the objects of a batch table, shape (F, F), symmetric."""
    idx = index if isinstance(index, Index) else load_index(index)
    D = np.array([_distances(idx.values[i], idx.norms[i], bool(idx.degenerate[i]), idx) for i in range(len(idx.files))])
    return idx.files, np.maximum(D, D.T)
