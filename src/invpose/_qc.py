"""The quality-control figure of a volume alignment: checkerboards and edge overlays (private).

:func:`invpose.plot.plot_alignment` draws it for two volumes; :func:`alignment_planes` (public through
:mod:`invpose.plot`) gives the sampled planes as arrays. The planes are the three world-axis planes
through the fixed scan's centroid (axial x-y, coronal x-z, sagittal y-z), over the fixed scan's field
of view. The moving scan ``b`` is sampled at ``R x + t`` for each world point ``x`` of the fixed scan
``a`` (the identity before the alignment), trilinear, zero outside its grid. Each plane is scaled by
its own 99.5th percentile, so two contrasts (T1 against T2) are shown side by side without one
swamping the other. Scanner volumes in mm (NIfTI, DICOM, MGH: world RAS+) get anatomical labels on
each side of each panel (L/R, P/A, I/S); other volumes get -x/+x, -y/+y, -z/+z.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .density import Volume

#: (name, horizontal world axis, vertical world axis, axis held fixed) of each panel
PLANES = (("axial", 0, 1, 2), ("coronal", 0, 2, 1), ("sagittal", 1, 2, 0))
_ANATOMY = (("L", "R"), ("P", "A"), ("I", "S"))  # the ends of world x, y, z in RAS+
_PLAIN = (("-x", "+x"), ("-y", "+y"), ("-z", "+z"))


@dataclass(frozen=True)
class Plane:
    """One world plane through the fixed scan, sampled in both scans.

    Attributes
    ----------
    name : {"axial", "coronal", "sagittal"}
    fixed, moving : ndarray of shape (H, W)
        The fixed scan ``a`` and the moving scan ``b`` at the plane's points (``b`` at ``R x + t``),
        each scaled by its own 99.5th percentile and clipped to [0, 1]; row 0 is the lower end of the
        vertical axis.
    extent : tuple of float
        ``(left, right, bottom, top)`` in world units (for ``imshow(..., origin="lower")``).
    labels : tuple of str
        The ends of the horizontal and vertical axes: ``(left, right, bottom, top)``.
    """

    name: str
    fixed: np.ndarray
    moving: np.ndarray
    extent: tuple[float, float, float, float]
    labels: tuple[str, str, str, str]


def _sampler(vol: Volume, max_side: int = 192) -> Any:
    """World points (3, N) -> trilinear values of ``vol``'s density, strided to <= ``max_side`` per axis."""
    from scipy import ndimage

    step = max(1, int(np.ceil(max(vol.shape) / max_side)))
    data = np.asarray(vol.data[::step, ::step, ::step], dtype=np.float32)
    if vol.background is not None:
        data = np.maximum(data - np.float32(vol.background), 0)
    aff = vol.affine.copy()
    aff[:3, :3] = aff[:3, :3] * step
    inv = np.linalg.inv(aff)

    def at(world: np.ndarray) -> np.ndarray:
        idx = inv[:3, :3] @ world + inv[:3, 3:]
        return ndimage.map_coordinates(data, idx, order=1, cval=0.0)

    return at


def _scaled(values: np.ndarray) -> np.ndarray:
    top = np.percentile(values, 99.5) if values.size else 0.0
    return np.clip(values / top, 0, 1) if top > 0 else np.zeros_like(values)


