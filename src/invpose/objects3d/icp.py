"""The fine finish for surfaces and point sets: ICP from a start pose (``refine="icp"``).

The moments give a global start, about a degree from the truth on two independent samplings of one
surface (the sampling floor of the moments); iterative closest points (Besl and McKay 1992) take it
from there to the floor of the points themselves (hundredths of a degree). The registration runs on
`small_gicp <https://github.com/koide3/small_gicp>`_ (generalized ICP, Segal et al. 2009: point
covariances on both sides, multi-threaded; the extra ``[points]``). Without it, a point-to-plane loop
on :class:`scipy.spatial.cKDTree` (Chen and Medioni 1992) does the same job: measured on the bunny
at 20k points it takes 1.6-1.8x small_gicp's time (``docs/clouds.md``), inside the 2x that the project
allows a fallback, so a missing extra costs speed, not the finish (``Alignment.refine["backend"]``
says which ran).

:func:`cloud_points` turns a mesh or a point set into the points the finish uses, :class:`Cloud`
prepares them once (tree, normals or covariances), :func:`register` runs one ICP between two prepared
clouds, and :func:`trimmed_distance` scores a pose by the mean of the closest half of the distances
(robust to a partial view and to outliers).

References
----------
.. [1] P. J. Besl, N. D. McKay, "A method for registration of 3-D shapes", IEEE Transactions on
   Pattern Analysis and Machine Intelligence 14(2), 239-256, 1992.
.. [2] Y. Chen, G. Medioni, "Object modelling by registration of multiple range images", Image and
   Vision Computing 10(3), 145-155, 1992 (point-to-plane).
.. [3] A. Segal, D. Haehnel, S. Thrun, "Generalized-ICP", Robotics: Science and Systems, 2009.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._accel import column_bounds, neighbourhood_scatter, smallest_eigen
from ..density import Density, Mesh, PointSet, Volume
from ..errors import InputError
from ._icp_threads import threads

__all__ = ["EXTRA", "SAMPLES", "Cloud", "IcpStep", "backend", "cloud_points", "register", "trimmed_distance"]

#: The extra that brings the ICP library.
EXTRA = "points"
#: Points per object that the finish uses (a mesh is sampled on its surface, a larger point set
#: subsampled, both with a fixed seed: an exact copy gives the moved copy of the same points).
SAMPLES = 20000
#: Neighbours of the local plane (normals) and covariance fits: on the bunny with 0.5% noise GICP
#: from 1.7 deg ends at 0.32 deg with 10, 0.13 deg with 20 (``docs/clouds.md``).
NEIGHBOURS = 20
#: Neighbours of the covariances of the last ICP on all points: 7 on clean clouds (``docs/clouds.md``).
#: Benchmark median errors with 20 / 10 / 7 / 6 / 5 / 4: 0.0034 (resampled) / 0.0062 / 0.0049 / 0.0037 /
#: 0.0031 / 0.048 deg (4 collapses, and turned 2 held-out 50% crops wrong); 7 against 10 on the 200 other
#: held-out pairs 0.0040 against 0.0054 deg, the same successes; on 18 line-scanner pairs
#: (``benchmarks/neighbours_scan_lines.py``) 0.0029 against 0.0027 deg, no difference beyond the pairs'
#: spread. 7 keeps a distance from 4.
#: Two noisy clouds are smoothed and keep the 20 of the other levels (10 gave 0.07 and 0.24 deg with 0.5
#: and 1% noise, against 0.066 and 0.19).
FINE_NEIGHBOURS = 7
#: Points whose neighbours measure a cloud's sampling distance and surface (:meth:`Cloud.area`).
PROBES = 2000
#: Of the probed points, those whose neighbourhoods measure the thickness (:meth:`Cloud.thickness`).
THICKNESS_PROBES = 500
#: The neighbour whose distance measures the surface a cloud samples (:meth:`Cloud.area`).
AREA_K = 16
#: Fraction of the closest distances that :func:`trimmed_distance` averages.
TRIM = 0.5


#: Each axis' 5 bits spread to every third bit (x's Morton code on a 32^3 grid; y's and z's shifted by 1, 2).
_SPREAD = np.array([sum(((i >> b) & 1) << (3 * b) for b in range(5)) for i in range(32)], dtype=np.uint16)


def spatial_order(points: np.ndarray) -> np.ndarray:
    """The permutation (n,) that puts points in Morton (Z-curve) order on a 32^3 grid of their box.

    Points near each other in space then lie near each other in memory, so a k-d tree's queries for
    them in turn hit the same nodes: small_gicp's 7-NN queries of a cloud's own 20k points (the bunny)
    take 0.8 of their time in a random order, its nearest-neighbour queries 0.7; a finer grid (up to
    2^10 a side) gained nothing more. The 15-bit codes are sorted by numpy's radix sort (0.04 ms).

    Parameters
    ----------
    points : ndarray of shape (n, 3)

    Returns
    -------
    ndarray of shape (n,)

    Examples
    --------
    >>> from invpose.objects3d.icp import spatial_order
    >>> x = np.array([[1.0, 1, 1], [0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> spatial_order(x).tolist()
    [1, 2, 3, 0]
    """
    if len(points) == 0:
        return np.zeros(0, dtype=np.intp)
    lo, hi = column_bounds(points)
    span = float(np.max(hi - lo))
    q = np.minimum(((points - lo) * (32 / max(span, 1e-300))).astype(np.intp), 31)
    code = _SPREAD[q[:, 0]] | (_SPREAD[q[:, 1]] << 1) | (_SPREAD[q[:, 2]] << 2)
    return np.argsort(code, kind="stable")


def backend() -> str:
    """The ICP backend available: ``"small_gicp"`` (extra ``[points]``) or the ``"scipy"`` fallback.

    Returns
    -------
    str

    Examples
    --------
    >>> from invpose.objects3d.icp import backend
    >>> backend() in ("small_gicp", "scipy")
    True
    """
    try:
        import small_gicp  # noqa: F401
    except ImportError:
        return "scipy"
    return "small_gicp"


def cloud_points(d: Density, n: int = SAMPLES, seed: int = 0) -> np.ndarray:
    """The points of a mesh's surface or of a point set, at most ``n`` of them (a fixed random choice).

    Parameters
    ----------
    d : Mesh or PointSet
        A mesh is sampled uniformly by area (``n`` points); a point set gives its points of positive
        weight (a random ``n`` of them where it has more).
    n : int
        Points wanted.
    seed : int
        Seed of the choice.

    Returns
    -------
    ndarray of shape (m, 3)

    Raises
    ------
    InputError
        A volume (the finish for volumes is ``refine="intensity"``).

    Examples
    --------
    >>> from invpose.datasets import sample_mesh
    >>> from invpose.density import as_density
    >>> from invpose.objects3d.icp import cloud_points
    >>> cloud_points(as_density(sample_mesh(), mode="surface"), n=500).shape
    (500, 3)
    """
    rng = np.random.default_rng(seed)
    if isinstance(d, Mesh):
        tri = d.triangles
        area = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
        face = np.minimum(np.searchsorted(np.cumsum(area), rng.random(n) * area.sum()), len(area) - 1)
        u, v = rng.random(n), rng.random(n)
        flip = u + v > 1
        u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
        t = tri[face]
        return t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
    if isinstance(d, PointSet):
        pts = d.points if d.weights is None else d.points[d.weights > 0]
        if len(pts) > n:
            pts = pts[np.sort(rng.choice(len(pts), n, replace=False))]
        return pts
    if isinstance(d, Volume):
        raise InputError("--refine icp needs meshes or point sets; volumes are finished by --refine intensity")
    raise InputError(f"--refine icp needs meshes or point sets, got {type(d).__name__}")


class Cloud:
    """Points prepared once for :func:`register` and :func:`trimmed_distance`: a k-d tree and the local
    planes (normals; covariances for small_gicp's generalized ICP).

    Parameters
    ----------
    points : ndarray of shape (n, 3)
    engine : {"small_gicp", "scipy"}, optional
        Default: :func:`backend`.
    neighbours : int
        Neighbours of the local covariances and normals (:data:`NEIGHBOURS`).
    ordered : bool, keyword-only
        Keep the points in Morton order (:func:`spatial_order`: the k-d tree's queries of them 20-30%
        faster). ``given`` keeps them as given, and the fixed random choices (:meth:`sample`, the probes)
        are made in that order, so an ordered cloud gives the same subsamples as an unordered one.

    Examples
    --------
    >>> from invpose.objects3d.icp import Cloud
    >>> c = Cloud(np.random.default_rng(0).random((200, 3)))
    >>> len(c), c.engine in ("small_gicp", "scipy")
    (200, True)
    """

    def __init__(self, points: np.ndarray, engine: str | None = None, neighbours: int = NEIGHBOURS, *,
                 ordered: bool = False) -> None:
        given = np.ascontiguousarray(points, dtype=float)
        if len(given) < NEIGHBOURS:
            raise InputError(f"--refine icp needs at least {NEIGHBOURS} points per object, got {len(given)}")
        #: The points as given; :attr:`points` holds them in Morton order where ``ordered``.
        self.given = given
        self.points = given[spatial_order(given)] if ordered else given
        self.engine = engine or backend()
        #: Neighbours of the local covariances (GICP) and normals.
        self.neighbours = neighbours
        self._extent: float | None = None
        self._ckdtree: Any = None
        self._tree: Any = None
        self._native: Any = None
        self._normals: np.ndarray | None = None
        self._probed: tuple[np.ndarray, np.ndarray] | None = None

    def __len__(self) -> int:
        return len(self.points)

    @property
    def extent(self) -> float:
        """The diagonal of the bounding box (made on first use)."""
        if self._extent is None:
            lo, hi = column_bounds(self.points)
            self._extent = float(np.linalg.norm(hi - lo))
        return self._extent

    @property
    def tree(self) -> Any:
        """A :class:`scipy.spatial.cKDTree` of the points, made on first use (the scipy engine, the normals)."""
        if self._ckdtree is None:
            from scipy.spatial import cKDTree

            self._ckdtree = cKDTree(self.points)
        return self._ckdtree

    def _small_gicp(self) -> tuple[Any, Any]:
        """small_gicp's point cloud and k-d tree (no covariances yet), made on first use."""
        if self._tree is None:
            import small_gicp

            pc = small_gicp.PointCloud(self.points)
            self._tree = (pc, small_gicp.KdTree(pc, num_threads=threads(len(self))))
        return self._tree

    @property
    def native(self) -> tuple[Any, Any]:
        """small_gicp's point cloud (with covariances) and k-d tree, made on first use."""
        if self._native is None:
            import small_gicp

            pc, tree = self._small_gicp()
            small_gicp.estimate_covariances(pc, tree, num_neighbors=self.neighbours, num_threads=threads(len(self)))
            self._native = (pc, tree)
        return self._native

    def prepare(self) -> Cloud:
        """The k-d tree and the local planes :func:`register` uses, made now (small_gicp's covariances, or
        the scipy loop's normals) rather than inside the first call (which a
        :class:`~invpose.objects3d._icp_threads.Pacer` times)."""
        if self.engine == "small_gicp":
            self.native  # noqa: B018
        else:
            self.normals  # noqa: B018
        return self

    def nearest(self, x: np.ndarray) -> np.ndarray:
        """The distance (m,) from each point of ``x`` (m, 3) to its nearest point of the cloud (small_gicp's
        k-d tree where the cloud's engine is small_gicp: 5x faster than ``cKDTree.query`` at 1000 points)."""
        if self.engine == "small_gicp":
            _, sq = self._small_gicp()[1].batch_nearest_neighbor_search(np.ascontiguousarray(x, dtype=float),
                                                                        num_threads=threads(len(x)))
            return np.sqrt(np.asarray(sq, dtype=float))
        return self.tree.query(x, workers=threads(len(x)))[0]

    @property
    def normals(self) -> np.ndarray:
        """Unit normals (n, 3) of the local planes (least-squares planes of the nearest neighbours)."""
        if self._normals is None:
            _, idx = self.tree.query(self.points, k=self.neighbours, workers=threads(len(self)))
            self._normals = smallest_eigen(neighbourhood_scatter(self.points, idx))[1]  # axis in closed form
        return self._normals

    def spacing(self) -> float:
        """The median distance from a point to its nearest neighbour (on at most :data:`PROBES` of the points)."""
        return float(np.median(self.probe(2)[0][:, 1]))

    def area(self) -> float:
        """The surface the points sample: ``n pi r^2 / k``, ``r`` the median distance to the
        :data:`AREA_K`-th neighbour (on at most :data:`PROBES` of the points). Measured on the benchmark's
        clouds (``docs/clouds.md``): two samplings of one surface agree to 1-3% (the nearest neighbour's
        distance, squared, to 2-12%), a 90% crop reads 0.89-0.92 of the whole."""
        return float(len(self) * np.pi * np.median(self.probe()[0][:, AREA_K] ** 2) / AREA_K)

    def thickness(self) -> float:
        """How far the points are from lying on a surface: the median, over :data:`THICKNESS_PROBES` points,
        of ``sqrt(l_min / l_mid)`` of the covariance of the point and its :data:`AREA_K` nearest
        neighbours. Measured on the benchmark's clouds of 20k points: 0.07-0.26 for clean samplings, up to
        0.36 with 20% outliers, 0.57 for 2000 samples of the wrinkled pial surface; 0.61-0.63 with noise of
        0.5% of the diagonal, 0.73-0.74 with 1%."""
        idx = self.probe()[1][:: max(1, PROBES // THICKNESS_PROBES), : AREA_K + 1]
        lam = np.linalg.eigvalsh(neighbourhood_scatter(self.points, idx))
        return float(np.median(np.sqrt(np.maximum(lam[:, 0], 0.0) / np.maximum(lam[:, 1], 1e-300))))

    def probe(self, k: int = AREA_K + 1) -> tuple[np.ndarray, np.ndarray]:
        """Distances and indices (m, k) from a fixed random :data:`PROBES` of the points to their ``k``
        nearest points (themselves first; made on first use, again only for a larger ``k``: the sampling
        distance alone needs 2). The sampling distance, the surface, the thickness and the outlier look
        (:func:`~invpose.objects3d._outliers.inlier_weights`' quick look) share one query."""
        k = min(k, len(self))
        if self._probed is None or self._probed[0].shape[1] < k:
            idx, d = self.knn(self.sample(PROBES), k)
            self._probed = (d, idx)
        return self._probed

    def sample(self, n: int) -> np.ndarray:
        """A fixed random ``n`` (m, 3) of the points (all where there are no more), chosen and kept in the
        order they were given in (:attr:`given`)."""
        if len(self) <= n:
            return self.given
        return self.given[np.sort(np.random.default_rng(0).choice(len(self), n, replace=False))]

    def knn(self, x: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Indices (m, k) and distances (m, k) of the k nearest points of the cloud to each of ``x`` (m, 3)."""
        x = np.ascontiguousarray(x, dtype=float)
        if self.engine == "small_gicp":
            idx, sq = self._small_gicp()[1].batch_knn_search(x, k, num_threads=threads(len(x)))
            return np.asarray(idx), np.sqrt(np.asarray(sq, dtype=float))
        d, idx = self.tree.query(x, k=k, workers=threads(len(x)))
        return idx.reshape(len(x), k), d.reshape(len(x), k)

    def smoothed(self, k: int, passes: int = 1, neighbours: int | None = None) -> Cloud:
        """The cloud with each point replaced by the mean of its ``k`` nearest points (itself included),
        ``passes`` times over the same neighbours (a wider kernel for one k-NN query), its covariances
        from ``neighbours`` (default: this cloud's)."""
        from scipy.sparse import csr_matrix

        idx = self.knn(self.points, k)[0]
        n, k = idx.shape
        mean = csr_matrix((np.full(n * k, 1.0 / k), idx.ravel(), np.arange(0, n * k + 1, k)), shape=(n, len(self)))
        x = self.points  # the means as one sparse product per pass (gathering (n, k, 3) took 4x as long)
        for _ in range(passes):
            x = mean @ x
        return Cloud(x, self.engine, neighbours or self.neighbours)


@dataclass(frozen=True)
class IcpStep:
    """One ICP run (:func:`register`).

    Attributes
    ----------
    rotation : ndarray of shape (3, 3)
    translation : ndarray of shape (3,)
        ``x_target = R x_source + t``.
    iterations : int
    engine : str
    """

    rotation: np.ndarray
    translation: np.ndarray
    iterations: int
    engine: str


def register(source: Cloud, target: Cloud, R: np.ndarray, t: np.ndarray, *, max_distance: float,
             iterations: int = 30, tol_deg: float = 1e-4, num_threads: int | None = None) -> IcpStep:
    """ICP from ``(R, t)``: ``target ~ R source + t`` (pairs further apart than ``max_distance`` ignored).

    Parameters
    ----------
    source, target : Cloud
    R : ndarray of shape (3, 3)
    t : ndarray of shape (3,)
        The start.
    max_distance : float
        Largest distance of a point pair (world units).
    iterations : int
        At most this many steps.
    tol_deg : float
        Converged when a step turns by less (degrees; the shift tolerance is that angle at the
        target's extent).
    num_threads : int, optional
        Threads of small_gicp (default: :func:`~invpose.objects3d._icp_threads.threads` of the larger
        cloud; a :class:`~invpose.objects3d._icp_threads.Pacer` chooses them for a run of calls on small
        clouds).

    Returns
    -------
    IcpStep

    Examples
    --------
    >>> from invpose.objects3d.icp import Cloud, register
    >>> from invpose.rotations import matrix_from_rotvec
    >>> x = np.random.default_rng(0).normal(size=(500, 3)) * [3.0, 2.0, 1.0]
    >>> R = matrix_from_rotvec([0.02, -0.03, 0.01])
    >>> step = register(Cloud(x), Cloud(x @ R.T), np.eye(3), np.zeros(3), max_distance=2.0)
    >>> bool(np.allclose(step.rotation, R, atol=1e-6))
    True
    """
    extent = target.extent
    tol = np.radians(tol_deg)
    if source.engine == "small_gicp" and target.engine == "small_gicp":
        import small_gicp

        (src, _), (tgt, tree) = source.native, target.native
        T0 = np.eye(4)
        T0[:3, :3], T0[:3, 3] = R, t
        out = small_gicp.align(tgt, src, tree, init_T_target_source=T0, registration_type="GICP",
                               max_correspondence_distance=float(max_distance),
                               num_threads=num_threads or threads(max(len(source), len(target))),
                               max_iterations=int(iterations), rotation_epsilon=tol,
                               translation_epsilon=tol * extent)
        T = np.asarray(out.T_target_source)
        return IcpStep(T[:3, :3].copy(), T[:3, 3].copy(), int(out.iterations), "small_gicp")
    return _point_to_plane(source, target, R, t, max_distance, iterations, tol, extent)


def _point_to_plane(source: Cloud, target: Cloud, R: np.ndarray, t: np.ndarray, max_distance: float,
                    iterations: int, tol: float, extent: float) -> IcpStep:
    """The scipy fallback: linearized point-to-plane steps (Chen and Medioni 1992) on a k-d tree."""
    from scipy.spatial.transform import Rotation

    R, t = np.array(R, float), np.array(t, float)
    normals = target.normals
    it = 0
    while it < iterations:
        it += 1
        p = source.points @ R.T + t
        d, j = target.tree.query(p, distance_upper_bound=max_distance, workers=threads(len(p)))
        ok = np.isfinite(d)
        if ok.sum() < 6:
            break
        p, q, n = p[ok], target.points[j[ok]], normals[j[ok]]
        A = np.hstack([np.cross(p, n), n])
        x = np.linalg.lstsq(A, np.einsum("ij,ij->i", n, q - p), rcond=None)[0]
        dR = Rotation.from_rotvec(x[:3]).as_matrix()
        R, t = dR @ R, dR @ t + x[3:]
        if np.linalg.norm(x[:3]) < tol and np.linalg.norm(x[3:]) < tol * extent:
            break
    return IcpStep(R, t, it, "scipy")


def trimmed_distance(source: np.ndarray, target: Cloud, keep: float = TRIM) -> tuple[float, np.ndarray]:
    """The mean of the closest ``keep`` fraction of the distances from each source point to the target.

    Parameters
    ----------
    source : ndarray of shape (n, 3)
        Points, already moved into the target's frame.
    target : Cloud
    keep : float
        Fraction of the distances averaged (the smallest ones).

    Returns
    -------
    score : float
    distances : ndarray of shape (n,)
        Every point's distance to the target.

    Examples
    --------
    >>> from invpose.objects3d.icp import Cloud, trimmed_distance
    >>> x = np.random.default_rng(0).random((100, 3))
    >>> score, d = trimmed_distance(x, Cloud(x))
    >>> score, d.shape
    (0.0, (100,))
    """
    d = target.nearest(source)
    k = max(1, int(round(keep * len(d))))
    return float(np.partition(d, k - 1)[:k].mean()), d
