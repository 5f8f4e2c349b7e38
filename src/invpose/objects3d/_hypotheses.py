"""Closed-form candidates for the rotation between two objects, and the choice among them.

Near-symmetric objects make the third-order signs and the parity of a closed form fragile under
resampling; the moment residual (:class:`~invpose.objects3d.refine.MomentMismatch`), not the closed
form, decides between the candidates. The ratio of the best residual to that of the best *distinct*
alternative is the ambiguity that :func:`invpose.align` reports (and turns into "degenerate" for a
congruent copy of a symmetric object).

Each candidate is a rotoreflection ``R = diag(1, 1, eps) P(a, b)`` (Canterakis (1995), eq. (19)/(20): the mirror
and the rotation acting on the zeta-coded harmonics), scored by how well the action eq. (23) carries
``a``'s spherical moments onto ``b``'s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..rotations import angle_between
from ._methods import METHODS, Hypothesis
from ._moments_of import ObjectMoments
from .refine import MomentMismatch, Refinement

#: A candidate whose starting residual exceeds this multiple of the best start is not refined
#: (the best distinct alternative always is: the ambiguity needs it).
PRUNE_RATIO = 4.0
#: Rotations closer than this (degrees, same parity) are the same hypothesis.
DISTINCT_DEG = 1.0


def candidates(ma: ObjectMoments, mb: ObjectMoments, chosen: str, R0: np.ndarray,
               proper: bool | None) -> list[Hypothesis]:
    """The chosen closed form ``R0`` first, then the hypotheses of every method in
    :data:`~invpose.objects3d._methods.METHODS` (Canterakis' proper normal form and its mirror image,
    every sign choice of the principal axes where both objects' axes are defined, ...).

    ``proper``: True keeps rotations only, False rotoreflections only, None both.
    """
    hyps = [(chosen, R0)] + [h for m in METHODS.values() for h in m.hypotheses(ma, mb)]
    if proper is None:
        return hyps
    return by_parity(hyps)[0 if proper else 1]


def by_parity(hyps: list[Hypothesis]) -> tuple[list[Hypothesis], list[Hypothesis]]:
    """The rotations and the rotoreflections among ``hyps``, each in the order given (one batched det)."""
    proper = np.linalg.det(np.array([R for _, R in hyps])) > 0 if hyps else np.zeros(0, bool)
    return [h for h, p in zip(hyps, proper) if p], [h for h, p in zip(hyps, proper) if not p]


def _distinct(R1: np.ndarray, R2: np.ndarray) -> bool:
    """Other parity, or more than :data:`DISTINCT_DEG` apart."""
    return bool(np.linalg.det(R1) * np.linalg.det(R2) < 0 or angle_between(R1, R2) > DISTINCT_DEG)


def _distinct_pairs(Rs: np.ndarray) -> np.ndarray:
    """:func:`_distinct` of every pair of rotoreflections ``Rs`` (k, 3, 3), as a (k, k) bool array:
    the angle of ``R_i^T R_j`` as :func:`~invpose.rotations.angle_between` measures it, batched."""
    proper = np.linalg.det(Rs) > 0
    D = np.einsum("iba,jbc->ijac", Rs, Rs)
    c = np.clip((np.trace(D, axis1=2, axis2=3) - 1.0) / 2.0, -1.0, 1.0)
    skew = np.stack([D[..., 2, 1] - D[..., 1, 2], D[..., 0, 2] - D[..., 2, 0], D[..., 1, 0] - D[..., 0, 1]], axis=-1)
    deg = np.degrees(np.arctan2(np.linalg.norm(skew, axis=-1) / 2.0, c))
    return (proper[:, None] != proper[None, :]) | (deg > DISTINCT_DEG)


def to_refine(hyps: list[Hypothesis], r0: list[float], n_refine: int = 3, alternative: bool = True) -> list[int]:
    """Indices of the candidates worth refining, best start first, from their starting residuals ``r0``.

    Candidates are ordered by starting residual; one within :data:`DISTINCT_DEG` of a better one is
    the same hypothesis and dropped; of the rest, the best and (with ``alternative``) the best distinct
    alternative are always kept, further ones (up to ``n_refine`` in all, the chosen closed form
    ``hyps[0]`` beyond that) only while their start is within :data:`PRUNE_RATIO` of the best start.
    """
    if not hyps:
        return []
    distinct = _distinct_pairs(np.asarray([R for _, R in hyps], dtype=float))
    kept: list[int] = []
    for k in sorted(range(len(hyps)), key=r0.__getitem__):
        if all(distinct[k, j] for j in kept):
            kept.append(k)
    need = 2 if alternative else 1
    bound = PRUNE_RATIO * r0[kept[0]]
    return [k for i, k in enumerate(kept) if i < need or ((i < n_refine or k == 0) and r0[k] <= bound)]


@dataclass(frozen=True)
class Choice:
    """The outcome of :func:`best_hypothesis`.

    Attributes
    ----------
    label : str
        The winning candidate's label.
    refinement : Refinement
        Its refinement.
    ambiguity : float
        Its residual over that of the best *distinct* alternative (0 without one).
    start_residuals : list of float
        The starting residual of every candidate, in the order given.
    """

    label: str
    refinement: Refinement
    ambiguity: float
    start_residuals: list[float]


def best_hypothesis(fit: MomentMismatch, hyps: list[Hypothesis], n_refine: int = 3,
                    alternative: bool = True, start_bound: float = np.inf) -> Choice | None:
    """Refine the candidates :func:`to_refine` keeps; return the best, with the ratio of its residual to
    that of the best *distinct* alternative (> 1 degree away, or of the other parity; 0 without one).
    Each candidate is decomposed once (:meth:`MomentMismatch.starts`), for its score and its refinement.
    None, with nothing refined, when every starting residual exceeds ``start_bound``."""
    starts = fit.starts([R for _, R in hyps])
    r0 = fit.residuals_at(starts)
    if min(r0) > start_bound:
        return None
    keep = to_refine(hyps, r0, n_refine, alternative)
    refined = sorted(((fit.refine(hyps[k][1], starts[k]), hyps[k][0]) for k in keep), key=lambda x: x[0].residual_after)
    best, label = refined[0]
    alt = [r.residual_after for r, _ in refined[1:] if _distinct(r.rotation, best.rotation)]
    ambiguity = best.residual_after / alt[0] if alt and alt[0] > 0 else 0.0
    return Choice(label, best, float(ambiguity), r0)
