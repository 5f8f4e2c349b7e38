"""The image of the absolute conic and its dual, and ``K`` from the dual by Cholesky.

Rosenhahn (1999), Lemma 4.1 / eq. (4.9): a point ``x`` of the image lies on the
image of the absolute conic iff ``x^T omega x = 0`` with ``omega = K^-T K^-1``; its dual (the conic of
tangent lines) is ``W = K K^T`` (eq. 4.15-4.17), independent of the camera's pose. ``K`` is recovered
from ``W`` by an upper-triangular Cholesky factorisation ``W = K K^T`` with ``K[2, 2] = 1``.

``K = [[k11, k12, k13], [0, k22, k23], [0, 0, 1]]`` with ``k11, k22 > 0`` (pixels, x right, y down).
"""

from __future__ import annotations

import numpy as np

from ...errors import InputError

__all__ = [
    "image_of_absolute_conic",
    "dual_image_of_absolute_conic",
    "intrinsics_from_dual_conic",
    "check_intrinsics",
]


def check_intrinsics(K: np.ndarray) -> np.ndarray:
    """Validate a calibration matrix; return it as a float (3, 3) array scaled to ``K[2, 2] = 1``.

    Raises
    ------
    InputError
        Wrong shape, non-finite entries, non-zero lower triangle, or non-positive ``k11``/``k22``.

    Parameters
    ----------
    K : ndarray of shape (3, 3)
        Upper-triangular calibration matrix (any scale).

    Returns
    -------
    ndarray of shape (3, 3)
        ``K / K[2, 2]``.

    Examples
    --------
    >>> import numpy as np
    >>> K = np.array([[700.0, 0.5, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> from invpose.camera.selfcalib.absolute_conic import check_intrinsics
    >>> check_intrinsics(2.0 * K)[0].tolist()
    [700.0, 0.5, 256.0]
    """
    K = np.asarray(K, dtype=float)
    if K.shape != (3, 3) or not np.all(np.isfinite(K)):
        raise InputError(f"K must be a finite (3, 3) matrix, got shape {K.shape}")
    if K[2, 2] == 0:
        raise InputError("K[2, 2] must be non-zero")
    K = K / K[2, 2]
    scale = max(abs(K[0, 0]), abs(K[1, 1]), 1.0)
    if max(abs(K[1, 0]), abs(K[2, 0]), abs(K[2, 1])) > 1e-9 * scale:
        raise InputError("K must be upper triangular")
    if K[0, 0] <= 0 or K[1, 1] <= 0:
        raise InputError("K must have positive k11 and k22")
    return K


def image_of_absolute_conic(K: np.ndarray) -> np.ndarray:
    """``omega = K^-T K^-1`` (3, 3), the image of the absolute conic.

    Rosenhahn (1999), Lemma 4.1, eq. (4.9) (there called ``B``).

    Parameters
    ----------
    K : ndarray of shape (3, 3)
        Calibration matrix.

    Returns
    -------
    ndarray of shape (3, 3)
        Symmetric, positive definite.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 4.1, eq. (4.9).

    Examples
    --------
    >>> import numpy as np
    >>> K = np.array([[700.0, 0.5, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> from invpose.camera.selfcalib.absolute_conic import dual_image_of_absolute_conic, image_of_absolute_conic
    >>> np.allclose(image_of_absolute_conic(K) @ dual_image_of_absolute_conic(K), np.eye(3))
    True
    """
    Ki = np.linalg.inv(check_intrinsics(K))
    return Ki.T @ Ki


def dual_image_of_absolute_conic(K: np.ndarray) -> np.ndarray:
    """``W = K K^T`` (3, 3), the dual image of the absolute conic, scaled to ``W[2, 2] = 1``.

    Rosenhahn (1999), eqs. (4.15)-(4.17).

    Parameters
    ----------
    K : ndarray of shape (3, 3)
        Calibration matrix.

    Returns
    -------
    ndarray of shape (3, 3)
        Symmetric, positive definite.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eqs. (4.15)-(4.17).

    Examples
    --------
    >>> import numpy as np
    >>> K = np.array([[700.0, 0.5, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> from invpose.camera.selfcalib.absolute_conic import dual_image_of_absolute_conic
    >>> np.allclose(dual_image_of_absolute_conic(K), K @ K.T)
    True
    """
    K = check_intrinsics(K)
    return K @ K.T


def intrinsics_from_dual_conic(W: np.ndarray, *, zero_skew: bool = False, rtol: float = 1e-12) -> np.ndarray:
    """``K`` (3, 3) from the dual conic ``W = K K^T`` by an upper-triangular Cholesky factorisation.

    Rosenhahn (1999), Sec. 4.3: "Bei gegebenem W ist K ... eindeutig durch die Choleskyzerlegung
    W = K K^T gegeben" (after eq. 4.14). ``W`` is symmetrised and scaled to ``W[2, 2] = 1`` (a
    negative-definite ``W``, the same conic, is flipped first).

    Parameters
    ----------
    W : ndarray of shape (3, 3)
        Symmetric, positive definite up to scale.
    zero_skew : bool
        Return ``k12 = 0`` (the orthogonal part of ``W`` that ``k12`` would carry is dropped:
        ``k22 = sqrt(W22 - W23^2)``, ``k11 = sqrt(W11 - W13^2)``).
    rtol : float
        Smallest accepted eigenvalue relative to the largest.

    Returns
    -------
    ndarray of shape (3, 3)
        Upper triangular ``K`` with positive diagonal and ``K[2, 2] = 1``.

    Raises
    ------
    InputError
        ``W`` not finite, not (3, 3), or not (close to) positive definite.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.3 (after eq. (4.14)).

    Examples
    --------
    >>> import numpy as np
    >>> K = np.array([[700.0, 0.5, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> from invpose.camera.selfcalib.absolute_conic import dual_image_of_absolute_conic, intrinsics_from_dual_conic
    >>> W = dual_image_of_absolute_conic(K)
    >>> np.allclose(intrinsics_from_dual_conic(5.0 * W), K)  # any scale of W
    True
    >>> round(float(intrinsics_from_dual_conic(W, zero_skew=True)[0, 1]), 6)
    0.0
    """
    W = np.asarray(W, dtype=float)
    if W.shape != (3, 3) or not np.all(np.isfinite(W)):
        raise InputError(f"W must be a finite (3, 3) matrix, got shape {W.shape}")
    W = 0.5 * (W + W.T)
    if W[2, 2] < 0:
        W = -W
    if W[2, 2] <= 0:
        raise InputError("W[2, 2] must be non-zero: not the dual image of an absolute conic")
    W = W / W[2, 2]
    ev = np.linalg.eigvalsh(W)
    if ev[0] <= rtol * ev[-1]:
        raise InputError(f"W is not positive definite (eigenvalues {ev.tolist()})")
    # Upper-triangular factor: W = K K^T  <=>  J W J = (J K J)(J K J)^T, J the exchange matrix.
    J = np.eye(3)[::-1]
    L = np.linalg.cholesky(J @ W @ J)
    K = J @ L @ J
    K = K / K[2, 2]
    if zero_skew:
        k13, k23 = W[0, 2], W[1, 2]
        k22 = np.sqrt(W[1, 1] - k23**2)
        k11 = np.sqrt(max(W[0, 0] - k13**2, 0.0))
        if k11 <= 0:
            raise InputError("W gives a zero focal length with zero skew")
        K = np.array([[k11, 0.0, k13], [0.0, k22, k23], [0.0, 0.0, 1.0]])
    return K
