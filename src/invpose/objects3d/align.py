"""Align two objects without correspondences: ``x_b = R x_a + t`` from their moments.

Both objects are put into normal position by the same closed form (the one both are well
conditioned for, :func:`~invpose.objects3d.pose.choose_method`); ``R0 = R_b R_a^T`` is then refined
by least squares over the spherical moments of orders 2 and 3 (:mod:`~invpose.objects3d.refine`), and
``t = c_b - R c_a`` from the centroids.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import itertools

import numpy as np

from ..rotations import angle_between

from .invariants import distance_between, invariants_from_moments
from .moments_of import ObjectMoments, object_moments
from .pose import Method, Pose, choose_method, pose_from_moments

#: Principal axes count as defined (for sign hypotheses) above this relative eigenvalue gap.
AXES_TOL = 1e-3
#: Residual ratio (best / best distinct alternative) above which align warns, and above which it
#: reports the alignment as degenerate.
AMBIGUITY_WARN = 0.3
AMBIGUITY_DEGENERATE = 0.8
#: Invariant distance (scale-invariant, order 4) above which the objects are not congruent copies.
CONGRUENT_TOL = 0.05
from .principal import principal_axes_from_moments
from .refine import MomentMismatch, Refinement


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
    ambiguity : float
        Residual of the chosen alignment over that of the best distinct alternative (0: unique;
        near 1: a symmetric twin fits as well; above 0.8 the alignment is reported degenerate).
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
    ambiguity: float = 0.0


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
    fit = MomentMismatch(ma.spherical, mb.spherical, scale, tuple(o for o in refine_orders if o <= order))
    step, ambiguity = 0.0, 0.0
    if refine:
        label, ref, ambiguity = _best_hypothesis(fit, _hypotheses(ma, mb, chosen, R, proper_only))
        R, residual, step, chosen = ref.rotation, ref.residual_after, ref.step_deg, label + "+refined"
        if ambiguity > AMBIGUITY_WARN:
            why = ("the object is nearly symmetric and the answer may be one of its symmetric twins"
                   if inv_dist <= CONGRUENT_TOL else "the best fit between these different objects is not unique")
            warnings.append(f"another alignment explains the moments almost as well (residual ratio {ambiguity:.2f}): {why}")
    else:
        residual = fit.residual(R)
    if inv_dist > CONGRUENT_TOL:
        warnings.append(f"invariant distance {inv_dist:.3g}: the objects may not be congruent")
    # a symmetric twin that fits as well makes the answer undetermined, but only for congruent copies:
    # for different objects (a template and a patient) the best moment fit is still an answer
    degenerate = ambiguity > AMBIGUITY_DEGENERATE and inv_dist <= CONGRUENT_TOL
    reason = "two distinct alignments fit the moments equally well (symmetric object)" if degenerate else ""
    t = mb.centroid - R @ ma.centroid
    return Alignment(
        R, t, bool(np.linalg.det(R) < 0), cond, degenerate, reason, chosen, inv_dist, residual, step,
        tuple(warnings), pa, pb, ambiguity,
    )


def _hypotheses(ma: ObjectMoments, mb: ObjectMoments, chosen: str, R0: np.ndarray, proper_only: bool) -> list[tuple[str, np.ndarray]]:
    """Closed-form candidates for ``R``: the chosen path, the other parity of Canterakis' normal
    form, and every sign choice of the principal axes (where both objects' axes are defined).

    Near-symmetric objects make the third-order signs and the parity fragile under resampling; the
    moment residual, not the closed form, decides between these candidates.
    """
    out = [(chosen, R0)]
    if not proper_only:
        qa = pose_from_moments(ma, method="canterakis", proper_only=True)
        qb = pose_from_moments(mb, method="canterakis", proper_only=True)
        if not (qa.degenerate or qb.degenerate):
            out.append(("canterakis-proper", qb.rotation @ qa.rotation.T))
    va = principal_axes_from_moments(ma.central)
    vb = principal_axes_from_moments(mb.central)
    if min(va.conditioning["gap"], vb.conditioning["gap"]) > AXES_TOL:
        for d in itertools.product((1.0, -1.0), repeat=3):
            R = vb.rotation @ np.diag(d) @ va.rotation.T
            if proper_only and np.linalg.det(R) < 0:
                continue
            out.append((f"principal{'' if d == (1.0, 1.0, 1.0) else ' (signs %+d%+d%+d)' % d}", R))
    return out


def _best_hypothesis(fit: MomentMismatch, hyps: list[tuple[str, np.ndarray]], n_refine: int = 3) -> tuple[str, Refinement, float]:
    """Refine the ``n_refine`` best candidates (and the first); return the best, with the ratio of its
    residual to that of the best *distinct* alternative (> 1 degree away, or of the other parity)."""
    order = sorted(range(len(hyps)), key=lambda k: fit.residual(hyps[k][1]))
    keep = sorted(set(order[:n_refine]) | {0})
    refined = sorted(((fit.refine(hyps[k][1]), hyps[k][0]) for k in keep), key=lambda x: x[0].residual_after)
    best, label = refined[0]
    alt = [r.residual_after for r, _ in refined[1:] if angle_between(r.rotation, best.rotation) > 1.0]
    ambiguity = best.residual_after / alt[0] if alt and alt[0] > 0 else 0.0
    return label, best, float(ambiguity)

