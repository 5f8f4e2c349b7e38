"""Epipolar geometry: the fundamental matrix, epipoles, the essential matrix and its decomposition.

Convention (``ARCHITECTURE.md``): two views with relative pose ``X2 = R X1 + t`` (camera-1 coordinates
to camera-2 coordinates), ``P1 = K1 [I | 0]``, ``P2 = K2 [R | t]``, pixels ``x = (u, v, 1)`` with u right
and v down. The fundamental matrix satisfies ``x2^T F x1 = 0`` (Rosenhahn (1999), eq. 4.11, with
the roles of the images named explicitly here), so ``F x1`` is the epipolar line in image 2, ``F e1 = 0``
and ``F^T e2 = 0``. For a known motion ``F = K2^-T [t]_x R K1^-1`` (eq. 4.161 / 5.2; the thesis writes
the transposed pair ``m'^T F m`` with ``F = K^-T E K'^-1``).

Estimation: Hartley's normalised 8-point algorithm with rank-2 enforcement (Hartley (1997), "In defense
of the eight-point algorithm"), refinement by minimising the symmetric epipolar distance (Rosenhahn
(1999), eq. 5.3) over a rank-2 (orthonormal) parametrisation (Bartoli and Sturm (2004)), and RANSAC for
outliers through OpenCV's USAC (``cv2.USAC_MAGSAC``, MAGSAC++) when OpenCV is installed.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..errors import InputError
from ..rotations import matrix_from_rotvec
from ._essential import (_proper, decompose_essential, epipoles, essential_from_fundamental, fundamental_from_motion,
                         skew, triangulate)

__all__ = [
    "skew",
    "normalization_matrix",
    "eight_point",
    "enforce_rank2",
    "epipolar_distances",
    "symmetric_epipolar_distance",
    "sampson_residuals",
    "refine_fundamental",
    "estimate_fundamental",
    "FundamentalEstimate",
    "epipoles",
    "fundamental_from_motion",
    "essential_from_fundamental",
    "decompose_essential",
    "triangulate",
]


def _check_points(x1: np.ndarray, x2: np.ndarray, minimum: int) -> tuple[np.ndarray, np.ndarray]:
    x1 = np.asarray(x1, dtype=float)
    x2 = np.asarray(x2, dtype=float)
    if x1.ndim != 2 or x1.shape[1] != 2 or x1.shape != x2.shape:
        raise InputError(f"point arrays must both have shape (N, 2), got {x1.shape} and {x2.shape}")
    if not (np.all(np.isfinite(x1)) and np.all(np.isfinite(x2))):
        raise InputError("point coordinates must be finite")
    if len(x1) < minimum:
        raise InputError(f"need at least {minimum} correspondences, got {len(x1)}")
    return x1, x2


def _h(x: np.ndarray) -> np.ndarray:
    return np.concatenate([x, np.ones((len(x), 1))], axis=1)


def normalization_matrix(x: np.ndarray) -> np.ndarray:
    """Hartley's normalisation ``T`` (3, 3): centroid to the origin, mean distance ``sqrt(2)``.

    Parameters
    ----------
    x : ndarray of shape (N, 2)
        Pixels.

    Returns
    -------
    ndarray of shape (3, 3)
        ``T`` acting on homogeneous pixels.

    References
    ----------
    .. [1] R. I. Hartley, "In defense of the eight-point algorithm", IEEE Trans. PAMI 19(6), 580-593, 1997.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import normalization_matrix
    >>> h = np.c_[pair.x1, np.ones(len(pair.x1))] @ normalization_matrix(pair.x1).T
    >>> np.allclose(h[:, :2].mean(axis=0), 0.0), round(float(np.linalg.norm(h[:, :2], axis=1).mean()), 6)
    (True, 1.414214)
    """
    x = np.asarray(x, dtype=float)
    c = x.mean(axis=0)
    d = np.sqrt(((x - c) ** 2).sum(axis=1)).mean()
    s = np.sqrt(2.0) / d if d > 0 else 1.0
    return np.array([[s, 0, -s * c[0]], [0, s, -s * c[1]], [0, 0, 1.0]])


def enforce_rank2(F: np.ndarray) -> np.ndarray:
    """Closest rank-2 matrix in the Frobenius norm (smallest singular value set to zero), unit norm.

    Parameters
    ----------
    F : ndarray of shape (3, 3)

    Returns
    -------
    ndarray of shape (3, 3)
        Rank 2, unit Frobenius norm.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.epipolar import enforce_rank2
    >>> F = enforce_rank2(np.arange(9.0).reshape(3, 3) + np.eye(3))
    >>> int(np.linalg.matrix_rank(F)), round(float(np.linalg.norm(F)), 6)
    (2, 1.0)
    """
    U, S, Vt = np.linalg.svd(F)
    F2 = U @ np.diag([S[0], S[1], 0.0]) @ Vt
    return F2 / np.linalg.norm(F2)


def eight_point(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Normalised 8-point algorithm with rank-2 enforcement (Hartley (1997)).

    Parameters
    ----------
    x1, x2 : ndarray of shape (N, 2), N >= 8
        Corresponding pixels in image 1 and image 2.

    Returns
    -------
    ndarray of shape (3, 3)
        ``F`` with ``x2^T F x1 = 0``, rank 2, unit Frobenius norm.

    References
    ----------
    .. [1] R. I. Hartley, "In defense of the eight-point algorithm", IEEE Trans. PAMI 19(6), 580-593, 1997.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> F = fundamental_from_motion(K, K, R, t)
    >>> from invpose.camera.epipolar import eight_point
    >>> F8 = eight_point(pair.x1, pair.x2)  # noise-free: the true F up to sign
    >>> bool(min(np.abs(F8 - F).max(), np.abs(F8 + F).max()) < 1e-8)
    True
    """
    x1, x2 = _check_points(x1, x2, 8)
    T1, T2 = normalization_matrix(x1), normalization_matrix(x2)
    p1 = _h(x1) @ T1.T
    p2 = _h(x2) @ T2.T
    A = (p2[:, :, None] * p1[:, None, :]).reshape(len(p1), 9)
    _, S, Vt = np.linalg.svd(A)
    if len(S) >= 8 and S[7] <= 1e-12 * S[0]:
        raise InputError("correspondences are degenerate for the 8-point algorithm (rank < 8)")
    Fn = enforce_rank2(Vt[-1].reshape(3, 3))
    F = T2.T @ Fn @ T1
    return F / np.linalg.norm(F)


