"""Closed-form candidates for the rotation between two objects, and the choice among them.

Near-symmetric objects make the third-order signs and the parity of a closed form fragile under
resampling; the moment residual (:class:`~invpose.objects3d.refine.MomentMismatch`), not the closed
form, decides between the candidates. The ratio of the best residual to that of the best *distinct*
alternative is the ambiguity that :func:`invpose.align` reports (and turns into "degenerate" for a
congruent copy of a symmetric object).
"""

from __future__ import annotations

import itertools

import numpy as np

from ..rotations import angle_between
from .moments_of import ObjectMoments
from .pose import pose_from_moments
from .principal import principal_axes_from_moments
from .refine import MomentMismatch, Refinement

#: Principal axes count as defined (for sign hypotheses) above this relative eigenvalue gap.
AXES_TOL = 1e-3

Hypothesis = tuple[str, np.ndarray]


def candidates(ma: ObjectMoments, mb: ObjectMoments, chosen: str, R0: np.ndarray, proper: bool | None) -> list[Hypothesis]:
    """The chosen closed form ``R0``, Canterakis' proper normal form, and every sign choice of the
    principal axes (where both objects' axes are defined).

    ``proper``: True keeps rotations only, False rotoreflections only, None both.
    """
    out: list[Hypothesis] = []

    def keep(label: str, R: np.ndarray) -> None:
        det = np.linalg.det(R)
        if proper is None or (det > 0) == proper:
            out.append((label, R))

    keep(chosen, R0)
    qa = pose_from_moments(ma, method="canterakis", proper_only=True)
    qb = pose_from_moments(mb, method="canterakis", proper_only=True)
    if not (qa.degenerate or qb.degenerate):
        Rc = qb.rotation @ qa.rotation.T
        keep("canterakis-proper", Rc)
        # the mirror image through b's centre in Canterakis' frame: the rotoreflection candidate
        keep("canterakis-mirrored", qb.rotation @ np.diag([1.0, 1.0, -1.0]) @ qa.rotation.T)
    va = principal_axes_from_moments(ma.central)
    vb = principal_axes_from_moments(mb.central)
    if min(va.conditioning["gap"], vb.conditioning["gap"]) > AXES_TOL:
        for d in itertools.product((1.0, -1.0), repeat=3):
            label = "principal" if d == (1.0, 1.0, 1.0) else "principal (signs %+d%+d%+d)" % d
            keep(label, vb.rotation @ np.diag(d) @ va.rotation.T)
    return out


def best_hypothesis(fit: MomentMismatch, hyps: list[Hypothesis], n_refine: int = 3) -> tuple[str, Refinement, float]:
    """Refine the ``n_refine`` best candidates (and the first); return the best, with the ratio of its
    residual to that of the best *distinct* alternative (> 1 degree away, or of the other parity)."""
    order = sorted(range(len(hyps)), key=lambda k: fit.residual(hyps[k][1]))
    keep = sorted(set(order[:n_refine]) | {0})
    refined = sorted(((fit.refine(hyps[k][1]), hyps[k][0]) for k in keep), key=lambda x: x[0].residual_after)
    best, label = refined[0]
    alt = [r.residual_after for r, _ in refined[1:] if angle_between(r.rotation, best.rotation) > 1.0]
    ambiguity = best.residual_after / alt[0] if alt and alt[0] > 0 else 0.0
    return label, best, float(ambiguity)
