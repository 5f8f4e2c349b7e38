"""Points, lines and 3-vectors on the image plane under camera rotation.

Source: Kanatani (1987): Thm 1 (eq. 2.2) points, Thm 2 (eq. 2.8) lines,
Lemma 2 (point of a vector), Lemma 3 (line of a vector), Appendix A (duality and conjugacy).
Image coordinates are measured from the principal point (x right, y down), focal length ``f``.

Appendix A, checked numerically: the dual point of the line ``x cos t + y sin t = d`` is
``-(f^2 / d) (cos t, sin t)`` (as printed). Two points P, Q on a line l are *conjugate* when their
vectors are orthogonal (that is how the Appendix uses the word: the points of two principal axes of
a tensor are conjugate). With H the foot of the perpendicular from the origin to l, D = |OH| and
d = |PH|, Q lies on the other side of H at distance ``(f^2 + D^2) / d``; the printed ``f^2 / d`` holds
only for lines through the origin (D = 0).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError

__all__ = [
    "rotate_points",
    "rotate_lines",
    "point_from_vector",
    "vector_from_point",
    "line_from_vector",
    "vector_from_line",
    "dual_point",
    "dual_line",
    "conjugate_point",
    "axes_from_point_and_line",
]


def _xy(points: np.ndarray) -> np.ndarray:
    p = np.asarray(points, dtype=float)
    if p.shape[-1] != 2:
        raise InputError(f"points must have shape (..., 2), got {p.shape}")
    return p


def vector_from_point(points: np.ndarray, f: float) -> np.ndarray:
    """3-vectors ``(x, y, f)`` (..., 3) of image points (..., 2) (inverse of Kanatani's Lemma 2).

    Parameters
    ----------
    points : ndarray of shape (..., 2)
        Image points ``(x, y)`` relative to the principal point.
    f : float
        Focal length.

    Returns
    -------
    ndarray of shape (..., 3)

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Lemma 2.

    Examples
    --------
    >>> from invpose.camera import vector_from_point
    >>> vector_from_point([[10.0, -5.0]], 500.0).tolist()
    [[10.0, -5.0, 500.0]]
    """
    p = _xy(points)
    return np.concatenate([p, np.full(p.shape[:-1] + (1,), float(f))], axis=-1)


def point_from_vector(v: np.ndarray, f: float) -> np.ndarray:
    """Kanatani's Lemma 2: the point ``(f a / c, f b / c)`` (..., 2) of a 3-vector ``(a, b, c)`` (c = 0: at infinity).

    Parameters
    ----------
    v : ndarray of shape (..., 3)
        3-vectors ``(a, b, c)``.
    f : float
        Focal length.

    Returns
    -------
    ndarray of shape (..., 2)
        Image points; ``inf``/``nan`` for ``c = 0``.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Lemma 2.

    Examples
    --------
    >>> from invpose.camera import point_from_vector
    >>> point_from_vector([2.0, -1.0, 100.0], 500.0).tolist()
    [10.0, -5.0]
    """
    v = np.asarray(v, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(f) * v[..., :2] / v[..., 2:3]


def line_from_vector(v: np.ndarray, f: float) -> np.ndarray:
    """Kanatani's Lemma 3: the line ``a : b : f c`` (..., 3), i.e. ``a x + b y + f c = 0``, of a 3-vector.

    Parameters
    ----------
    v : ndarray of shape (..., 3)
        3-vectors ``(a, b, c)``.
    f : float
        Focal length.

    Returns
    -------
    ndarray of shape (..., 3)
        Line coefficients ``(A, B, C)`` of ``A x + B y + C = 0``.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Lemma 3.

    Examples
    --------
    >>> from invpose.camera import line_from_vector
    >>> line_from_vector([1.0, 0.0, -0.02], 500.0).tolist()  # the line x = 10
    [1.0, 0.0, -10.0]
    """
    v = np.asarray(v, dtype=float)
    return np.concatenate([v[..., :2], float(f) * v[..., 2:3]], axis=-1)


def vector_from_line(line: np.ndarray, f: float) -> np.ndarray:
    """The 3-vector ``(A, B, C / f)`` of the line ``A x + B y + C = 0`` (Kanatani (1987), eq. (2.9)).

    Parameters
    ----------
    line : ndarray of shape (..., 3)
        Coefficients ``(A, B, C)``.
    f : float
        Focal length.

    Returns
    -------
    ndarray of shape (..., 3)

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, eq. (2.9).

    Examples
    --------
    >>> from invpose.camera import vector_from_line
    >>> vector_from_line([1.0, 0.0, -10.0], 500.0).tolist()
    [1.0, 0.0, -0.02]
    """
    line = np.asarray(line, dtype=float)
    return np.concatenate([line[..., :2], line[..., 2:3] / float(f)], axis=-1)


def rotate_points(points: np.ndarray, R: np.ndarray, f: float) -> np.ndarray:
    """Where points (..., 2) are seen after the camera turns by ``R`` (Kanatani (1987), Thm 1, eq. (2.2)).

    ``x' = f (r11 x + r21 y + r31 f) / (r13 x + r23 y + r33 f)``, ``y' = f (r12 x + ...) / (...)``,
    i.e. the point of ``R^T (x, y, f)``.

    Parameters
    ----------
    points : ndarray of shape (..., 2)
        Image points relative to the principal point.
    R : ndarray of shape (3, 3)
        Camera rotation (its columns are the new camera axes in the old frame).
    f : float
        Focal length.

    Returns
    -------
    ndarray of shape (..., 2)

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Thm 1, eq. (2.2).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> R = Rotation.from_rotvec([0.05, -0.1, 0.2]).as_matrix()
    >>> from invpose.camera import rotate_points
    >>> p = np.array([[10.0, -5.0], [40.0, 30.0]])
    >>> np.allclose(rotate_points(rotate_points(p, R, 500.0), R.T, 500.0), p)  # turning back
    True
    """
    R = np.asarray(R, dtype=float)
    return point_from_vector(vector_from_point(points, f) @ R, f)


def rotate_lines(lines: np.ndarray, R: np.ndarray, f: float) -> np.ndarray:
    """The line ``A : B : C`` (..., 3) after the camera turns by ``R`` (Kanatani (1987), Thm 2, eq. (2.8)).

    ``A' : B' : C' = r11 A + r21 B + r31 C/f : r12 A + r22 B + r32 C/f : f (r13 A + r23 B) + r33 C``.

    Parameters
    ----------
    lines : ndarray of shape (..., 3)
        Line coefficients ``(A, B, C)``.
    R : ndarray of shape (3, 3)
        Camera rotation.
    f : float
        Focal length.

    Returns
    -------
    ndarray of shape (..., 3)
        Line coefficients (up to scale) in the turned camera.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Thm 2, eq. (2.8).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> R = Rotation.from_rotvec([0.05, -0.1, 0.2]).as_matrix()
    >>> from invpose.camera import rotate_lines, rotate_points
    >>> line, p = np.array([1.0, 2.0, -30.0]), np.array([10.0, 10.0])  # p lies on the line
    >>> A, B, C = rotate_lines(line, R, 500.0)
    >>> x, y = rotate_points(p, R, 500.0)
    >>> bool(abs(A * x + B * y + C) < 1e-9)  # incidence is kept
    True
    """
    R = np.asarray(R, dtype=float)
    return line_from_vector(vector_from_line(lines, f) @ R, f)


def dual_point(line: np.ndarray, f: float) -> np.ndarray:
    """Kanatani's App. A (A.2): the point dual to the line ``A x + B y + C = 0`` (..., 3): the point of its vector.

    Kanatani (1987), App. A, eq. (A.2). For ``x cos t + y sin t = d``
    this is ``(-(f^2/d) cos t, -(f^2/d) sin t)``.

    Parameters
    ----------
    line : ndarray of shape (..., 3)
        Line coefficients ``(A, B, C)``.
    f : float
        Focal length.

    Returns
    -------
    ndarray of shape (..., 2)

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, App. A, eq. (A.2).

    Examples
    --------
    >>> from invpose.camera import dual_point
    >>> dual_point([0.6, 0.8, -10.0], 500.0).tolist()  # d = 10, t = atan2(0.8, 0.6): -(f^2 / d) (0.6, 0.8)
    [-15000.0, -20000.0]
    """
    return point_from_vector(vector_from_line(line, f), f)


def dual_line(points: np.ndarray, f: float) -> np.ndarray:
    """Kanatani's App. A: the line (..., 3) dual to a point: the line of its vector, ``x X + y Y + f^2 = 0``.

    Kanatani (1987), App. A.

    Parameters
    ----------
    points : ndarray of shape (..., 2)
        Image points.
    f : float
        Focal length.

    Returns
    -------
    ndarray of shape (..., 3)
        Line coefficients ``(X, Y, f^2)``.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, App. A.

    Examples
    --------
    >>> from invpose.camera import dual_line, dual_point
    >>> dual_line([-15000.0, -20000.0], 500.0).tolist()
    [-15000.0, -20000.0, 250000.0]
    >>> dual_point(dual_line([-15000.0, -20000.0], 500.0), 500.0).tolist()  # duality is an involution
    [-15000.0, -20000.0]
    """
    return line_from_vector(vector_from_point(points, f), f)


def conjugate_point(point: np.ndarray, line: np.ndarray, f: float) -> np.ndarray:
    """Kanatani's App. A: the point Q on ``line`` conjugate to ``point`` P (on the line): vectors orthogonal.

    Kanatani (1987), App. A (its printed distance ``f^2 / |PH|`` holds only for ``|OH| = 0``).

    Q = the intersection of ``line`` with the dual line of P. With H the foot of the perpendicular from
    the origin, Q is on the other side of H at distance ``(f^2 + |OH|^2) / |PH|``.

    Parameters
    ----------
    point : ndarray of shape (..., 2)
        The point P on ``line``.
    line : ndarray of shape (..., 3)
        Line coefficients ``(A, B, C)``.
    f : float
        Focal length.

    Returns
    -------
    ndarray of shape (..., 2)
        The conjugate point Q.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, App. A.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera import conjugate_point, vector_from_point
    >>> f, line, P = 500.0, np.array([0.0, 1.0, -20.0]), np.array([30.0, 20.0])  # y = 20: |OH| = 20, |PH| = 30
    >>> Q = conjugate_point(P, line, f)
    >>> round(float(Q[0]), 6), round(float(vector_from_point(P, f) @ vector_from_point(Q, f)), 6)
    (-8346.666667, 0.0)
    """
    lp = vector_from_line(line, f)
    vq = np.cross(lp, vector_from_point(point, f))  # orthogonal to both: on the line, and to P's vector
    return point_from_vector(vq, f)


def axes_from_point_and_line(point: np.ndarray, line: np.ndarray, f: float) -> np.ndarray:
    """Kanatani's App. A / Thm 4: the three principal axes from the point P3 and a line l1 through it.

    Returns
    -------
    ndarray of shape (3, 3)
        Unit columns ``e1, e2, e3`` (right-handed): ``e3`` the vector of P3, ``e1`` the vector of l1
        (l1 is dual to P1), ``e2 = e3 x e1`` (P2 = l1 meet l3).

    Parameters
    ----------
    point : ndarray of shape (2,)
        The point P3.
    line : ndarray of shape (3,)
        A line l1 through P3, coefficients ``(A, B, C)``.
    f : float
        Focal length.

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Thm 4 and App. A.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera import axes_from_point_and_line
    >>> E = axes_from_point_and_line([0.0, 0.0], [1.0, 0.0, 0.0], 500.0)  # the image centre and the y axis
    >>> np.allclose(E, np.eye(3))
    True
    """
    e3 = vector_from_point(point, f)
    e3 = e3 / np.linalg.norm(e3)
    e1 = vector_from_line(line, f)
    e1 = e1 - (e1 @ e3) * e3  # exact when P3 is on l1
    n = np.linalg.norm(e1)
    if n == 0:
        raise InputError("the line is the dual of the point: no axes")
    e1 = e1 / n
    return np.stack([e1, np.cross(e3, e1), e3], axis=1)
