"""Alignment of two scans that do not cover the same anatomy: moments of the part both fields of view see.

The moments of a whole object and of a cropped copy of it differ, so the moment pose of a tight crop
against a padded scan (or of a scan whose top was not imaged) is off by degrees to tens of degrees.
Given a pose ``x_b = R x_a + t``, :func:`field_of_view_mask` keeps the voxels of ``a`` that ``b``'s
grid covers under it, and those of ``b`` that ``a``'s grid covers under its inverse; the moments of
the two restricted densities give the next pose (:func:`overlap_iterated`), until the pose stops
moving. Started from each of a few candidate poses (the moment pose and the best-verified signed
permutations of the principal frames, :mod:`invpose.objects3d.verify`), the restriction pulls a start
that is far off towards the pose the shared part defines; the images then decide between the
results. The restriction is a geometric mask of grid boxes (three linear index maps per voxel), so
each step costs one masked moment pass per scan.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..density import Volume
from ..moments.geometric import moments_about_centroid
from ..rotations import angle_between
from ._moments_of import ObjectMoments, _from_central

__all__ = ["field_of_view_mask", "OverlapResult", "overlap_iterated"]

#: Steps of :func:`overlap_iterated` at most.
MAX_STEPS = 12
#: The iteration stops when a step turns the pose by less than this (degrees).
STOP_DEG = 0.05


def field_of_view_mask(vol: Volume, other: Volume, R: np.ndarray, t: np.ndarray) -> np.ndarray:
    """The voxels of ``vol`` whose centres ``x`` map (``R x + t``) inside ``other``'s grid.

    Parameters
    ----------
    vol, other : Volume
        The grids (their affines and shapes; the voxel values are not read).
    R : ndarray of shape (3, 3)
    t : ndarray of shape (3,)
        ``x_other = R x_vol + t``, world coordinates.

    Returns
    -------
    ndarray of bool, shape of ``vol``
        Inside: within half a voxel of ``other``'s outermost voxel centres.

    Examples
    --------
    >>> from invpose.density import Volume
    >>> from invpose.objects3d.overlap import field_of_view_mask
    >>> a, b = Volume(np.ones((10, 4, 4))), Volume(np.ones((5, 4, 4)))
    >>> m = field_of_view_mask(a, b, np.eye(3), np.zeros(3))  # b covers the first half of a
    >>> int(m.sum()), bool(m[:5].all() and not m[5:].any())
    (80, True)
    """
    M = np.linalg.inv(other.affine) @ np.block([[R, np.reshape(t, (3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]])
    M = M @ vol.affine
    axes = [np.arange(n, dtype=np.float32) for n in vol.shape]
    ijk = (axes[0][:, None, None], axes[1][None, :, None], axes[2][None, None, :])
    inside = np.ones(vol.shape, bool)
    for r, top in enumerate(np.asarray(other.shape, dtype=np.float32) - 1):
        u = M[r, 0] * ijk[0] + M[r, 1] * ijk[1] + M[r, 2] * ijk[2] + np.float32(M[r, 3])
        inside &= (u >= -0.5) & (u <= top + 0.5)
    return inside


@dataclass(frozen=True)
class OverlapResult:
    """The outcome of :func:`overlap_iterated`.

    Attributes
    ----------
    rotation : ndarray of shape (3, 3)
    translation : ndarray of shape (3,)
        The last pose ``x_b = R x_a + t``.
    steps : int
        Moment passes on the restricted pair.
    converged : bool
        The last step turned the pose by less than :data:`STOP_DEG`.
    kept_a, kept_b : float
        The fraction of each object's mass inside the other's field of view at the last pose.
    last_step_deg : float
        How far the last step turned the pose, degrees.
    remaining_deg : float
        The distance still to go, estimated from the last steps as for a contraction
        (``last q / (1 - q)``, ``q`` the largest ratio of consecutive steps among the last three);
        infinite where the steps do not shrink (an oscillation); 0 when converged.
    alignment : Any
        The :class:`~invpose.objects3d.Alignment` of the last restricted moments.

    Examples
    --------
    >>> from invpose.objects3d.overlap import OverlapResult
    >>> r = OverlapResult(np.eye(3), np.zeros(3), 2, True, 0.8, 1.0, 0.01, 0.0, None)
    >>> r.converged, r.kept_a
    (True, 0.8)
    """

    rotation: np.ndarray
    translation: np.ndarray
    steps: int
    converged: bool
    kept_a: float
    kept_b: float
    last_step_deg: float
    remaining_deg: float
    alignment: Any


def _restricted(d: Volume, info: dict[str, Any], mask: np.ndarray, order: int, exact: bool) -> ObjectMoments:
    keep = mask if d.mask is None else (np.asarray(d.mask, bool) & mask)
    Mc, c = moments_about_centroid(replace(d, mask=keep, check_values=False), order, exact=exact)
    return _from_central(Mc, c, info)


def overlap_iterated(a: Volume, info_a: dict[str, Any], b: Volume, info_b: dict[str, Any], R: np.ndarray,
                     t: np.ndarray, solve: Any, *, order: int = 4, exact: bool = False,
                     max_steps: int = MAX_STEPS) -> OverlapResult:
    """Iterate pose -> the part each field of view covers -> moments -> pose, from ``(R, t)``.

    Parameters
    ----------
    a, b : Volume
        The two scans (their background model and masks applied).
    info_a, info_b : dict
        How each was measured (the ``info`` of :func:`~invpose.objects3d._moments_of.prepare_density`).
    R : ndarray of shape (3, 3)
    t : ndarray of shape (3,)
        The start ``x_b = R x_a + t``.
    solve : callable
        ``solve(ma, mb) -> Alignment`` (e.g. :func:`~invpose.objects3d.align_moments` with the
        caller's options).
    order : int
        Moment order.
    exact : bool
        Exact moment sums.
    max_steps : int
        Steps at most.

    Returns
    -------
    OverlapResult

    Raises
    ------
    InputError
        Where a restriction leaves an object without mass (the start maps it outside the other's grid).

    Examples
    --------
    >>> from invpose.datasets import sample_blobs
    >>> from invpose.density import Volume
    >>> from invpose.objects3d import align_moments
    >>> from invpose.objects3d.overlap import overlap_iterated
    >>> blobs = sample_blobs("asymmetric", (40, 40, 40), 1.0)
    >>> a = blobs.sample((40, 40, 40), np.eye(4), np.float64)
    >>> b = Volume(np.ascontiguousarray(a.data[:, :, :26]))  # a scan that stops at z = 25
    >>> r = overlap_iterated(a, {}, b, {}, np.eye(3), np.zeros(3), align_moments)
    >>> r.converged, round(r.kept_b, 6), bool(np.allclose(r.rotation, np.eye(3), atol=1e-6))
    (True, 1.0, True)
    """
    R, t = np.asarray(R, dtype=float), np.asarray(t, dtype=float)
    res, converged, steps, history = None, False, 0, [float("inf")]
    for steps in range(1, max_steps + 1):  # noqa: B007 - steps is reported
        ma = _restricted(a, info_a, field_of_view_mask(a, b, R, t), order, exact)
        mb = _restricted(b, info_b, field_of_view_mask(b, a, R.T, -R.T @ t), order, exact)
        res = solve(ma, mb)
        step = angle_between(res.rotation, R)
        history.append(step)
        R, t = res.rotation, res.translation
        if step < STOP_DEG:
            converged = True
            break
    kept_a = float(_mass_inside(a, b, R, t))
    kept_b = float(_mass_inside(b, a, R.T, -R.T @ t))
    return OverlapResult(R, t, steps, converged, kept_a, kept_b, float(history[-1]), _remaining(history, converged),
                         res)


def _remaining(history: list[float], converged: bool) -> float:
    """The distance still to go after the steps ``history`` (degrees; see :class:`OverlapResult`)."""
    if converged:
        return 0.0
    last = history[-4:]
    ratios = [b / a for a, b in zip(last[:-1], last[1:]) if np.isfinite(a) and a > 0]
    q = max(ratios, default=float("inf"))
    return float(history[-1] * q / (1.0 - q)) if q < 1.0 else float("inf")


def _mass_inside(d: Volume, other: Volume, R: np.ndarray, t: np.ndarray) -> float:
    w = np.asarray(d.data, dtype=float) - (d.background or 0.0)
    w = np.maximum(w, 0.0) if not d.signed else w
    if d.mask is not None:
        w = w * np.asarray(d.mask, bool)
    total = float(w.sum())
    return float(w[field_of_view_mask(d, other, R, t)].sum()) / total if total > 0 else 0.0
