"""Fitting Listing's plane to measured eye orientations: primary position, plane, thickness.

Listing's law as in Rosenhahn (1999), Sec. 3.2.1 (see ``docs/references.md``); the subspace model and
the fit are invpose's own.

The model (derived in ``docs/listing.md``): the orientations that obey Listing's law with primary
orientation ``q_p`` are ``r q_p`` with ``r`` about an axis perpendicular to ``p``; they are the unit
quaternions of a 3-D linear subspace of R^4, the one orthogonal to ``m = (0, p) q_p``. Hence

* their Gibbs vectors lie exactly on the plane ``m_0 + m_vec . g = 0`` (through the origin only when
  the reference orientation itself obeys the law; then its normal is halfway between the reference gaze
  and ``p``, the half-angle rule of Rosenhahn (1999), Sec. 3.2.1);
* the primary position is ``p = m c_s m^-1`` and the primary orientation ``q_p = -(0, p) m``;
* an orientation's torsion about the law is ``tau = 2 atan(q.m / ((0, g) q).m)`` exactly
  (:func:`invpose.eye.listing.torsion_from_normal`).

The fit estimates ``m`` (3 degrees of freedom) by least median of torsions over random minimal
samples (three orientations span the subspace), then trims at ``inlier_sigma`` robust standard
deviations and refines by least squares on the torsions (scipy ``least_squares``), re-trimming until
the inlier set is stable. The thickness is the standard deviation of the inliers' torsion, corrected
for the trimming of a normal distribution.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import norm

from ..errors import InputError
from ..rotations import unit_vectors
from ._quat import C_S, geodesic, pure, qmul, qrotate
from .listing import primary_position_from_normal

#: Fewer orientations than this give a degenerate result (3 fix the plane, the rest measure it).
MIN_ORIENTATIONS = 5
#: Smallest root-mean-square gaze spread (degrees) in the weaker direction about the primary position.
MIN_SPREAD_DEG = 0.5
#: Orientations on which the least-median candidates are scored.
_SCORE_SUBSET = 300


@dataclass(frozen=True)
class ListingPlane:
    """Listing's plane fitted to eye orientations (``invpose.eye.listing_plane``).

    Attributes
    ----------
    primary_position : ndarray of shape (3,)
        Unit gaze direction (head frame) at the primary orientation.
    normal : ndarray of shape (3,)
        Unit normal of the plane of Gibbs vectors (relative to the reference orientation, head frame),
        oriented so that ``normal . primary_position >= 0``.
    thickness : float
        Standard deviation of the torsion about Listing's law, degrees (inliers).
    offset : float
        The plane is ``normal . g = offset`` (Gibbs units; 0 when the reference obeys the law).
    primary_orientation : ndarray of shape (4,)
        ``q_p`` (scalar first, ``w >= 0``).
    quaternion_normal : ndarray of shape (4,)
        ``m``, the unit normal of Listing's subspace of quaternions.
    primary_position_uncertainty : float
        One-sigma angular uncertainty of the primary position, degrees (from the least-squares
        covariance).
    thickness_uncertainty : float
        One-sigma uncertainty of ``thickness``, degrees.
    n_inliers, n_orientations : int
        Orientations kept as inliers, and given.
    inliers : ndarray of shape (n,), bool
        Which orientations are inliers.
    torsion : ndarray of shape (n,)
        Every orientation's torsion about the fitted law, degrees.
    degenerate : bool
        True when the data do not determine the plane (too few orientations, or gazes along one line).
    reason : str
        Why it is degenerate ("" otherwise).

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen
       Kameraparameter mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1.

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import listing_plane, simulate_listing
    >>> fit = listing_plane(simulate_listing(40, torsion_noise_deg=0.0, seed=0).quaternions)
    >>> np.allclose(fit.primary_position, [1.0, 0.0, 0.0]), round(fit.thickness, 6), sorted(fit.summary())[:3]
    (True, 0.0, ['degenerate', 'n_inliers', 'n_orientations'])
    """

    primary_position: np.ndarray
    normal: np.ndarray
    thickness: float
    offset: float = float("nan")
    primary_orientation: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    quaternion_normal: np.ndarray = field(default_factory=lambda: np.full(4, np.nan))
    primary_position_uncertainty: float = float("nan")
    thickness_uncertainty: float = float("nan")
    n_inliers: int = 0
    n_orientations: int = 0
    inliers: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    torsion: np.ndarray = field(default_factory=lambda: np.zeros(0))
    degenerate: bool = False
    reason: str = ""

    def summary(self) -> dict[str, Any]:
        """The CLI's JSON fields (numpy arrays as lists; NaN where undetermined)."""
        return {
            "primary_position": self.primary_position.tolist(),
            "plane_normal": self.normal.tolist(),
            "thickness_deg": self.thickness,
            "plane_offset": self.offset,
            "primary_orientation": self.primary_orientation.tolist(),
            "primary_position_uncertainty_deg": self.primary_position_uncertainty,
            "thickness_uncertainty_deg": self.thickness_uncertainty,
            "n_inliers": self.n_inliers,
            "n_orientations": self.n_orientations,
            "degenerate": self.degenerate,
            "reason": self.reason,
        }


