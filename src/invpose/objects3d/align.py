"""Align two objects without correspondences: ``x_b = R x_a + t`` from their moments.

Both objects are put into normal position by the same closed form (the one both are well
conditioned for, :func:`~invpose.objects3d.pose.choose_method`); ``R0 = R_b R_a^T`` is then refined
by least squares over the spherical moments of orders 2 and 3 (:mod:`~invpose.objects3d.refine`), and
``t = c_b - R c_a`` from the centroids.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .invariants import distance_between, invariants_from_moments
from .moments_of import object_moments
from .pose import Method, Pose, choose_method, pose_from_moments
from .refine import refine_rotation


@dataclass(frozen=True)
class Alignment:
    """The rigid motion (possibly with reflection) that carries object a onto object b.

    Attributes
    ----------
    rotation : ndarray of shape (3, 3)
        Orthogonal ``R``; ``det(R) = -1`` when a reflection was needed.
    translation : ndarray of shape (3,)
        ``t`` in world units: ``x_b = R @ x_a + t``.
    reflection : bool
    conditioning : float
        The smaller of the two poses' conditioning numbers.
    degenerate : bool
    reason : str
    method : str
        Closed form used (``"principal"`` or ``"canterakis"``), ``"+refined"`` when refined.
    invariant_distance : float
        Distance of the scale-invariant O(3) invariants (order 4): near 0 for congruent copies.
    residual : float
        Relative residual of the fitted spherical moments after the alignment.
    refinement_deg : float
        How far the refinement moved the closed-form rotation, in degrees.
    warnings : tuple of str
    pose_a, pose_b : Pose
    """

    rotation: np.ndarray
    translation: np.ndarray
    reflection: bool
    conditioning: float
    degenerate: bool
    reason: str
    method: str
    invariant_distance: float
    residual: float
    refinement_deg: float
    warnings: tuple[str, ...]
    pose_a: Pose
    pose_b: Pose


def align(
    a: Any,
    b: Any,
    *,
    method: Method = "auto",
    proper_only: bool = False,
    refine: bool = True,
    order: int = 4,
    refine_orders: tuple[int, ...] = (2, 3),
    **opts: Any,
) -> Alignment:
    """The rotoreflection ``R`` and translation ``t`` with ``x_b = R x_a + t`` (no correspondences).

    Parameters
    ----------
    a, b : volume, points, mesh or density (see :func:`invpose.as_density`)
    method : {"auto", "principal", "canterakis"}
        Closed form for the start (``"auto"``: principal axes where both objects' second-moment
        eigenvalues are well separated, Canterakis' third-order normalization otherwise).
    proper_only : bool
        Forbid reflections.
    refine : bool
        Least-squares refinement over the spherical moments of ``refine_orders``.
    order : int
        Highest moment order computed (>= 3); the invariant distance uses all of them.
    refine_orders : tuple of int
        Orders the refinement fits (each <= ``order``). Default (2, 3): on resampled volumes the
        interpolation kernel's fourth cumulant is cubic, not isotropic, and biases order 4
        (measured in ``docs/objects3d.md``); orders 2 and 3 are unbiased by a symmetric kernel with
        isotropic covariance. Pass (2, 3, 4) to include order 4.
    **opts
        Passed to the loaders / moments (``mode``, ``spacing``, ``affine``, ``exact``, ...).
    """
    ma = object_moments(a, order=order, **opts)
    mb = object_moments(b, order=order, **opts)
    chosen = choose_method([ma, mb]) if method == "auto" else method
    pa = pose_from_moments(ma, method=chosen, proper_only=proper_only)
    pb = pose_from_moments(mb, method=chosen, proper_only=proper_only)
    warnings: list[str] = []
    if (pa.degenerate or pb.degenerate) and method == "auto":
        other = "canterakis" if chosen == "principal" else "principal"
        qa = pose_from_moments(ma, method=other, proper_only=proper_only)
        qb = pose_from_moments(mb, method=other, proper_only=proper_only)
        if not (qa.degenerate or qb.degenerate):
            warnings.append(f"{chosen} was degenerate ({(pa if pa.degenerate else pb).reason}); used {other}")
            pa, pb, chosen = qa, qb, other
    ia = invariants_from_moments(ma, reflection_invariant=not proper_only, scale_invariant=True)
    ib = invariants_from_moments(mb, reflection_invariant=not proper_only, scale_invariant=True)
    inv_dist = distance_between(ia, ib)
    warnings += list(pa.warnings) + list(pb.warnings)
    if abs(ma.mass - mb.mass) > 1e-2 * max(ma.mass, mb.mass):
        warnings.append(f"the objects' masses differ ({ma.mass:.6g} vs {mb.mass:.6g}): not congruent copies")
    cond = min(pa.conditioning, pb.conditioning)
    if pa.degenerate or pb.degenerate:
        reason = pa.reason if pa.degenerate else pb.reason
        nan3 = np.full((3, 3), np.nan)
        return Alignment(nan3, np.full(3, np.nan), False, cond, True, reason, chosen, inv_dist, float("nan"), 0.0, tuple(warnings), pa, pb)
    R = pb.rotation @ pa.rotation.T
    scale = {n: ma.scale(n) for n in range(order + 1)}
    ref = refine_rotation(ma.spherical, mb.spherical, R, scale, orders=tuple(o for o in refine_orders if o <= order))
    if refine:
        R = ref.rotation
        chosen += "+refined"
    residual = ref.residual_after if refine else ref.residual_before
    if inv_dist > 0.05:
        warnings.append(f"invariant distance {inv_dist:.3g}: the objects may not be congruent")
    t = mb.centroid - R @ ma.centroid
    return Alignment(
        R, t, bool(np.linalg.det(R) < 0), cond, False, "", chosen, inv_dist, residual,
        ref.step_deg if refine else 0.0, tuple(warnings), pa, pb,
    )
