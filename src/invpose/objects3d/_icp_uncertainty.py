"""A calibrated standard uncertainty of an ICP pose (the pose :func:`~invpose.objects3d.icp.register` ends at).

The linearized point-to-plane covariance (Chen and Medioni 1992; the closed form Censi 2007 derives for
the Hessian term): at the converged pose each matched source point ``p_i`` (moved) with the normal
``n_i`` of the target's local plane gives a row ``J_i = [((p_i - c) x n_i)^T, n_i^T]`` (``c`` the
matched points' centroid), and with the residual variance ``s^2`` of the point-to-plane distances
(a robust scale: :func:`raw_covariance`) ``cov = s^2 (J^T J)^-1``. The raw sigma is the square root
of the largest eigenvalue of its rotation block, and the translation sigma at ``c`` that of its
translation block. The rows are computed on a fixed random :data:`SUBSET` of the source points and the
covariance scaled by ``SUBSET / n`` to all ``n`` (the sigmas by ``sqrt(SUBSET / n)``: as if every point
carried as much information). That treats the residuals as independent and the target as exact; neither
holds, so the raw sigma understates the error, and :data:`ROTATION_GAIN`, :data:`TRANSLATION_GAIN` and
:data:`NOISE_GAIN` calibrate it (measured by ``benchmarks/calibrate_icp_uncertainty.py``).
"""

from __future__ import annotations

import numpy as np

from .._accel import column_mean, smallest_eigen
from .icp import Cloud

__all__ = ["icp_uncertainty"]

#: Source points the covariance is computed on (a fixed random choice; one call at 20k points: 5-6 ms on
#: a quiet 2-core machine, 7-11 ms beside other jobs, half of it the k-NN query).
SUBSET = 2000
#: Neighbours of each matched point's target plane (as :data:`~invpose.objects3d.icp.NEIGHBOURS`).
K = 20
#: Calibration (``benchmarks/calibrate_icp_uncertainty.py``: bunny, rabbit, pial x 9 cases x 2 seeds, 20k
#: points, ``align(a, b)`` at commit c136f38, 53 non-degenerate pairs). True rotation error / raw sigma:
#: 0.9-7 clean (resampled, outliers, crops; median 2.6), 1-2.7 with b decimated to 10%, 1-5.7 with 0.5%
#: noise on both sides, 6.7-9.9 with 1% (shared target planes correlate the residuals; noise on both sides
#: biases ICP). Reported: raw x ``ROTATION_GAIN * (1 + NOISE_GAIN * max(0, v - VARIATION_FLOOR))``, ``v``
#: the median surface variation of the target planes: fit there, 50/53 errors within 2x, 38/53 within 1x.
#: Re-measured at 571eac1 with 3 seeds (79 pairs, seed 2 not fit): 77/79 within 2x (misses: a decimated
#: rabbit at 3.0x, a 5% outlier pair at 2.0x), 63/79 within 1x, 26/26 of seed 2 within 2x; the reported
#: value at most 7x the error but once (16x: an error of 0.0002 deg on a resampled rabbit).
ROTATION_GAIN = 3.0
#: The translation's (same noise factor): 51/53 within 2x at c136f38, 78/79 at 571eac1 (outliers: error/raw to 9x).
TRANSLATION_GAIN = 4.0
#: Surface variation ``l0 / (l0 + l1 + l2)`` of the K neighbours (Pauly et al. 2002): 0.002-0.01 on the
#: clean bunny and rabbit, 0.03-0.05 on the folded pial surface, 0.05-0.11 decimated, 0.10-0.11 with 0.5%
#: noise, 0.17-0.18 with 1%. It depends on the density (noise against the neighbours' radius): the gains
#: are measured at 20k points. The residual over the sampling distance saturates instead (0.40-0.45 at
#: both noise levels: with noise above the sampling distance the nearest neighbours share the depth).
VARIATION_FLOOR = 0.04
NOISE_GAIN = 15.0


