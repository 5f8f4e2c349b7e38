"""Simulated eye orientations that obey Listing's law, with torsional noise, curvature and outliers."""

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
    primary_torsion_deg : float
        Torsion of the primary orientation about ``p`` (0: the reference orientation obeys the law).
    outlier_deg : (float, float)
        Range of the outlier rotation angles.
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