def alignment_planes(a: Volume, b: Volume, rotation: np.ndarray, translation: np.ndarray,
                     size: int = 160) -> list[Plane]:
    """The axial, coronal and sagittal planes of the fixed scan ``a`` with ``b`` mapped onto them.

    Parameters
    ----------
    a, b : Volume
        The fixed and the moving scan.
    rotation : ndarray of shape (3, 3)
    translation : ndarray of shape (3,)
        The alignment ``x_b = R x_a + t`` (the identity shows the scans before it).
    size : int
        Samples along the longer side of each plane.

    Returns
    -------
    list of Plane
        Axial (x-y), coronal (x-z), sagittal (y-z), through ``a``'s centroid.

    Examples
    --------
    >>> from invpose import datasets
    >>> from invpose.plot import alignment_planes
    >>> va = datasets.sample_volume(shape=(32, 32, 32))
    >>> planes = alignment_planes(va, va, np.eye(3), np.zeros(3), size=64)
    >>> [p.name for p in planes], bool(np.allclose(planes[0].fixed, planes[0].moving))
    (['axial', 'coronal', 'sagittal'], True)
    """
    R, t = np.asarray(rotation, float), np.asarray(translation, float)
    at_a, at_b = _sampler(a), _sampler(b)
    corners = np.array([[i, j, k] for i in (0, a.shape[0] - 1) for j in (0, a.shape[1] - 1)
                        for k in (0, a.shape[2] - 1)], float)
    world = corners @ a.affine[:3, :3].T + a.affine[:3, 3]
    lo, hi = world.min(0), world.max(0)
    from .objects3d._moments_of import object_moments

    centre = object_moments(a, order=3).centroid
    ends = _ANATOMY if (a.scan and a.units == "mm") else _PLAIN
    step = float(np.max(hi - lo)) / max(size - 1, 1)
    out = []
    for name, h, v, fixed_axis in PLANES:
        us = np.arange(lo[h], hi[h] + step / 2, step)
        vs = np.arange(lo[v], hi[v] + step / 2, step)
        pts = np.zeros((3, len(vs), len(us)))
        pts[h], pts[v] = us[None, :], vs[:, None]
        pts[fixed_axis] = centre[fixed_axis]
        pts = pts.reshape(3, -1)
        fa = at_a(pts).reshape(len(vs), len(us))
        fb = at_b(R @ pts + t[:, None]).reshape(len(vs), len(us))
        out.append(Plane(name, _scaled(fa), _scaled(fb), (us[0], us[-1], vs[0], vs[-1]),
                         (*ends[h], *ends[v])))
    return out


def checkerboard(fixed: np.ndarray, moving: np.ndarray, tiles: int = 8) -> np.ndarray:
    """``fixed`` and ``moving`` (H, W) in alternating square tiles, ``tiles`` along the longer side."""
    H, W = fixed.shape
    side = max(1, int(np.ceil(max(H, W) / tiles)))
    rows, cols = np.indices((H, W)) // side
    return np.where((rows + cols) % 2 == 0, fixed, moving)


def edges(img: np.ndarray, quantile: float = 0.9) -> np.ndarray:
    """A boolean edge map of ``img`` (H, W): the gradient magnitude (Sobel) above its ``quantile`` over
    the object (where ``img`` > 5% of its top)."""
    from scipy import ndimage

    mag = np.hypot(ndimage.sobel(img, 0), ndimage.sobel(img, 1))
    inside = ndimage.binary_dilation(img > 0.05, iterations=2)
    if not inside.any():
        return np.zeros_like(img, dtype=bool)
    return mag > np.quantile(mag[inside], quantile)


def draw_volume_panels(fig: Any, a: Volume, b: Volume, R: np.ndarray, t: np.ndarray) -> None:
    """Four rows by three planes on ``fig``: checkerboard and edges before, then after ``(R, t)``."""
    axes = fig.subplots(4, 3)
    for block, (Rm, tm, when) in enumerate(((np.eye(3), np.zeros(3), "before"), (R, t, "after"))):
        for col, p in enumerate(alignment_planes(a, b, Rm, tm)):
            board = axes[2 * block, col]
            board.imshow(checkerboard(p.fixed, p.moving), cmap="gray", origin="lower", extent=p.extent,
                         vmin=0, vmax=1, interpolation="nearest")
            board.set_title(f"{when}: {p.name}, checkerboard a | b", fontsize=9)
            over = axes[2 * block + 1, col]
            rgb = np.repeat(p.moving[..., None], 3, axis=-1)
            rgb[edges(p.fixed)] = (1.0, 0.85, 0.0)
            over.imshow(rgb, origin="lower", extent=p.extent, interpolation="nearest")
            over.set_title(f"{when}: {p.name}, edges of a over b", fontsize=9)
            for ax in (board, over):
                _label(ax, p)


def _label(ax: Any, p: Plane) -> None:
    ax.set_xticks([])
    ax.set_yticks([])
    left, right, bottom, top = p.labels
    style = {"transform": ax.transAxes, "fontsize": 9, "color": "#ff5555", "fontweight": "bold"}
    ax.text(0.01, 0.5, left, ha="left", va="center", **style)
    ax.text(0.99, 0.5, right, ha="right", va="center", **style)
    ax.text(0.5, 0.01, bottom, ha="center", va="bottom", **style)
    ax.text(0.5, 0.99, top, ha="center", va="top", **style)
