"""Kruppa's equations: the classic (epipole + tangent-line polynomial) and Hartley's SVD form.

Rosenhahn (1999), Sec. 4.3 (Hartley's form: Hartley (1997), "Kruppa's equations derived from the
fundamental matrix"; the focal-length start: Bougnoux (1998)). Convention: ``x2^T F x1 = 0``; ``W1 = K1 K1^T`` and
``W2 = K2 K2^T`` are the dual images of the absolute conic in image 1 and image 2 (eq. 4.15).

* Classic (eqs. 4.19-4.40): the line ``l = e1 x (1, tau, 0)`` through the epipole of image 1 is tangent
  to the conic iff ``P1(tau) = l^T W1 l = k0 + k1 tau + k2 tau^2 = 0`` (4.28-4.31); the corresponding
  epipolar line in image 2 is ``F (1, tau, 0)^T`` (4.37), tangent iff ``P3(tau) = 0``. Both quadratics
  have the same roots: ``k0''/k0 = k1''/k1 = k2''/k2`` (4.38-4.40), two independent equations.
* Hartley (eqs. 4.41-4.47): ``F = U diag(r, s, 0) V^T``;
  ``v2^T W1 v2 / (r^2 u1^T W2 u1) = -v2^T W1 v1 / (r s u1^T W2 u2) = v1^T W1 v1 / (s^2 u2^T W2 u2)``.
  (With our ``x2^T F x1 = 0`` the ``v`` side is image 1; the thesis' (4.47) has one ``W`` for both.)

Each proportionality ``a ~ b`` of two 3-vectors is returned as the cross product of the unit vectors
(zero iff proportional; scale-free, no division by a coefficient that may vanish).
"""

from __future__ import annotations

import numpy as np

from ..epipolar import epipoles

__all__ = [
    "tangent_polynomial",
    "kruppa_classic_residuals",
    "kruppa_hartley_residuals",
    "bougnoux_focal",
]