def listing_plane(
    quaternions: np.ndarray,
    *,
    inlier_sigma: float = 3.0,
    n_trials: int = 256,
    seed: int | None = 0,
) -> ListingPlane:
    """Fit Listing's plane to eye orientations, robust to outliers.

    Parameters
    ----------
    quaternions : ndarray of shape (n, 4)
        Eye orientations (eye -> head, scalar first ``(w, x, y, z)``; normalized here, either sign).
    inlier_sigma : float
        Trimming threshold in robust standard deviations of the torsion.
    n_trials : int
        Random minimal samples for the least-median start.
    seed : int, optional
        Seed of the sampling (the default makes the fit deterministic).

    Returns
    -------
    ListingPlane
        ``degenerate`` with a ``reason`` when there are fewer than :data:`MIN_ORIENTATIONS`
        orientations or their gazes do not spread in two directions about the primary position (all at
        one gaze, or all on one great circle through the primary position).

    Raises
    ------
    InputError
        Wrong shape, non-finite or zero quaternions.

    References
    ----------
    .. [1] B. Rosenhahn, "Modellierung dreidimensionaler Augenbewegungen und Berechnung der internen Kameraparameter
       mittels Geometrischer Algebra", diploma thesis, Universitaet Kiel, 1999, Sec. 3.2.1 (Listing's law; the fit
       is derived in ``docs/listing.md``).

    Examples
    --------
    >>> import numpy as np
    >>> from invpose.eye import listing_plane, simulate_listing
    >>> p = np.array([1.0, 0.3, 0.1]) / np.linalg.norm([1.0, 0.3, 0.1])
    >>> fit = listing_plane(simulate_listing(60, p, torsion_noise_deg=0.5, seed=1).quaternions)
    >>> fit.degenerate, bool(np.degrees(np.arccos(fit.primary_position @ p)) < 3.0)
    (False, True)
    >>> bool(0.2 < fit.thickness < 1.0)  # the simulated 0.5 degrees of torsional noise
    True
    """
    q = _check(quaternions)
    n = len(q)
    if n < MIN_ORIENTATIONS:
        return _degenerate(n, f"{n} orientations: at least {MIN_ORIENTATIONS} are needed")
    h = qmul(pure(qrotate(q, C_S)), q)  # (0, g) q: the torsion's denominator
    rng = np.random.default_rng(seed)
    m = _least_median_start(q, h, rng, n_trials)
    tau = _torsion(q, h, m)
    c = _trim_factor(inlier_sigma)
    sigma = max(1.4826 * (1 + 5 / (n - 3)) * np.median(np.abs(tau)), 1e-12)
    inl = np.abs(tau) <= inlier_sigma * sigma
    jac, basis = np.zeros((0, 3)), np.zeros((4, 3))
    for _ in range(20):
        if inl.sum() < MIN_ORIENTATIONS:
            break
        m, jac, basis = _refine(q[inl], h[inl], m)
        tau = _torsion(q, h, m)
        sigma = max(np.sqrt(np.mean(tau[inl] ** 2)) / c, 1e-12)
        new = np.abs(tau) <= inlier_sigma * sigma
        if np.array_equal(new, inl):
            break
        inl = new
    k = int(inl.sum())
    if k < MIN_ORIENTATIONS:
        return _degenerate(n, f"only {k} orientations agree with one plane")
    p = primary_position_from_normal(m)
    reason = _spread_reason(q[inl], p)
    qp = qmul(pure(p), m)
    qp = -qp if qp[0] < 0 else qp
    nv = m[1:] / np.linalg.norm(m[1:])
    sgn = 1.0 if nv @ p >= 0 else -1.0
    thickness = float(np.degrees(np.sqrt(np.mean(tau[inl] ** 2)) / c))
    return ListingPlane(
        primary_position=p,
        normal=sgn * nv,
        thickness=thickness,
        offset=float(-sgn * m[0] / np.linalg.norm(m[1:])),
        primary_orientation=qp,
        quaternion_normal=m,
        primary_position_uncertainty=_position_uncertainty(m, jac, tau[inl], basis),
        thickness_uncertainty=thickness / np.sqrt(2.0 * max(k - 3, 1)),
        n_inliers=k,
        n_orientations=n,
        inliers=inl,
        torsion=np.degrees(tau),
        degenerate=bool(reason),
        reason=reason,
    )


def _check(quaternions: np.ndarray) -> np.ndarray:
    q = np.asarray(quaternions, dtype=float)
    if q.ndim != 2 or q.shape[1] != 4:
        raise InputError(f"orientations must have shape (n, 4) (w, x, y, z), got {q.shape}")
    return unit_vectors(q, "an orientation quaternion")


def _torsion(q: np.ndarray, h: np.ndarray, m: np.ndarray) -> np.ndarray:
    """Torsions (n,) or (n, K) about the subspace of normal(s) ``m`` (4,) or (K, 4); radians."""
    mt = m.T
    with np.errstate(divide="ignore", invalid="ignore"):
        return 2.0 * np.arctan((q @ mt) / (h @ mt))


