"""Figures for 3-D objects (needs matplotlib, the ``[plot]`` extra; imported lazily, Agg canvas).

* :func:`plot_alignment`: objects ``a`` and ``b`` before and after ``x_b = R x_a + t``, with their
  normal frames (the pose axes ``R_pose e_k`` drawn from the centroid, length = rms radius). Meshes
  and point sets as projections onto the world planes x-y, x-z, y-z. Two volumes get a quality-control
  figure instead: in the axial, coronal and sagittal planes through the fixed scan ``a``, a checkerboard
  of ``a`` and ``b`` mapped onto it, and ``a``'s edges over ``b``, before and after, labelled L/R, P/A,
  I/S for scanner volumes (:func:`alignment_planes` gives the planes as arrays);
* :func:`plot_invariants`: the classical norms ``|F_nl|`` by ``(n, l)`` and the complete invariant
  vector, coloured by ``(n, l)``;
* :func:`plot_distance_matrix`: the invariant-distance matrix of a batch table.

Each writes one PNG and returns its path. No pyplot state is touched (``matplotlib.figure.Figure``
with the Agg canvas), so this is safe inside other programs and tests.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from .density import Mesh, Volume, as_density
from ._figures import new_figure, save_png
from ._qc import Plane, alignment_planes, draw_volume_panels

__all__ = ["plot_alignment", "alignment_planes", "Plane", "plot_invariants", "plot_distance_matrix"]

_AXIS_COLOURS = ("#ff7f0e", "#bcbd22", "#1f77b4")  # normal frame e_1, e_2, e_3 (orange, olive, blue)
_A, _B = "#d62728", "#17becf"  # object a (red), object b (cyan)


# --------------------------------------------------------------------------------------- alignment


def _samples(obj: Any, n: int = 6000, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """World points (N, 3) and weights (N,) that show the object (vertices, points)."""
    if isinstance(obj, Mesh):
        pts, w = obj.vertices, np.ones(len(obj.vertices))
    else:
        pts, w = obj.points, (np.ones(len(obj.points)) if obj.weights is None else obj.weights)
    if len(pts) > n:
        keep = np.random.default_rng(seed).choice(len(pts), n, replace=False)
        pts, w = pts[keep], w[keep]
    return pts, w


def _preview(vol: Volume, max_side: int = 160) -> tuple[np.ndarray, np.ndarray]:
    """The volume's data as an ndarray (strided to at most ``max_side`` per axis) and its affine."""
    step = max(1, int(np.ceil(max(vol.shape) / max_side)))
    data = np.asarray(vol.data[::step, ::step, ::step], dtype=float)
    aff = vol.affine.copy()
    aff[:3, :3] = aff[:3, :3] * step
    return data, aff


def _frame(pose: Any, radius: float) -> tuple[np.ndarray, np.ndarray]:
    return pose.translation, pose.rotation * radius  # columns: the normal axes, scaled


def plot_alignment(a: Any, b: Any, out: str | os.PathLike[str], alignment: Any = None, **opts: Any) -> Path:
    """Objects ``a`` and ``b`` before and after the alignment ``x_b = R x_a + t``.

    Meshes and point sets: projections with the normal frames. Two volumes: checkerboards of the fixed
    scan ``a`` and the moving scan ``b`` mapped onto ``a``'s axial, coronal and sagittal planes, and
    ``a``'s edges (yellow) over ``b``, before and after the alignment (see :func:`alignment_planes`).

    Parameters
    ----------
    a, b : object
        Anything :func:`invpose.as_density` accepts, or what :func:`invpose.io.load` gives.
    out : str or path-like
        The PNG written (parent folders are made).
    alignment : Alignment, optional
        From :func:`invpose.align` (computed here with ``**opts`` when not given).
    **opts
        Options of :func:`invpose.align` (and of the density: ``mode``, ``weights``, ``spacing``, ...).

    Returns
    -------
    Path
        ``out``.

    Examples
    --------
    >>> import os, shutil, tempfile
    >>> from invpose.datasets import sample_points
    >>> from invpose.plot import plot_alignment
    >>> from invpose.rotations import matrix_from_rotvec
    >>> pts, _ = sample_points(n=500)
    >>> tmp = tempfile.mkdtemp()
    >>> png = plot_alignment(pts, pts @ matrix_from_rotvec([0.3, -0.2, 0.5]).T + 1.0, os.path.join(tmp, "a.png"))
    >>> png.name, png.stat().st_size > 0
    ('a.png', True)
    >>> shutil.rmtree(tmp)
    """
    from .objects3d.align import align
    from .objects3d._moments_of import object_moments

    dens_opts = {k: v for k, v in opts.items() if k in ("mode", "weights", "spacing", "affine", "signed", "force")}
    da, db = as_density(a, **dens_opts), as_density(b, **dens_opts)
    res = alignment if alignment is not None else align(da, db, **opts)
    volumes = isinstance(db, Volume) and isinstance(da, Volume)
    fig = new_figure(12, 15) if volumes else new_figure(12, 8)
    if res.degenerate:
        fig.suptitle(f"alignment undetermined: {res.reason}", fontsize=10)
    else:
        fig.suptitle(f"x_b = R x_a + t   ({res.method}, reflection: {'yes' if res.reflection else 'no'}, "
                     f"conditioning {res.conditioning:.2g}, invariant distance {res.invariant_distance:.2g})",
                     fontsize=10)
    R = np.eye(3) if res.degenerate else res.rotation
    t = np.zeros(3) if res.degenerate else res.translation
    if volumes:
        draw_volume_panels(fig, da, db, R, t)
        return save_png(fig, out)
    axes = fig.subplots(2, 3)
    ra = object_moments(da, order=3, exact=bool(opts.get("exact", False))).radius
    rb = object_moments(db, order=3, exact=bool(opts.get("exact", False))).radius
    fa, fb = _frame(res.pose_a, ra), _frame(res.pose_b, rb)
    fa_after = (R @ fa[0] + t, R @ fa[1])
    _point_panels(axes, da, db, R, t, fa, fb, fa_after)
    axes[0, 0].set_ylabel("before", fontsize=12)
    axes[1, 0].set_ylabel("after: R a + t", fontsize=12)
    return save_png(fig, out)