def tangent_polynomial(e: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Coefficients ``(k0, k1, k2)`` of ``(e x y)^T W (e x y)`` for ``y = (1, tau, 0)``.

    Rosenhahn (1999), eqs. (4.19)-(4.31) (there with ``W`` written through the ``delta``'s of
    4.18; the printed (4.29)-(4.31) are the special case ``W = K K^T`` with zero skew).

    Parameters
    ----------
    e : ndarray of shape (3,)
        The epipole (homogeneous).
    W : ndarray of shape (3, 3)
        Dual image of the absolute conic.

    Returns
    -------
    ndarray of shape (3,)
        ``(k0, k1, k2)`` of ``P(tau) = k0 + k1 tau + k2 tau^2``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.3, eqs. (4.19)-(4.31).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.selfcalib.absolute_conic import dual_image_of_absolute_conic
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> F, W = fundamental_from_motion(K, K, R, t), dual_image_of_absolute_conic(K)
    >>> from invpose.camera.epipolar import epipoles
    >>> from invpose.camera.selfcalib.kruppa import tangent_polynomial
    >>> e1 = epipoles(F)[0]
    >>> tau = np.roots(tangent_polynomial(e1, W)[::-1])  # the two tangents from the epipole (complex)
    >>> line = np.cross(e1, [1.0, tau[0], 0.0])
    >>> bool(abs(line @ W @ line) < 1e-9)
    True
    """
    d0 = np.cross(e, [1.0, 0.0, 0.0])
    d1 = np.cross(e, [0.0, 1.0, 0.0])
    return np.array([d0 @ W @ d0, 2.0 * d0 @ W @ d1, d1 @ W @ d1])


def _proportional(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.cross(a / np.linalg.norm(a), b / np.linalg.norm(b))


def kruppa_classic_residuals(F: np.ndarray, W1: np.ndarray, W2: np.ndarray | None = None) -> np.ndarray:
    """Classic Kruppa equations (4.38)-(4.40) for one fundamental matrix, (3,) (rank 2).

    Rosenhahn (1999), eqs. (4.38)-(4.40).

    ``P1`` from the epipole of image 1 (4.32), ``P3`` from the lines ``F (1, tau, 0)^T`` in image 2
    (4.37); zero iff their coefficient vectors are proportional.

    Parameters
    ----------
    F : ndarray of shape (3, 3)
        ``x2^T F x1 = 0``.
    W1 : ndarray of shape (3, 3)
        Dual image of the absolute conic in image 1.
    W2 : ndarray of shape (3, 3), optional
        In image 2 (default ``W1``).

    Returns
    -------
    ndarray of shape (3,)
        Zero iff the two tangent polynomials are proportional.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.3, eqs. (4.32)-(4.40).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.selfcalib.absolute_conic import dual_image_of_absolute_conic
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> F, W = fundamental_from_motion(K, K, R, t), dual_image_of_absolute_conic(K)
    >>> from invpose.camera.selfcalib.kruppa import kruppa_classic_residuals
    >>> bool(np.abs(kruppa_classic_residuals(F, W)).max() < 1e-9)
    True
    >>> K_wrong = K.copy()
    >>> K_wrong[0, 0] = 900.0
    >>> bool(np.abs(kruppa_classic_residuals(F, dual_image_of_absolute_conic(K_wrong))).max() > 1e-3)
    True
    """
    W2 = W1 if W2 is None else W2
    e1, _ = epipoles(F)
    k = tangent_polynomial(e1, W1)
    c0, c1 = F[:, 0], F[:, 1]  # F (1, tau, 0)^T = c0 + tau c1
    k3 = np.array([c0 @ W2 @ c0, 2.0 * c0 @ W2 @ c1, c1 @ W2 @ c1])
    return _proportional(k, k3)


def kruppa_hartley_residuals(F: np.ndarray, W1: np.ndarray, W2: np.ndarray | None = None) -> np.ndarray:
    """Hartley's form of the Kruppa equations (4.47) for one fundamental matrix, (3,) (rank 2).

    Rosenhahn (1999), Sec. 4.3.1, eq. (4.47); Hartley (1997).

    Parameters
    ----------
    F : ndarray of shape (3, 3)
        ``x2^T F x1 = 0``.
    W1 : ndarray of shape (3, 3)
        Dual image of the absolute conic in image 1.
    W2 : ndarray of shape (3, 3), optional
        In image 2 (default ``W1``).

    Returns
    -------
    ndarray of shape (3,)
        Zero iff the three ratios are equal.

    References
    ----------
    .. [1] R. I. Hartley, "Kruppa's equations derived from the fundamental matrix", IEEE Trans. PAMI 19(2), 133-135,
       1997.
    .. [2] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.3.1, eqs. (4.41)-(4.47).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.selfcalib.absolute_conic import dual_image_of_absolute_conic
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> F, W = fundamental_from_motion(K, K, R, t), dual_image_of_absolute_conic(K)
    >>> from invpose.camera.selfcalib.kruppa import kruppa_hartley_residuals
    >>> bool(np.abs(kruppa_hartley_residuals(F, W)).max() < 1e-9)
    True
    """
    W2 = W1 if W2 is None else W2
    U, S, Vt = np.linalg.svd(F)
    r, s = S[0], S[1]
    u1, u2 = U[:, 0], U[:, 1]
    v1, v2 = Vt[0], Vt[1]
    num = np.array([v2 @ W1 @ v2, -(v2 @ W1 @ v1), v1 @ W1 @ v1])
    den = np.array([r * r * (u1 @ W2 @ u1), r * s * (u1 @ W2 @ u2), s * s * (u2 @ W2 @ u2)])
    return _proportional(num, den)


def bougnoux_focal(F: np.ndarray, pp1: np.ndarray, pp2: np.ndarray) -> float:
    """Focal length of image 1 from ``F`` alone (Bougnoux 1998), the two-view baseline.

    Zero skew, unit aspect and known principal points ``pp1``, ``pp2`` (pixels, (2,)); derived from
    Kruppa's equations. With ``x2^T F x1 = 0`` and ``e2`` the epipole of image 2:
    ``f1^2 = -(p2^T [e2]_x I~ F p1)(p1^T F^T p2) / (p2^T [e2]_x I~ F I~ F^T p2)``, ``I~ = diag(1, 1, 0)``
    (checked numerically); swap the images (``F^T``, ``pp2, pp1``) for ``f2``. Returns ``nan`` where
    ``f^2 <= 0`` (noise or a critical configuration, e.g. optical axes that meet).

    Parameters
    ----------
    F : ndarray of shape (3, 3)
        ``x2^T F x1 = 0``.
    pp1, pp2 : ndarray of shape (2,)
        Principal points of image 1 and image 2.

    Returns
    -------
    float
        ``f1`` in pixels, or ``nan``.

    References
    ----------
    .. [1] S. Bougnoux, "From projective to Euclidean space under any practical situation, a criticism of
       self-calibration", ICCV 1998.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> from invpose.camera.selfcalib.kruppa import bougnoux_focal
    >>> K1 = np.array([[700.0, 0.0, 256.0], [0.0, 700.0, 250.0], [0.0, 0.0, 1.0]])  # square pixels
    >>> round(bougnoux_focal(fundamental_from_motion(K1, K1, R, t), (256.0, 250.0), (256.0, 250.0)), 6)
    700.0
    """
    from ..epipolar import skew

    p1 = np.array([pp1[0], pp1[1], 1.0])
    p2 = np.array([pp2[0], pp2[1], 1.0])
    _, e2 = epipoles(F)
    It = np.diag([1.0, 1.0, 0.0])
    num = -(p2 @ skew(e2) @ It @ F @ p1) * (p1 @ F.T @ p2)
    den = p2 @ skew(e2) @ It @ F @ It @ F.T @ p2
    fsq = num / den
    return float(np.sqrt(fsq)) if fsq > 0 else float("nan")
