"""Candidate poses for a scan whose field of view cuts the object: which part of the other scan it saw.

A slab, or a scan whose top was not imaged, holds the part of the object on one side of a plane: its
grid's face where the object touches the border. The moments of that part and of the whole object
share no principal frame, so none of the frame permutations is near the truth (70-165 deg off on a
55% slab moved by 40 or 120 deg), and the field-of-view iteration (:mod:`invpose.objects3d.overlap`)
has no start in its basin. The cut part is found instead: its support has a volume (mm^3, invariant
under a rigid motion) that fixes, for each direction ``n`` of a sphere of directions, the plane that
cuts off the same volume of the whole object's support; the part on the ``+n`` side whose second
moments (the eigenvalues of its covariance, rotation invariants) best match the cut scan's gives
candidate rotations between the two principal frames, kept where they carry the cut's normal onto
the grid face that made it. The images then choose (:mod:`invpose.objects3d._volume_check`).

This is what no registration library offers for a partial field of view without an initial pose; it
costs ~0.1-0.3 s and runs only where the moment pose is not confirmed and one support is clearly
smaller than the other.
"""

from __future__ import annotations

import itertools

import numpy as np

from .._accel import column_mean
from ..density import Volume

__all__ = ["cut_candidates"]

#: The smaller support must hold at most this fraction of the larger one's volume.
MAX_KEPT = 0.95
#: A face of the grid cuts the object where the support fills at least this fraction of the largest
#: cross-section of the support along that axis.
CUT_FACE = 0.25
#: Points of the larger support used to find the plane, and directions tried.
POINTS = 8_000
DIRECTIONS = 600
#: Directions whose part matches the cut scan's second moments best, turned into candidates.
BEST_DIRECTIONS = 6
#: A candidate rotation must carry the cut's normal within this angle (deg) of the grid face's normal.
NORMAL_DEG = 25.0


def _points(s: Volume) -> np.ndarray:
    idx = np.argwhere(np.asarray(s.data) > 0.5).astype(float)
    return idx @ s.affine[:3, :3].T + s.affine[:3, 3]


def _cut_face(s: Volume) -> np.ndarray | None:
    """The outward world normal (3,) of the grid face that cuts the support most, or None."""
    data = np.asarray(s.data) > 0.5
    best, normal = 0.0, None
    for axis in range(3):
        sections = data.sum(axis=tuple(k for k in range(3) if k != axis))
        top = float(sections.max())
        for end, sign in ((0, -1.0), (-1, 1.0)):
            share = float(sections[end]) / top if top > 0 else 0.0
            if share >= CUT_FACE and share > best:
                n = s.affine[:3, axis] * sign
                best, normal = share, n / np.linalg.norm(n)
    return normal


def _directions(n: int) -> np.ndarray:
    """``n`` nearly uniform unit vectors (a Fibonacci sphere), shape (n, 3)."""
    k = np.arange(n) + 0.5
    z = 1 - 2 * k / n
    phi = np.pi * (1 + 5 ** 0.5) * k
    r = np.sqrt(1 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _moments(pts: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Centroid (3,), covariance eigenvalues (3,) ascending and eigenvectors (3, 3) of points (N, 3)."""
    c = column_mean(pts)
    d = pts - c
    w, V = np.linalg.eigh(d.T @ d / (len(pts) - 1))  # np.cov's, 5x faster
    return c, np.maximum(w, 1e-12), V


def _frames(Vp: np.ndarray, Vx: np.ndarray) -> list[np.ndarray]:
    """The proper rotations carrying the frame ``Vp`` onto ``Vx`` axis by axis, any signs (4)."""
    out = []
    for signs in itertools.product((1.0, -1.0), repeat=3):
        R = Vx @ np.diag(signs) @ Vp.T
        if np.linalg.det(R) > 0:
            out.append(R)
    return out


def cut_candidates(sa: Volume, sb: Volume) -> list[tuple[np.ndarray, np.ndarray]]:
    """Poses ``x_b = R x_a + t`` where one scan's field of view cuts the object (see the module text).

    Parameters
    ----------
    sa, sb : Volume
        The two scans' supports (0/1 densities, :func:`invpose.objects3d._volume_check.support`).

    Returns
    -------
    list of (ndarray of shape (3, 3), ndarray of shape (3,))
        Best first; empty where neither support is clearly smaller or the smaller one has no cut face.

    Examples
    --------
    >>> from invpose.datasets import sample_blobs
    >>> from invpose.density import Volume
    >>> from invpose.objects3d._cut import cut_candidates
    >>> from invpose.rotations import angle_between
    >>> a = sample_blobs("asymmetric", (48, 48, 48), 1.0).sample((48, 48, 48), np.eye(4), np.float64)
    >>> full = Volume((a.data > 0.05).astype(np.float32))
    >>> cut = Volume(np.ascontiguousarray(full.data[:, :, :24]))  # the scan stops half way up
    >>> min(angle_between(R, np.eye(3)) for R, _ in cut_candidates(full, cut)) < 5.0
    True
    """
    va = float(np.asarray(sa.data).sum()) * abs(np.linalg.det(sa.affine[:3, :3]))
    vb = float(np.asarray(sb.data).sum()) * abs(np.linalg.det(sb.affine[:3, :3]))
    if min(va, vb) <= 0 or min(va, vb) > MAX_KEPT * max(va, vb):
        return []
    partial_is_b = vb < va
    whole, part = (sa, sb) if partial_is_b else (sb, sa)
    face = _cut_face(part)
    if face is None:
        return []
    keep = min(va, vb) / max(va, vb)
    pts = _points(whole)
    if len(pts) > POINTS:
        pts = pts[np.random.default_rng(0).choice(len(pts), POINTS, replace=False)]
    cx, wx, Vx = _moments(_points(part))
    dirs = _directions(DIRECTIONS)
    proj = pts @ dirs.T  # (N, D)
    level = np.quantile(proj, 1.0 - keep, axis=0)
    kept = proj >= level
    K = kept.astype(np.float64)
    count = K.sum(0)
    mean = (pts.T @ K) / count  # (3, D)
    pairs = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]
    second = np.stack([(pts[:, i] * pts[:, j]) @ K for i, j in pairs]) / count  # (6, D)
    cov = np.empty((len(dirs), 3, 3))
    for (i, j), row in zip(pairs, second):
        cov[:, i, j] = cov[:, j, i] = row - mean[i] * mean[j]
    wp = np.maximum(np.linalg.eigvalsh(cov), 1e-12)  # (D, 3) ascending
    scores = np.linalg.norm(np.log(wp) - np.log(wx), axis=1)
    out: list[tuple[float, np.ndarray, np.ndarray]] = []
    for j in np.argsort(scores)[:BEST_DIRECTIONS]:
        cp, _, Vp = _moments(pts[kept[:, j]])
        for R in _frames(Vp, Vx):  # whole -> part
            # the removed side (-n) of the whole must land beyond the cut face of the part's grid
            if np.degrees(np.arccos(np.clip(-(R @ dirs[j]) @ face, -1, 1))) <= NORMAL_DEG:
                out.append((scores[j], R, cx - R @ cp))
    out.sort(key=lambda s: s[0])
    if partial_is_b:
        return [(R, t) for _, R, t in out]
    return [(R.T, -R.T @ t) for _, R, t in out]  # part (a) -> whole (b) inverted: x_b = R^T (x_a - t)
