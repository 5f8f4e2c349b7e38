"""The pinhole camera in projective 3-space P^3 (G(1,3,0)): projection by meets, epipoles, the absolute
conic's image.

Rosenhahn (1999), Sec. 4.1, 4.2 and 4.4, on the algebra of :mod:`invpose.ga.projective3` (points are
4-vectors, planes 3-blades; its conventions apply here). A camera ``P = K [R | t]`` is its optical
centre and the frame of its image plane; a point is projected by meeting the line through it and the
centre with the image plane, so it works for complex points too (the absolute conic's points, eq. (4.58)).

References
----------
.. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
   Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Secs. 4.1, 4.2,
   4.4.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..ga._homogeneous import _unit
from ..ga._kingdon import MultiVector
from ..ga.projective import conic_through_five_points
from ..ga.projective3 import (bracket, join, meet, plane, point_coordinates)
from .pinhole import projection_matrix
from .selfcalib.absolute_conic import check_intrinsics

__all__ = [
    "PinholeCamera",
    "pinhole_camera",
    "optical_centre",
    "project",
    "image_coordinates",
    "epipole",
    "ABSOLUTE_CONIC_POINTS",
    "absolute_conic_image",
]

# ---------------------------------------------------------------------------------------------
# The pinhole camera in P^3 (Rosenhahn (1999), Secs. 4.1, 4.2, 4.4)
# ---------------------------------------------------------------------------------------------

#: The five points of the absolute conic (Rosenhahn (1999), eq. (4.58)): A, B, A', B', C' (rows), complex, W = 0.
ABSOLUTE_CONIC_POINTS = np.array(
    [[1, 1j, 0, 0], [1j, 1, 0, 0], [1j, 0, 1, 0], [1, 0, 1j, 0], [0, 1j, 1, 0]], dtype=complex
)
ABSOLUTE_CONIC_POINTS.setflags(write=False)


@dataclass(frozen=True)
class PinholeCamera:
    """A pinhole camera ``P = K [R | t]`` as objects of P^3 (Rosenhahn (1999), Sec. 4.1).

    Attributes
    ----------
    K, R : ndarray of shape (3, 3)
        Intrinsics (``K[2, 2] = 1``) and the world -> camera rotation.
    t : ndarray of shape (3,)
        Translation, ``X_cam = R X + t``.
    centre : ndarray of shape (4,)
        The optical centre, the meet of the three planes of the rows of P (Lemma 2.9), scaled to
        ``W = 1``: ``(-R^-1 t, 1)``.
    frame : ndarray of shape (3, 4)
        Rows ``b1, b2, b3``: the pixel ``x = (u, v, w)`` is the point ``u b1 + v b2 + w b3`` of the
        image plane (the plane at depth 1 in front of the centre, ``Z_cam = 1``). ``b3`` is the pixel
        origin, ``b1, b2`` the directions (at infinity) of the pixel axes; ``P b_i = e_i``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.1,
       eq. (4.6), Lemma 2.9.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera import p3camera as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> cam = p3.pinhole_camera(K, np.eye(3), [0.5, 0.0, 4.0])
    >>> np.allclose(cam.centre, [-0.5, 0.0, -4.0, 1.0]), cam.matrix.shape  # the centre (-R^T t, 1)
    (True, (3, 4))
    """

    K: np.ndarray
    R: np.ndarray
    t: np.ndarray
    centre: np.ndarray
    frame: np.ndarray

    @property
    def matrix(self) -> np.ndarray:
        """``P = K [R | t]`` (3, 4), from :func:`invpose.camera.pinhole.projection_matrix`."""
        return projection_matrix(self.K, self.R, self.t)

    @property
    def image_plane(self) -> MultiVector:
        """The image plane ``b1 ^ b2 ^ b3`` (a 3-blade)."""
        return join(*self.frame)


def optical_centre(P: np.ndarray) -> np.ndarray:
    """The centre ``C`` (4,) of a camera (3, 4): the meet of its three row planes, ``P C = 0``.

    ``C = p1 v p2 v p3`` (Rosenhahn (1999), Lemma 2.9) with ``p_i = plane(P[i])``; the zero vector if the rows
    are dependent (rank P < 3).

    Parameters
    ----------
    P : ndarray of shape (3, 4)
        Camera matrix.

    Returns
    -------
    ndarray of shape (4,)
        Homogeneous centre (not rescaled).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 2.9.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import p3camera as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> C = p3.optical_centre(cam.matrix)
    >>> np.allclose(cam.matrix @ (C / C[3]), 0.0, atol=1e-9), np.allclose(C[:3] / C[3], -R.T @ [0.5, 0.0, 4.0])
    (True, True)
    """
    P = np.asarray(P)
    if P.shape != (3, 4):
        raise InputError(f"P must have shape (3, 4), got {P.shape}")
    return point_coordinates(meet(meet(plane(P[0]), plane(P[1])), plane(P[2])))


def pinhole_camera(K: np.ndarray, R: np.ndarray | None = None, t: np.ndarray | None = None) -> PinholeCamera:
    """The :class:`PinholeCamera` of ``P = K [R | t]`` (``X_cam = R X + t``; R defaults to I, t to 0).

    Rosenhahn (1999), Sec. 4.1, eq. (4.6).

    ``K`` is checked by :func:`invpose.camera.selfcalib.absolute_conic.check_intrinsics` (scaled to
    ``K[2, 2] = 1``); ``R`` may be any invertible 3x3 matrix (a rotation in practice).

    Parameters
    ----------
    K : ndarray of shape (3, 3)
        Intrinsics (upper triangular, positive focal lengths).
    R : ndarray of shape (3, 3), optional
        World -> camera rotation (default identity).
    t : ndarray of shape (3,), optional
        Translation (default zero).

    Returns
    -------
    PinholeCamera

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.1, eq. (4.6).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import p3camera as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> np.allclose(cam.matrix @ cam.frame.T, np.eye(3))  # P b_i = e_i
    True
    """
    K = check_intrinsics(K)
    P = projection_matrix(K, R, t)  # validates the shapes
    A = P[:, :3]
    if abs(np.linalg.det(A)) <= 1e-12 * np.linalg.norm(A) ** 3:
        raise InputError("R must be invertible")
    c = optical_centre(P)
    frame = np.zeros((3, 4))
    frame[:, :3] = np.linalg.inv(A).T  # b_i = (A^-1 e_i, 0) ...
    frame[2] += c / c[3]  # ... and the pixel origin b3 = (A^-1 e3 + C, 1), so that P b_i = e_i
    return PinholeCamera(K, np.linalg.solve(K, A), np.linalg.solve(K, P[:, 3]), c / c[3], frame)


def image_coordinates(cam: PinholeCamera, Y) -> np.ndarray:
    """Homogeneous pixels (..., 3) of points ``Y`` of the image plane, by brackets with the centre.

    ``Y = y1 b1 + y2 b2 + y3 b3``, so ``y1 = [C Y b2 b3] / [C b1 b2 b3]`` (and cyclically): the
    plane's own 3-brackets, taken as 4-brackets with the centre ``C`` off the plane (Rosenhahn (1999), Lemma 2.7).

    Parameters
    ----------
    cam : PinholeCamera
        The camera.
    Y : ndarray of shape (..., 4) or kingdon MultiVector
        Points of the image plane.

    Returns
    -------
    ndarray of shape (..., 3)
        Homogeneous pixels ``y`` with ``Y = y1 b1 + y2 b2 + y3 b3``.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Lemma 2.7.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import p3camera as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> np.allclose(p3.image_coordinates(cam, 2.0 * cam.frame[0] + 3.0 * cam.frame[2]), [2.0, 0.0, 3.0])
    True
    """
    C, b = cam.centre, cam.frame
    den = bracket(C, b[0], b[1], b[2])
    rows = [bracket(C, Y, b[(i + 1) % 3], b[(i + 2) % 3]) for i in range(3)]
    return np.stack(np.broadcast_arrays(*rows), axis=-1) / den


def project(cam: PinholeCamera, X: np.ndarray) -> np.ndarray:
    """Project ``X`` (..., 4) as the meet of the ray ``C ^ X`` with the image plane (Rosenhahn (1999), Sec. 4.1).

    Returns homogeneous pixels (..., 3), equal to ``P X`` up to a factor (real or complex X). A point
    on the principal plane (depth 0) has a ray parallel to the image plane: its image is at infinity
    (``w = 0``). The centre itself has no image: the zero vector.

    Parameters
    ----------
    cam : PinholeCamera
        The camera.
    X : ndarray of shape (..., 4), real or complex
        Homogeneous points.

    Returns
    -------
    ndarray of shape (..., 3)
        Homogeneous pixels.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.1.

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import p3camera as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> X = np.array([0.3, -0.2, 1.0, 1.0])
    >>> x, Px = p3.project(cam, X), cam.matrix @ X
    >>> np.allclose(x / x[2], Px / Px[2])
    True
    """
    ray = join(cam.centre, X)
    return image_coordinates(cam, point_coordinates(meet(ray, cam.image_plane)))


def epipole(cam: PinholeCamera, other: PinholeCamera) -> np.ndarray:
    """The epipole (3,) in ``cam``'s image: the meet of the baseline ``C ^ C'`` with its image plane.

    Rosenhahn (1999), Sec. 4.2, eq. (4.13): ``e = P C'``. Zero if the two centres coincide.

    Parameters
    ----------
    cam, other : PinholeCamera
        The camera whose image holds the epipole, and the second camera.

    Returns
    -------
    ndarray of shape (3,)
        Homogeneous pixel.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.2, eq. (4.13).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import p3camera as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> other = p3.pinhole_camera(K, np.eye(3), [-1.0, 0.0, 4.0])
    >>> e, PC = p3.epipole(cam, other), cam.matrix @ other.centre
    >>> np.allclose(e / e[2], PC / PC[2])
    True
    """
    return image_coordinates(cam, point_coordinates(meet(join(cam.centre, other.centre), cam.image_plane)))


def absolute_conic_image(cam: PinholeCamera, points: np.ndarray = ABSOLUTE_CONIC_POINTS) -> np.ndarray:
    """The image of the absolute conic from five of its points projected by meets (Rosenhahn (1999), Sec. 4.4).

    Rosenhahn's five complex points A, B, A', B', C' (4.58) (or any five points of ``Omega_inf``,
    (..., 5, 4)) are projected by :func:`project` and the conic through their images is
    :func:`invpose.ga.projective.conic_through_five_points` (the bracket form (2.168) = (4.56)). It
    equals ``omega = (K K^T)^-1`` (Lemma 4.1, eq. (4.9)) up to a factor, independent of R and t.

    Returns
    -------
    ndarray of shape (..., 3, 3), complex
        Scaled so that the entry of largest modulus is 1 (imaginary parts at rounding level for a
        real camera).

    Parameters
    ----------
    cam : PinholeCamera
        The camera.
    points : ndarray of shape (..., 5, 4), complex
        Five points of the absolute conic, default Rosenhahn's (4.58).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 4.4, eqs. (4.9), (4.56),
       (4.58), (2.168).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import p3camera as p3
    >>> K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    >>> R = Rotation.from_rotvec([0.1, -0.2, 0.05]).as_matrix()
    >>> cam = p3.pinhole_camera(K, R, [0.5, 0.0, 4.0])
    >>> omega = p3.absolute_conic_image(cam)
    >>> w = np.linalg.inv(K @ K.T)
    >>> np.allclose(omega.real / omega.real[2, 2], w / w[2, 2]), bool(np.abs(omega.imag).max() < 1e-9)
    (True, True)
    """
    images = _unit(project(cam, np.asarray(points)))  # unit rows: the conic's threshold is not scale-free
    c = conic_through_five_points(images)
    flat = c.reshape(c.shape[:-2] + (9,))
    big = np.take_along_axis(flat, np.abs(flat).argmax(-1)[..., None], -1)
    return c / np.where(big == 0, 1.0, big)[..., None]
