"""The robust start of ``refine="icp"``: a point set's scattered outliers weighted 0 before the moments.

Samples of a surface lie at about the same distance from each other; scattered outliers lie where the
points have a volume's density, much further from their neighbours. :func:`inlier_weights` tells them
apart by the distance to the k-th neighbour, :func:`robust_pair` applies it to both inputs of
:func:`invpose.align` (``docs/clouds.md``, "Robust start").
"""

from __future__ import annotations

import numpy as np

from ..density import Density, PointSet
from .icp import FINE_NEIGHBOURS, NEIGHBOURS, PROBES, Cloud, backend

#: Neighbour whose distance measures the local density (:func:`inlier_weights`).
DENSITY_K = 8
#: A point whose k-th neighbour is further than this multiple of the median is an outlier.
DENSITY_FACTOR = 2.5
#: Outlier weighting is applied only when it removes at least this fraction of the points.
MIN_OUTLIERS = 0.01

def inlier_weights(points: np.ndarray, cloud: Cloud | None = None) -> np.ndarray:
    """0 for the points of low local density (scattered outliers), 1 for the others.

    The distance of each point to its :data:`DENSITY_K`-th neighbour, against
    :data:`DENSITY_FACTOR` times its median over all points: samples of a surface lie at about the
    same distance from each other, scattered outliers much further (a volume's density of points, not
    a surface's).

    Parameters
    ----------
    points : ndarray of shape (n, 3)
    cloud : Cloud, optional
        The :class:`~invpose.objects3d.icp.Cloud` of these points where one is made already (its k-d
        tree is used, not built again).

    Returns
    -------
    ndarray of shape (n,)
        0.0 or 1.0.

    Examples
    --------
    >>> from invpose.objects3d._outliers import inlier_weights
    >>> rng = np.random.default_rng(0)
    >>> plane = np.c_[rng.random((2000, 2)), np.zeros(2000)]
    >>> w = inlier_weights(np.r_[plane, rng.random((200, 3)) * 4 - 2])
    >>> float(w[:2000].mean()) > 0.99, float(w[2000:].mean()) < 0.2
    (True, True)
    """
    k = min(DENSITY_K, len(points) - 1)
    if k < 1:
        return np.ones(len(points))
    pts = np.ascontiguousarray(points, dtype=float)
    if cloud is None and len(pts) >= NEIGHBOURS:  # a Cloud's k-d tree: small_gicp's where it is installed
        cloud = Cloud(pts)
    if cloud is not None:
        dk = cloud.knn(pts, k + 1)[1][:, k]
    else:  # too few points for a Cloud
        from scipy.spatial import cKDTree

        dk = cKDTree(pts).query(pts, k=k + 1)[0][:, k]
    level = float(np.median(dk))
    if not level > 0:  # repeated points: no density to compare
        return np.ones(len(points))
    return (dk <= DENSITY_FACTOR * level).astype(float)


def _few_outliers(points: np.ndarray) -> tuple[bool, Cloud | None]:
    """True where the :data:`~invpose.objects3d.icp.PROBES` probed points of the cloud
    (:meth:`~invpose.objects3d.icp.Cloud.probe`, a fixed random choice) have under a quarter of
    :data:`MIN_OUTLIERS` of outliers (:func:`inlier_weights`' rule): the whole cloud is then not weighted.
    Clean samplings have none (0-0.005% on the benchmark's), a cloud with 1% has 20 expected in 2000.
    With the answer, the :class:`~invpose.objects3d.icp.Cloud` of all the points that the look made (its
    k-d tree and its probes serve the finish again), None for a cloud too small to look at."""
    if len(points) <= 2 * PROBES:
        return False, None
    cloud = Cloud(points, backend(), FINE_NEIGHBOURS, ordered=True)
    dk = cloud.probe()[0][:, DENSITY_K]  # the probes' query, shared with the finish's surface measures
    level = float(np.median(dk))
    return level > 0 and float(np.mean(dk > DENSITY_FACTOR * level)) < MIN_OUTLIERS / 4, cloud


def robust_pair(da: Density, db: Density) -> tuple[Density, Density, dict[str, float], dict[str, Cloud | None]]:
    """Both inputs with the outliers of a point set weighted 0 (:func:`inlier_weights`, where they are at
    least :data:`MIN_OUTLIERS` of its points), and the fraction removed from each.

    Parameters
    ----------
    da, db : Mesh or PointSet

    Returns
    -------
    da, db : Mesh or PointSet
    removed : dict
        ``{"a": fraction, "b": fraction}``.
    clouds : dict
        ``{"a": Cloud or None, "b": ...}``: the prepared points of a point set left as it was (for
        :func:`finish_by_icp`, which then builds no second k-d tree of them).

    Examples
    --------
    >>> from invpose.density import PointSet
    >>> from invpose.objects3d._outliers import robust_pair
    >>> rng = np.random.default_rng(0)
    >>> plane = PointSet(np.r_[np.c_[rng.random((2000, 2)), np.zeros(2000)], rng.random((200, 3)) * 4 - 2])
    >>> _, b, removed, _ = robust_pair(plane, plane)
    >>> removed["a"] > 0.05, float(b.weights.sum()) < 2100
    (True, True)
    """
    (ra, out_a, ca), (rb, out_b, cb) = _robust(da), _robust(db)
    return ra, rb, {"a": out_a, "b": out_b}, {"a": ca, "b": cb}


def _robust(d: Density) -> tuple[Density, float, Cloud | None]:
    """A point set with its outliers weighted 0 (when there are at least :data:`MIN_OUTLIERS` of them),
    the fraction removed, and the Cloud of its points where it is left as it was; a mesh as it is."""
    if not isinstance(d, PointSet):
        return d, 0.0, None
    few, cloud = _few_outliers(d.points)
    if few:
        return d, 0.0, cloud
    w = inlier_weights(d.points, cloud)
    removed = float(1.0 - w.mean())
    if removed < MIN_OUTLIERS:
        return d, 0.0, cloud
    weights = w if d.weights is None else w * d.weights
    return PointSet(d.points, weights, signed=d.signed, units=d.units), removed, None
