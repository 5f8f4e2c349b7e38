"""Points, lines and 3-vectors on the image plane under camera rotation.

Source: 001_5f55b09f299bd8cb.txt (Kanatani 1987): Thm 1 (eq. 2.2) points, Thm 2 (eq. 2.8) lines,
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
    """3-vectors ``(x, y, f)`` (..., 3) of image points (..., 2) (inverse of Lemma 2)."""
    p = _xy(points)
    return np.concatenate([p, np.full(p.shape[:-1] + (1,), float(f))], axis=-1)


def point_from_vector(v: np.ndarray, f: float) -> np.ndarray:
    """Lemma 2: the point ``(f a / c, f b / c)`` (..., 2) of a 3-vector ``(a, b, c)`` (c = 0: at infinity)."""
    v = np.asarray(v, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return float(f) * v[..., :2] / v[..., 2:3]


def line_from_vector(v: np.ndarray, f: float) -> np.ndarray:
    """Lemma 3: the line ``a : b : f c`` (..., 3), i.e. ``a x + b y + f c = 0``, of a 3-vector."""
    v = np.asarray(v, dtype=float)
    return np.concatenate([v[..., :2], float(f) * v[..., 2:3]], axis=-1)


def vector_from_line(line: np.ndarray, f: float) -> np.ndarray:
    """The 3-vector ``(A, B, C / f)`` of the line ``A x + B y + C = 0`` (eq. 2.9)."""
    line = np.asarray(line, dtype=float)
    return np.concatenate([line[..., :2], line[..., 2:3] / float(f)], axis=-1)


def rotate_points(points: np.ndarray, R: np.ndarray, f: float) -> np.ndarray:
    """Thm 1 (eq. 2.2): where points (..., 2) are seen after the camera turns by ``R``.

    ``x' = f (r11 x + r21 y + r31 f) / (r13 x + r23 y + r33 f)``, ``y' = f (r12 x + ...) / (...)``,
    i.e. the point of ``R^T (x, y, f)``.
    """
    R = np.asarray(R, dtype=float)
    return point_from_vector(vector_from_point(points, f) @ R, f)


def rotate_lines(lines: np.ndarray, R: np.ndarray, f: float) -> np.ndarray:
    """Thm 2 (eq. 2.8): the line ``A : B : C`` (..., 3) after the camera turns by ``R``.

    ``A' : B' : C' = r11 A + r21 B + r31 C/f : r12 A + r22 B + r32 C/f : f (r13 A + r23 B) + r33 C``.
    """
    R = np.asarray(R, dtype=float)
    return line_from_vector(vector_from_line(lines, f) @ R, f)


def dual_point(line: np.ndarray, f: float) -> np.ndarray:
    """App. A (A.2): the point dual to the line ``A x + B y + C = 0`` (..., 3): the point of its vector.

    For ``x cos t + y sin t = d`` this is ``(-(f^2/d) cos t, -(f^2/d) sin t)``.
    """
    return point_from_vector(vector_from_line(line, f), f)


def dual_line(points: np.ndarray, f: float) -> np.ndarray:
    """App. A: the line (..., 3) dual to a point: the line of its vector, ``x X + y Y + f^2 = 0``."""
    return line_from_vector(vector_from_point(points, f), f)


def conjugate_point(point: np.ndarray, line: np.ndarray, f: float) -> np.ndarray:
    """App. A: the point Q on ``line`` conjugate to ``point`` P (on the line): vectors orthogonal.

    Q = the intersection of ``line`` with the dual line of P. With H the foot of the perpendicular from
    the origin, Q is on the other side of H at distance ``(f^2 + |OH|^2) / |PH|``.
    """
    lp = vector_from_line(line, f)
    vq = np.cross(lp, vector_from_point(point, f))  # orthogonal to both: on the line, and to P's vector
    return point_from_vector(vq, f)


def axes_from_point_and_line(point: np.ndarray, line: np.ndarray, f: float) -> np.ndarray:
    """App. A / Thm 4: the three principal axes from the point P3 and a line l1 through it.

    Returns
    -------
    ndarray of shape (3, 3)
        Unit columns ``e1, e2, e3`` (right-handed): ``e3`` the vector of P3, ``e1`` the vector of l1
        (l1 is dual to P1), ``e2 = e3 x e1`` (P2 = l1 meet l3).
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