def raw_covariance(source: np.ndarray, target: Cloud, R: np.ndarray, t: np.ndarray, reach: float
                   ) -> tuple[np.ndarray, float]:
    """The linearized point-to-plane covariance of the pose, uncalibrated (module docstring).

    Parameters
    ----------
    source : ndarray of shape (n, 3)
        The registered side's points (before the pose).
    target : Cloud
    R : ndarray of shape (3, 3)
    t : ndarray of shape (3,)
        ``target ~ R source + t``.
    reach : float
        Source points further than this from their nearest target point are left out.

    Returns
    -------
    cov : ndarray of shape (6, 6)
        Of the small rotation vector (radians, first three) and the translation at the matched points'
        centroid (world units, last three), scaled from the subset to all ``n`` source points; NaN where
        fewer than 6 points match.
    variation : float
        Median surface variation of the matched points' target planes (:data:`VARIATION_FLOOR`).

    Notes
    -----
    ``s``: 1.4826 x the median absolute deviation of ``n_i . (p_i - q_i)`` (``q_i`` the nearest target
    point), robust to the points beyond a partial view's edge. The distance to the fitted plane (through
    the neighbours' centroid) carries the curvature's offset, growing with the neighbours' radius squared:
    on 3000 samples of :func:`invpose.datasets.sample_mesh` it read 8-25x the error, this one 2-5x.
    """
    src = np.asarray(source, dtype=float)
    n = len(src)
    if n > SUBSET:
        src = src[np.sort(np.random.default_rng(0).choice(n, SUBSET, replace=False))]
    p = np.ascontiguousarray(src @ np.asarray(R, float).T + np.asarray(t, float))
    idx, dist = target.knn(p, min(K, len(target)))
    ok = dist[:, 0] <= reach
    m = int(ok.sum())
    if m < 6:
        return np.full((6, 6), np.nan), float("nan")
    p, idx = p[ok], idx[ok]
    nb = target.points[idx] - p[:, None]  # (m, k, 3), about the matched point (well conditioned)
    mu = nb.mean(axis=1)
    scatter = np.matmul(nb.transpose(0, 2, 1), nb) - nb.shape[1] * mu[:, :, None] * mu[:, None, :]
    low, normals = smallest_eigen(scatter)
    r = -np.einsum("mi,mi->m", normals, nb[:, 0])  # n . (p - q), q the nearest target point
    s = 1.4826 * float(np.median(np.abs(r - np.median(r))))
    J = np.hstack([np.cross(p - column_mean(p), normals), normals])  # (m, 6)
    cov = s**2 * np.linalg.pinv(J.T @ J) * (len(src) / n)  # the subset's covariance, scaled to all n points
    trace = np.einsum("mii->m", scatter)
    variation = float(np.median(np.maximum(low, 0.0) / np.where(trace > 0, trace, 1.0)))
    return cov, variation


def icp_uncertainty(source: np.ndarray, target: Cloud, R: np.ndarray, t: np.ndarray, reach: float
                    ) -> dict[str, float]:
    """The calibrated standard uncertainty of an ICP pose ``target ~ R source + t``.

    Parameters
    ----------
    source : ndarray of shape (n, 3)
        Points of the side that was registered onto ``target`` (before the pose).
    target : Cloud
        The other side (:class:`~invpose.objects3d.icp.Cloud`; its k-d tree is reused).
    R : ndarray of shape (3, 3)
    t : ndarray of shape (3,)
    reach : float
        Pairs further apart are ignored (the ICP's largest pair distance).

    Returns
    -------
    dict
        ``{"rotation_deg": float, "translation": float}``: the rotation's standard uncertainty (degrees,
        the largest axis) and the translation's at the matched source points' centroid (world units);
        NaN where fewer than 6 points are within ``reach``.

    References
    ----------
    .. [1] Y. Chen, G. Medioni, "Object modelling by registration of multiple range images", Image and
       Vision Computing 10(3), 145-155, 1992 (the point-to-plane linearization, rows ``J_i``).
    .. [2] A. Censi, "An accurate closed-form estimate of ICP's covariance", IEEE International
       Conference on Robotics and Automation (ICRA), 3167-3172, 2007 (``cov = s^2 (J^T J)^-1`` as the
       Hessian part of the closed form, and why it understates the error).
    .. [3] M. Pauly, M. Gross, L. P. Kobbelt, "Efficient simplification of point-sampled surfaces", IEEE
       Visualization 2002, 163-170 (the surface variation ``l0 / (l0 + l1 + l2)`` of the noise term).

    Examples
    --------
    >>> from invpose.objects3d.icp import Cloud
    >>> from invpose.objects3d._icp_uncertainty import icp_uncertainty
    >>> rng = np.random.default_rng(0)
    >>> u = rng.normal(size=(6000, 3))
    >>> x = u / np.linalg.norm(u, axis=1, keepdims=True) * [3.0, 2.0, 1.0]  # an ellipsoid's surface
    >>> y = x[:3000] + rng.normal(scale=0.005, size=(3000, 3))
    >>> out = icp_uncertainty(y, Cloud(x[3000:]), np.eye(3), np.zeros(3), reach=1.0)
    >>> 0 < out["rotation_deg"] < 0.1 and 0 < out["translation"] < 0.01
    True
    """
    cov, variation = raw_covariance(source, target, R, t, reach)
    if not np.all(np.isfinite(cov)):
        return {"rotation_deg": float("nan"), "translation": float("nan")}
    gain = 1.0 + NOISE_GAIN * max(0.0, variation - VARIATION_FLOOR)
    rot = np.degrees(np.sqrt(max(float(np.linalg.eigvalsh(cov[:3, :3])[-1]), 0.0)))
    shift = np.sqrt(max(float(np.linalg.eigvalsh(cov[3:, 3:])[-1]), 0.0))
    return {"rotation_deg": float(ROTATION_GAIN * gain * rot), "translation": float(TRANSLATION_GAIN * gain * shift)}
