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
from ..rotations import angle_between
from ._cut import cut_candidates
from .overlap import MAX_STEPS, overlap_iterated
from .verify import DISTINCT_DEG, FOREGROUND, frame_candidates, image_samples, nmi_score, verify_alignment

__all__ = ["verifiable", "support", "support_alignment", "checked_by_images", "intensity_from_starts"]

#: A support is taken on a grid of at most about this many voxels (every k-th voxel of a larger scan):
#: it gives a candidate pose that the images check, and filling its holes is its cost (~30 ms at 1 M; a
#: 2 mm head, 1.1 M voxels, keeps its grid).
SUPPORT_VOXELS = 2_000_000

#: The field-of-view iteration runs on grids of at most about this many voxels (every k-th voxel; a 2 mm
#: head, 1.1 M voxels, keeps its grid).
OVERLAP_VOXELS = 400_000
#: Steps on the full grids that finish a coarse field-of-view iteration.
FINE_STEPS = 3
#: Every start is first iterated this many steps; the :data:`CONTINUED` best (by the images) go on to
#: :data:`~invpose.objects3d.overlap.MAX_STEPS`.
PROBE_STEPS = 4
CONTINUED = 2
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
#: The rotation uncertainty (deg) of a pose taken from the outlines' axes: their measured spread (a
#: T2-like cartoon head at 120 deg: 0.7-9.7 deg over six noise draws, tests/objects3d/test_scan_kinds.py).
AXES_DEG = 5.0
#: Starts from the part a cut field of view saw (:func:`~invpose.objects3d._cut.cut_candidates`), best
#: scoring first.
CUT_STARTS = 3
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

    First, the moments of the two scans' *supports* (the voxels above the background level, holes
    filled) give a second pose, which a change of contrast or a bias field moves far less than the
    intensity-weighted moments; the images choose between the two (:func:`support_alignment`).

    Returns the alignment and, where it is degenerate, the starts worth an intensity finish (best
    first; empty otherwise).
    """
    samples = image_samples(a)
    extra: list[Pose3] = []
    sups = None  # the two supports, taken once: the support pose and the cut candidates both use them
    if a.scan and b.scan:  # scanner images: their contrast may differ
        sups = (support(a), support(b))
        res, extra = _with_support_choice(res, a, b, sups, infos, solve, order, exact, samples, allow_reflection)
    pa, pb = res.pose_a, res.pose_b
    alts = frame_candidates(pa.rotation, pa.translation, pb.rotation, pb.translation, allow_reflection) + extra
    check = verify_alignment(a, b, res.rotation, res.translation, alts, samples)
    chosen = res.verification or {}
    if check.overlap >= FULL_VIEW and not check.ambiguous:
        return replace(res, verification={**check.as_dict(), **chosen}), []
    scored = sorted(((nmi_score(samples, b, *Rt), Rt) for Rt in alts), key=lambda s: -s[0][0])
    # where one field of view cuts the object (a slab), the part it saw gives starts the frames do not
    cut = cut_candidates(*(sups or (support(a), support(b))))
    cuts = sorted(((nmi_score(samples, b, *Rt), Rt) for Rt in cut),
                  key=lambda s: -s[0][0])
    starts_scored = ([((check.score, check.overlap), (res.rotation, res.translation))] + cuts[:CUT_STARTS]
                     + scored[: OVERLAP_STARTS - 1])
    starts = [Rt for _, Rt in starts_scored]
    # the fields of view matter only where a start maps part of a's object outside b's grid
    partial = [Rt for (_, overlap), Rt in starts_scored if overlap < FULL_VIEW]
    if not partial:
        return replace(res, verification={**check.as_dict(), **chosen}, degenerate=True, reason=check.reason), starts
    # the iterations run on grids of at most OVERLAP_VOXELS voxels; a large pair's winner is finished on
    # the full grids (a few steps from the coarse pose)
    ca, cb = _coarse(a), _coarse(b)
    def run(A: Volume, B: Volume, R0: np.ndarray, t0: np.ndarray, steps: int) -> Any:
        try:
            return overlap_iterated(A, infos[0], B, infos[1], R0, t0, solve, order=order, exact=exact,
                                    max_steps=steps)
        except InputError:  # this start maps an object outside the other's field of view
            return None

    def score(r: Any) -> float:
        return nmi_score(samples, b, r.rotation, r.translation)[0]

    # a few steps from every start, then the ones the images prefer carried on (all on coarse grids)
    runs = [r for r in (run(ca, cb, R0, t0, PROBE_STEPS) for R0, t0 in partial) if r is not None]
    runs.sort(key=lambda r: -score(r))
    runs = [run(ca, cb, r.rotation, r.translation, MAX_STEPS) or r for r in runs[:CONTINUED]] + runs[CONTINUED:]
    runs.sort(key=lambda r: -score(r))  # the images choose; an iteration that did not settle is no answer
    if runs and (ca is not a or cb is not b):
        runs[0] = run(a, b, runs[0].rotation, runs[0].translation, FINE_STEPS) or runs[0]
    if not runs:
        return replace(res, verification={**check.as_dict(), **chosen}, degenerate=True, reason=check.reason or (
            "the fields of view of the two scans do not overlap under any candidate pose")), starts
    best = runs[0]
    others = [(r.rotation, r.translation) for r in runs[1:]] + alts
    final = verify_alignment(a, b, best.rotation, best.translation, others, samples)
    info = {**final.as_dict(), **chosen, "field_of_view": {"steps": best.steps, "last_step_deg": best.last_step_deg,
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
    if final.ambiguous or not best.remaining_deg <= SETTLE_DEG or not unc["rotation_deg"] <= SETTLE_DEG:
        if final.reason:
            reason = final.reason
        elif not best.remaining_deg <= SETTLE_DEG:
            reason = (f"the field-of-view iteration did not settle (about {best.remaining_deg:.2g} deg still to go): "
                      "the part both scans see does not fix the pose by its moments")
        else:
            reason = (f"the part both scans see fixes the pose by its moments only to about {unc['rotation_deg']:.2g} "
                      f"deg ({best.kept_a:.0%} of a's object inside b's field of view)")
        reason += "; --refine intensity (refine='intensity') may finish it"
        return replace(out, degenerate=True, reason=reason), ranked_runs
    return out, []


def _coarse(vol: Volume, max_voxels: int = OVERLAP_VOXELS) -> Volume:
    """``vol`` on every k-th voxel, so that it has at most about ``max_voxels`` (itself if small)."""
    step = int(np.ceil((vol.data.size / max_voxels) ** (1.0 / 3.0)))
    if step <= 1:
        return vol
    s = slice(None, None, step)
    mask = None if vol.mask is None else np.asarray(vol.mask)[s, s, s]
    return replace(vol, data=np.ascontiguousarray(np.asarray(vol.data)[s, s, s]), mask=mask,
                   affine=vol.affine @ np.diag([step, step, step, 1.0]), check_values=False)


def support(vol: Volume, outline: bool = False) -> Volume:
    """A scan's support as a binary density: the voxels above its background level, holes filled.

    Parameters
    ----------
    vol : Volume
        A scan (with its background level and mask; a volume without a level keeps its positive voxels
        above 1% of its largest value, as :func:`invpose.objects3d.verify.image_samples` does).
    outline : bool
        A scanner image's support above its noise ceiling where that is below its background level:
        the object's outline whatever its contrast (Otsu's split falls inside the tissue of a T2-like
        scan). Default: above the background level (Otsu's split of tissue from air: its moments match
        better between scans of other fields of view and bias; the scalp and neck of a noise-level
        outline vary with them).

    Returns
    -------
    Volume
        float32 ones inside, on the same grid (every k-th voxel and the matching affine where the scan
        has more than :data:`SUPPORT_VOXELS` voxels).

    Examples
    --------
    >>> from invpose.density import Volume
    >>> from invpose.objects3d._volume_check import support
    >>> v = np.zeros((9, 9, 9)); v[2:7, 2:7, 2:7] = 2.0; v[4, 4, 4] = 0.0  # a shell with a hole
    >>> s = support(Volume(v, background=0.5))
    >>> float(s.data.sum()), float(s.data[4, 4, 4])
    (125.0, 1.0)
    """
    from scipy import ndimage

    from ..background import noise_level, subsample

    grid = _coarse(vol, SUPPORT_VOXELS)
    data = np.asarray(grid.data)
    level = grid.background if grid.background is not None else FOREGROUND * float(data.max())
    if outline and grid.background is not None and vol.scan:
        # the outline of the object, whatever its contrast: the noise ceiling where it is lower than the
        # model's level (Otsu's split falls inside the tissue of a T2-weighted scan)
        level = min(level, noise_level(subsample(data)))
    inside = data > level
    if grid.mask is not None:
        inside &= np.asarray(grid.mask, bool)
    return Volume(ndimage.binary_fill_holes(inside).astype(np.float32), grid.affine, check_values=False)  # 0/1


def support_alignment(a: Volume, b: Volume, infos: tuple[dict[str, Any], dict[str, Any]], solve: Any, *,
                      order: int = 4, exact: bool = False) -> Any:
    """The moment alignment of the two scans' supports (:func:`support`), or None where one is empty.

    Parameters
    ----------
    a, b : Volume
        The scans.
    infos : (dict, dict)
        How each was measured (carried into the result's ``inputs``).
    solve : callable
        ``solve(ma, mb) -> Alignment``.
    order : int
        Moment order.
    exact : bool
        Exact moment sums.

    Returns
    -------
    Alignment or None
    """
    moms = _support_moments((support(a), support(b)), infos, order, exact)
    return None if moms is None else solve(*moms)


def _support_moments(sups: tuple[Volume, Volume], infos: tuple[dict[str, Any], dict[str, Any]], order: int,
                     exact: bool) -> list[Any] | None:
    """The moments of two supports (:func:`support`), or None where one is empty."""
    from ..moments.geometric import moments_about_centroid
    from ._moments_of import _from_central

    moms = []
    for s, info in zip(sups, infos):
        if not s.data.any():
            return None
        Mc, c = moments_about_centroid(s, order, exact=exact)
        moms.append(_from_central(Mc, c, info))
    return moms


def _covariance_frame(m: Any) -> np.ndarray:
    """The principal axes (columns, a proper frame) of an object's second-order central moments."""
    from .principal import _covariance_from_moments

    V = np.linalg.eigh(_covariance_from_moments(m.central))[1]
    return V if np.linalg.det(V) > 0 else V * np.array([1.0, 1.0, -1.0])


def _best_support_frame(frames: list[Pose3], samples: tuple[np.ndarray, np.ndarray], b: Volume, best: float,
                        poses: list[np.ndarray]) -> tuple[float, Pose3] | None:
    """``(score, (R, t))``: the signed permutation of the outlines' axes that the images score highest, where it lies in
    another basin than the moment poses (more than :data:`DISTINCT_DEG` from each of ``poses``) and
    beats the best of them (score ``best``) clearly: by half of that pose's lead over the typical
    permutation (the median). A symmetric outline (an ellipsoidal head) leaves the moment fits to choose
    between twins by noise, and a contrast change turns the intensity frames; the axes are cruder than
    the moments where those are right (a bias field: 4-6 deg off where the moments are within 1 deg),
    so they win only by a margin."""
    poses = [P for P in poses if np.all(np.isfinite(P))]
    scored = [(nmi_score(samples, b, R, t)[0], (R, t)) for R, t in frames]
    if not scored:
        return None
    typical = float(np.median([sc for sc, _ in scored]))
    far = [(sc, Rt) for sc, Rt in scored if all(angle_between(Rt[0], P) > DISTINCT_DEG for P in poses)]
    if not far:
        return None
    top, Rt = max(far, key=lambda s: s[0])
    return (top, Rt) if top > best + 0.5 * max(best - typical, 0.0) else None


def _with_support_choice(res: Any, a: Volume, b: Volume, sups: tuple[Volume, Volume],
                         infos: tuple[dict[str, Any], dict[str, Any]], solve: Any, order: int, exact: bool,
                         samples: tuple[np.ndarray, np.ndarray], allow_reflection: bool) -> tuple[Any, list[Pose3]]:
    """``res``, the support alignment or a signed permutation of the outlines' axes, whichever the images
    prefer (recorded in ``verification``), and the others as more candidates for the images to check
    (with the outlines' 24 axis permutations: the truth may be near neither moment pose)."""
    try:
        moms = _support_moments(sups, infos, order, exact)
        alt = None if moms is None else solve(*moms)
        # the outlines (noise ceiling: whatever the contrast) give the axes the images score
        lines = _support_moments((support(a, outline=True), support(b, outline=True)), infos, order, exact)
    except InputError:  # a support without extent
        moms, alt, lines = None, None, None
    if alt is not None and not np.all(np.isfinite(alt.rotation)):
        alt = None
    extra: list[Pose3] = []
    if lines is not None:
        ma, mb = lines
        extra = frame_candidates(_covariance_frame(ma), ma.centroid, _covariance_frame(mb), mb.centroid,
                                 allow_reflection)
    s_int = nmi_score(samples, b, res.rotation, res.translation)[0]
    # a symmetric support (a brain mask is nearly mirror symmetric) leaves its moment fit ambiguous: the
    # intensities decide here, and the verification after this decides whether the images confirm it
    s_sup = -np.inf if alt is None else nmi_score(samples, b, alt.rotation, alt.translation)[0]
    framed = _best_support_frame(extra, samples, b, max(s_int, s_sup),
                                 [res.rotation] + ([] if alt is None else [alt.rotation]))
    others = [(res.rotation, res.translation)] + ([] if alt is None else [(alt.rotation, alt.translation)])
    if framed is not None:  # the images prefer a signed permutation of the outlines' axes, far from both poses
        s_axes, (R_axes, t_axes) = framed
        choice = {"density": "support", "intensity_score": float(s_int), "support_score": float(s_sup),
                  "axes_score": float(s_axes)}
        base = alt if alt is not None else res
        unc = {**base.uncertainty, "rotation_deg": max(base.uncertainty.get("rotation_deg", 0.0), AXES_DEG)}
        return replace(base, rotation=R_axes, translation=t_axes, inputs=res.inputs, verification=choice,
                       uncertainty=unc, method=f"{base.method}+support-axes", degenerate=False,
                       reason=""), others + extra
    if alt is None:
        return res, extra
    choice = {"density": "support" if s_sup > s_int else "intensity", "intensity_score": float(s_int),
              "support_score": float(s_sup)}
    if s_sup <= s_int:
        return replace(res, verification=choice), others[1:] + extra
    return replace(alt, inputs=res.inputs, method=f"{alt.method}+support", verification=choice, degenerate=False,
                   reason=""), others[:1] + extra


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
        if all(angle_between(R, Rd) > DISTINCT_DEG for Rd, _ in distinct):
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
    # finishes from other starts that land near the best one show how loosely the metric holds it
    spread = [angle_between(f.rotation, best.rotation) for f in finishes[1:]]
    spread = [d for d in spread if d < DISTINCT_DEG]
    info = {**check.as_dict(), "intensity_starts": len(finishes), "spread_deg": max(spread, default=None),
            "field_of_view": (res.verification or {}).get("field_of_view")}
    if spread:
        best = replace(best, uncertainty={**best.uncertainty, "rotation_deg": max(
            best.uncertainty.get("rotation_deg", 0.0), max(spread))})
    method = f"{best.method}({len(finishes)} starts)"
    if check.ambiguous:
        return replace(best, verification=info, method=method, degenerate=True, reason=check.reason)
    loose = best.uncertainty.get("rotation_deg", 0.0)
    if not loose <= SETTLE_DEG:  # the finish kept a pose that the images and the moments hold only loosely
        return replace(best, verification=info, method=method, degenerate=True, reason=(
            f"the intensity finish did not tighten the pose: it is fixed only to about {loose:.2g} deg"))
    return replace(best, verification=info, method=method, degenerate=False, reason="")
