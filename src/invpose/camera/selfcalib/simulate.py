"""Synthetic two-view data for self-calibration tests and the simulation study (Rosenhahn (1999), Sec. 5.1).

Rosenhahn (1999), Sec. 5.1: points in space imaged by two cameras with known ``K`` and
motion, then Gaussian pixel noise. Here the points are drawn as random pixels of image 1 at random
depths, kept when they are in front of camera 2 and inside image 2.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ...errors import InputError
from ._problem import ImagePair

__all__ = ["synthetic_pair", "motion_about"]


def synthetic_pair(
    K: np.ndarray,
    R: np.ndarray,
    t: np.ndarray,
    n: int,
    *,
    noise: float = 0.0,
    image_size: tuple[int, int] = (512, 512),
    depth: tuple[float, float] = (4.0, 8.0),
    rng: np.random.Generator | None = None,
    K2: np.ndarray | None = None,
) -> ImagePair:
    """``n`` correspondences of random scene points seen by ``K [I|0]`` and ``K2 [R|t]``.

    Parameters
    ----------
    K, K2 : ndarray of shape (3, 3)
        Calibrations of image 1 and image 2 (``K2`` defaults to ``K``).
    R, t : ndarray of shape (3, 3) and (3,)
        The relative motion, ``X2 = R X1 + t``.
    n : int
        Number of correspondences.
    noise : float
        Standard deviation (pixels) of the Gaussian noise added to both images.
    image_size : (W, H)
        Image size in pixels; both images' points lie inside it.
    depth : (near, far)
        Depth range of the points in camera 1 (units of ``t``).
    rng : numpy.random.Generator, optional
        Random generator (default a fresh one).

    Returns
    -------
    ImagePair
        Pixels ``x1``, ``x2`` (n, 2) and the true ``R``, ``t``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 5.1.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about, synthetic_pair
    >>> K = np.array([[700.0, 0.0, 256.0], [0.0, 650.0, 250.0], [0.0, 0.0, 1.0]])
    >>> pair = synthetic_pair(K, *motion_about("y", 20.0, [1.0, 0.0, 0.0]), 30, rng=np.random.default_rng(0))
    >>> pair.x1.shape, pair.x2.shape, bool(((pair.x2 >= 0) & (pair.x2 <= 511)).all())
    ((30, 2), (30, 2), True)
    """
    rng = np.random.default_rng() if rng is None else rng
    K2 = K if K2 is None else K2
    W, H = image_size
    x1s, x2s = [], []
    tries = 0
    while len(x1s) < n:
        tries += 1
        if tries > 1000 * n:
            raise InputError("the two views hardly overlap: cannot place the points")
        x = rng.uniform([0, 0], [W - 1, H - 1])
        X = np.linalg.solve(K, [x[0], x[1], 1.0]) * rng.uniform(*depth)
        X2 = R @ X + t
        if X2[2] <= 1e-3:
            continue
        y = K2 @ X2
        y = y[:2] / y[2]
        if 0 <= y[0] <= W - 1 and 0 <= y[1] <= H - 1:
            x1s.append(x)
            x2s.append(y)
    x1, x2 = np.array(x1s), np.array(x2s)
    x1 = x1 + rng.normal(0, noise, x1.shape)
    x2 = x2 + rng.normal(0, noise, x2.shape)
    return ImagePair(x1, x2, np.asarray(R, float), np.asarray(t, float))


def motion_about(axes: str, degrees, t) -> tuple[np.ndarray, np.ndarray]:
    """``(R, t)`` with ``R`` the extrinsic rotation about ``axes`` ("x", "xy", "zyx" ...) by ``degrees``.

    Parameters
    ----------
    axes : str
        scipy's extrinsic Euler sequence (lower case), e.g. ``"x"``, ``"xy"``, ``"zyx"``.
    degrees : float or sequence of float
        One angle per axis, degrees.
    t : ndarray of shape (3,)
        Translation.

    Returns
    -------
    R : ndarray of shape (3, 3)
    t : ndarray of shape (3,)

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.selfcalib.simulate import motion_about
    >>> R, t = motion_about("z", 90.0, [1.0, 0.0, 0.0])
    >>> np.allclose(R @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), t.tolist()
    (True, [1.0, 0.0, 0.0])
    """
    R = Rotation.from_euler(axes, np.atleast_1d(degrees), degrees=True).as_matrix()
    return R, np.asarray(t, dtype=float)