def _draw_frame(ax: Any, origin: np.ndarray, axes3: np.ndarray, plane: tuple[int, int], style: str,
                to_2d: Any = None) -> None:
    i, j = plane
    for k in range(3):
        p0, p1 = origin, origin + axes3[:, k]
        if to_2d is not None:
            p0, p1 = to_2d(p0), to_2d(p1)
        ax.annotate("", xy=(p1[i], p1[j]), xytext=(p0[i], p0[j]),
                    arrowprops={"arrowstyle": "->", "color": _AXIS_COLOURS[k], "lw": 2, "linestyle": style})


def _point_panels(axes: Any, da: Any, db: Any, R: np.ndarray, t: np.ndarray, fa: Any, fb: Any, fa_after: Any) -> None:
    pa, _ = _samples(da) if not isinstance(da, Volume) else (_volume_points(da), None)
    pb, _ = _samples(db) if not isinstance(db, Volume) else (_volume_points(db), None)
    names = "xyz"
    for row, (qa, frame_a) in enumerate(((pa, fa), (pa @ R.T + t, fa_after))):
        for col, (i, j) in enumerate(((0, 1), (0, 2), (1, 2))):
            ax = axes[row, col]
            ax.scatter(qa[:, i], qa[:, j], s=1, c=_A, alpha=0.35, linewidths=0, label="a")
            ax.scatter(pb[:, i], pb[:, j], s=1, c=_B, alpha=0.35, linewidths=0, label="b")
            _draw_frame(ax, frame_a[0], frame_a[1], (i, j), "solid")
            _draw_frame(ax, fb[0], fb[1], (i, j), "dashed")
            ax.set_aspect("equal", adjustable="datalim")
            ax.set_xlabel(names[i])
            ax.set_title(f"{names[i]}-{names[j]} projection", fontsize=9)
            if row == 0 and col == 0:
                ax.legend(loc="upper right", markerscale=8, fontsize=8, title="frames: a solid, b dashed",
                          title_fontsize=7)


def _volume_points(vol: Volume, n: int = 6000) -> np.ndarray:
    """World positions of the densest voxels (for a volume drawn beside a mesh or points)."""
    data, aff = _preview(vol, 64)
    flat = data.ravel()
    keep = np.argsort(flat)[-min(n, flat.size):]
    idx = np.stack(np.unravel_index(keep, data.shape), axis=1).astype(float)
    return idx @ aff[:3, :3].T + aff[:3, 3]


# -------------------------------------------------------------------------------------- invariants


