"""Least-squares refinement of a rotoreflection over spherical moments, scale-free and robust.

Given the spherical moments of two centred objects ``a`` and ``b`` and a starting ``R0`` with
``b ~ R0 . a``, minimize ``sum_(n,l) w_nl || C_l (D_l(R) Fa_nl - Fb_nl) ||^2`` over
``R = R0 expm([w]_x)`` (the determinant is kept), where ``D_l(R)`` is the action of
000_9b22defe6574d790.txt eq. (23) (:func:`invpose.moments.spherical.action_matrix`) and ``C_l`` the
diagonal of ``c_l^m`` (eq. 8), in which the action is unitary (so the residual is rotation invariant).

Scale-free: each object's order-``n`` moments are divided by *its own* ``m0 r^n`` (mass and rms
radius), so an intensity scale between two scans (mass x1000) or a slightly different size changes
nothing (before, both were divided by the first object's scale and the fit was biased by the mass
ratio). Robust: each subspace ``(n, l)`` is weighted by how consistent its rotation-invariant norm
``|F_nl|`` is between the two objects (:func:`consistency_weights`): a subspace whose norms differ by
a fraction ``d`` can at best be fitted to within ``d``, and a cropped field of view or noise that
moves one subspace must not pull the rotation degrees away from what the others agree on. ``l = 0``
subspaces are invariant and left out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from ..moments.spherical import action_matrix, decompose_rotoreflection, invariant_norm, norm_weights

Moments = dict[tuple[int, int], np.ndarray]
#: Norm mismatch (relative) at which a subspace's weight has fallen to a half.
CONSISTENCY_SCALE = 0.05


@dataclass(frozen=True)
class Refinement:
    """Refined ``rotation`` (3, 3), the relative residual before and after, the step in degrees, and
    the rotation's standard uncertainty from the linearized residual (degrees, before calibration)."""

    rotation: np.ndarray
    residual_before: float
    residual_after: float
    step_deg: float
    sigma_deg: float = float("nan")


def consistency_weights(Fa: Moments, Fb: Moments, keys: list[tuple[int, int]], scale: float = CONSISTENCY_SCALE) -> dict[tuple[int, int], float]:
    """Weight per subspace from the relative mismatch ``d`` of its invariant norms: ``1 / (1 + (d/s)^2)``.

    ``d = ||Fa| - |Fb|| / ((|Fa| + |Fb|) / 2)`` for the scale-normalized moments; 1 for congruent copies.
    """
    out = {}
    for k in keys:
        na, nb = invariant_norm(Fa[k]), invariant_norm(Fb[k])
        d = abs(na - nb) / max(0.5 * (na + nb), 1e-300)
        out[k] = 1.0 / (1.0 + (d / scale) ** 2)
    return out


class MomentMismatch:
    """The weighted, stacked difference ``C (D(R) F_a - F_b)`` over the spherical moments of ``orders``.

    Parameters
    ----------
    Fa, Fb : dict (n, l) -> complex ndarray (2l+1,)
        Spherical moments of the centred objects (:func:`~invpose.moments.spherical.spherical_moment_set`).
    scale_a, scale_b : dict n -> float
        ``m0 r^n`` per order of each object: each object's moments are divided by its own.
    orders : tuple of int
    robust : bool
        Weight subspaces by :func:`consistency_weights` (else all weigh 1).
    """

    def __init__(self, Fa: Moments, Fb: Moments, scale_a: dict[int, float], scale_b: dict[int, float] | None = None,
                 orders: tuple[int, ...] = (2, 3), robust: bool = True) -> None:
        scale_b = scale_a if scale_b is None else scale_b
        self.keys = [k for k in Fa if k[0] in orders and k[1] > 0 and k in Fb]
        wa = {k: Fa[k] / scale_a[k[0]] for k in self.keys}
        wb = {k: Fb[k] / scale_b[k[0]] for k in self.keys}
        self.weights = consistency_weights(wa, wb, self.keys) if robust else {k: 1.0 for k in self.keys}
        # unitary coordinates (c_l^m) times the subspace's weight (on the residual: sqrt)
        self.wa = {k: wa[k] * norm_weights(k[1]) * np.sqrt(self.weights[k]) for k in self.keys}
        self.wb = {k: wb[k] * norm_weights(k[1]) * np.sqrt(self.weights[k]) for k in self.keys}
        self.norm = float(np.linalg.norm(np.concatenate([np.abs(self.wb[k]) for k in self.keys]))) or 1.0

    def vector(self, R: np.ndarray) -> np.ndarray:
        """Residual vector (real), relative to the size of b's weighted moments."""
        a, b, eps = decompose_rotoreflection(R)
        out = []
        cache: dict[int, np.ndarray] = {}
        for key in self.keys:
            l = key[1]
            if l not in cache:
                c = norm_weights(l)
                cache[l] = (c[:, None] * action_matrix(l, a, b, eps)) / c[None, :]  # unitary in c-coordinates
            d = cache[l] @ self.wa[key] - self.wb[key]
            # c * hat F^-m = (-1)^m conj(c * hat F^m) (eq. 7): m = l..0 carry all the information
            d = d[: l + 1]
            out.append(d.real)
            out.append(d.imag[:-1])
        return np.concatenate(out) / self.norm

    def residual(self, R: np.ndarray) -> float:
        """Relative residual ``|C (D(R) F_a - F_b)| / |C F_b|`` (0 for an exact alignment)."""
        return float(np.linalg.norm(self.vector(R)))

    def refine(self, R0: np.ndarray) -> Refinement:
        """Least squares over ``R = R0 expm([w]_x)`` (determinant kept); never worse than ``R0``."""

        def fun(w: np.ndarray) -> np.ndarray:
            return self.vector(R0 @ Rotation.from_rotvec(w).as_matrix())

        r0 = float(np.linalg.norm(fun(np.zeros(3))))
        sol = least_squares(fun, np.zeros(3), method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200)
        r1 = float(np.linalg.norm(sol.fun))
        if not r1 <= r0:
            return Refinement(R0, r0, r0, 0.0, _sigma_deg(fun, np.zeros(3), r0))
        R = R0 @ Rotation.from_rotvec(sol.x).as_matrix()
        return Refinement(R, r0, r1, float(np.degrees(np.linalg.norm(sol.x))), _sigma_deg(fun, sol.x, r1, sol.jac))


def _sigma_deg(fun, x: np.ndarray, r: float, jac: np.ndarray | None = None) -> float:  # type: ignore[no-untyped-def]
    """Standard uncertainty (degrees) of the rotation from the linearized residual:
    ``sigma^2 = |r|^2 / (m - 3)`` per component, covariance ``sigma^2 (J^T J)^-1``, largest axis."""
    if jac is None:
        h = 1e-6
        f0 = fun(x)
        jac = np.stack([(fun(x + h * e) - f0) / h for e in np.eye(3)], axis=1)
    m = jac.shape[0]
    if m <= 3:
        return float("nan")
    JtJ = jac.T @ jac
    ev = np.linalg.eigvalsh(JtJ)
    if not ev[0] > 0:
        return float("inf")
    s2 = r * r / (m - 3)
    return float(np.degrees(np.sqrt(s2 / ev[0])))
