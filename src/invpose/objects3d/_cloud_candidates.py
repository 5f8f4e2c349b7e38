"""The candidate poses of ``refine="icp"``: the maps between two clouds' principal frames, and for a
partial view the moment poses of the whole object's half-space cuts and their half-turns.

A view that sees part of an object has other principal axes and other moments than the whole: the
moment pose of the whole is then far off, while a cut of the whole on the side the scanner saw has the
view's moments (``docs/clouds.md``, "Candidates" and "The 50% pial crop").
"""

from __future__ import annotations

import functools
import itertools
from typing import Any

import numpy as np

from ._cut import _moments
from .icp import Cloud
from .verify import frame_candidates

#: b is a partial view of a (or a of b) when its surface is below this fraction of the other's.
PARTIAL = 0.92
#: Half-space cuts whose moments give candidates for a partial view (directions: the 26 of a cube's
#: faces, edges and corners in the whole object's principal frame, the first CUTS of them).
CUTS = 26
#: Moment order of the cuts' poses: the closed forms use orders 2 and 3 (order 4 gave the same poses to
#: the last digit on the benchmark's crops, at 2 ms more for 26 cuts).
CUT_ORDER = 3
#: The identity and a mirror (the rotoreflection candidates of a partial view's cuts, ``allow_reflection``).
MIRRORS = (np.eye(3), np.diag([1.0, 1.0, -1.0]))


def _frame(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Principal axes (columns, right-handed) and centroid of points."""
    c, _, F = _moments(x)  # the covariance's axes
    if np.linalg.det(F) < 0:
        F[:, 2] *= -1
    return F, c


def _candidates(res: Any, pa: np.ndarray, pb: np.ndarray, allow_reflection: bool = False
                ) -> list[tuple[np.ndarray, np.ndarray]]:
    """The moment pose (where it is defined) and the 24 proper maps between the principal frames of the
    inlier points (48 with the rotoreflections where they are allowed)."""
    (Fa, ca), (Fb, cb) = _frame(pa), _frame(pb)
    out = frame_candidates(Fa, ca, Fb, cb, allow_reflection=allow_reflection)
    if np.all(np.isfinite(res.rotation)):
        out.insert(0, (res.rotation, res.translation))
    return out


def _cut_candidates(a: Cloud, b: Cloud, keep: float, swap: bool, solve: Any, mirrored: bool = False
                    ) -> tuple[list[tuple[np.ndarray, np.ndarray]], list[Any]]:
    """Where b sees only part of a (its surface, :meth:`~invpose.objects3d.icp.Cloud.area` of all its
    points, is ``keep`` of a's, below :data:`PARTIAL`; ``swap``: a is the partial one): the moment
    alignment of a's half-space cuts keeping that fraction, along :data:`CUTS` directions of a's
    principal frame, onto b. A cut on the side the scanner saw has b's moments, so its moment pose is
    near the truth where the whole object's is not. ``solve(ma, mb) -> (R, t) or None``: the closed-form
    moment pose (:func:`~invpose.objects3d.align.moment_pose`, passed in by the caller). ``mirrored``:
    also the rotoreflections, from the mirrored cuts. With the poses, for each a function giving its three
    half-turns about the cut's principal axes (:func:`_turns`: the signs the third moments may not
    decide; how many are screened: ``_clouds.TURNED``)."""
    from ._moments_of import object_moments

    if keep > PARTIAL:
        return [], []
    whole, part = (b, a) if swap else (a, b)
    mp = object_moments(part.points, CUT_ORDER)
    out, turns = [], []
    dirs = np.array([d for d in itertools.product((-1.0, 0.0, 1.0), repeat=3) if any(d)]) @ _frame(whole.points)[0].T
    for u in dirs[: CUTS]:
        h = whole.points @ u
        cut = whole.points[h <= np.quantile(h, keep)]
        if len(cut) < 20:
            continue
        for M in MIRRORS[: 2 if mirrored else 1]:  # a mirrored cut's pose R' gives the rotoreflection R' M
            pose = solve(object_moments(cut @ M, CUT_ORDER), mp)
            if pose is None:  # degenerate
                continue
            R, t = pose[0] @ M, pose[1]
            out.append((R.T, -R.T @ t) if swap else (R, t))
            turns.append(functools.partial(_turns, R, t, cut, swap))
    return out, turns


def _turns(R: np.ndarray, t: np.ndarray, cut: np.ndarray, swap: bool) -> list[tuple[np.ndarray, np.ndarray]]:
    """The moment pose ``(R, t)`` of a cut followed by the three half-turns about the cut's principal axes
    (its centroid kept where the moments put it), inverted where ``swap``."""
    F, c = _frame(cut)
    out = []
    for s in ((1.0, -1.0, -1.0), (-1.0, 1.0, -1.0), (-1.0, -1.0, 1.0)):
        Rs = R @ (F * s) @ F.T
        ts = R @ c + t - Rs @ c
        out.append((Rs.T, -Rs.T @ ts) if swap else (Rs, ts))
    return out
