"""Two volumes' alignment checked against the images, and the finish where the moments leave it open.

:func:`checked_by_images` is what :func:`invpose.align` does for two volumes held in memory after the
moment alignment: verify it (:mod:`invpose.objects3d.verify`), take the fields of view into account
where they differ (:mod:`invpose.objects3d.overlap`), and report a pose the images do not confirm as
degenerate. :func:`intensity_from_starts` is ``--refine intensity`` for such a pair: the intensity
finish from each of the best starts, the images choosing among the results.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import Any

import numpy as np

from ..density import Density, Volume
from ..errors import InputError
from .overlap import overlap_iterated
from .verify import DISTINCT_DEG, frame_candidates, image_samples, nmi_score, verify_alignment

__all__ = ["verifiable", "checked_by_images", "intensity_from_starts"]

#: Starts of the intensity finish where the moments leave the pose open (each costs one registration).
INTENSITY_STARTS = 3


def verifiable(da: Density, db: Density) -> bool:
    """Two volumes held in memory (a dask volume is not sampled: its verification would read it again)."""
    return all(isinstance(d, Volume) and isinstance(d.data, np.ndarray) for d in (da, db))


#: A verified pose that maps at least this fraction of ``a``'s foreground into ``b``'s field of view
#: (and is confirmed) is kept as it is; otherwise the fields of view are taken into account.
FULL_VIEW = 0.98
#: Starts of the field-of-view iteration: the moment pose and the best-scoring frame permutations.
OVERLAP_STARTS = 4
#: A field-of-view iteration with more than this (degrees) still to go has not settled: the shared part
#: does not determine the pose (``--refine intensity`` can finish it).
SETTLE_DEG = 3.0


Pose3 = tuple[np.ndarray, np.ndarray]


def checked_by_images(res: Any, a: Volume, b: Volume, infos: tuple[dict[str, Any], dict[str, Any]], solve: Any, *,
                      order: int, exact: bool, allow_reflection: bool) -> tuple[Any, list[Pose3]]:
    """The moment alignment of two volumes checked against the images (:mod:`invpose.objects3d.verify`).

    A confirmed pose that sees the whole object is returned with its verification. Otherwise (a partial
    field of view, or images that prefer another pose) the pose is iterated on the part both fields of
    view cover (:func:`~invpose.objects3d.overlap.overlap_iterated`) from the moment pose and the
    best-scoring signed permutations of the principal frames; the images choose among the results, and
    a choice they do not confirm is degenerate.

    Returns the alignment and, where it is degenerate, the starts worth an intensity finish (best
    first; empty otherwise).
    """
    pa, pb = res.pose_a, res.pose_b
    alts = frame_candidates(pa.rotation, pa.translation, pb.rotation, pb.translation, allow_reflection)
    check = verify_alignment(a, b, res.rotation, res.translation, alts)
    if check.overlap >= FULL_VIEW and not check.ambiguous:
        return replace(res, verification=check.as_dict()), []
    samples = image_samples(a)
    scored = [(nmi_score(samples, b, *Rt), Rt) for Rt in alts]
    ranked = [Rt for _, Rt in sorted(scored, key=lambda s: -s[0][0])]
    starts = [(res.rotation, res.translation)] + ranked[: OVERLAP_STARTS - 1]
    # the fields of view matter only where a start maps part of a's object outside b's grid
    partial = [Rt for Rt in starts if nmi_score(samples, b, *Rt)[1] < FULL_VIEW]
    if not partial:
        return replace(res, verification=check.as_dict(), degenerate=True, reason=check.reason), starts
    runs = []
    for R0, t0 in partial:
        try:
            runs.append(overlap_iterated(a, infos[0], b, infos[1], R0, t0, solve, order=order, exact=exact))
        except InputError:  # this start maps an object outside the other's field of view
            continue
    if not runs:
        return replace(res, verification=check.as_dict(), degenerate=True, reason=check.reason or (
            "the fields of view of the two scans do not overlap under any candidate pose")), starts
    # settled runs first (an oscillating iteration is no answer), then by how well the images agree
    runs.sort(key=lambda r: (not r.remaining_deg <= SETTLE_DEG, -nmi_score(samples, b, r.rotation, r.translation)[0]))
    best = runs[0]
    others = [(r.rotation, r.translation) for r in runs[1:]] + alts
    final = verify_alignment(a, b, best.rotation, best.translation, others)
    info = {**final.as_dict(), "field_of_view": {"steps": best.steps, "last_step_deg": best.last_step_deg,
                                                 "remaining_deg": best.remaining_deg,
                                                 "kept_fraction": [best.kept_a, best.kept_b],
                                                 "starts": len(starts)}}
    unc = dict(best.alignment.uncertainty)
    unc["rotation_deg"] = max(unc.get("rotation_deg", 0.0), best.remaining_deg)
    out = replace(best.alignment, inputs=res.inputs, verification=info, uncertainty=unc,
                  method=f"{best.alignment.method}+field-of-view({best.steps} steps)",
                  warnings=best.alignment.warnings + (
                      f"the scans cover different parts of the object: aligned on the part both fields of view "
                      f"see ({best.kept_a:.0%} of a, {best.kept_b:.0%} of b)",))
    ranked_runs = [(r.rotation, r.translation) for r in runs]
    if final.ambiguous or not best.remaining_deg <= SETTLE_DEG:
        reason = final.reason or (f"the field-of-view iteration did not settle (about {best.remaining_deg:.2g} deg "
                                  "still to go): the part both scans see does not fix the pose by its moments; "
                                  "--refine intensity (refine='intensity') may finish it")
        return replace(out, degenerate=True, reason=reason), ranked_runs
    return out, []


def intensity_from_starts(res: Any, a: Volume, b: Volume, starts: list[tuple[np.ndarray, np.ndarray]],
                          finish: Callable[[Any], Any], allow_reflection: bool) -> Any:
    """The intensity finish from the best few distinct ``starts``; the images choose among the results.

    The result is confirmed (no longer degenerate) only where the images prefer it clearly over every
    distinct other finish and over the signed permutations of the principal frames
    (:func:`~invpose.objects3d.verify.verify_alignment`).

    Parameters
    ----------
    res : Alignment
        The degenerate moment alignment (its poses, inputs and verification).
    a, b : Volume
        The two scans.
    starts : list of (ndarray of shape (3, 3), ndarray of shape (3,))
        Candidate poses, best first (:func:`checked_by_images`).
    finish : callable
        ``finish(alignment) -> alignment``: the intensity finish from an alignment's pose.
    allow_reflection : bool
        Whether the frame alternatives include reflections.

    Returns
    -------
    Alignment
    """
    distinct: list[tuple[np.ndarray, np.ndarray]] = []
    for R, t in starts:
        if all(_angle(R, Rd) > DISTINCT_DEG for Rd, _ in distinct):
            distinct.append((R, t))
    finishes = [finish(replace(res, rotation=R, translation=t, degenerate=False, reason=""))
                for R, t in distinct[:INTENSITY_STARTS]]
    samples = image_samples(a)
    finishes.sort(key=lambda f: -nmi_score(samples, b, f.rotation, f.translation)[0])
    best = finishes[0]
    pa, pb = res.pose_a, res.pose_b
    others = [(f.rotation, f.translation) for f in finishes[1:]]
    others += frame_candidates(pa.rotation, pa.translation, pb.rotation, pb.translation, allow_reflection)
    check = verify_alignment(a, b, best.rotation, best.translation, others)
    info = {**check.as_dict(), "intensity_starts": len(finishes),
            "field_of_view": (res.verification or {}).get("field_of_view")}
    method = f"{best.method}({len(finishes)} starts)"
    if check.ambiguous:
        return replace(best, verification=info, method=method, degenerate=True, reason=check.reason)
    return replace(best, verification=info, method=method, degenerate=False, reason="")


def _angle(R1: np.ndarray, R2: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(R1.T @ R2) - 1.0) / 2.0, -1.0, 1.0))))