def epipolar_distances(F: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Signed point-line distances (pixels): of ``x2`` to ``F x1`` and of ``x1`` to ``F^T x2``, each (N,).

    Parameters
    ----------
    F : ndarray of shape (3, 3)
        ``x2^T F x1 = 0``.
    x1, x2 : ndarray of shape (N, 2)
        Corresponding pixels.

    Returns
    -------
    d2, d1 : ndarray of shape (N,)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (5.3).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> F = fundamental_from_motion(K, K, R, t)
    >>> from invpose.camera.epipolar import epipolar_distances
    >>> d2, d1 = epipolar_distances(F, pair.x1, pair.x2)
    >>> bool(np.abs(d2).max() < 1e-9), bool(np.abs(d1).max() < 1e-9)
    (True, True)
    """
    p1, p2 = _h(np.asarray(x1, float)), _h(np.asarray(x2, float))
    l2 = p1 @ F.T  # F x1, lines in image 2
    l1 = p2 @ F  # F^T x2, lines in image 1
    alg = (p2 * l2).sum(axis=1)
    return alg / np.hypot(l2[:, 0], l2[:, 1]), alg / np.hypot(l1[:, 0], l1[:, 1])


def symmetric_epipolar_distance(F: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """``d(x2, F x1)^2 + d(x1, F^T x2)^2`` per correspondence (N,) (Rosenhahn (1999), eq. (5.3)).

    Parameters
    ----------
    F : ndarray of shape (3, 3)
        ``x2^T F x1 = 0``.
    x1, x2 : ndarray of shape (N, 2)
        Corresponding pixels.

    Returns
    -------
    ndarray of shape (N,)
        Squared pixels.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (5.3).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> F = fundamental_from_motion(K, K, R, t)
    >>> from invpose.camera.epipolar import symmetric_epipolar_distance
    >>> d = symmetric_epipolar_distance(F, pair.x1 + [0.0, 1.0], pair.x2)  # image-1 points moved 1 px down
    >>> d.shape, bool(0.0 < d.mean() < 4.0)
    ((50,), True)
    """
    d2, d1 = epipolar_distances(F, x1, x2)
    return d2**2 + d1**2


def sampson_residuals(F: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Signed Sampson residuals (pixels), (N,): the first-order geometric error of ``x2^T F x1 = 0``.

    ``r = x2^T F x1 / sqrt((F x1)_1^2 + (F x1)_2^2 + (F^T x2)_1^2 + (F^T x2)_2^2)``; ``sum r^2`` is the
    negative log-likelihood (up to constants) for isotropic Gaussian pixel noise, to first order.

    Parameters
    ----------
    F : ndarray of shape (3, 3)
        ``x2^T F x1 = 0``.
    x1, x2 : ndarray of shape (N, 2)
        Corresponding pixels.

    Returns
    -------
    ndarray of shape (N,)

    References
    ----------
    .. [1] P. D. Sampson, "Fitting conic sections to 'very scattered' data: an iterative refinement of the Bookstein
       algorithm", Computer Graphics and Image Processing 18(1), 97-108, 1982.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> F = fundamental_from_motion(K, K, R, t)
    >>> from invpose.camera.epipolar import sampson_residuals
    >>> bool(np.abs(sampson_residuals(F, pair.x1, pair.x2)).max() < 1e-9)
    True
    """
    p1, p2 = _h(np.asarray(x1, float)), _h(np.asarray(x2, float))
    l2 = p1 @ F.T
    l1 = p2 @ F
    alg = (p2 * l2).sum(axis=1)
    return alg / np.sqrt(l2[:, 0] ** 2 + l2[:, 1] ** 2 + l1[:, 0] ** 2 + l1[:, 1] ** 2)


def refine_fundamental(F0: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Minimise the symmetric epipolar distance (eq. 5.3) over rank-2 matrices, starting from ``F0``.

    The distance is Rosenhahn (1999), eq. (5.3).

    Orthonormal parametrisation (Bartoli & Sturm): ``F = U diag(1, s, 0) V^T`` with ``U, V`` in SO(3)
    updated by rotation vectors; 7 parameters, rank 2 at every step. Levenberg-Marquardt (scipy).

    Returns
    -------
    ndarray of shape (3, 3)
        Refined ``F`` (unit norm).

    Parameters
    ----------
    F0 : ndarray of shape (3, 3)
        Start (e.g. from :func:`eight_point`).
    x1, x2 : ndarray of shape (N, 2), N >= 8
        Corresponding pixels.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (5.3).
    .. [2] A. Bartoli, P. Sturm, "Nonlinear estimation of the fundamental matrix with minimal parameters", IEEE Trans.
       PAMI 26(3), 426-432, 2004.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import eight_point, refine_fundamental, symmetric_epipolar_distance
    >>> noisy = synthetic_pair(K, R, t, 50, noise=0.5, rng=np.random.default_rng(1))
    >>> F0 = eight_point(noisy.x1, noisy.x2)
    >>> F1 = refine_fundamental(F0, noisy.x1, noisy.x2)
    >>> cost = lambda F: float(symmetric_epipolar_distance(F, noisy.x1, noisy.x2).sum())
    >>> cost(F1) <= cost(F0), int(np.linalg.matrix_rank(F1))
    (True, 2)
    """
    x1, x2 = _check_points(x1, x2, 8)
    T1, T2 = normalization_matrix(x1), normalization_matrix(x2)
    Fn = np.linalg.inv(T2).T @ F0 @ np.linalg.inv(T1)
    U, S, Vt = np.linalg.svd(Fn)
    U0, V0 = _proper(U), _proper(Vt.T)
    s0 = S[1] / S[0]

    def build(p: np.ndarray) -> np.ndarray:
        Uu = U0 @ matrix_from_rotvec(p[:3])
        Vv = V0 @ matrix_from_rotvec(p[3:6])
        return T2.T @ (Uu @ np.diag([1.0, p[6], 0.0]) @ Vv.T) @ T1

    def fun(p: np.ndarray) -> np.ndarray:
        d2, d1 = epipolar_distances(build(p), x1, x2)
        return np.concatenate([d2, d1])

    p0 = np.concatenate([np.zeros(6), [s0]])
    res = least_squares(fun, p0, method="lm", x_scale="jac", max_nfev=200)
    F = build(res.x)
    return F / np.linalg.norm(F)


@dataclass(frozen=True)
class FundamentalEstimate:
    """A fundamental matrix estimated from correspondences.

    Attributes
    ----------
    F : ndarray of shape (3, 3)
        ``x2^T F x1 = 0``, rank 2, unit norm.
    inliers : ndarray of shape (N,), bool
        Correspondences kept (all True without RANSAC).
    rms : float
        RMS symmetric epipolar distance per image (pixels) over the inliers.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.epipolar import estimate_fundamental
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> pair = synthetic_pair(K, *motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1]), 50, rng=np.random.default_rng(0))
    >>> est = estimate_fundamental(pair.x1, pair.x2, ransac=False)
    >>> est.F.shape, int(est.inliers.sum()), bool(est.rms < 1e-6)
    ((3, 3), 50, True)
    """

    F: np.ndarray
    inliers: np.ndarray
    rms: float


def estimate_fundamental(
    x1: np.ndarray,
    x2: np.ndarray,
    *,
    ransac: bool = True,
    threshold: float = 1.0,
    confidence: float = 0.999,
    refine: bool = True,
) -> FundamentalEstimate:
    """Robust ``F``: RANSAC (OpenCV USAC-MAGSAC++), normalised 8-point on the inliers, refinement (eq. 5.3).

    Parameters
    ----------
    x1, x2 : ndarray of shape (N, 2), N >= 8
        Corresponding pixels.
    ransac : bool
        Reject outliers first (needs OpenCV and N >= 15; otherwise all points are used).
    threshold : float
        RANSAC inlier threshold (pixels).
    confidence : float
        RANSAC confidence.
    refine : bool
        Minimise the symmetric epipolar distance after the linear estimate.

    Returns
    -------
    FundamentalEstimate
        ``F`` (3, 3), the inlier mask (N,) and the RMS epipolar distance of the inliers (pixels).

    References
    ----------
    .. [1] D. Barath, J. Noskova, M. Ivashechkin, J. Matas, "MAGSAC++, a fast, reliable and accurate robust estimator",
       CVPR 2020.
    .. [2] R. I. Hartley, "In defense of the eight-point algorithm", IEEE Trans. PAMI 19(6), 580-593, 1997.
    .. [3] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (5.3).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import estimate_fundamental
    >>> noisy = synthetic_pair(K, R, t, 50, noise=0.5, rng=np.random.default_rng(1))
    >>> est = estimate_fundamental(noisy.x1, noisy.x2, ransac=False)
    >>> int(est.inliers.sum()), bool(0.2 < est.rms < 1.0)
    (50, True)
    """
    x1, x2 = _check_points(x1, x2, 8)
    inl = np.ones(len(x1), dtype=bool)
    if ransac and len(x1) >= 15:
        try:
            import cv2
        except ImportError:  # pragma: no cover - the [cv] extra is optional
            cv2 = None
            warnings.warn(
                "OpenCV is not installed (pip install 'invpose[cv]'): RANSAC is skipped and outliers are "
                "not rejected", RuntimeWarning, stacklevel=2,
            )
        if cv2 is not None:
            _, mask = cv2.findFundamentalMat(
                x1.astype(np.float64), x2.astype(np.float64), cv2.USAC_MAGSAC, threshold, confidence, 10000
            )
            if mask is not None and int(mask.sum()) >= 8:
                inl = mask.ravel().astype(bool)
    F = eight_point(x1[inl], x2[inl])
    if refine:
        F = refine_fundamental(F, x1[inl], x2[inl])
    rms = float(np.sqrt(np.mean(symmetric_epipolar_distance(F, x1[inl], x2[inl])) / 2.0))
    return FundamentalEstimate(F=F, inliers=inl, rms=rms)
