"""Figures for Listing's law (needs matplotlib, the ``[plot]`` extra; imported lazily, Agg canvas).

* :func:`plot_displacement_planes` -- the plane of rotation vectors at the start position and after a
  gaze change (Rosenhahn (1999), Figs. 15-16: 64 degrees, the plane turns by 32);
* :func:`plot_curved_plane` -- the curved plane from segments (Rosenhahn (1999), Fig. 14, example
  (3.49)-(3.50));
* :func:`plot_fit` -- a fitted Listing plane with the data's rotation vectors and torsions.

Each writes one PNG and returns its path. No pyplot state is touched (``matplotlib.figure.Figure``
with the Agg canvas), so this is safe inside other programs and tests.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any
from collections.abc import Sequence

import numpy as np

from .._figures import new_figure, save_png
from ._quat import C_S, gibbs
from .curved import curved_plane_segments
from .fit import ListingPlane
from .listing import displacement_plane_normal, saccade_between


def _figure(width: float, height: float) -> Any:
    return new_figure(width, height, three_d=True, layout=None)


def _gaze_grid(extent_deg: float, n: int) -> np.ndarray:
    h = np.radians(np.linspace(-extent_deg, extent_deg, n))
    th, ph = np.meshgrid(h, h)
    g = np.stack([np.cos(th) * np.cos(ph), np.sin(th) * np.cos(ph), -np.sin(ph)], axis=-1)
    return g.reshape(-1, 3)


def plot_displacement_planes(
    out: str | Path,
    gaze_angles_deg: Sequence[float] = (0.0, 64.0),
    extent_deg: float = 40.0,
    n: int = 13,
) -> Path:
    """Rotation vectors of the saccades ``S(b, a)`` from gaze ``a`` (Rosenhahn (1999), eq. (3.20), Figs. 15-16).

    For each angle, ``a`` is the start position turned about the head's z axis; ``b`` runs over a grid
    of gazes about ``a`` (Fick angles up to ``extent_deg`` from ``a``). Drawn: the rotation (Gibbs)
    vectors, the gaze ``a`` (solid), the start position (dashed) and the plane normal ``a + c_s``
    (dotted), which lies at half the gaze angle.

    Parameters
    ----------
    out : str or Path
        The PNG file to write.
    gaze_angles_deg : sequence of float
        One panel per gaze angle ``a`` (degrees about the head's z axis).
    extent_deg : float
        Half-width of the grid of target gazes about ``a``, degrees.
    n : int
        Grid points per axis (``n * n`` targets).

    Returns
    -------
    Path
        The written PNG.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.3,
       eq. (3.20), Figs. 15-16.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from invpose.eye.plot import plot_displacement_planes
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = plot_displacement_planes(pathlib.Path(tmp) / "planes.png", n=5)
    ...     path.suffix, path.stat().st_size > 0
    ('.png', True)
    """
    fig = _figure(5.0 * len(gaze_angles_deg), 5.0)
    b = _gaze_grid(extent_deg, n)
    for k, ang in enumerate(gaze_angles_deg):
        t = np.radians(ang)
        a = np.array([np.cos(t), np.sin(t), 0.0])
        rz = np.array([[np.cos(t), -np.sin(t), 0.0], [np.sin(t), np.cos(t), 0.0], [0.0, 0.0, 1.0]])
        g = gibbs(saccade_between(b @ rz.T, a))  # targets on a grid about a
        normal = displacement_plane_normal(a)
        ax = fig.add_subplot(1, len(gaze_angles_deg), k + 1, projection="3d")
        ax.scatter(g[:, 0], g[:, 1], g[:, 2], s=8, c=g[:, 2], cmap="viridis", depthshade=False)
        line = np.linspace(0, 1.0, 2)[:, None]
        ax.plot(*(line * a).T, "k-", lw=2, label="gaze a")
        ax.plot(*(line * C_S).T, "k--", lw=1.5, label="start position c_s")
        dots = np.linspace(0, 0.8, 9)[:, None] * normal
        ax.plot(*dots.T, "r.", ms=6, label="plane normal")
        tilt = np.degrees(np.arccos(normal @ C_S))
        ax.set_title(f"gaze turned {ang:g} deg: plane turned {tilt:.1f} deg", fontsize=10)
        ax.set_xlim(-1, 1), ax.set_ylim(-1, 1), ax.set_zlim(-1, 1)
        ax.set_xticks([-1, 0, 1]), ax.set_yticks([-1, 0, 1]), ax.set_zticks([-1, 0, 1])
        ax.set_xlabel("x (gaze at c_s)"), ax.set_ylabel("y"), ax.set_zlabel("z")
        ax.set_box_aspect((1, 1, 1))
        ax.set_proj_type("ortho")
        ax.view_init(elev=20, azim=tilt - 55)
        if k == 0:
            ax.legend(loc="upper left", fontsize=8)
    fig.suptitle("Listing's plane: rotation vectors of saccades from gaze a (Rosenhahn 1999, eq. 3.20)")
    return save_png(fig, out)


def plot_curved_plane(
    out: str | Path,
    distance: float = 4.0,
    width: float = 1.0,
    angles_deg: tuple[float, float] = (17.0, 13.0),
) -> Path:
    """The curved plane from five segments: ``Phi_1`` and its neighbours (Rosenhahn (1999), (3.49)-(3.50), Fig. 14).

    ``Phi_1 = (1, 0, 0) + distance I`` covers ``|y|, |z| <= width``; the segments towards +-z are bent by
    ``angles_deg[0]`` (rotation axis y), those towards +-y by ``angles_deg[1]`` (axis z). Needs the
    ``[ga]`` extra (kingdon) besides matplotlib.

    Parameters
    ----------
    out : str or Path
        The PNG file to write.
    distance : float
        ``d_1`` of the first plane ``Phi_1``.
    width : float
        Projected width of each segment.
    angles_deg : (float, float)
        Bending angles towards +-z and towards +-y, degrees.

    Returns
    -------
    Path
        The written PNG.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.3,
       eqs. (3.45)-(3.50), Fig. 14.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from invpose.eye.plot import plot_curved_plane
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = plot_curved_plane(pathlib.Path(tmp) / "curved.png")
    ...     path.suffix, path.stat().st_size > 0
    ('.png', True)
    """
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    fig = _figure(6.5, 7.0)
    fig.subplots_adjust(bottom=0.2, top=0.95)
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    dirs = np.array([[0, 0, 1.0], [0, 0, -1.0], [0, -1.0, 0], [0, 1.0, 0]])
    a0, a1 = angles_deg
    chains = curved_plane_segments([1, 0, 0], distance, dirs, [width, width], [[a0], [a0], [a1], [a1]], degrees=True)
    centre = np.array([distance, 0.0, 0.0])
    quads = [centre + width * np.array([[0, -1, -1], [0, 1, -1], [0, 1, 1], [0, -1, 1]], dtype=float)]
    labels = []
    for chain in chains:
        seg = chain[1]
        lateral = width * seg.axis
        end = seg.outer
        quads.append(np.array([seg.inner - lateral, seg.inner + lateral, end + lateral, end - lateral]))
        labels.append((end, seg))
    colors = ["#4477aa", "#ee6677", "#ee6677", "#228833", "#228833"]
    ax.add_collection3d(Poly3DCollection(quads, facecolors=colors, edgecolors="k", alpha=0.6))
    lines = [f"Phi1 = (1, 0, 0) + {distance:g} I"]
    for k, (_, seg) in enumerate(labels):
        n = np.round(seg.normal, 5) + 0.0
        lines.append(f"Phi{k + 2} = ({n[0]:.5f}, {n[1]:.5f}, {n[2]:.5f}) + {seg.distance:.5f} I")
        ax.text(*seg.outer, f"Phi{k + 2}", fontsize=8)
    ax.text(*centre, "Phi1", fontsize=8)
    fig.text(0.02, 0.02, "\n".join(lines), family="monospace", fontsize=8)
    ax.set_xlim(distance - 2, distance + 0.5), ax.set_ylim(-2.2, 2.2), ax.set_zlim(-2.2, 2.2)
    ax.set_xlabel("x"), ax.set_ylabel("y"), ax.set_zlabel("z")
    ax.set_box_aspect((2.5, 4.4, 4.4))
    ax.view_init(elev=20, azim=-50)
    ax.set_title(f"Curved Listing plane from segments (Rosenhahn 1999, eqs. 3.45-3.50; {a0:g} and {a1:g} deg)",
                 fontsize=10)
    return save_png(fig, out)


def plot_fit(fit: ListingPlane, quaternions: np.ndarray, out: str | Path) -> Path:
    """A fitted Listing plane: the data's Gibbs vectors (inliers, outliers), the plane, the torsions.

    Parameters
    ----------
    fit : ListingPlane
        From :func:`invpose.eye.listing_plane` of ``quaternions``.
    quaternions : ndarray of shape (n, 4)
        The fitted orientations (scalar first).
    out : str or Path
        The PNG file to write.

    Returns
    -------
    Path
        The written PNG.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> from invpose.eye import listing_plane, simulate_listing
    >>> from invpose.eye.plot import plot_fit
    >>> q = simulate_listing(30, seed=0).quaternions
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = plot_fit(listing_plane(q), q, pathlib.Path(tmp) / "fit.png")
    ...     path.suffix, path.stat().st_size > 0
    ('.png', True)
    """
    q = np.asarray(quaternions, dtype=float)
    g = gibbs(q / np.linalg.norm(q, axis=1, keepdims=True))
    fig = _figure(11.0, 5.0)
    fig.subplots_adjust(wspace=0.35)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    inl = fit.inliers if fit.inliers.size == len(q) else np.ones(len(q), dtype=bool)
    ax.scatter(*g[inl].T, s=4, c="#4477aa", label="inliers", depthshade=False)
    if np.any(~inl):
        ax.scatter(*g[~inl].T, s=8, c="#ee6677", marker="x", label="outliers", depthshade=False)
    if not fit.degenerate:
        n = fit.normal
        u = np.linalg.svd(n[:, None])[0][:, 1:]
        s = np.linspace(-1, 1, 2) * float(np.max(np.abs(g[inl] - fit.offset * n)))
        uu, vv = np.meshgrid(s, s)
        pts = fit.offset * n + uu[..., None] * u[:, 0] + vv[..., None] * u[:, 1]
        ax.plot_surface(pts[..., 0], pts[..., 1], pts[..., 2], alpha=0.2, color="grey")
        ax.plot(*np.stack([np.zeros(3), 0.5 * fit.primary_position]).T, "k-", lw=2, label="primary position")
        # edge-on: look along a direction in the plane, so that its thickness shows
        ax.view_init(elev=10, azim=float(np.degrees(np.arctan2(n[1], n[0]))) + 90.0)
    ax.set_box_aspect((1, 1, 1))
    ax.set_proj_type("ortho")
    ax.set_xlabel("g_x"), ax.set_ylabel("g_y"), ax.set_zlabel("g_z")
    ax.legend(fontsize=8)
    ax.set_title("Gibbs vectors and the fitted plane (edge-on)", fontsize=10)
    ax2 = fig.add_subplot(1, 2, 2)
    if fit.torsion.size:
        ax2.hist(fit.torsion[inl], bins=40, color="#4477aa")
    ax2.set_xlabel("torsion about Listing's law (deg)")
    ax2.set_ylabel("fixations")
    ax2.set_title(f"thickness {fit.thickness:.3f} deg, {fit.n_inliers}/{fit.n_orientations} inliers", fontsize=10)
    return save_png(fig, out)
