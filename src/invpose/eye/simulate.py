"""Simulated eye orientations that obey Listing's law, with torsional noise, curvature and outliers.

Listing's law as in Rosenhahn (1999), Sec. 3.2.1 (see ``docs/references.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ._quat import C_S, qaxis_angle, qmul, qrotate, unit
from .listing import listing_orientation, primary_orientation


@dataclass(frozen=True)
class SimulatedFixations:
    """What :func:`simulate_listing` made, with the truth beside it.

    Attributes
    ----------
    quaternions : ndarray of shape (n, 4)
        Eye orientations (eye -> head, scalar first), ``w >= 0``.
    gaze : ndarray of shape (n, 3)
        Their gaze directions ``q (1, 0, 0) q^-1``.
    torsion : ndarray of shape (n,)
        Torsion about Listing's law in degrees (noise plus curvature), before any outlier corruption.
    outlier : ndarray of shape (n,), bool
        Which fixations were corrupted.
    primary_position : ndarray of shape (3,)
        The true primary position.
    primary_orientation : ndarray of shape (4,)
        The true primary orientation ``q_p``.

    Examples
    --------
    >>> from invpose.eye import simulate_listing
    >>> sim = simulate_listing(10, outlier_fraction=0.2, seed=0)
    >>> sim.quaternions.shape, sim.gaze.shape, int(sim.outlier.sum()), sim.primary_position.tolist()
    ((10, 4), (10, 3), 2, [1.0, 0.0, 0.0])
    """

    quaternions: np.ndarray
    gaze: np.ndarray
    torsion: np.ndarray
    outlier: np.ndarray
    primary_position: np.ndarray
    primary_orientation: np.ndarray


def simulate_listing(
    n: int,
    primary_position: np.ndarray = C_S,
    spread_deg: float = 25.0,
    torsion_noise_deg: float = 0.5,
    curvature: float = 0.0,
    outlier_fraction: float = 0.0,
    seed: int | np.random.Generator | None = None,
    *,
    primary_torsion_deg: float = 0.0,
    outlier_deg: tuple[float, float] = (5.0, 30.0),
) -> SimulatedFixations:
    """Fixations that obey Listing's law for a primary position, with noise (``docs/listing.md``).

    Gaze directions are uniform over the spherical cap of radius ``spread_deg`` about the primary
    position. Each orientation is ``R_g(tau) L(g)``: the Listing orientation ``G(p -> g) q_p`` turned
    about its own gaze by ``tau = N(0, torsion_noise_deg) + 2 atan(curvature tan^2(beta/2))``, ``beta``
    the eccentricity from the primary position (curvature: a rotationally symmetric bowl of the
    rotation-vector surface, ``tan(tau/2) = curvature |r|^2`` for the Listing rotation vector ``r``).
    A fraction ``outlier_fraction`` of them is then turned by a random rotation of ``outlier_deg``
    (uniform range, degrees) about a uniformly random axis.

    Parameters
    ----------
    n : int
        Number of fixations.
    primary_position : ndarray of shape (3,)
        Head-frame gaze at the primary orientation (normalized here).
    spread_deg, torsion_noise_deg : float
        Cap radius of the gaze directions; standard deviation of the torsional noise.
    curvature : float
        Bowl coefficient (Gibbs units), 0 for a flat Listing plane.
    outlier_fraction : float
        In ``[0, 1)``.
    seed : int or Generator, optional
        Seed of the random generator, or the generator.
    primary_torsion_deg : float
        Torsion of the primary orientation about ``p`` (0: the reference orientation obeys the law).
    outlier_deg : (float, float)
        Range of the outlier rotation angles.

    Returns
    -------
    SimulatedFixations
        The orientations with their gazes, torsions, outlier flags and the true primary position and
        orientation.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import listing_torsion, simulate_listing
    >>> sim = simulate_listing(20, torsion_noise_deg=0.0, seed=0)
    >>> sim.quaternions.shape, bool(np.allclose(listing_torsion(sim.quaternions), 0.0))
    ((20, 4), True)
    """
    if n < 1 or not 0 <= outlier_fraction < 1 or spread_deg <= 0 or spread_deg >= 180:
        raise InputError("simulate_listing needs n >= 1, 0 <= outlier_fraction < 1, 0 < spread < 180")
    rng = np.random.default_rng(seed)
    p = unit(primary_position, "primary position")
    qp = primary_orientation(p, primary_torsion_deg, degrees=True)
    # uniform on the cap: cos(beta) uniform in [cos(spread), 1]
    cb = rng.uniform(np.cos(np.radians(spread_deg)), 1.0, n)
    beta = np.arccos(np.clip(cb, -1.0, 1.0))
    az = rng.uniform(0.0, 2 * np.pi, n)
    local = np.stack([np.cos(beta), np.sin(beta) * np.cos(az), np.sin(beta) * np.sin(az)], axis=-1)
    gaze = qrotate(qp, local)  # the cap about c_s carried to the cap about p
    tau = np.radians(torsion_noise_deg) * rng.standard_normal(n)
    tau = tau + 2.0 * np.arctan(curvature * np.tan(beta / 2) ** 2)
    q = qmul(qaxis_angle(gaze, tau), listing_orientation(gaze, qp))
    outlier = np.zeros(n, dtype=bool)
    k = int(round(outlier_fraction * n))
    if k:
        idx = rng.choice(n, size=k, replace=False)
        outlier[idx] = True
        axis = unit(rng.standard_normal((k, 3)))
        ang = np.radians(rng.uniform(*outlier_deg, size=k))
        q[idx] = qmul(qaxis_angle(axis, ang), q[idx])
    q = np.where(q[:, :1] < 0, -q, q)
    gaze_out = qrotate(q, C_S)
    return SimulatedFixations(q, gaze_out, np.degrees(tau), outlier, p, qp)


@dataclass(frozen=True)
class SimulatedRecording:
    """An eye-tracker recording made by :func:`simulate_recording`, with the truth beside it.

    Attributes
    ----------
    time : ndarray of shape (n,)
        Sample times, seconds.
    quaternions : ndarray of shape (n, 4)
        Sample orientations (scalar first, eye -> head).
    fixation : ndarray of shape (n,), int
        Index of the fixation a sample belongs to, -1 during saccades.
    fixations : SimulatedFixations
        The fixations' true orientations (noise-free within a fixation) and the law's truth.

    Examples
    --------
    >>> from invpose.eye import simulate_recording
    >>> rec = simulate_recording(2, seed=0)
    >>> rec.fixations.quaternions.shape, bool((rec.fixation == -1).any()), round(float(rec.time[1]), 6)
    ((2, 4), True, 0.004)
    """

    time: np.ndarray
    quaternions: np.ndarray
    fixation: np.ndarray
    fixations: SimulatedFixations


def simulate_recording(
    n_fixations: int,
    primary_position: np.ndarray = C_S,
    spread_deg: float = 25.0,
    torsion_noise_deg: float = 0.5,
    seed: int | None = None,
    *,
    rate_hz: float = 250.0,
    duration_s: tuple[float, float] = (0.2, 0.5),
    saccade_deg_per_s: float = 300.0,
    sample_noise_deg: float = 0.05,
) -> SimulatedRecording:
    """Samples of fixations (from :func:`simulate_listing`) joined by constant-speed saccades.

    Each fixation lasts a uniform ``duration_s`` and its samples are its orientation turned by a
    random rotation vector of ``N(0, sample_noise_deg)`` per component (tracker noise). Between
    fixations the eye turns along the great arc of quaternions (scipy ``Slerp``) at
    ``saccade_deg_per_s`` (about the gaze change; the saccade's first and last samples are its
    fixations'). A slerp between two Listing orientations stays in Listing's subspace, so saccade
    samples obey the law too.

    Parameters
    ----------
    n_fixations : int
        Number of fixations.
    primary_position : ndarray of shape (3,)
        Head-frame gaze at the primary orientation (normalized here).
    spread_deg, torsion_noise_deg : float
        As in :func:`simulate_listing`.
    seed : int, optional
        Seed of the random generator.
    rate_hz : float
        Sampling rate.
    duration_s : (float, float)
        Range of the fixation durations, seconds.
    saccade_deg_per_s : float
        Speed of the saccades.
    sample_noise_deg : float
        Per-component standard deviation of the tracker noise, degrees.

    Returns
    -------
    SimulatedRecording
        Times (n,), sample orientations (n, 4), each sample's fixation index and the true fixations.

    Examples
    --------
    >>> from invpose.eye import simulate_recording
    >>> rec = simulate_recording(3, seed=0)
    >>> rec.quaternions.shape == (len(rec.time), 4), sorted(set(rec.fixation.tolist()))
    (True, [-1, 0, 1, 2])
    """
    from scipy.spatial.transform import Rotation, Slerp

    if n_fixations < 1 or rate_hz <= 0 or saccade_deg_per_s <= 0:
        raise InputError("simulate_recording needs n_fixations >= 1 and positive rates")
    rng = np.random.default_rng(seed)
    fix = simulate_listing(n_fixations, primary_position, spread_deg, torsion_noise_deg, seed=rng)
    dt = 1.0 / rate_hz
    quats, labels = [], []
    for j, qj in enumerate(fix.quaternions):
        k = max(int(round(rng.uniform(*duration_s) * rate_hz)), 1)
        noise = Rotation.from_rotvec(np.radians(sample_noise_deg) * rng.standard_normal((k, 3)))
        quats.append((noise * Rotation.from_quat(qj, scalar_first=True)).as_quat(scalar_first=True))
        labels.append(np.full(k, j))
        if j + 1 < n_fixations:
            ang = np.degrees(np.arccos(np.clip(fix.gaze[j] @ fix.gaze[j + 1], -1.0, 1.0)))
            m = int(np.ceil(ang / saccade_deg_per_s * rate_hz))
            if m > 1:
                ends = Rotation.from_quat(fix.quaternions[j : j + 2], scalar_first=True)
                inner = Slerp([0.0, 1.0], ends)(np.arange(1, m) / m)
                quats.append(inner.as_quat(scalar_first=True))
                labels.append(np.full(m - 1, -1))
    q = np.concatenate(quats)
    q = np.where(q[:, :1] < 0, -q, q)
    return SimulatedRecording(dt * np.arange(len(q)), q, np.concatenate(labels), fix)
