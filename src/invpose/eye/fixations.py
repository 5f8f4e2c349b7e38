"""Eye-tracker samples averaged into fixations (a velocity threshold, I-VT).

The rule (``docs/listing.md``, Salvucci & Goldberg's I-VT (ETRA 2000) on the gaze direction):

1. the gaze of every sample is ``g_i = q_i (1, 0, 0) q_i^-1`` (torsion does not enter: trackers
   measure it far more noisily than the gaze, and a torsional drift is not a saccade);
2. its velocity is Engbert & Kliegl's five-sample estimate (Vision Res. 43, 2003), written for
   uneven sampling: ``|g_{i+2} + g_{i+1} - g_{i-1} - g_{i-2}| / (t_{i+2} + t_{i+1} - t_{i-1} - t_{i-2})``
   (radians per second for small steps; indices clipped at the ends). Against consecutive differences
   it divides the velocity noise of white tracker noise by about four;
3. a sample is a fixation sample when it and its neighbours in that window are present (not NaN) and
   its velocity is at most ``velocity_threshold`` (deg/s);
4. a fixation is a maximal run of consecutive fixation samples without a time step longer than
   ``max_gap`` (default three times the median step: a longer one is a blink or lost track), lasting
   at least ``min_duration`` seconds (``t_last - t_first``); shorter runs are dropped;
5. its orientation is the quaternion mean of its samples (scipy ``Rotation.mean``: the rotation
   nearest in the chordal L2 sense, independent of the quaternions' signs).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

from ..errors import InputError
from ._quat import C_S, qrotate

#: Default gaze-velocity threshold, degrees per second (I-VT's usual 30 deg/s).
VELOCITY_THRESHOLD = 30.0
#: Default shortest fixation, seconds.
MIN_DURATION = 0.1


@dataclass(frozen=True)
class Fixations:
    """Fixations found in a recording (:func:`average_fixations`).

    Attributes
    ----------
    quaternions : ndarray of shape (k, 4)
        Mean orientation of each fixation (scalar first, eye -> head, ``w >= 0``).
    start, end : ndarray of shape (k,)
        Time of each fixation's first and last sample (seconds).
    n_samples : ndarray of shape (k,), int
        Samples averaged into each fixation.
    n_used : int
        Samples in fixations (of ``n_total``).
    n_total : int
        Samples in the recording, missing ones included.

    Examples
    --------
    >>> from invpose.eye import average_fixations, simulate_recording
    >>> rec = simulate_recording(3, seed=0)
    >>> fix = average_fixations(rec.quaternions, rec.time)
    >>> fix.quaternions.shape, fix.n_total == len(rec.time), bool(fix.n_used <= fix.n_total)
    ((3, 4), True, True)
    """

    quaternions: np.ndarray
    start: np.ndarray
    end: np.ndarray
    n_samples: np.ndarray
    n_used: int
    n_total: int


def average_fixations(
    quaternions: np.ndarray,
    time: np.ndarray,
    *,
    velocity_threshold: float = VELOCITY_THRESHOLD,
    min_duration: float = MIN_DURATION,
    max_gap: float | None = None,
) -> Fixations:
    """Group samples into fixations by gaze velocity and average each (module docstring).

    Parameters
    ----------
    quaternions : ndarray of shape (n, 4)
        Sample orientations (scalar first, unit); NaN rows are missing samples.
    time : ndarray of shape (n,)
        Sample times in seconds, strictly increasing.
    velocity_threshold : float
        Largest gaze velocity inside a fixation, degrees per second.
    min_duration : float
        Shortest fixation, seconds.
    max_gap : float, optional
        Longest time step inside a fixation, seconds (default three times the median step).

    Returns
    -------
    Fixations
        Possibly empty (``k = 0``).

    Raises
    ------
    InputError
        Mismatched shapes, fewer than two samples, times not strictly increasing or not finite,
        non-positive thresholds.

    References
    ----------
    .. [1] D. D. Salvucci, J. H. Goldberg, "Identifying fixations and saccades in eye-tracking protocols", Proc. Eye
       Tracking Research & Applications Symposium (ETRA), 71-78, 2000.
    .. [2] R. Engbert, R. Kliegl, "Microsaccades uncover the orientation of covert attention", Vision Research 43(9),
       1035-1045, 2003.

    Examples
    --------
    >>> from invpose.eye import average_fixations, simulate_recording
    >>> rec = simulate_recording(5, seed=2)
    >>> len(average_fixations(rec.quaternions, rec.time).quaternions)
    5
    """
    q = np.asarray(quaternions, dtype=float)
    t = np.asarray(time, dtype=float)
    if q.ndim != 2 or q.shape[1] != 4 or t.shape != (len(q),):
        raise InputError(f"fixations need quaternions (n, 4) and times (n,), got {q.shape} and {t.shape}")
    if len(q) < 2 or not np.all(np.isfinite(t)):
        raise InputError("fixations need at least two samples with finite times")
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmax(dt <= 0))
        raise InputError(f"time must increase strictly (sample {i + 2}: {t[i + 1]} after {t[i]})")
    if velocity_threshold <= 0 or min_duration < 0 or (max_gap is not None and max_gap <= 0):
        raise InputError("the velocity threshold and the gap must be positive, the minimum duration >= 0")
    gap = 3.0 * float(np.median(dt)) if max_gap is None else float(max_gap)
    ok = np.all(np.isfinite(q), axis=1)
    g = np.full((len(q), 3), np.nan)
    g[ok] = qrotate(q[ok] / np.linalg.norm(q[ok], axis=1, keepdims=True), C_S)
    still = ok & (np.degrees(_velocity(g, t)) <= velocity_threshold)  # NaN velocity: not still
    joined = still[:-1] & still[1:] & (dt <= gap)
    runs = _runs(joined, still)
    keep = [(a, b) for a, b in runs if t[b] - t[a] >= min_duration and b > a]
    means = [Rotation.from_quat(q[a : b + 1], scalar_first=True).mean() for a, b in keep]
    quats = np.array([m.as_quat(canonical=True, scalar_first=True) for m in means]).reshape(-1, 4)
    counts = np.array([b - a + 1 for a, b in keep], dtype=int)
    return Fixations(
        quaternions=quats,
        start=np.array([t[a] for a, _ in keep]),
        end=np.array([t[b] for _, b in keep]),
        n_samples=counts,
        n_used=int(counts.sum()),
        n_total=len(q),
    )


def _velocity(g: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Five-sample gaze speed (n,), radians per second (NaN next to missing samples)."""
    i = np.arange(len(g))
    hi1, hi2 = np.minimum(i + 1, len(g) - 1), np.minimum(i + 2, len(g) - 1)
    lo1, lo2 = np.maximum(i - 1, 0), np.maximum(i - 2, 0)
    num = np.linalg.norm(g[hi2] + g[hi1] - g[lo1] - g[lo2], axis=1)
    return num / (t[hi2] + t[hi1] - t[lo1] - t[lo2])


def _runs(joined: np.ndarray, ok: np.ndarray) -> list[tuple[int, int]]:
    """Maximal index ranges ``[a, b]`` of present samples linked by ``joined`` steps (n - 1,)."""
    breaks = np.flatnonzero(~joined) + 1  # a new run starts after every broken step
    starts = np.concatenate([[0], breaks])
    ends = np.concatenate([breaks - 1, [len(ok) - 1]])
    return [(int(a), int(b)) for a, b in zip(starts, ends) if ok[a]]
