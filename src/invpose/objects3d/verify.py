"""An alignment of two volumes checked against the images: candidate poses scored by mutual information.

The moments give one pose; near ties, other axis signs and partial fields of view give others. Each
candidate ``x_b = R x_a + t`` is scored by the normalized mutual information (Studholme et al. 1999)
between ``a``'s intensities at a fixed sample of its foreground voxels and ``b``'s intensities
(trilinear) at the mapped points, over the samples that land inside ``b``'s field of view. Mutual
information needs no common contrast (T1 against T2, a bias field), and the score is a few thousand
samples and one joint histogram (numpy), milliseconds per candidate.

:func:`verify_alignment` scores the chosen pose and the 24 proper maps between the two objects'
principal frames (48 with reflections), and reports the contrast between the chosen pose and the
best *distinct* alternative (more than :data:`DISTINCT_DEG` away): where the images cannot tell them
apart, or an alternative explains the images better, the answer is not determined by the data and
:func:`invpose.align` says so (``degenerate``, exit code 3), instead of returning a confident number.

References
----------
.. [1] C. Studholme, D. L. G. Hill, D. J. Hawkes, "An overlap invariant entropy measure of 3D medical
   image alignment", Pattern Recognition 32(1), 71-86, 1999 (normalized mutual information).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..density import Volume
from ..rotations import angle_between

__all__ = ["Verification", "image_samples", "nmi_score", "frame_candidates", "verify_alignment"]

#: Foreground voxels of ``a`` sampled (fixed seed): enough for a 24-bin joint histogram.
SAMPLES = 4000
#: Voxels drawn at random per sample wanted (the foreground among them is kept).
DRAW = 16
#: Foreground: density above this fraction of its largest value.
FOREGROUND = 0.01
#: Bins of each intensity axis of the joint histogram.
BINS = 24
#: A candidate whose samples land inside ``b``'s field of view less often than this scores 0.
MIN_OVERLAP = 0.2
#: Candidates further apart than this (degrees, or of another parity) are distinct alternatives.
DISTINCT_DEG = 10.0
#: The images confirm a pose only where its information ``score - 1`` is at least this multiple of
#: the typical candidate's above it, ``(score - typical) / (typical - 1)``: measured on MNI152 pairs,
#: right poses 2.9-13, a wrong local optimum of the intensity finish on a slab 0.55.
MIN_GAIN = 1.0
#: The chosen pose is ambiguous when (score - best distinct alternative) is below this fraction of
#: (score - the candidates' median score): measured on MNI152 pairs, a right pose has 0.9-1.0, a slab
#: whose principal frames do not match 0.0-0.1.
AMBIGUOUS_CONTRAST = 0.25


@dataclass(frozen=True)
class Verification:
    """How well the images confirm an alignment (:func:`verify_alignment`).

    Attributes
    ----------
    metric : str
        ``"nmi"``: normalized mutual information ``(H(a) + H(b)) / H(a, b)``, 1 (independent) to 2.
    score : float
        The chosen pose's score.
    overlap : float
        Fraction of ``a``'s foreground samples that the chosen pose maps inside ``b``'s field of view.
    runner_up : float
        The best score of a distinct alternative (0 without one).
    runner_up_deg : float
        Its angle from the chosen pose, degrees.
    typical : float
        The median score of all candidates.
    contrast : float
        ``(score - runner_up) / (score - typical)``; below :data:`AMBIGUOUS_CONTRAST` the images do not
        decide, and negative means an alternative fits them better.
    gain : float
        ``(score - typical) / (typical - 1)``: how much more the images share at the chosen pose than at
        a typical candidate; below :data:`MIN_GAIN` the pose is no better than a random one.
    n_candidates : int
        Candidates scored (the chosen pose included).
    ambiguous : bool
        The images do not confirm the chosen pose.
    reason : str
        Why, when ``ambiguous``.

    Examples
    --------
    >>> from invpose.objects3d.verify import Verification
    >>> v = Verification("nmi", 1.4, 0.9, 1.1, 180.0, 1.08, 0.94, 4.0, 25, False, "")
    >>> v.as_dict()["contrast"]
    0.94
    """

    metric: str
    score: float
    overlap: float
    runner_up: float
    runner_up_deg: float
    typical: float
    contrast: float
    gain: float
    n_candidates: int
    ambiguous: bool
    reason: str

    def as_dict(self) -> dict[str, Any]:
        """The fields as plain Python values (the JSON's ``verification``).

        Returns
        -------
        dict

        Examples
        --------
        >>> from invpose.objects3d.verify import Verification
        >>> sorted(Verification("nmi", 1.4, 0.9, 1.1, 180.0, 1.08, 0.94, 4.0, 25, False, "").as_dict())[:3]
        ['ambiguous', 'contrast', 'metric']
        """
        return {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in self.__dict__.items()}


def image_samples(vol: Volume, n: int = SAMPLES, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """World positions and intensities of ``n`` foreground voxels of a volume (a fixed random sample).

    Foreground: where the density (the value above the background level, inside the mask) exceeds
    :data:`FOREGROUND` of its largest value, so that the faint tails of a smooth computed density do
    not count as object.

    Parameters
    ----------
    vol : Volume
        An in-memory volume.
    n : int
        Samples (all foreground voxels where there are fewer).
    seed : int
        Seed of the sample (the same volume gives the same sample).

    Returns
    -------
    x : ndarray of shape (n, 3)
        World coordinates (the volume's affine).
    values : ndarray of shape (n,)
        The voxels' stored values (intensities).

    Examples
    --------
    >>> from invpose.density import Volume
    >>> from invpose.objects3d.verify import image_samples
    >>> v = np.zeros((8, 8, 8)); v[2:6, 2:6, 2:6] = 1.0
    >>> x, values = image_samples(Volume(v, np.diag([2.0, 2.0, 2.0, 1.0])), n=10)
    >>> x.shape, float(values.min()), bool(x.min() >= 4.0 and x.max() <= 10.0)
    ((10, 3), 1.0, True)
    """
    data = np.asarray(vol.data)
    flat = data.reshape(-1)
    level = float(vol.background) if vol.background is not None else 0.0
    mask = None if vol.mask is None else np.asarray(vol.mask, bool).reshape(-1)
    rng = np.random.default_rng(seed)
    # draw voxels at random and keep the foreground ones (no pass over the whole grid for a sample of
    # a few thousand; the largest value is that of the draw); all of the foreground where the random
    # draw finds too little of it
    draw = np.unique(rng.integers(0, flat.size, size=min(flat.size, DRAW * n)))
    values = flat[draw]
    threshold = level + FOREGROUND * (float(values.max()) - level)
    keep = values > threshold
    if mask is not None:
        keep &= mask[draw]
    idx = draw[keep]
    if idx.size < n:
        fg = flat > threshold
        if mask is not None:
            fg &= mask
        idx = np.flatnonzero(fg)
    if idx.size > n:
        idx = np.sort(rng.choice(idx, n, replace=False))
    ijk = np.stack(np.unravel_index(idx, data.shape), axis=1).astype(float)
    x = ijk @ vol.affine[:3, :3].T + vol.affine[:3, 3]
    return x, flat[idx].astype(float)


def _bin(v: np.ndarray) -> np.ndarray:
    """Equal bins over the values' range, :data:`BINS` of them (as :func:`numpy.histogram2d` bins)."""
    lo, hi = float(v.min()), float(v.max())
    if not hi > lo:
        return np.zeros(v.shape, np.intp)
    return np.minimum(((v - lo) * (BINS / (hi - lo))).astype(np.intp), BINS - 1)


def _joint_histogram(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Counts of ``(u, v)`` in a BINS x BINS grid over each one's range (one ``bincount``)."""
    return np.bincount(_bin(u) * BINS + _bin(v), minlength=BINS * BINS).reshape(BINS, BINS).astype(float)


def _entropy(p: np.ndarray) -> float:
    q = p[p > 0]
    return float(-(q * np.log(q)).sum())


def nmi_score(samples: tuple[np.ndarray, np.ndarray], b: Volume, R: np.ndarray, t: np.ndarray
              ) -> tuple[float, float]:
    """Normalized mutual information of ``a``'s samples and ``b`` at ``R x + t``, and the overlap.

    Parameters
    ----------
    samples : (ndarray of shape (n, 3), ndarray of shape (n,))
        ``a``'s sample (:func:`image_samples`): world positions and intensities.
    b : Volume
        The other image.
    R : ndarray of shape (3, 3)
    t : ndarray of shape (3,)
        The candidate ``x_b = R x_a + t`` (world coordinates).

    Returns
    -------
    score : float
        ``(H(a) + H(b)) / H(a, b)`` over the samples inside ``b``'s grid (1 to 2); 0 when fewer than
        :data:`MIN_OVERLAP` of them are inside.
    overlap : float
        The fraction of samples inside ``b``'s grid.

    Examples
    --------
    >>> from invpose.density import Volume
    >>> from invpose.objects3d.verify import image_samples, nmi_score
    >>> rng = np.random.default_rng(1)
    >>> v = Volume(np.pad(rng.random((10, 10, 10)) + 1.0, 3))
    >>> s = image_samples(v)
    >>> right, _ = nmi_score(s, v, np.eye(3), np.zeros(3))
    >>> wrong, _ = nmi_score(s, v, np.diag([-1.0, -1.0, 1.0]), np.array([15.0, 15.0, 0.0]))
    >>> bool(right > 1.9 > 1.2 > wrong)
    True
    """
    from scipy import ndimage  # not at import: `import invpose` loads no scipy

    x, va = samples
    inv = np.linalg.inv(b.affine)
    ijk = (x @ R.T + t) @ inv[:3, :3].T + inv[:3, 3]
    inside = np.all((ijk >= 0) & (ijk <= np.array(b.shape) - 1), axis=1)
    overlap = float(inside.mean()) if len(inside) else 0.0
    if overlap < MIN_OVERLAP or inside.sum() < 2 * BINS:
        return 0.0, overlap
    vb = ndimage.map_coordinates(np.asarray(b.data, dtype=np.float32), ijk[inside].T, order=1, mode="nearest")
    p = _joint_histogram(va[inside], vb) / inside.sum()
    joint = _entropy(p.ravel())
    if joint <= 0:
        return 0.0, overlap
    return (_entropy(p.sum(1)) + _entropy(p.sum(0))) / joint, overlap


def frame_candidates(frame_a: np.ndarray, centre_a: np.ndarray, frame_b: np.ndarray, centre_b: np.ndarray,
                     allow_reflection: bool = False) -> list[tuple[np.ndarray, np.ndarray]]:
    """The rigid maps that carry one principal frame onto the other: every signed permutation of the axes.

    Parameters
    ----------
    frame_a, frame_b : ndarray of shape (3, 3)
        The objects' frames (axes as columns; :attr:`invpose.objects3d.Pose.rotation`).
    centre_a, centre_b : ndarray of shape (3,)
        Their centroids.
    allow_reflection : bool
        Also the maps with ``det R = -1`` (48 in all; else the 24 rotations).

    Returns
    -------
    list of (ndarray of shape (3, 3), ndarray of shape (3,))
        ``(R, t)`` with ``x_b = R x_a + t``.

    Examples
    --------
    >>> from invpose.objects3d.verify import frame_candidates
    >>> c = frame_candidates(np.eye(3), np.zeros(3), np.eye(3), np.ones(3))
    >>> len(c), bool(any(np.allclose(R, np.eye(3)) for R, _ in c)), len(frame_candidates(
    ...     np.eye(3), np.zeros(3), np.eye(3), np.zeros(3), allow_reflection=True))
    (24, True, 48)
    """
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            P = np.zeros((3, 3))
            P[range(3), perm] = signs
            if not allow_reflection and np.linalg.det(P) < 0:
                continue
            R = frame_b @ P @ frame_a.T
            out.append((R, centre_b - R @ centre_a))
    return out


def verify_alignment(a: Volume, b: Volume, R: np.ndarray, t: np.ndarray,
                     alternatives: list[tuple[np.ndarray, np.ndarray]],
                     samples: tuple[np.ndarray, np.ndarray] | None = None) -> Verification:
    """Score the chosen pose and its alternatives against the images; say whether the images decide.

    Parameters
    ----------
    a, b : Volume
        The two images (in memory).
    R : ndarray of shape (3, 3)
    t : ndarray of shape (3,)
        The chosen ``x_b = R x_a + t``.
    alternatives : list of (R, t)
        Other candidate poses (e.g. :func:`frame_candidates`).
    samples : (ndarray of shape (n, 3), ndarray of shape (n,)), optional
        ``a``'s sample (:func:`image_samples`), where the caller has it already.

    Returns
    -------
    Verification

    Examples
    --------
    >>> from invpose.density import Volume
    >>> from invpose.objects3d.verify import frame_candidates, verify_alignment
    >>> v = np.zeros((30, 30, 30)); v[5:25, 8:20, 10:16] = 1.0; v[5:12, 8:12, 10:13] = 3.0
    >>> a = Volume(v)
    >>> check = verify_alignment(a, a, np.eye(3), np.zeros(3), frame_candidates(np.eye(3), np.zeros(3),
    ...                                                                          np.eye(3), np.zeros(3)))
    >>> check.ambiguous, round(check.score, 3), check.n_candidates
    (False, 2.0, 25)
    """
    samples = image_samples(a) if samples is None else samples
    score, overlap = nmi_score(samples, b, R, t)
    scored = [(nmi_score(samples, b, Ra, ta)[0], angle_between(R, Ra)) for Ra, ta in alternatives]
    typical = float(np.median([score] + [s for s, _ in scored]))
    distinct = [(s, deg) for s, deg in scored if deg > DISTINCT_DEG]
    runner_up, runner_deg = max(distinct, default=(0.0, 0.0))
    spread = score - typical
    contrast = (score - runner_up) / spread if spread > 0 else (0.0 if score <= runner_up else 1.0)
    gain = (score - typical) / (typical - 1.0) if typical > 1.0 else (np.inf if score > typical else 0.0)
    reason = ""
    if score <= 0:
        reason = (f"the alignment maps only {overlap:.0%} of the first image's object into the second image's "
                  "field of view: the images do not confirm it")
    elif contrast < AMBIGUOUS_CONTRAST:
        better = "explains the images better" if runner_up > score else "explains the images about as well"
        reason = (f"a pose {runner_deg:.0f} deg away {better} (mutual information {runner_up:.3f} vs "
                  f"{score:.3f}): the images do not decide the alignment (a partial field of view, or a "
                  "symmetric object)")
    elif gain < MIN_GAIN:
        reason = (f"the images share little more at this pose than at a random one (mutual information {score:.3f}, "
                  f"typical candidate {typical:.3f}): they do not confirm the alignment")
    return Verification("nmi", float(score), overlap, float(runner_up), float(runner_deg), typical,
                        float(contrast), float(gain), 1 + len(alternatives), bool(reason), reason)
