"""Synthetic views of a stationary planar region seen by a turning camera (for tests, benchmarks, docs).

A region (optionally textured) is drawn on the image plane of a *reference* camera, in that camera's
pixel coordinates; it stands for the scene rays through it. :func:`render` shows it to a camera that
has turned by ``R`` (Kanatani (1987), Thm 1: a reference ray ``v`` is seen as ``R^T v``), so
the new pixel ``p'`` sees the reference pixel ``K R K^-1 p'`` (when that ray is in front of the
reference camera). Each pixel is supersampled on an ``s x s`` grid: the value is the coverage
(times the texture), i.e. an anti-aliased image rendered from the analytic region, not a warp of
another rendering.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from ..errors import InputError
from .pinhole import default_principal_point, intrinsics

__all__ = ["PlaneRegion", "ellipse_region", "polygon_region", "render"]


@dataclass(frozen=True)
class PlaneRegion:
    """A region on the reference image plane: an ellipse or a polygon, optionally textured.

    Attributes
    ----------
    kind : str
        ``"ellipse"`` or ``"polygon"``.
    params : ndarray
        Ellipse ``(cx, cy, semi_x, semi_y, angle)`` or polygon vertices of shape (N, 2), in reference
        pixels (x right, y down).
    texture : ndarray of shape (h, w) or None
        Gray texture, bilinearly interpolated, with texture pixel ``(0, 0)`` at ``texture_origin``.
    texture_origin : tuple of float
        Reference-plane position of texture pixel (0, 0).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.synthetic import ellipse_region
    >>> region = ellipse_region((31.5, 31.5), (12.0, 6.0))
    >>> region.kind, region.inside(np.array([[31.5, 31.5], [50.0, 31.5]])).tolist()
    ('ellipse', [True, False])
    """

    kind: str
    params: np.ndarray
    texture: np.ndarray | None = None
    texture_origin: tuple[float, float] = (0.0, 0.0)

    def inside(self, xy: np.ndarray) -> np.ndarray:
        """Boolean (...,) for reference-plane points (..., 2)."""
        x, y = xy[..., 0], xy[..., 1]
        if self.kind == "ellipse":
            cx, cy, sa, sb, ang = self.params
            c, s = np.cos(ang), np.sin(ang)
            u = (x - cx) * c + (y - cy) * s
            v = -(x - cx) * s + (y - cy) * c
            return (u / sa) ** 2 + (v / sb) ** 2 <= 1.0
        verts = self.params
        inside = np.zeros(x.shape, dtype=bool)
        n = len(verts)
        for i in range(n):  # crossing-number test
            x0, y0 = verts[i]
            x1, y1 = verts[(i + 1) % n]
            cond = (y0 > y) != (y1 > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
            inside ^= cond & (x < xc)
        return inside

    def outline(self, n: int = 720) -> np.ndarray:
        """Points (m, 2) on the boundary (for bounding boxes)."""
        if self.kind == "ellipse":
            cx, cy, sa, sb, ang = self.params
            t = np.linspace(0, 2 * np.pi, n, endpoint=False)
            c, s = np.cos(ang), np.sin(ang)
            u, v = sa * np.cos(t), sb * np.sin(t)
            return np.stack([cx + u * c - v * s, cy + u * s + v * c], axis=1)
        v = self.params
        nxt = np.roll(v, -1, axis=0)
        t = np.linspace(0, 1, max(2, n // len(v)), endpoint=False)[None, :, None]
        return (v[:, None, :] + t * (nxt - v)[:, None, :]).reshape(-1, 2)

    def value(self, xy: np.ndarray) -> np.ndarray:
        """Scene value at reference-plane points: coverage 0/1 times the texture (if any)."""
        val = self.inside(xy).astype(float)
        if self.texture is not None:
            tx = xy[..., 0] - self.texture_origin[0]
            ty = xy[..., 1] - self.texture_origin[1]
            tex = ndimage.map_coordinates(self.texture, [ty.ravel(), tx.ravel()], order=1, mode="nearest")
            val = val * tex.reshape(val.shape)
        return val

    def with_texture(self, texture: np.ndarray, origin: tuple[float, float]) -> PlaneRegion:
        return PlaneRegion(self.kind, self.params, np.asarray(texture, dtype=float), tuple(origin))


def ellipse_region(center: tuple[float, float], semi_axes: tuple[float, float], angle: float = 0.0) -> PlaneRegion:
    """Ellipse with centre, semi-axes (pixels) and angle (radians, x towards y) on the reference plane.

    Parameters
    ----------
    center : (float, float)
        Centre in reference pixels (x right, y down).
    semi_axes : (float, float)
        Semi-axes along the (turned) x and y directions, pixels.
    angle : float
        Turn of the axes, radians.

    Returns
    -------
    PlaneRegion

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.camera.synthetic import ellipse_region, render
    >>> image = render(ellipse_region((31.5, 31.5), (20.0, 10.0), 0.3), (64, 64), 100.0)
    >>> round(float(image.sum() / (np.pi * 20.0 * 10.0)), 2)  # coverage sums to the area
    1.0
    """
    return PlaneRegion("ellipse", np.array([*center, *semi_axes, angle], dtype=float))


def polygon_region(vertices: np.ndarray) -> PlaneRegion:
    """Simple polygon with vertices (N, 2) in reference pixels.

    Parameters
    ----------
    vertices : ndarray of shape (N, 2), N >= 3
        Vertices in reference pixels, in order.

    Returns
    -------
    PlaneRegion

    Examples
    --------
    >>> from invpose.camera.synthetic import polygon_region, render
    >>> square = polygon_region([[10.0, 10.0], [30.0, 10.0], [30.0, 30.0], [10.0, 30.0]])
    >>> round(float(render(square, (40, 40), 100.0).sum()), 6)  # a 20 x 20 square
    400.0
    """
    v = np.asarray(vertices, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2 or len(v) < 3:
        raise InputError("polygon vertices must have shape (N >= 3, 2)")
    return PlaneRegion("polygon", v)


def render(
    region: PlaneRegion,
    shape: tuple[int, int],
    focal: float,
    rotation: np.ndarray | None = None,
    principal_point: tuple[float, float] | None = None,
    supersample: int = 4,
) -> np.ndarray:
    """Anti-aliased image (H, W) of ``region`` seen after the camera turned by ``rotation``.

    Parameters
    ----------
    region : PlaneRegion
        Drawn on the reference camera's image plane (same focal length and principal point).
    shape : (H, W)
    focal : float
        Focal length in pixels.
    rotation : ndarray of shape (3, 3), optional
        Camera rotation from the reference camera (identity: the reference view itself).
    principal_point : (cx, cy), optional
        Default the image centre.
    supersample : int
        Samples per pixel along each axis.

    Returns
    -------
    ndarray of shape (H, W), float64
        Mean scene value over each pixel square (coverage for an untextured region).

    References
    ----------
    .. [1] K. Kanatani, "Camera rotation invariance of image characteristics", Computer Vision, Graphics, and Image
       Processing 39(3), 328-354, 1987, Thm 1, eq. (2.2).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.spatial.transform import Rotation
    >>> from invpose.camera import rotation_features
    >>> from invpose.camera.synthetic import ellipse_region, render
    >>> region = ellipse_region((31.5, 31.5), (12.0, 6.0), 0.3)
    >>> R = Rotation.from_rotvec([0.02, -0.03, 0.3]).as_matrix()
    >>> a, b = render(region, (64, 64), 100.0), render(region, (64, 64), 100.0, R)
    >>> round(rotation_features(b, 100.0).C / rotation_features(a, 100.0).C, 2)  # same region, turned camera
    1.0
    """
    H, W = int(shape[0]), int(shape[1])
    cx, cy = default_principal_point((H, W)) if principal_point is None else principal_point
    K = intrinsics(focal, cx, cy)
    R = np.eye(3) if rotation is None else np.asarray(rotation, dtype=float)
    M = K @ R @ np.linalg.inv(K)  # new pixel -> reference pixel (homogeneous)
    Minv = np.linalg.inv(M)
    out = np.zeros((H, W))
    ol = region.outline()
    q = np.c_[ol, np.ones(len(ol))] @ Minv.T
    if np.any(q[:, 2] <= 0):
        raise InputError("region is not in front of the rotated camera")
    q = q[:, :2] / q[:, 2:]
    x0, y0 = np.floor(q.min(axis=0)).astype(int) - 2
    x1, y1 = np.ceil(q.max(axis=0)).astype(int) + 3
    x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, W), min(y1, H)
    if x1 <= x0 or y1 <= y0:
        return out
    s = int(supersample)
    off = (np.arange(s) + 0.5) / s - 0.5
    xs = (np.arange(x0, x1)[:, None] + off[None, :]).ravel()
    ys = (np.arange(y0, y1)[:, None] + off[None, :]).ravel()
    X, Y = np.meshgrid(xs, ys)
    p = np.stack([X, Y, np.ones_like(X)], axis=-1) @ M.T
    front = p[..., 2] > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        xy = p[..., :2] / p[..., 2:3]
    val = np.where(front, region.value(np.where(front[..., None], xy, 0.0)), 0.0)
    out[y0:y1, x0:x1] = val.reshape(y1 - y0, s, x1 - x0, s).mean(axis=(1, 3))
    return out