def _least_median_start(q: np.ndarray, h: np.ndarray, rng: np.random.Generator, trials: int) -> np.ndarray:
    """Normal with the least median |torsion| among minimal samples and the total-least-squares one.

    Candidates are scored on at most :data:`_SCORE_SUBSET` orientations; ``|tan(tau / 2)|`` ranks
    like ``|tau|``, so no arctangent is needed.
    """
    n = len(q)
    idx = rng.integers(0, n, size=(2 * trials, 3))
    idx = idx[(idx[:, 0] != idx[:, 1]) & (idx[:, 0] != idx[:, 2]) & (idx[:, 1] != idx[:, 2])][:trials]
    _, _, vt = np.linalg.svd(q[idx])  # (trials, 3, 4): the null vector is the last row
    _, vecs = np.linalg.eigh(q.T @ q)
    cand = np.vstack([vecs[:, 0], vt[:, -1, :]])
    sub = rng.choice(n, size=_SCORE_SUBSET, replace=False) if n > _SCORE_SUBSET else np.arange(n)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.abs((q[sub] @ cand.T) / (h[sub] @ cand.T))
    score = np.median(np.nan_to_num(t, nan=np.inf), axis=0)
    return cand[int(np.argmin(score))]


def _refine(q: np.ndarray, h: np.ndarray, m0: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least squares on the torsions over ``m = normalize(m0 + B d)``; returns m, Jacobian, B."""
    basis = np.linalg.svd(m0[:, None])[0][:, 1:]  # (4, 3), orthogonal to m0

    def normal(d: np.ndarray) -> np.ndarray:
        v = m0 + basis @ d
        return v / np.linalg.norm(v)

    res = least_squares(lambda d: _torsion(q, h, normal(d)), np.zeros(3), method="lm")
    m = normal(res.x)
    # Jacobian at the solution in a chart centred there (for the covariance)
    basis = np.linalg.svd(m[:, None])[0][:, 1:]
    return m, _chart_derivative(lambda n: _torsion(q, h, n), m, basis), basis


def _chart_derivative(f, m: np.ndarray, basis: np.ndarray, eps: float = 1e-7) -> np.ndarray:
    """Central differences of ``f`` at the unit normal ``m`` along ``normalize(m +- eps b)`` for the
    columns ``b`` of ``basis``: shape (k, n_columns) for ``f`` returning (k,)."""
    return np.stack(
        [
            (f(unit_vectors(m + eps * b, "normal")) - f(unit_vectors(m - eps * b, "normal"))) / (2 * eps)
            for b in basis.T
        ],
        axis=1,
    )


def _position_uncertainty(m: np.ndarray, jac: np.ndarray, tau: np.ndarray, basis: np.ndarray) -> float:
    """One-sigma angle (degrees) of the primary position from the torsion residuals' covariance."""
    dof = len(tau) - 3
    if dof <= 0 or jac.size == 0:
        return float("nan")
    s2 = float(np.sum(tau**2) / dof)
    try:
        cov = s2 * np.linalg.inv(jac.T @ jac)
    except np.linalg.LinAlgError:
        return float("inf")
    jp = _chart_derivative(primary_position_from_normal, m, basis)
    return float(np.degrees(np.sqrt(max(np.trace(jp @ cov @ jp.T), 0.0))))


def _spread_reason(q: np.ndarray, p: np.ndarray) -> str:
    """Empty when the gazes of ``q`` (inliers) spread in two directions about ``p``, else why not.

    The tilt of the plane about an axis is measured only by gazes away from that axis: the vector parts
    ``sin(beta_i / 2) u_i`` of ``G(p -> g_i)`` (perpendicular to ``p``) must not lie along one line.
    Their weaker root-mean-square spread, as a gaze angle, must reach :data:`MIN_SPREAD_DEG`.
    """
    g = qrotate(q, C_S)
    mean = g.mean(axis=0)
    mean /= np.linalg.norm(mean)
    if np.degrees(np.max(np.arccos(np.clip(g @ mean, -1, 1)))) < MIN_SPREAD_DEG:
        return "all orientations are at one gaze: the plane is undetermined"
    v = geodesic(p, g)[:, 1:]  # sin(beta/2) times the axis (bounded, unlike the Gibbs vector)
    lam = np.linalg.eigvalsh(v.T @ v / len(v))  # one eigenvalue ~0 (along p)
    if np.degrees(2 * np.arcsin(min(np.sqrt(max(lam[1], 0.0)), 1.0))) < MIN_SPREAD_DEG:
        return (
            "the gaze directions vary along one line only (a great circle through the primary position): "
            "the plane is undetermined"
        )
    return ""


def _trim_factor(k: float) -> float:
    """Standard deviation of a standard normal truncated to ``|x| <= k``."""
    return float(np.sqrt(1.0 - 2.0 * k * norm.pdf(k) / (2.0 * norm.cdf(k) - 1.0)))


def _degenerate(n: int, reason: str) -> ListingPlane:
    nan3 = np.full(3, np.nan)
    return ListingPlane(nan3, nan3.copy(), float("nan"), n_orientations=n, degenerate=True, reason=reason)
