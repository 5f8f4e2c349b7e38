"""Kanatani's standard position of a region (Kanatani (1987), Sec. 8), private.

The camera rotation that makes ``R^T B R`` diagonal (the largest principal value last, the mean
direction in front), with the half-turn about the optical axis fixed by the weight-3 tensor. The public
names are re-exported by :mod:`invpose.camera`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._equivalence import _centred
from ._features import Features, rotation_features
from .rotation import _proper, warp_camera_rotation

__all__ = ["StandardPosition", "standard_position", "standard_position_image"]


@dataclass(frozen=True)
class StandardPosition:
    """Result of :func:`standard_position`.

    Attributes
    ----------
    rotation : ndarray of shape (3, 3)
        Camera rotation that brings the region to the standard position: ``R^T B R`` diagonal with the
        largest value last, ``(R^T a)_3 > 0``; x along the larger of the two other principal values;
        the remaining half-turn about the optical axis fixed by the weight-3 tensor (skewness along x
        made positive).
    sigma : ndarray of shape (3,)
        The principal values ``(sigma_1 >= sigma_2, sigma_3)`` (sigma_3 the largest).
    features : Features
        The features after that rotation.
    degenerate : bool
        True when two principal values are equal or the region is symmetric (the rotation is undetermined).
    reason : str
        Why it is degenerate ("" otherwise).

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and
       Image Processing 39(3), 328-354, 1987, Sec. 8.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera import rotation_features, standard_position
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> region = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [15.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> sp = standard_position(rotation_features(render(region, (96, 96), 120.0), 120.0))
    >>> B = sp.features.B
    >>> sp.degenerate, bool(np.allclose(B, np.diag(np.diag(B)), atol=1e-12 * np.abs(B).max()))  # B diagonal
    (False, True)
    """

    rotation: np.ndarray
    sigma: np.ndarray
    features: Features
    degenerate: bool
    reason: str


def standard_position(features: Features, *, eig_tol: float = 2e-3) -> StandardPosition:
    """The camera rotation to Kanatani's standard position (Kanatani (1987), Sec. 8).

    Parameters
    ----------
    features : Features
        From :func:`rotation_features`.
    eig_tol : float
        Relative gap of the two smaller principal values below which the axes count as undetermined.

    Returns
    -------
    StandardPosition

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Sec. 8.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import rotation_features
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> region = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [15.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> R = Rotation.from_rotvec(np.radians([4.0, -3.0, 20.0])).as_matrix()  # the camera turns by R
    >>> view_a, view_b = render(region, (96, 96), 120.0), render(region, (96, 96), 120.0, R)
    >>> fa, fb = rotation_features(view_a, 120.0), rotation_features(view_b, 120.0)
    >>> from invpose.camera import standard_position
    >>> sa, sb = standard_position(fa), standard_position(fb)
    >>> R_ab = sa.rotation @ sb.rotation.T  # both reach one standard position: R = R_a R_b^T
    >>> error_deg = float(np.degrees(Rotation.from_matrix(R_ab.T @ R).magnitude()))
    >>> np.allclose(sa.sigma, sb.sigma, rtol=2e-3), error_deg < 0.5
    (True, True)
    """
    s, E = np.linalg.eigh(features.B)
    E = E[:, [1, 0, 2]]  # sigma_1 >= sigma_2 (x along the major invariant axis), sigma_3 largest
    s = s[[1, 0, 2]]
    if features.a @ E[:, 2] < 0:
        E[:, 2] *= -1
    E = _proper(E @ np.diag([1.0, 1.0, 1.0]))
    if np.linalg.det(E) < 0:
        E[:, 1] *= -1
    degenerate, reason = False, ""
    moved = features.transformed(E)
    c = _centred(moved)
    skew = float(c.kappa[0, 0, 0])
    if skew < 0:
        E = E @ np.diag([-1.0, -1.0, 1.0])
        moved = features.transformed(E)
    gap = (s[0] - s[1]) / (s[0] + s[1])
    if gap <= eig_tol:
        degenerate, reason = True, "two equal invariant principal values: the axes in the image are undetermined"
    elif abs(skew) / c.size2**1.5 < 1e-4:
        degenerate, reason = True, "the region is symmetric: the half-turn about the optical axis is undetermined"
    return StandardPosition(E, s, moved, degenerate, reason)


def standard_position_image(
    image: np.ndarray,
    focal: float,
    principal_point: tuple[float, float] | None = None,
    *,
    interp: str = "bilinear",
) -> tuple[np.ndarray, StandardPosition]:
    """The image warped to the standard position (Kanatani (1987), Sec. 8) and its :class:`StandardPosition`.

    Parameters
    ----------
    image : ndarray of shape (H, W)
        Mask or non-negative gray image.
    focal : float
        Focal length in pixels.
    principal_point : (cx, cy), optional
        Default the image centre.
    interp : {"nearest", "bilinear"}
        Interpolation of the warp.

    Returns
    -------
    warped : ndarray of shape (H, W)
        The image after the camera turned by ``position.rotation``.
    position : StandardPosition

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Sec. 8.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import rotation_features
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> region = polygon_region(np.array([[-20.0, -10.0], [25.0, -15.0], [15.0, 20.0], [-10.0, 18.0]]) + 47.5)
    >>> R = Rotation.from_rotvec(np.radians([4.0, -3.0, 20.0])).as_matrix()  # the camera turns by R
    >>> view_a, view_b = render(region, (96, 96), 120.0), render(region, (96, 96), 120.0, R)
    >>> fa, fb = rotation_features(view_a, 120.0), rotation_features(view_b, 120.0)
    >>> from invpose.camera import standard_position_image
    >>> warped_a, pos_a = standard_position_image(view_a, 120.0)
    >>> warped_b, pos_b = standard_position_image(view_b, 120.0)
    >>> bool(np.abs(warped_a - warped_b).mean() < 0.01)  # both views land in one standard position
    True
    """
    feats = rotation_features(image, focal, principal_point)
    sp = standard_position(feats)
    warped = warp_camera_rotation(image, sp.rotation, focal, feats.principal_point, interp=interp)
    return warped, sp
