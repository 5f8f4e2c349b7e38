"""``refine="icp"`` for meshes and point sets: the candidate search, the ICP finish, the honest outcome.

:func:`finish_by_icp` is what :func:`invpose.align` does after the moment alignment of two surfaces or
point sets when the finish is ICP (``docs/clouds.md`` has the measurements behind each number):

1. **Outliers** (point sets, before the moments: :func:`~invpose.objects3d._outliers.robust_pair`):
   scattered outliers weighted 0, so that they move neither the moment start nor the ICP.
2. **Candidates** (:mod:`invpose.objects3d._cloud_candidates`): the moment pose, the 24 proper maps
   between the two principal frames, and where one cloud is a partial view of the other the moment
   poses of half-space cuts of the whole one and their half-turns.
3. **Screening and coarse scoring** (:func:`_search`): the candidates scored where they stand by the
   trimmed distance (:func:`~invpose.objects3d.icp.trimmed_distance`, the closest half of the
   distances) on 1000 points per side, the best :data:`SCREENED` (:data:`SCREENED_PARTIAL` on a partial
   view) through :data:`COARSE_STEPS` ICP steps (on the threads a :class:`~invpose.objects3d._icp_threads.Pacer`
   times), the best :data:`CONTINUED` basins through the rest of :data:`COARSE_TOTAL`, scored in the direction
   that scores better (a partial view is explained by the whole, not the other way round).
4. **Finish**: the best and the best distinct alternative refined on 5000 points (an alternative
   already clearly worse, :data:`CLEAR_LOSER`, is measured where it is), the best finished on all
   points, on both clouds smoothed alike where both are noisy. A noisy cloud against a clean one is
   smoothed before the search (:class:`~invpose.objects3d._cloud_levels.Levels`: the three densities
   and the noise).
5. **Outcome**: the overlap of the two clouds at the pose (the fraction of each within a few median
   distances of the other), the ambiguity (the fraction of points the best distinct alternative brings
   within :data:`AMBIGUITY_MEDIAN` median distances, over the pose's own; above :data:`AMBIGUOUS` the
   pose is undetermined: a symmetric object, or a partial view that does not decide, reported as
   degenerate), and the calibrated uncertainty (:mod:`invpose.objects3d._icp_uncertainty`).
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from ..density import Density, Mesh, PointSet
from ..rotations import angle_between
from ._cloud_candidates import _candidates, _cut_candidates
from ._cloud_levels import SMOOTHING, SMOOTHING_PASSES, Levels, subsample
from ._icp_uncertainty import icp_uncertainty
from ._icp_threads import Pacer
from .icp import FINE_NEIGHBOURS, NEIGHBOURS, SAMPLES, TRIM, Cloud, backend, cloud_points, register, trimmed_distance

#: ``refine="auto"`` finishes point sets of at least this many points by ICP.
MIN_POINTS = 100
#: ICP steps of each screened candidate on the coarse subsample: every one gets the first
#: :data:`COARSE_STEPS`, the best :data:`CONTINUED` of them (more than :data:`SAME_DEG` apart) the
#: rest of :data:`COARSE_TOTAL` (on the benchmark's 60 pairs 4 basins gave the same results as 8, and
#: so did 3, but 3 turned one of 72 held-out 50% crops into a confident wrong pose; 3 + 3 steps lost two
#: benchmark pairs to exit 3). 2 + 6 steps: the benchmark's results and the 200 other held-out pairs'
#: as 3 + 5, on the 72 held-out 50% crops 67 right, 5 exit 3, none wrong against 65 / 6 / 1; 1 + 7: 63 /
#: 7 / 2 (``docs/clouds.md``).
COARSE_STEPS = 2
COARSE_TOTAL = 8
CONTINUED = 4
#: Candidates screened at their start, without ICP steps: the best :data:`SCREENED` (more than
#: :data:`SAME_DEG` apart) by the trimmed distance on the coarse clouds go on to the ICP steps. Measured on
#: the benchmark's 60 pairs: 8 (and 6, and 5) gave the same successes, exits and ambiguities as all 25-51;
#: on 72 held-out 50% crops (seeds 2-25) 6 with 3 basins gave two more confident wrong poses than 8 with 4.
SCREENED = 8
#: Candidates screened where one cloud is a partial view of the other (the cut candidates and their
#: turns: ranked where they stand, the right one is further down than on a full view, :data:`TURNED`).
SCREENED_PARTIAL = 16
#: Candidates within this angle (degrees) after the first steps are in one basin: only the better goes on.
SAME_DEG = 2.0
#: Largest pair distance of the coarse ICP, as a fraction of the bounding-box diagonal.
COARSE_REACH = 0.1
#: Distinct candidates refined on the medium subsample: the best (finished on all points) and the
#: alternative whose inliers measure the ambiguity (a second alternative changed no result).
FINISHED = 2
#: An alternative whose coarse trimmed distance is above this multiple of the best's is not refined on
#: the medium subsample (its ambiguity is measured at its coarse pose: far below :data:`AMBIGUOUS`).
CLEAR_LOSER = 1.5
#: ICP steps of the best candidate on the medium subsample (10 gave the benchmark's results as 20: the
#: last ICP on all points goes on from there).
MEDIUM_STEPS = 10
#: ICP steps of the alternatives on the medium subsample (they only measure the ambiguity; 8 gave the
#: benchmark's ambiguities to 0.01 and the same exits as 20).
ALTERNATIVE_STEPS = 8
#: The medium steps converge when a step turns by less than this (degrees): the last ICP on all points
#: takes the precision from there. 3e-3 against 1e-4: the same results on the benchmark and on the 272
#: held-out pairs (errors to the digit, ambiguities within 0.01), 2% less time.
MEDIUM_TOL_DEG = 3e-3
#: At most this many steps of the last ICP on all points (10 gave the benchmark the results of 20),
#: converged when a step turns by less than :data:`FINE_TOL_DEG` degrees (3e-4: the same errors as 1e-4
#: to 1e-5 deg, a step less).
FINE_STEPS = 10
FINE_TOL_DEG = 3e-4
#: The same on smoothed noisy clouds (:data:`~invpose.objects3d._cloud_levels.NOISY`): their poses are good
#: to 0.05-0.3 deg and GICP steps on in ever smaller moves, all :data:`FINE_STEPS` of them at 3e-4. 3e-3:
#: the benchmark's noisy median errors 0.0773 and 0.185 deg against 0.0772 and 0.184, every held-out
#: result the same.
NOISY_TOL_DEG = 3e-3
#: The axis signs of a cut's moment pose come from its third moments, which a cut whose halves look alike
#: does not decide (the pial surface's 50% crop, seed 1: the moment pose of the cut nearest the scanner's
#: side was a half-turn from the truth, and no candidate started within 30 deg of it). The cuts among the
#: best :data:`TURNED` screened candidates have their three half-turns about the cut's principal axes
#: screened too, and the best :data:`TURNS_KEPT` of those (distinct) go on beside the screened candidates
#: (in their place they displaced the 8th, which was the right one on a held-out 50% bunny crop).
#: Measured on 72 held-out 50% crops (seeds 2-25, ``docs/clouds.md``): the turns of the best 4 cuts, 2
#: kept, with 8 screened: 60 right, 11 exit 3, 1 wrong; all screened cuts' turns, 8 kept, with 16
#: screened (:data:`SCREENED_PARTIAL`): 65 / 6 / 1, at 0.22 against 0.19 s a pair; no screening at all:
#: 66 / 5 / 1 at 0.35 s.
TURNED = 16
TURNS_KEPT = 8
#: Candidates further apart than this (degrees) are distinct alternatives.
DISTINCT_DEG = 10.0
#: Pair distances of the finish: this multiple of the median distance at the coarse pose (and at
#: least :data:`REACH_SPACING` sampling distances).
REACH_MEDIAN = 3.0
REACH_SPACING = 3.0
#: A point is "in the overlap" within this multiple of the median distance at the final pose.
OVERLAP_MEDIAN = 3.0
#: The better-explained cloud has at least this fraction in the overlap on every right pose of the
#: benchmark (0.99-1.00; a wrong 50% crop pose of a held-out rabbit seed: 0.92): below it a warning says
#: neither lies on the other (not degenerate: two scans that each see their own part are a real case).
EXPLAINED = 0.95
#: The ambiguity compares the points within this multiple of the median distance at the best pose: 1.0
#: (1.5 before the cuts' half-turns, :data:`TURNED`, which found on the rabbit's 50% crop, seed 1, an
#: alternative a half-turn away bringing 63% of its points within 1.5 medians against the pose's 78%,
#: 0.81; within 1.0 median 0.73, while a symmetric object's alternative fits as well at any distance: the
#: ellipsoid's 0.98-1.02). The closer distance also lowers the ambiguity of some wrong poses (a 74 deg
#: wrong pose of the pial 50% crop without the cut candidates: 0.83 at 1.5, 0.77 at 1.0).
AMBIGUITY_MEDIAN = 1.0
#: Where the best distinct alternative brings more than this multiple of the chosen pose's points within
#: that distance, it is taken instead (the trimmed distance, half the points, chose a pose that explains
#: fewer of them; measured: two decimated held-out rabbits read 1.5-1.6 and exited 3).
SWAP = 1.2
#: The pose is undetermined when the best distinct alternative brings more than this fraction of its
#: points within that distance (calibrated in ``docs/clouds.md``).
AMBIGUOUS = 0.8


#: Two meshes whose invariant distance (``Alignment.invariant_distance``) is at most this are copies: the
#: moment answer is exact (1e-11 deg; or rightly degenerate, a symmetric copy) and kept. Measured: an
#: exact copy 4e-15, a copy through float32 vertices (STL) 2e-7 to 3e-7; a remeshed copy 0.0014 at half
#: the faces, 0.0048 at a tenth; a cropped part 0.18-0.42. Above it the ICP finish takes over
#: (``docs/clouds.md``: the moments were 9-30 deg off on crops to 97-75%, 0.04-3.1 deg on remeshed
#: copies; the ICP 0.002-0.005 and 0.003-0.6), unless the surfaces confirm none of its poses (degenerate:
#: no match, or ambiguous): two different shapes keep the moments' best fit, with a warning.
MESH_EXACT = 1e-5
#: The pose is not a match where the trimmed distance at the end (:func:`_trimmed` on the medium clouds)
#: exceeds this many sampling distances (the larger cloud spacing of the two: :meth:`Cloud.spacing`).
#: Measured (``docs/clouds.md``): every right pose of the benchmark's 66 reads 0.39-1.26 (noise and
#: outliers included: both the distances and the spacing grow with the noise; 1.09-1.14 with 2-5% noise),
#: two views that each see 70% of the bunny or the rabbit 1.49-1.51; two different objects (the bunny,
#: rabbit, pial and ellipsoid against each other, 12 pairs) 2.9-6.9, wrong poses of two views that share
#: 10-40% of the object 2.2-3.9 (but the rabbit's 180 deg flips of such views 1.51: not caught).
MISMATCH = 2.0


def default_finish(da: Density, db: Density) -> str:
    """``refine="auto"``: ``"icp"`` for a point set without weights (a scan or a sampled surface) against
    a point set or a mesh; ``"moments+icp"`` for two meshes (finished by ICP on their surfaces, a part of
    the mesh or a remeshed copy, except where the two are copies, :data:`MESH_EXACT`, or the surfaces
    confirm no pose: then the moments); ``"moments"`` otherwise (volumes, weighted point sets: densities;
    point sets of fewer than :data:`MIN_POINTS` points: too few for local planes).

    Parameters
    ----------
    da, db : Volume, Mesh or PointSet

    Returns
    -------
    str

    Examples
    --------
    >>> from invpose.density import PointSet
    >>> from invpose.objects3d._clouds import default_finish
    >>> x = np.random.default_rng(0).random((200, 3))
    >>> w = np.ones(200)
    >>> default_finish(PointSet(x), PointSet(x)), default_finish(PointSet(x, w), PointSet(x, w))
    ('icp', 'moments')
    """
    if isinstance(da, Mesh) and isinstance(db, Mesh):
        return "moments+icp"
    kinds = [(isinstance(d, PointSet) and d.weights is None, isinstance(d, Mesh) or (
        isinstance(d, PointSet) and len(d.points) >= MIN_POINTS)) for d in (da, db)]
    return "icp" if any(scan for scan, _ in kinds) and all(cloud for _, cloud in kinds) else "moments"


def _score(Ra: np.ndarray, ta: np.ndarray, a: Cloud, b: Cloud) -> tuple[float, bool]:
    """The trimmed distance of the pose, in the better direction (True: b's points to a)."""
    ab, _ = trimmed_distance(a.points @ Ra.T + ta, b)
    ba, _ = trimmed_distance((b.points - ta) @ Ra, a)
    return (ba, True) if ba < ab else (ab, False)


def _distances(R: np.ndarray, t: np.ndarray, a: Cloud, b: Cloud, from_b: bool) -> np.ndarray:
    """Each point's distance to the other cloud at the pose: b's points to a (``from_b``), else a's to b."""
    return (trimmed_distance((b.points - t) @ R, a)[1] if from_b else trimmed_distance(a.points @ R.T + t, b)[1])


def _trimmed_many(poses: list[tuple[np.ndarray, np.ndarray]], a: Cloud, b: Cloud, from_b: bool) -> list[float]:
    """The trimmed distance of each pose (as :func:`_distances` then :func:`_trimmed`), the points of all
    poses in one nearest-neighbour query (one call instead of one per pose: 3x faster for 51 poses of
    1000 points)."""
    src, target = (b, a) if from_b else (a, b)
    moved = [(src.points - t) @ R if from_b else src.points @ R.T + t for R, t in poses]
    d = target.nearest(np.concatenate(moved)).reshape(len(poses), len(src))
    return [_trimmed(row) for row in d]


def _trimmed(d: np.ndarray) -> float:
    k = max(1, int(round(TRIM * len(d))))
    return float(np.partition(d, k - 1)[:k].mean())


def _reach(d: np.ndarray, spacing: float) -> float:
    """Largest pair distance of an ICP from a pose whose distances are ``d``."""
    return max(REACH_MEDIAN * float(np.median(d)), REACH_SPACING * spacing)


def _icp(a: Cloud, b: Cloud, R: np.ndarray, t: np.ndarray, reach: float, steps: int, from_b: bool,
         tol_deg: float = 1e-4, threads: int | None = None) -> tuple[np.ndarray, np.ndarray, str]:
    """ICP of a onto b, run from b's points onto a's where b is the better-explained side."""
    if from_b:
        s = register(b, a, R.T, -R.T @ t, max_distance=reach, iterations=steps, tol_deg=tol_deg, num_threads=threads)
        return s.rotation.T, -s.rotation.T @ s.translation, s.engine
    s = register(a, b, R, t, max_distance=reach, iterations=steps, tol_deg=tol_deg, num_threads=threads)
    return s.rotation, s.translation, s.engine


def _search(cands: list[tuple[np.ndarray, np.ndarray]], levels: Levels, from_b: bool,
            kept: list[tuple[np.ndarray, np.ndarray]] | None = None, turns: dict[int, Any] | None = None, *,
            pace: Pacer) -> list[tuple[float, np.ndarray, bool, np.ndarray, np.ndarray]]:
    """Steps 3-4 of the module docstring: every candidate through a short ICP on the coarse clouds
    (:data:`COARSE_STEPS`, the best :data:`CONTINUED` basins to :data:`COARSE_TOTAL`), the best
    :data:`FINISHED` distinct ones refined on the medium clouds (clear losers, :data:`CLEAR_LOSER`, left at
    their coarse pose); ``(trimmed distance, distances, from_b, R, t)`` of those, best first. The first
    steps run from the side with less surface onto the other (``from_b``: b's; a partial view onto the
    whole). The poses ``kept`` (an ``init=`` pose) pass the screening whatever their score. ``turns``:
    functions giving more poses of some candidates (by index: a cut's half-turns), screened where the
    candidate is among the best :data:`TURNED` of them that pass the screening, the best
    :data:`TURNS_KEPT` of those going on beside them. ``pace``: the :class:`~invpose.objects3d._icp_threads.Pacer`
    whose block the search runs in (it times the first steps for the small clouds' threads)."""
    ca, cb = levels.coarse
    reach = COARSE_REACH * levels.diag
    turns = turns or {}
    limit = SCREENED_PARTIAL if turns else SCREENED  # a partial view's candidates rank worse where they stand
    if limit and len(cands) > limit:
        zero = sorted(zip(_trimmed_many(cands, ca, cb, from_b), [from_b] * len(cands), *zip(*cands),
                          range(len(cands))), key=lambda c: c[0])
        best = _distinct(zero, SAME_DEG, limit)
        more = [p for c in [c for c in best if c[4] in turns][:TURNED] for p in turns[c[4]]()]
        if more and TURNS_KEPT:  # the best turns go on beside the screened ones (they would displace the 8th)
            turned = sorted(zip(_trimmed_many(more, ca, cb, from_b), [from_b] * len(more), *zip(*more),
                                [-1] * len(more)), key=lambda c: c[0])
            best += _distinct(best + turned, SAME_DEG, len(best) + TURNS_KEPT)[len(best):]
        cands = [(c[2], c[3]) for c in best] + list(kept or [])
    else:
        cands = cands + [p for f in turns.values() for p in f()]
    ca.prepare(), cb.prepare()  # their planes made before the Pacer times the first steps
    stepped = [pace.run(lambda n, R=R, t=t: _icp(ca, cb, R, t, reach, COARSE_STEPS, from_b, threads=n)[:2])
               for R, t in cands]
    first = sorted(zip(_trimmed_many(stepped, ca, cb, from_b), [from_b] * len(stepped), *zip(*stepped)),
                   key=lambda c: c[0])  # scored in that direction only; both from the continued steps on
    scored = []
    for _, from_b, R, t in _distinct(first, SAME_DEG, CONTINUED):
        R1, t1, _ = _icp(ca, cb, R, t, reach, COARSE_TOTAL - COARSE_STEPS, from_b)
        scored.append((*_score(R1, t1, ca, cb), R1, t1))
    scored.sort(key=lambda c: c[0])
    kept = _distinct(scored, DISTINCT_DEG, FINISHED)
    ma, mb = levels.medium
    out = []
    for i, (score, from_b, R, t) in enumerate(kept):
        if i == 0 or score <= CLEAR_LOSER * kept[0][0]:
            R, t, _ = _icp(ma, mb, R, t, _reach(_distances(R, t, ma, mb, from_b), levels.spacing),
                           MEDIUM_STEPS if i == 0 else ALTERNATIVE_STEPS, from_b, MEDIUM_TOL_DEG)
        d = _distances(R, t, ma, mb, from_b)
        out.append((_trimmed(d), d, from_b, R, t))
    return sorted(out, key=lambda c: c[0])


def _ambiguity(medium: list[tuple[float, np.ndarray, bool, np.ndarray, np.ndarray]], ma: Cloud, mb: Cloud,
               diag: float) -> tuple[float, float, float, int | None]:
    """The ambiguity of the first of ``medium`` (``(score, distances, from_b, R, t)``): the most points a
    distinct other one brings within :data:`AMBIGUITY_MEDIAN` median distances of the first's, over the
    first's own; with that distance, the first's inlier fraction and the index of that other (None)."""
    _, d_best, from_b, R, _ = medium[0]
    near = AMBIGUITY_MEDIAN * max(float(np.median(d_best)), 1e-9 * diag)  # an exact copy: its own points
    inliers = float(np.mean(d_best <= near))
    alts = [(float(np.mean(_distances(Ro, to, ma, mb, from_b) <= near)), i)
            for i, (_, _, _, Ro, to) in enumerate(medium) if i and angle_between(Ro, R) > DISTINCT_DEG]
    alt_inliers, alt = max(alts, default=(0.0, None))
    return (alt_inliers / inliers if inliers > 0 else 1.0), near, inliers, alt


def _prepared(cloud: Cloud | None, points: np.ndarray, engine: str) -> Cloud:
    """``cloud`` where it holds these very points on this engine (:func:`robust_pair`'s), else a new one."""
    if cloud is not None and cloud.given is points and cloud.engine == engine:
        return cloud
    return Cloud(points, engine, FINE_NEIGHBOURS, ordered=True)


def _distinct(scored: list[tuple[float, bool, np.ndarray, np.ndarray]], deg: float, n: int
              ) -> list[tuple[float, bool, np.ndarray, np.ndarray]]:
    """The first ``n`` of ``(score, from_b, R, t)`` (best first) that are more than ``deg`` degrees from
    every one kept before them."""
    kept: list[tuple[float, bool, np.ndarray, np.ndarray]] = []
    mats, parity = np.empty((n, 3, 3)), np.empty(n)
    cos = np.cos(np.radians(deg))
    for c in scored:  # the angle of K^T R is above deg where (trace - 1) / 2 < cos(deg), or the parities differ
        sign = np.sign(np.linalg.det(c[2]))
        m = len(kept)
        if m == 0 or np.all((parity[:m] != sign) | ((np.einsum("kij,ij->k", mats[:m], c[2]) - 1) / 2 < cos)):
            mats[m], parity[m] = c[2], sign
            kept.append(c)
        if len(kept) == n:
            break
    return kept


def finish_by_icp(res: Any, da: Density, db: Density, removed: dict[str, float], allow_reflection: bool,
                  extra: list[tuple[np.ndarray, np.ndarray]] | None = None, *, solve: Any,
                  prepared: dict[str, Cloud | None] | None = None) -> Any:
    """The moment alignment ``res`` of two meshes or point sets, finished by ICP (module docstring).

    Parameters
    ----------
    res : Alignment
        The moment alignment.
    da, db : Mesh or PointSet
        As :func:`robust_pair` gave them (the moments of ``res`` are theirs).
    removed : dict
        The outlier fractions :func:`robust_pair` removed.
    allow_reflection : bool
        The rotoreflections are candidates too: the 24 between the principal frames and those of a
        partial view's mirrored cuts.
    extra : list of (R, t), optional
        More candidate poses (the ``init=`` pose of :func:`invpose.align`).
    solve : callable, keyword-only
        ``solve(ma, mb) -> (R, t) or None``: the closed-form moment pose the half-space cuts of a partial
        view are aligned by (:func:`~invpose.objects3d.align.moment_pose`; None where degenerate).
    prepared : dict, keyword-only, optional
        :func:`robust_pair`'s Clouds, used where they hold the very points the finish takes.

    Returns
    -------
    Alignment
    """
    warnings = [w for w in res.warnings if "may not be congruent" not in w and "almost as well" not in w]
    engine = backend()
    pa, pb = cloud_points(da, SAMPLES), cloud_points(db, SAMPLES)  # a point set's outliers (weight 0) are left out
    fa, fb = (_prepared((prepared or {}).get(k), p, engine) for k, p in (("a", pa), ("b", pb)))
    levels = Levels.of(fa, fb)
    fa, fb = levels.full  # a noisy scan against a clean surface: smoothed (Levels.of)
    start = [(res.rotation, res.translation)] if np.all(np.isfinite(res.rotation)) else []
    n = min(len(fa), len(fb))  # the surfaces compared at one density (the estimate's bias depends on it)
    area_a, area_b = subsample(fa, n).area(), subsample(fb, n).area()
    keep, swap = min(area_a, area_b) / max(area_a, area_b), area_a < area_b
    cuts, turned = _cut_candidates(*levels.coarse, keep, swap, solve, allow_reflection)
    cands = _candidates(res, pa, pb, allow_reflection) + list(extra or [])
    turns = {len(cands) + i: f for i, f in enumerate(turned)}
    cands += cuts
    with Pacer() as pace:  # the threads, timed on the first candidates' steps (_icp_threads)
        medium = _search(cands, levels, from_b=not swap, kept=extra, turns=turns, pace=pace)
        return _finish(res, medium, levels, start, warnings, removed, len(cands))


def _finish(res: Any, medium: list[tuple[float, np.ndarray, bool, np.ndarray, np.ndarray]], levels: Levels,
            start: list[tuple[np.ndarray, np.ndarray]], warnings: list[str], removed: dict[str, float],
            candidates: int) -> Any:
    """Step 5 of the module docstring after the search's ``medium`` (best first): the ambiguity, the
    overlap, the last ICP on all points, the uncertainty, the warnings and the outcome."""
    (fa, fb), (ma, mb), diag, noisy = levels.full, levels.medium, levels.diag, levels.noisy
    ambiguity, near, inliers, alt = _ambiguity(medium, ma, mb, diag)
    if ambiguity > SWAP and alt is not None:  # the alternative explains clearly more points: it is the pose
        medium = [medium[alt]] + [c for i, c in enumerate(medium) if i != alt]
        ambiguity, near, inliers, alt = _ambiguity(medium, ma, mb, diag)
    _, d_best, from_b, R, t = medium[0]
    tau = OVERLAP_MEDIAN * max(float(np.median(d_best)), levels.spacing)
    alt_inliers = ambiguity * inliers
    alt_deg = angle_between(medium[alt][3], R) if alt is not None else 0.0
    alt_mirrored = alt is not None and bool(np.linalg.det(medium[alt][3]) * np.linalg.det(R) < 0)
    other = _distances(R, t, ma, mb, not from_b)
    overlap = {"a": float(np.mean((other if from_b else d_best) <= tau)),
               "b": float(np.mean((d_best if from_b else other) <= tau))}
    fine_spacing = max(fa.spacing(), fb.spacing())
    fine = tuple(c.smoothed(SMOOTHING, SMOOTHING_PASSES, NEIGHBOURS) for c in (fa, fb)) if noisy else (fa, fb)
    reach = _reach(d_best, fine_spacing)
    tol = NOISY_TOL_DEG if noisy or levels.smoothed else FINE_TOL_DEG
    R, t, engine = _icp(*fine, R, t, reach, FINE_STEPS, from_b, tol)
    uncertainty = icp_uncertainty(levels.raw[0].given, levels.raw[1], R, t, reach)  # calibrated a onto b, raw points
    best = _trimmed(_distances(R, t, ma, mb, from_b))  # both on the medium subsample (the same points)
    before = _trimmed(_distances(*start[0], ma, mb, from_b)) if start else float("nan")
    moved = angle_between(start[0][0], R) if start else float("nan")
    if max(overlap.values()) < EXPLAINED:
        warnings.append(f"neither cloud lies wholly on the other at this pose ({overlap['a']:.0%} of a and "
                        f"{overlap['b']:.0%} of b within reach): where one is a part of the other the pose is "
                        "suspect (a wrong basin); two views that each see their own part can be right")
    elif min(overlap.values()) < 0.9:
        warnings.append(f"the clouds overlap on {overlap['a']:.0%} of a and {overlap['b']:.0%} of b at this pose: "
                        "a partial view, aligned on the shared part")
    reason = ""
    spacings = best / max(fine_spacing, 1e-12 * diag)  # repeated points: no spacing
    if spacings > MISMATCH:
        reason = (f"the surfaces do not match at the best pose found: the closest half of the points lie {best:.3g} "
                  f"from the other cloud on average, {spacings:.1f} sampling distances (a right pose: about 1): "
                  "different objects, or views that share less than half their surface")
    elif ambiguity > AMBIGUOUS:
        what = "its mirror image" if alt_mirrored else f"a pose {alt_deg:.0f} deg away"
        reason = (f"{what} fits the surfaces about as well ({alt_inliers:.0%} of the points within {near:.3g} "
                  f"against {inliers:.0%}): a {'mirror-' if alt_mirrored else ''}symmetric object, or a partial "
                  "view that does not decide the pose")
    info = {"method": "icp", "metric_before": before, "metric_after": best, "moved_deg": moved,
            "moved_mm": float(np.linalg.norm(t - start[0][1])) if start else None, "backend": engine,
            "moments": res.refine, "candidates": candidates, "ambiguity": float(ambiguity),
            "moments_ambiguity": float(res.ambiguity), "overlap": overlap, "outliers": dict(removed),
            "spacings": float(spacings),
            "points": [len(fa), len(fb)], "smoothed": ["a", "b"] if noisy else list(levels.smoothed)}
    return replace(res, rotation=R, translation=t, reflection=bool(np.linalg.det(R) < 0), ambiguity=float(ambiguity),
                   method=res.method + "+icp", degenerate=bool(reason), reason=reason,
                   warnings=tuple(warnings), refine=info, uncertainty=uncertainty)
