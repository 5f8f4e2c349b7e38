"""Epipoles, the fundamental matrix of a known motion, the essential matrix and its decomposition.

Rosenhahn (1999), eq. (4.161)/(5.2) (``F = K2^-T [t]_x R K1^-1``), (5.1) (``E = K2^T F K1``)
and (5.4) (the epipoles), with the relative pose recovered from ``E = [t]_x R`` by the cheirality
check on DLT-triangulated points (Hartley and Zisserman (2004), Secs. 9.6 and 12.2). Conventions
(``X2 = R X1 + t``, ``x2^T F x1 = 0``) as in :mod:`invpose.camera.epipolar`, which re-exports every
public name here and holds the estimation of ``F`` from correspondences.
"""

from __future__ import annotations

import numpy as np


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix ``[v]_x`` (3, 3): ``[v]_x w = v x w``.

    Parameters
    ----------
    v : ndarray of shape (3,)

    Returns
    -------
    ndarray of shape (3, 3)
        Antisymmetric.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.epipolar import skew
    >>> (skew([1.0, 2.0, 3.0]) @ [4.0, 5.0, 6.0]).tolist()
    [-3.0, 6.0, -3.0]
    """
    v = np.asarray(v)
    return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]], dtype=v.dtype)


def _proper(U: np.ndarray) -> np.ndarray:
    return U if np.linalg.det(U) > 0 else -U


def epipoles(F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Epipoles ``(e1, e2)`` (3,) each: ``F e1 = 0``, ``F^T e2 = 0``.

    Rosenhahn (1999), eq. (5.4): ``min ||F p||`` over ``||p|| = 1`` (the last right singular
    vector), likewise for ``F^T``. Unit norm, signed so that the third component is >= 0.

    Parameters
    ----------
    F : ndarray of shape (3, 3)
        ``x2^T F x1 = 0``.

    Returns
    -------
    e1, e2 : ndarray of shape (3,)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (5.4).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> F = fundamental_from_motion(K, K, R, t)
    >>> from invpose.camera.epipolar import epipoles
    >>> e1, e2 = epipoles(F)
    >>> c2 = K @ (-R.T @ t)  # camera 2's centre seen in image 1
    >>> np.allclose(F @ e1, 0.0), np.allclose(np.cross(e1, c2 / np.linalg.norm(c2)), 0.0)
    (True, True)
    """
    U, _, Vt = np.linalg.svd(np.asarray(F, dtype=float))
    e1, e2 = Vt[-1], U[:, -1]
    e1 = -e1 if e1[2] < 0 else e1
    e2 = -e2 if e2[2] < 0 else e2
    return e1, e2