def plot_invariants(inv: Any, out: str | os.PathLike[str], title: str = "") -> Path:
    """Bar charts of an object's invariants by ``(n, l)``.

    Parameters
    ----------
    inv : Invariants
        From :func:`invpose.objects3d.invariants.compute_invariants`.
    out : str or path-like
        The PNG written (parent folders are made).
    title : str
        The figure's title (default: the order).

    Returns
    -------
    Path
        ``out``.

    Examples
    --------
    >>> import os, shutil, tempfile
    >>> from invpose.datasets import sample_points
    >>> from invpose.plot import plot_invariants
    >>> pts, _ = sample_points(n=500)
    >>> tmp = tempfile.mkdtemp()
    >>> png = plot_invariants(invpose.compute_invariants(pts, 4), os.path.join(tmp, "inv.png"))
    >>> png.name, png.stat().st_size > 0
    ('inv.png', True)
    >>> shutil.rmtree(tmp)
    """
    from .objects3d.invariants import block_index, invariant_layout

    keys = invariant_layout(inv.order)
    fig = new_figure(min(14.0, max(7.0, 0.12 * len(inv.labels))), 6.5)
    top, bottom = fig.subplots(2, 1)
    cmap = _colours(len(keys))
    top.bar(range(len(keys)), inv.norms, color=cmap)
    top.set_yscale("log" if np.all(inv.norms > 0) else "linear")
    top.set_xticks(range(len(keys)), [f"{n},{l}" for n, l in keys], fontsize=8)
    top.set_xlabel("(n, l)")
    top.set_ylabel("|F_nl|  (classical invariant)")
    top.set_title(title or f"invariants up to order {inv.order}", fontsize=10)
    if inv.degenerate:
        bottom.text(0.5, 0.5, f"complete invariants undetermined:\n{inv.reason}", ha="center", va="center",
                    transform=bottom.transAxes, fontsize=9, wrap=True)
        bottom.set_axis_off()
        return save_png(fig, out)
    group = block_index(inv.order)  # position in keys of each entry, -1 for the mass
    colours = ["0.4" if g < 0 else cmap[g] for g in group]
    bottom.bar(range(len(inv.values)), inv.values, color=colours)
    bottom.axhline(0, color="0.3", lw=0.5)
    bottom.set_yscale("symlog", linthresh=1e-3)  # the entries span several decades, both signs
    centres = [(np.flatnonzero(group == b).mean(), k) for b, k in enumerate(keys)]
    bottom.set_xticks([c for c, _ in centres], [f"{n},{l}" for _, (n, l) in centres], fontsize=8)
    bottom.set_xlabel("(n, l): real parts of F_nl^m for m = l..0, then imaginary parts for m = l..1 (first bar: mass)")
    bottom.set_ylabel("complete invariant (symlog)")
    return save_png(fig, out)


def _colours(k: int) -> list[Any]:
    from matplotlib import colormaps

    cmap = colormaps["tab20"]
    return [cmap(i % 20) for i in range(k)]


# ---------------------------------------------------------------------------------- distance matrix


def plot_distance_matrix(index: Any, out: str | os.PathLike[str]) -> Path:
    """The invariant-distance matrix of a batch table (``invpose batch`` output, or an Index).

    Parameters
    ----------
    index : str, path-like or Index
        A batch table with invariants, or an :class:`~invpose.retrieval.search.Index`.
    out : str or path-like
        The PNG written (parent folders are made).

    Returns
    -------
    Path
        ``out``.

    Examples
    --------
    >>> import os, shutil, tempfile
    >>> from invpose.plot import plot_distance_matrix
    >>> from invpose.retrieval import Index
    >>> norms = np.array([[1.0, 1.0, 0.1, 0.2], [1.1, 1.0, 0.3, 0.1]])  # |F_nl| of order 3: four blocks
    >>> index = Index(("a", "b"), np.zeros((2, 17)), norms, np.array([False, False]), 3, "auto")
    >>> tmp = tempfile.mkdtemp()
    >>> png = plot_distance_matrix(index, os.path.join(tmp, "d.png"))
    >>> png.name, png.stat().st_size > 0
    ('d.png', True)
    >>> shutil.rmtree(tmp)
    """
    from .retrieval.search import distance_matrix, load_index

    idx = index if not isinstance(index, (str, os.PathLike)) else load_index(index)
    files, D = distance_matrix(idx)
    names = [Path(f).name + (" *" if deg else "") for f, deg in zip(files, idx.degenerate)]
    n = len(names)
    size = min(4 + 0.45 * n, 24)
    fig = new_figure(size + 1.5, size)
    ax = fig.subplots()
    im = ax.imshow(D, cmap="viridis")
    ax.set_xticks(range(n), names, rotation=60, ha="right", fontsize=8 if n <= 30 else 5)
    ax.set_yticks(range(n), names, fontsize=8 if n <= 30 else 5)
    if n <= 15:
        for i in range(n):
            for j in range(n):
                ax.text(j, i, f"{D[i, j]:.2g}", ha="center", va="center", fontsize=7,
                        color="white" if D[i, j] < 0.6 * D.max() else "black")
    fig.colorbar(im, ax=ax, label="invariant distance (scale-invariant O(3))")
    note = "; * degenerate: compared by the classical norms |F_nl|" if idx.degenerate.any() else ""
    ax.set_title(f"{n} objects, invariants of order {idx.order}{note}", fontsize=10)
    return save_png(fig, out)
