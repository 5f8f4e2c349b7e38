"""Shape retrieval over a batch table: the objects nearest to a query by invariant distance.

The index is a table written by :func:`invpose.retrieval.batch.run_batch` (CSV or Parquet) with scale-invariant
O(3) invariants; :func:`search` measures the query exactly as the rows were measured and ranks the
rows by :func:`robust_distances`: the classical norms ``|F_nl|`` weighted by their sampling noise
(re-meshing, decimation, point sampling, voxelization move them little; the normal form's phases a
lot), or by the plain distance of :class:`Metric` ``("euclidean")``. A point-set file queried against
a surface index is an equal-weight sample of a surface density. ``docs/scale.md``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from .batch import BatchOptions, invariant_labels, process_file, read_table
from ..errors import InputError
from ..objects3d.invariants import block_index, block_layout

__all__ = ["Index", "Metric", "SearchHit", "SearchResult", "load_index", "search", "distance_matrix", "distances_to",
           "robust_distances", "SAMPLING_NOISE", "RELATIVE_NOISE"]


@dataclass(frozen=True)
class Index:
    """The searchable part of a batch table (what :func:`load_index` reads).

    Attributes
    ----------
    files : tuple of str
        The F objects' files.
    values : ndarray of shape (F, K)
        Their complete invariants (scale-invariant, O(3)).
    norms : ndarray of shape (F, B)
        Their classical norms ``|F_nl|``.
    degenerate : ndarray of bool, shape (F,)
        Rows whose complete invariants are undetermined.
    order : int
        The invariants' order N.
    mode : str
        The mesh density the table was made with.

    Examples
    --------
    >>> from invpose.retrieval import Index
    >>> index = Index(files=("a", "b"), values=np.zeros((2, 17)), norms=np.ones((2, 4)),
    ...               degenerate=np.array([False, True]), order=3, mode="auto")
    >>> len(index.files), index.values.shape
    (2, (2, 17))
    """

    files: tuple[str, ...]
    values: np.ndarray
    norms: np.ndarray
    degenerate: np.ndarray
    order: int
    mode: str


def load_index(path: str | os.PathLike[str]) -> Index:
    """Read a batch table as an :class:`Index` (rows with ``ok`` and invariants only).

    Parameters
    ----------
    path : str or path-like
        A table written by ``invpose batch`` (or :func:`invpose.retrieval.batch.run_batch`) with invariants.

    Returns
    -------
    Index
        The rows with ``ok`` and invariants.

    Raises
    ------
    InputError
        No rows with invariants, mixed or impossible orders, missing columns.

    Examples
    --------
    >>> import os, shutil, tempfile
    >>> from invpose.retrieval.batch import BatchOptions, run_batch
    >>> from invpose.datasets import sample_points
    >>> tmp = tempfile.mkdtemp()
    >>> pts, _ = sample_points(n=300)
    >>> np.savetxt(os.path.join(tmp, "cloud.xyz"), pts); np.savetxt(os.path.join(tmp, "squared.xyz"), pts ** 2)
    >>> _ = run_batch(tmp, os.path.join(tmp, "table.csv"), BatchOptions(invariants=3), progress=False)
    >>> from invpose.retrieval.search import load_index
    >>> index = load_index(os.path.join(tmp, "table.csv"))
    >>> [os.path.basename(f) for f in index.files], index.order, index.values.shape
    (['cloud.xyz', 'squared.xyz'], 3, (2, 17))
    >>> shutil.rmtree(tmp)
    """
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
        raise InputError(f"{path}: the table has no column {exc.args[0]!r} for order {order} "
                         "(an edited table?)") from None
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


#: Sampling noise of the scale-invariant norms ``|F_nl| / (m0 r^n)`` per order ``n = 2..12``: the median
#: change under re-sampling (1% vertex noise, loop re-mesh, decimation to 1/3, 3000 surface points, a
#: 64^3 voxelization) of the ten generated shapes of ``benchmarks/bench_retrieval.py`` (it prints them;
#: the shared meshes were not used). About ``2e-3 * 1.45^(n-3)``.
SAMPLING_NOISE = (2.9e-3, 2.0e-3, 2.4e-3, 4.7e-3, 6.9e-3, 9.8e-3, 1.6e-2, 2.2e-2, 3.6e-2, 4.1e-2, 7.6e-2)
#: Relative part of the noise model, ``sigma_b = SAMPLING_NOISE[n] + RELATIVE_NOISE (|F_b^a| + |F_b^q|) / 2``:
#: 0 by measurement (0.03 gains one hit of 76 at order 6, loses two at order 12; 0.1 and more lose).
RELATIVE_NOISE = 0.0
TERMS = ("norms", "complete", "both")


@dataclass(frozen=True)
class Metric:
    """How :func:`distances_to` compares two objects' invariants.

    Attributes
    ----------
    kind : {"robust", "euclidean", "norms"}
        ``"robust"`` (default): the noise-weighted distance of :func:`robust_distances`;
        ``"euclidean"``: the plain distance of the invariant vectors (the distance before the robust one, as
        :func:`invpose.objects3d.invariants.distance_between`); ``"norms"``: plain distance of the norms.
    terms : {"norms", "complete", "both"}
        Robust only: the classical norms ``|F_nl|`` (O(3)-invariant, no normal form: default), the
        complete invariants (the normal form's coefficients, in the unitary weights of
        :func:`~invpose.objects3d.invariants.block_layout`), or both averaged.
    orders : tuple of int or None
        Robust only: the moment orders ``n`` compared (default all of the index's).
    noise : tuple of float or None
        Robust only: absolute noise per order ``n = 2, 3, ..`` (default :data:`SAMPLING_NOISE`; the
        last entry serves higher orders).
    relative : float
        Robust only: relative noise (default :data:`RELATIVE_NOISE`).

    Examples
    --------
    >>> from invpose.retrieval.search import Metric
    >>> m = Metric(terms="both", orders=(3, 4))
    >>> m.kind, m.terms, m.orders
    ('robust', 'both', (3, 4))
    """

    kind: str = "robust"
    terms: str = "norms"
    orders: tuple[int, ...] | None = None
    noise: tuple[float, ...] | None = None
    relative: float = RELATIVE_NOISE

    def __post_init__(self) -> None:
        if self.kind not in ("robust", "euclidean", "norms"):
            raise InputError(f"unknown metric {self.kind!r}: use robust, euclidean or norms")
        if self.terms not in TERMS:
            raise InputError(f"unknown terms {self.terms!r}: use {', '.join(TERMS)}")
        if self.orders is not None and (not self.orders or any(not 2 <= int(n) for n in self.orders)):
            raise InputError(f"--orders must be moment orders >= 2, got {self.orders}")
        bad_noise = len(self.noise or (1,)) == 0 or (self.noise is not None and not all(v > 0 for v in self.noise))
        if not self.relative >= 0 or bad_noise:
            raise InputError("noise levels must be positive")


def distances_to(qv: np.ndarray, qn: np.ndarray, qdeg: bool, index: Index, metric: Metric = Metric()) -> np.ndarray:
    """Distances (F,) of one query, invariants ``qv`` (K,) and norms ``qn`` (B,), to every row of ``index``.

    Parameters
    ----------
    qv : ndarray of shape (K,)
        The query's invariants (as the index's rows: O(3), scale-invariant).
    qn : ndarray of shape (B,)
        The query's classical norms.
    qdeg : bool
        The query has no normal form (compare norms only).
    index : Index
        The rows compared.
    metric : Metric
        The distance.

    Returns
    -------
    ndarray of shape (F,)
        One distance per row of ``index``.

    Examples
    --------
    >>> from invpose.retrieval.search import Index, Metric, distances_to
    >>> index = Index(files=("a", "b"), values=np.array([[0.0, 1.0], [3.0, 5.0]]), norms=np.array([[1.0], [2.0]]),
    ...               degenerate=np.array([False, True]), order=3, mode="auto")
    >>> print(distances_to(np.array([0.0, 1.0]), np.array([1.5]), False, index, Metric(kind="euclidean")))
    [0.  0.5]

    ``b`` has no normal form (degenerate), so it is compared by its norm: ``|2 - 1.5|``.
    """
    if metric.kind == "euclidean":
        return _distances(qv, qn, qdeg, index)
    if metric.kind == "norms":
        return np.linalg.norm(index.norms - qn, axis=1)
    return robust_distances(qv, qn, qdeg, index, metric)


def robust_distances(qv: np.ndarray, qn: np.ndarray, qdeg: bool, index: Index, metric: Metric = Metric()) -> np.ndarray:
    """Noise-weighted distance of one query to every row of ``index``, shape (F,).

    ``d^2 = mean_b (x_b^a - x_b^q)^2 / sigma_b^2`` over the selected subspaces ``b = (n, l)`` (not
    ``(2, 0)``, which scale normalization makes 1 for every object), with the noise model
    ``sigma_b = s_n + rho (|F_b^a| + |F_b^q|) / 2`` (``s_n`` the sampling noise of order ``n``, ``rho``
    the relative noise). For the norms ``x_b = |F_nl| / (m0 r^n)`` (Canterakis (1995), eqs. (8), (9); scale- and
    O(3)-invariant); for the complete invariants ``x_b`` are the subspace's normal-form coefficients in
    unitary coordinates (``|x_b| = |F_nl|``), divided by ``sqrt(2l+1)`` per coordinate. A row or query
    without a normal form (degenerate) is compared by its norms. Symmetric in the two objects.

    Parameters
    ----------
    qv, qn, qdeg, index, metric
        As :func:`distances_to` (``metric.kind`` is ignored: this is the robust distance).

    Returns
    -------
    ndarray of shape (F,)
        One distance per row of ``index``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (8), (9).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.retrieval.search import Index
    >>> pts, _ = sample_points(n=300)
    >>> invs = [invpose.compute_invariants(p, 3, reflection_invariant=True, scale_invariant=True)
    ...         for p in (pts, 2 * pts, pts ** 2)]
    >>> index = Index(("a", "2a", "b"), np.array([i.values for i in invs]), np.array([i.norms for i in invs]),
    ...               np.zeros(3, bool), 3, "auto")
    >>> from invpose.retrieval.search import Metric, robust_distances
    >>> d = robust_distances(index.values[0], index.norms[0], False, index, Metric(terms="both"))
    >>> bool(d[1] < 1e-9), bool(d[2] > 1.0)
    (True, True)
    """
    keys, w = block_layout(index.order)
    bi = block_index(index.order)
    ns = np.array([n for n, _ in keys])
    ls = np.array([l for _, l in keys])
    sel = ~((ns == 2) & (ls == 0))
    if metric.orders is not None:
        sel &= np.isin(ns, [int(n) for n in metric.orders])
    if not sel.any():
        raise InputError(f"no invariants of orders {metric.orders} in an index of order {index.order}")
    table = np.asarray(SAMPLING_NOISE if metric.noise is None else metric.noise, float)
    s = table[np.minimum(ns - 2, len(table) - 1)] + metric.relative * 0.5 * (index.norms + qn)  # (F, B)
    d2n = np.mean(((index.norms - qn) / s)[:, sel] ** 2, axis=1)
    if metric.terms == "norms" or qdeg:
        return np.sqrt(d2n)
    member = (bi[bi >= 0][:, None] == np.arange(len(keys))).astype(float)  # (K-1, B)
    diff2 = (((index.values - qv) * w)[:, bi >= 0] ** 2) @ member
    d2c = np.mean((diff2 / (2 * ls + 1) / s**2)[:, sel], axis=1)
    d2 = d2c if metric.terms == "complete" else 0.5 * (d2c + d2n)
    return np.sqrt(np.where(index.degenerate | ~np.isfinite(d2), d2n, d2))


@dataclass(frozen=True)
class SearchHit:
    """One result of :func:`search`.

    Attributes
    ----------
    file : str
        The object's file, as in the index.
    distance : float
        Its invariant distance to the query.

    Examples
    --------
    >>> from invpose.retrieval import SearchHit
    >>> SearchHit("a.stl", 0.25).distance
    0.25
    """

    file: str
    distance: float


@dataclass(frozen=True)
class SearchResult:
    """What :func:`search` found: the nearest objects first.

    Attributes
    ----------
    query : str
        The query's file.
    hits : tuple of SearchHit
        Nearest first.
    order : int
        The invariants' order.
    degenerate : bool
        The query's complete invariants are undetermined: its classical norms were compared
        instead (an incomplete test).
    reason : str
        Why, where ``degenerate``.

    Examples
    --------
    >>> from invpose.retrieval import SearchHit, SearchResult
    >>> res = SearchResult("q.stl", (SearchHit("a.stl", 0.1), SearchHit("b.stl", 2.0)), 4, False, "")
    >>> [h.file for h in res.hits]
    ['a.stl', 'b.stl']
    """

    query: str
    hits: tuple[SearchHit, ...]
    order: int
    degenerate: bool
    reason: str


def search(query: str | os.PathLike[str], index: str | os.PathLike[str] | Index, k: int = 5, *,
           mode: str | None = None, metric: Metric = Metric()) -> SearchResult:
    """The ``k`` objects of ``index`` nearest to the object in file ``query`` by invariant distance.

    Parameters
    ----------
    query : path
        An object file; it is measured exactly as the index's rows were (order, O(3), scale-invariant).
    index : path or Index
        A batch table with invariants.
    k : int
        How many results.
    mode : str, optional
        Mesh density of the query; default the one the index was made with (a point-set file is its
        points, equal weights, in any mode).
    metric : Metric
        The distance (default: noise-weighted classical norms, all orders).

    Returns
    -------
    SearchResult
        The ``k`` nearest rows, nearest first.

    Examples
    --------
    >>> import os, shutil, tempfile
    >>> from invpose.retrieval.batch import BatchOptions, columns, process_file, write_table
    >>> from invpose.datasets import sample_points
    >>> tmp = tempfile.mkdtemp()
    >>> pts, _ = sample_points(n=300)
    >>> for name, p in [("a.xyz", pts), ("b.xyz", pts ** 2), ("c.xyz", 2 * pts)]:
    ...     np.savetxt(os.path.join(tmp, name), p)
    >>> opts = BatchOptions(invariants=3)
    >>> rows = [process_file(os.path.join(tmp, n), opts) for n in ("a.xyz", "b.xyz", "c.xyz")]
    >>> write_table(rows, os.path.join(tmp, "table.csv"), columns(opts))
    >>> from invpose.retrieval.search import search
    >>> res = search(os.path.join(tmp, "a.xyz"), os.path.join(tmp, "table.csv"), k=3)
    >>> [(os.path.basename(h.file), h.distance < 1e-6) for h in res.hits]  # the scaled copy ties with itself
    [('a.xyz', True), ('c.xyz', True), ('b.xyz', False)]
    >>> shutil.rmtree(tmp)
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
    d = distances_to(qv, qn, bool(row["degenerate"]), idx, metric)
    order = np.argsort(d, kind="stable")[:k]
    hits = tuple(SearchHit(idx.files[i], float(d[i])) for i in order)
    return SearchResult(str(query), hits, idx.order, bool(row["degenerate"]), row["reason"])


