"""The pinhole camera: intrinsics ``K``, projection matrices and the camera-rotation homography.

Conventions (``docs/conventions.md``, ``docs/camera.md``): image x to the right, y down, pixel centres
at integer coordinates, principal point by default at ``((W-1)/2, (H-1)/2)``. ``P = K [R | t]`` maps a
world point ``X`` (camera-1 frame for two views: ``X2 = R X1 + t``) to homogeneous pixels.

Camera rotation (Kanatani (1987), Thm 1, eq. 2.2): when the camera turns by ``R`` (its axes
in the old camera frame are the columns of ``R``), a scene ray seen as ``v = (x, y, f)`` in
camera-centred coordinates is seen afterwards as proportional to ``R^T v``. In pixels this is the
homography ``H = K R^T K^-1`` (:func:`rotation_homography`): ``p' ~ H p`` for ``p = (u, v, 1)``.
``K`` and ``P`` are those of Rosenhahn (1999), Sec. 4.1, eqs. (4.3)-(4.7) (full references in
``docs/references.md``).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = [
    "intrinsics",
    "projection_matrix",
    "project",
    "rotation_homography",
    "default_principal_point",
]


def intrinsics(
    f: float, cx: float, cy: float, skew: float = 0.0, aspect: float = 1.0
) -> np.ndarray:
    """Calibration matrix ``K`` (3, 3).

    The form of Rosenhahn (1999), eqs. (4.3)-(4.4), written with positive focal lengths (image y
    down, as in the module's conventions).

    Parameters
    ----------
    f : float
        Focal length in pixels (along x).
    cx, cy : float
        Principal point in pixels (pixel centres at integer coordinates).
    skew : float
        ``K[0, 1]``; zero for rectangular pixels.
    aspect : float
        Ratio ``f_y / f_x``; ``K[1, 1] = aspect * f``.

    Returns
    -------
    ndarray of shape (3, 3)
        ``[[f, skew, cx], [0, aspect f, cy], [0, 0, 1]]``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.1, eqs. (4.3)-(4.4).

    Examples
    --------
    >>> from invpose.camera import intrinsics
    >>> intrinsics(800.0, 319.5, 239.5).tolist()
    [[800.0, 0.0, 319.5], [0.0, 800.0, 239.5], [0.0, 0.0, 1.0]]
    """
    f = float(f)
    aspect = float(aspect)
    if not np.isfinite(f) or f <= 0:
        raise InputError(f"focal length must be a positive finite number, got {f}")
    if not np.isfinite(aspect) or aspect <= 0:
        raise InputError(f"aspect ratio must be positive and finite, got {aspect}")
    vals = [float(cx), float(cy), float(skew)]
    if not all(np.isfinite(vals)):
        raise InputError("principal point and skew must be finite")
    return np.array([[f, skew, cx], [0.0, aspect * f, cy], [0.0, 0.0, 1.0]], dtype=float)


def default_principal_point(shape: tuple[int, ...]) -> tuple[float, float]:
    """Image centre ``((W-1)/2, (H-1)/2)`` for an image of shape (H, W, ...).

    Parameters
    ----------
    shape : tuple of int
        Image shape ``(H, W, ...)``.

    Returns
    -------
    cx, cy : float

    Examples
    --------
    >>> from invpose.camera.pinhole import default_principal_point
    >>> default_principal_point((480, 640, 3))
    (319.5, 239.5)
    """
    h, w = int(shape[0]), int(shape[1])
    return (w - 1) / 2.0, (h - 1) / 2.0


def projection_matrix(K: np.ndarray, R: np.ndarray | None = None, t: np.ndarray | None = None) -> np.ndarray:
    """``P = K [R | t]`` of shape (3, 4); ``R`` defaults to ``I``, ``t`` to zero.

    Rosenhahn (1999), eq. (4.6).

    Parameters
    ----------
    K : ndarray of shape (3, 3)
        Intrinsics.
    R : ndarray of shape (3, 3), optional
        Rotation (world -> camera).
    t : ndarray of shape (3,), optional
        Translation: ``X_cam = R X + t``.

    Returns
    -------
    ndarray of shape (3, 4)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.1, eq. (4.6).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera import intrinsics, projection_matrix
    >>> P = projection_matrix(intrinsics(800.0, 320.0, 240.0), t=[0.0, 0.0, 2.0])
    >>> P[:, 3].tolist()
    [640.0, 480.0, 2.0]
    """
    K = np.asarray(K, dtype=float)
    if K.shape != (3, 3):
        raise InputError(f"K must have shape (3, 3), got {K.shape}")
    R = np.eye(3) if R is None else np.asarray(R, dtype=float)
    t = np.zeros(3) if t is None else np.asarray(t, dtype=float).reshape(-1)
    if R.shape != (3, 3) or t.shape != (3,):
        raise InputError(f"R must be (3, 3) and t (3,), got {R.shape} and {t.shape}")
    return K @ np.hstack([R, t[:, None]])


def project(P: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Project points ``X`` of shape (..., 3) (or homogeneous (..., 4)) with ``P`` (3, 4).

    Rosenhahn (1999), eq. (4.7): ``x = P X``, then ``(x1 / x3, x2 / x3)``.

    Returns
    -------
    ndarray of shape (..., 2)
        Pixel coordinates ``(x, y)``; points on the camera plane (depth 0) give inf/nan.

    Parameters
    ----------
    P : ndarray of shape (3, 4)
        Camera matrix.
    X : ndarray of shape (..., 3) or (..., 4)
        Points, Cartesian or homogeneous.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.1, eq. (4.7).

    Examples
    --------
    >>> from invpose.camera import intrinsics, project, projection_matrix
    >>> P = projection_matrix(intrinsics(800.0, 320.0, 240.0))
    >>> project(P, [[0.1, -0.05, 2.0]]).tolist()
    [[360.0, 220.0]]
    """
    P = np.asarray(P, dtype=float)
    X = np.asarray(X, dtype=float)
    if P.shape != (3, 4):
        raise InputError(f"P must have shape (3, 4), got {P.shape}")
    if X.shape[-1] == 3:
        X = np.concatenate([X, np.ones(X.shape[:-1] + (1,))], axis=-1)
    elif X.shape[-1] != 4:
        raise InputError(f"points must have shape (..., 3) or (..., 4), got {X.shape}")
    x = X @ P.T
    with np.errstate(divide="ignore", invalid="ignore"):
        return x[..., :2] / x[..., 2:3]


def rotation_homography(K: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Pixel homography of a camera rotation, ``H = K R^T K^-1`` (3, 3).

    Kanatani (1987), Thm 1, eq. (2.2): the camera turns by ``R``; a ray ``v`` becomes ``R^T v``.
    A pixel ``p = (x, y, 1)`` of the first view is seen at ``H p`` (up to scale) in the second.

    Parameters
    ----------
    K : ndarray of shape (3, 3)
        Intrinsics.
    R : ndarray of shape (3, 3)
        Camera rotation.

    Returns
    -------
    ndarray of shape (3, 3)
        ``H = K R^T K^-1``.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Thm 1, eq. (2.2).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import intrinsics, project, projection_matrix, rotation_homography
    >>> K, R = intrinsics(800.0, 320.0, 240.0), Rotation.from_rotvec([0.02, -0.05, 0.1]).as_matrix()
    >>> X = np.array([0.1, -0.05, 2.0])
    >>> p1, p2 = project(projection_matrix(K), X), project(projection_matrix(K, R.T), X)  # axes turned by R
    >>> q = rotation_homography(K, R) @ np.append(p1, 1.0)
    >>> np.allclose(q[:2] / q[2], p2)
    True
    """
    K = np.asarray(K, dtype=float)
    R = np.asarray(R, dtype=float)
    if K.shape != (3, 3) or R.shape != (3, 3):
        raise InputError("K and R must have shape (3, 3)")
    return K @ R.T @ np.linalg.inv(K)
