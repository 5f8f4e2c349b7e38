"""Least-squares refinement of a rotoreflection over spherical moments (issue 2, item 5).

Default orders (2, 3); see :func:`invpose.objects3d.align.align` for why order 4 is optional.

Given the spherical moments of two centred objects ``a`` and ``b`` and a starting ``R0`` with
``b ~ R0 . a``, minimize ``sum_(n,l) || D_l(R) F_a,nl - F_b,nl ||^2`` over ``R = R0 expm([w]_x)``
(the determinant is kept), where ``D_l(R)`` is the action of 000 eq. (23)
(:func:`invpose.moments.spherical.action_matrix`). Every order is divided by ``m0 r^n`` so the
orders weigh alike; ``l = 0`` subspaces are invariant and left out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from ..moments.spherical import action_matrix, decompose_rotoreflection

Moments = dict[tuple[int, int], np.ndarray]


@dataclass(frozen=True)
class Refinement:
    """Refined ``rotation`` (3, 3), the relative residual before and after, and the step in degrees."""

    rotation: np.ndarray
    residual_before: float
    residual_after: float
    step_deg: float


def _stack(Fa: Moments, Fb: Moments, R: np.ndarray, keys: list[tuple[int, int]]) -> np.ndarray:
    a, b, eps = decompose_rotoreflection(R)
    out = []
    cache: dict[int, np.ndarray] = {}
    for key in keys:
        l = key[1]
        if l not in cache:
            cache[l] = action_matrix(l, a, b, eps)
        d = (cache[l] @ Fa[key] - Fb[key])[: l + 1]  # m = l..0 (m < 0 follow by eq. 7)
        out.append(d.real)
        out.append(d.imag[:-1])
    return np.concatenate(out)


class MomentMismatch:
    """The scaled, stacked difference ``D(R) F_a - F_b`` over the spherical moments of ``orders``.

    Parameters
    ----------
    Fa, Fb : dict (n, l) -> complex ndarray (2l+1,)
        Spherical moments of the centred objects (:func:`~invpose.moments.spherical.spherical_moment_set`).
    scale : dict n -> float
        ``m0 r^n`` per order: each order's residual is divided by it.
    orders : tuple of int
    """

    def __init__(self, Fa: Moments, Fb: Moments, scale: dict[int, float], orders: tuple[int, ...] = (2, 3)) -> None:
        self.keys = [k for k in Fa if k[0] in orders and k[1] > 0 and k in Fb]
        self.wa = {k: Fa[k] / scale[k[0]] for k in self.keys}
        self.wb = {k: Fb[k] / scale[k[0]] for k in self.keys}
        self.norm = float(np.linalg.norm(np.concatenate([np.abs(self.wb[k]) for k in self.keys]))) or 1.0

    def vector(self, R: np.ndarray) -> np.ndarray:
        """Residual vector (real), relative to the size of b's moments."""
        return _stack(self.wa, self.wb, R, self.keys) / self.norm

    def residual(self, R: np.ndarray) -> float:
        """Relative residual ``|D(R) F_a - F_b| / |F_b|`` (0 for an exact alignment)."""
        return float(np.linalg.norm(self.vector(R)))

    def refine(self, R0: np.ndarray) -> Refinement:
        """Least squares over ``R = R0 expm([w]_x)`` (determinant kept); never worse than ``R0``."""

        def fun(w: np.ndarray) -> np.ndarray:
            return self.vector(R0 @ Rotation.from_rotvec(w).as_matrix())

        r0 = float(np.linalg.norm(fun(np.zeros(3))))
        sol = least_squares(fun, np.zeros(3), method="lm", xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=200)
        r1 = float(np.linalg.norm(sol.fun))
        if not r1 <= r0:
            return Refinement(R0, r0, r0, 0.0)
        R = R0 @ Rotation.from_rotvec(sol.x).as_matrix()
        return Refinement(R, r0, r1, float(np.degrees(np.linalg.norm(sol.x))))