def distance_matrix(index: str | os.PathLike[str] | Index,
                    metric: Metric = Metric()) -> tuple[tuple[str, ...], np.ndarray]:
    """Pairwise invariant distances of the objects of a batch table, shape (F, F), symmetric.

    Parameters
    ----------
    index : path or Index
        A batch table with invariants.
    metric : Metric
        The distance.

    Returns
    -------
    files : tuple of str
        The rows' files.
    distances : ndarray of shape (F, F)
        Symmetric, zero on the diagonal.

    Examples
    --------
    >>> from invpose.retrieval.search import Index, Metric, distance_matrix
    >>> index = Index(files=("a", "b"), values=np.array([[0.0, 1.0], [3.0, 5.0]]), norms=np.array([[1.0], [2.0]]),
    ...               degenerate=np.array([False, True]), order=3, mode="auto")
    >>> files, D = distance_matrix(index, Metric(kind="euclidean"))
    >>> print(files, D.tolist())  # b is degenerate: the distance of the norms
    ('a', 'b') [[0.0, 1.0], [1.0, 0.0]]
    """
    idx = index if isinstance(index, Index) else load_index(index)
    D = np.array([distances_to(idx.values[i], idx.norms[i], bool(idx.degenerate[i]), idx, metric)
                  for i in range(len(idx.files))])
    return idx.files, np.maximum(D, D.T)
