"""Canterakis' normalization with third-order moments only (Canterakis (1995), Sec. 5-6).

From the spherical moments ``hat F_31`` and ``hat F_33`` of a centred object, the chain of
intermediate variables ``C, mu, lambda -> G -> H -> nu -> I -> eps -> s -> (a, b)`` gives the unique
rotoreflection ``R = diag(1, 1, eps) P(a, b)`` with ``object = R . normal object``. Every step is a
zeta-coded Moebius substitution (:func:`invpose.moments.spherical.mobius_transform`):

* Sec. 5.1: ``C = sqrt(|F_31^1|^2 + (F_31^0 / 2)^2)``, ``mu = F_31^1 / C``, ``lambda = F_31^0 / (2C)``;
* Canterakis (1995), eq. (26): ``G(zeta) = ((zeta - lambda)/zeta)^l F((zeta - lambda)/mu)``;
* eq. (28): ``H(zeta) = ((zeta^2 - 1)/(4 zeta))^l G((zeta + 1)/(zeta - 1))``;
* eq. (30)-(32): ``|s| = |mu| / (1 - lambda)``, ``nu = sgn H_33^-1``, ``I^m = H^m (nu |s|)^m``;
* Sec. 5.2 end: ``eps = sgn Im I_33^2``; Sec. 6: ``s = eps nu |s|``,
  ``(a, b) = 1/2 sqrt(mu*/s*) (1 + s*, eps (1 - s*))``.

The singular configuration ``lambda -> +-1`` (the third-order dipole ``F_31`` along the z axis, where
``mu -> 0``) is avoided by pre-rotating the moments by a fixed 90-degree rotation and composing
(the normal form is unique, so the composition is exact). The object is degenerate when ``C``,
``H_33^-1`` or (with reflections allowed) ``Im I_33^2`` vanish relative to the object's scale.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..moments.spherical import (action_matrix, decompose_rotoreflection, mobius_transform,
                                 spherical_moments_from_geometric)
from ..rotations import matrix_from_cayley_klein

#: Relative size below which C, H_33^-1 or Im I_33^2 count as zero (degenerate).
DEGENERATE_TOL = 1e-7
#: |lambda| above which the moments are pre-rotated (Canterakis (1995): the configuration lambda -> 1 is singular).
LAMBDA_MAX = 0.8

_PRE_ROTATIONS = (
    np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]]),  # 90 degrees about x: z -> y
    np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]]),  # 90 degrees about y: z -> -x
)


@dataclass(frozen=True)
class CanterakisResult:
    """Result of the third-order normalization.

    Attributes
    ----------
    rotation : ndarray of shape (3, 3)
        ``R = diag(1, 1, eps) P(a, b)``: the object is ``R`` applied to its normal form.
    a, b : complex
        Cayley-Klein parameters of ``P`` (in the original frame).
    eps : int
        +1 rotation, -1 rotoreflection.
    conditioning : dict
        Scale-free sizes ``{"C": .., "H": .., "I": ..}`` of the quantities the method divides by
        (``C / (m0 r^3)``, ``|I_33^-1| / |I_33|``, ``|Im I_33^2| / |I_33|``).
    degenerate : bool
    reason : str
    pre_rotated : bool
        Whether the fixed pre-rotation for ``|lambda| > LAMBDA_MAX`` was used.

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d import canterakis_from_moments, object_moments
    >>> pts, w = sample_points(n=300)
    >>> res = canterakis_from_moments(object_moments(pts, 3, weights=w).central)
    >>> res.rotation.shape, bool(np.allclose(res.rotation @ res.rotation.T, np.eye(3)))
    ((3, 3), True)
    """

    rotation: np.ndarray
    a: complex
    b: complex
    eps: int
    conditioning: dict[str, float]
    degenerate: bool
    reason: str = ""
    pre_rotated: bool = False
    lam: float = 0.0
    extras: dict[str, complex] = field(default_factory=dict)


def _scale3(M: np.ndarray) -> float:
    """``m0 r^3`` with ``r^2`` the mean squared radius: the natural size of third-order moments."""
    m0 = M[0, 0, 0]
    r2 = (M[2, 0, 0] + M[0, 2, 0] + M[0, 0, 2]) / m0
    return float(abs(m0) * max(r2, 0.0) ** 1.5)


def canterakis_normalization(
    F31: np.ndarray,
    F33: np.ndarray,
    scale: float,
    *,
    proper_only: bool = False,
    tol: float = DEGENERATE_TOL,
    allow_prerotation: bool = True,
) -> CanterakisResult:
    """Unique rotoreflection from the third-order spherical moments (Canterakis (1995), Sec. 5-6).

    Parameters
    ----------
    F31, F33 : complex ndarray of shape (3,) and (7,)
        ``hat F_31`` and ``hat F_33`` (``m = l..-l``) of the **centred** object.
    scale : float
        ``m0 r^3``, the size against which ``C`` is judged.
    proper_only : bool
        Force ``eps = +1`` (no reflection); ``Im I_33^2`` then need not be non-zero.
    tol : float
        Relative size below which a divisor counts as zero (degenerate).
    allow_prerotation : bool
        Use the fixed pre-rotation where ``|lambda| > LAMBDA_MAX`` (near the singular ``lambda = +-1``).

    Returns
    -------
    CanterakisResult
        ``rotation = diag(1, 1, eps) P(a, b)`` of Canterakis (1995), Sec. 6 (``a, b`` from ``s``
        and ``mu``, ``s`` by eq. (32)), ``degenerate`` with a ``reason`` where a divisor vanishes.


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995,
       Sec. 5-6, eq. (25)-(32).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.moments import spherical_moment_set
    >>> from invpose.objects3d import canterakis_normalization
    >>> pts, w = sample_points(n=500)
    >>> M = invpose.central_moments(pts, 3, weights=w)
    >>> F = spherical_moment_set(M, 3)
    >>> res = canterakis_normalization(F[3, 1], F[3, 3], float(M[0, 0, 0]))
    >>> res.degenerate, res.eps, bool(np.allclose(res.rotation.T @ res.rotation, np.eye(3)))
    (False, 1, True)
    """
    F31 = np.asarray(F31, dtype=complex)
    F33 = np.asarray(F33, dtype=complex)
    C = float(np.sqrt(abs(F31[0]) ** 2 + (F31[1].real / 2) ** 2))
    kC = C / scale if scale > 0 else 0.0
    if not kC > tol:
        return _degenerate(
            {"C": kC, "H": 0.0, "I": 0.0},
            "the third-order dipole C vanishes (e.g. a centrally symmetric object: odd moments are zero)",
        )
    lam = float(F31[1].real / (2 * C))
    if allow_prerotation and abs(lam) > LAMBDA_MAX:
        # Pick the fixed pre-rotation Q that moves the dipole furthest from the z axis, normalize Q.f,
        # then compose: f = Q^-1 (Q f) = Q^-1 R_Q f_norm.
        best = None
        for Q in _PRE_ROTATIONS:
            a, b, e = decompose_rotoreflection(Q)
            G31 = action_matrix(1, a, b, e) @ F31
            lamQ = abs(G31[1].real / (2 * C))
            if best is None or lamQ < best[0]:
                best = (lamQ, Q, G31, action_matrix(3, a, b, e) @ F33)
        _, Q, G31, G33 = best  # type: ignore[misc]
        res = canterakis_normalization(G31, G33, scale, proper_only=proper_only, tol=tol, allow_prerotation=False)
        if res.degenerate:
            return res
        R = Q.T @ res.rotation
        a, b, e = decompose_rotoreflection(R)
        return CanterakisResult(R, a, b, e, res.conditioning, False, "", True, lam, res.extras)

    mu = complex(F31[0] / C)
    G = mobius_transform(F33, 1.0, -lam, 0.0, mu, mu)  # eq. (26)
    H = mobius_transform(G, 1.0, 1.0, 1.0, -1.0, 4.0)  # eq. (28)
    s_abs = abs(mu) / (1.0 - lam)  # eq. (30)
    I_unit = H * s_abs ** np.arange(3, -4, -1)  # I up to the phase nu: |I^m| is pose-independent
    normI = float(np.linalg.norm(I_unit))
    kH = abs(I_unit[4]) / normI if normI > 0 else 0.0
    if not kH > tol:
        return _degenerate({"C": kC, "H": kH, "I": 0.0},
                           "H_33^-1 vanishes: the rotation about the dipole axis is undetermined")
    nu = H[4] / abs(H[4])  # sgn H_33^-1 (index k = l - m = 4 for m = -1)
    I = H * (nu * s_abs) ** np.arange(3, -4, -1)  # eq. (32): I^m = H^m (nu |s|)^m
    kI = abs(I[1].imag) / normI
    if proper_only:
        eps = 1
    else:
        if not kI > tol:
            return _degenerate(
                {"C": kC, "H": kH, "I": kI},
                "Im I_33^2 vanishes: the object is (nearly) mirror symmetric, the parity is undetermined "
                "(a proper rotation fixes eps = +1: without --allow-reflection / allow_reflection=True, or for "
                "invariants without --reflection-invariant / reflection_invariant=True)",
            )
        eps = 1 if I[1].imag > 0 else -1
    s = eps * nu * s_abs
    c = 0.5 * np.sqrt(np.conj(mu) / np.conj(s))
    a = complex(c * (1 + np.conj(s)))
    b = complex(c * eps * (1 - np.conj(s)))
    R = np.diag([1.0, 1.0, float(eps)]) @ matrix_from_cayley_klein(a, b)
    cond = {"C": kC, "H": kH, "I": kI if not proper_only else float("inf")}
    return CanterakisResult(R, a, b, eps, cond, False, "", False, lam, {"mu": mu, "nu": complex(nu), "s": complex(s)})


def canterakis_from_moments(M: np.ndarray, *, proper_only: bool = False,
                            tol: float = DEGENERATE_TOL) -> CanterakisResult:
    """:func:`canterakis_normalization` from central geometric moments ``M`` (order >= 3).

    Parameters
    ----------
    M : ndarray of shape (N+1, N+1, N+1), N >= 3
        Central geometric moments.
    proper_only : bool, keyword-only
        Force ``eps = +1``.
    tol : float, keyword-only
        As :func:`canterakis_normalization`.

    Returns
    -------
    CanterakisResult


    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D
       objects" (in German: "Vollstaendige Invarianten und Lageberechnung fuer allgemeine Drehspiegelungen
       von 3D Objekten"), internal report 4/95, Technische Informatik I, TU Hamburg-Harburg, 1995,
       Sec. 5-6, eq. (25)-(32).

    Examples
    --------
    >>> from invpose.datasets import sample_points
    >>> from invpose.objects3d import canterakis_from_moments
    >>> from invpose.rotations import angle_between, matrix_from_rotvec
    >>> pts, w = sample_points(n=500)
    >>> M = invpose.central_moments(pts, 3, weights=w)
    >>> R = matrix_from_rotvec([0.2, 0.4, -0.3])
    >>> a, b = canterakis_from_moments(M), canterakis_from_moments(invpose.linear_transform_moments(M, R))
    >>> round(angle_between(b.rotation @ a.rotation.T, R), 6)  # the normal form is the same
    0.0
    """
    F31 = spherical_moments_from_geometric(M, 3, 1)
    F33 = spherical_moments_from_geometric(M, 3, 3)
    return canterakis_normalization(F31, F33, _scale3(M), proper_only=proper_only, tol=tol)


def _degenerate(cond: dict[str, float], reason: str) -> CanterakisResult:
    return CanterakisResult(np.full((3, 3), np.nan), complex(np.nan), complex(np.nan), 0, cond, True, reason)