def fundamental_from_motion(K1: np.ndarray, K2: np.ndarray, R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """``F = K2^-T [t]_x R K1^-1`` (3, 3), unit norm; Rosenhahn (1999), eqs. (4.161), (5.2).

    ``X2 = R X1 + t``; the essential matrix is ``E = [t]_x R`` (section 4.2).

    Parameters
    ----------
    K1, K2 : ndarray of shape (3, 3)
        Calibrations of image 1 and image 2.
    R : ndarray of shape (3, 3)
        Rotation, ``X2 = R X1 + t``.
    t : ndarray of shape (3,)
        Translation.

    Returns
    -------
    ndarray of shape (3, 3)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.2, eqs. (4.161), (5.2).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> F = fundamental_from_motion(K, K, R, t)
    >>> h1, h2 = np.c_[pair.x1, np.ones(50)], np.c_[pair.x2, np.ones(50)]
    >>> bool(np.abs(np.einsum("ni,ij,nj->n", h2, F, h1)).max() < 1e-9)  # x2^T F x1 = 0
    True
    """
    E = skew(np.asarray(t, dtype=float)) @ np.asarray(R, dtype=float)
    F = np.linalg.inv(K2).T @ E @ np.linalg.inv(K1)
    return F / np.linalg.norm(F)


def essential_from_fundamental(F: np.ndarray, K1: np.ndarray, K2: np.ndarray) -> np.ndarray:
    """``E = K2^T F K1`` (3, 3), projected onto essential matrices (singular values (1, 1, 0)/sqrt 2).

    Rosenhahn (1999), eq. (5.1).

    Parameters
    ----------
    F : ndarray of shape (3, 3)
        ``x2^T F x1 = 0``.
    K1, K2 : ndarray of shape (3, 3)
        Calibrations.

    Returns
    -------
    ndarray of shape (3, 3)

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, eq. (5.1).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import fundamental_from_motion
    >>> F = fundamental_from_motion(K, K, R, t)
    >>> from invpose.camera.epipolar import essential_from_fundamental
    >>> E = essential_from_fundamental(F, K, K)
    >>> np.allclose(np.linalg.svd(E)[1] * np.sqrt(2.0), [1.0, 1.0, 0.0])
    True
    """
    E = np.asarray(K2).T @ F @ np.asarray(K1)
    U, _, Vt = np.linalg.svd(E)
    return U @ np.diag([1.0, 1.0, 0.0]) @ Vt / np.sqrt(2.0)


def triangulate(P1: np.ndarray, P2: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """Linear (DLT) triangulation, (N, 3) points from pixels (N, 2) in two views with P1, P2 (3, 4).

    Parameters
    ----------
    P1, P2 : ndarray of shape (3, 4)
        Camera matrices.
    x1, x2 : ndarray of shape (N, 2)
        Corresponding pixels.

    Returns
    -------
    ndarray of shape (N, 3)

    References
    ----------
    .. [1] R. Hartley, A. Zisserman, "Multiple View Geometry in Computer Vision", 2nd ed., Cambridge University Press,
       2004, Sec. 12.2.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import triangulate
    >>> P1 = K @ np.hstack([np.eye(3), np.zeros((3, 1))])
    >>> P2 = K @ np.hstack([R, t[:, None]])
    >>> X = triangulate(P1, P2, pair.x1, pair.x2)
    >>> X.shape, bool(np.all((X[:, 2] > 3.99) & (X[:, 2] < 8.01)))  # synthetic_pair's depths 4 to 8
    ((50, 3), True)
    """
    x1, x2 = np.asarray(x1, float), np.asarray(x2, float)
    A = np.stack(
        [
            x1[:, 0:1] * P1[2] - P1[0],
            x1[:, 1:2] * P1[2] - P1[1],
            x2[:, 0:1] * P2[2] - P2[0],
            x2[:, 1:2] * P2[2] - P2[1],
        ],
        axis=1,
    )
    _, _, Vt = np.linalg.svd(A)
    X = Vt[:, -1, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        return X[:, :3] / X[:, 3:4]


def decompose_essential(
    E: np.ndarray, x1: np.ndarray, x2: np.ndarray, K1: np.ndarray, K2: np.ndarray
) -> tuple[np.ndarray, np.ndarray, int]:
    """Relative pose from ``E = [t]_x R`` with the cheirality check.

    The four candidates ``(U W V^T or U W^T V^T, +-u3)`` are tested by triangulating the
    correspondences; the one with the most points in front of both cameras wins.

    Returns
    -------
    R : ndarray of shape (3, 3)
    t : ndarray of shape (3,)
        Unit translation, ``X2 = R X1 + t`` up to the scale of ``t``.
    n_front : int
        Number of correspondences in front of both cameras for the chosen candidate.

    Parameters
    ----------
    E : ndarray of shape (3, 3)
        Essential matrix.
    x1, x2 : ndarray of shape (N, 2)
        Corresponding pixels (for the cheirality check).
    K1, K2 : ndarray of shape (3, 3)
        Calibrations.

    References
    ----------
    .. [1] R. Hartley, A. Zisserman, "Multiple View Geometry in Computer Vision", 2nd ed., Cambridge University Press,
       2004, Sec. 9.6.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> R, t = motion_about("xy", [10.0, 20.0], [1.0, 0.2, 0.1])  # X2 = R X1 + t
    >>> pair = synthetic_pair(K, R, t, 50, rng=np.random.default_rng(0))
    >>> from invpose.camera.epipolar import decompose_essential, essential_from_fundamental, fundamental_from_motion
    >>> E = essential_from_fundamental(fundamental_from_motion(K, K, R, t), K, K)
    >>> R2, t2, n_front = decompose_essential(E, pair.x1, pair.x2, K, K)
    >>> np.allclose(R2, R), np.allclose(t2, t / np.linalg.norm(t)), n_front
    (True, True, 50)
    """
    U, _, Vt = np.linalg.svd(np.asarray(E, dtype=float))
    U, Vt = _proper(U), _proper(Vt.T).T
    Wm = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    P1 = np.asarray(K1, float) @ np.hstack([np.eye(3), np.zeros((3, 1))])
    best = (-1, None, None)
    for R in (U @ Wm @ Vt, U @ Wm.T @ Vt):
        for t in (U[:, 2], -U[:, 2]):
            P2 = np.asarray(K2, float) @ np.hstack([R, t[:, None]])
            X = triangulate(P1, P2, x1, x2)
            z1 = X[:, 2]
            z2 = (X @ R.T + t)[:, 2]
            n = int(np.sum((z1 > 0) & (z2 > 0)))
            if n > best[0]:
                best = (n, R, t)
    return best[1], best[2], best[0]
