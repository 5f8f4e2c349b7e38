"""Spherical moments, their zeta-coding, and the action of O(3) on them (Canterakis (1995)).

Notation of Canterakis (1995): for ``n >= l``, ``n - l`` even, the (unnormalized) spherical
moment is ``hat F_nl^m = integral f(x) |x|^(n-l) hat e_l^m(x)^* dx`` (eq. 5), ``m = l, l-1, ..., -l``,
with the unnormalized solid harmonics ``hat e_l^m`` of eq. (3). Vectors are always ordered
``m = l, ..., -l`` (eqs. (10), (21)): index ``k`` holds ``m = l - k``.

The zeta-coding (eqs. (14)-(16)) ``hat e_l(x; zeta) = sum_m hat e_l^m(x) zeta^m = (p_1(zeta)^T S x)^l``
builds every ``hat e_l^m`` as a polynomial by repeated multiplication of the first-order harmonics
``hat e_1(x) = S x`` (eq. (17)); eq. (6) then writes ``hat F_nl^m`` as a linear combination of geometric
moments of order ``n``. The O(3) action is eq. (23): for ``R = E P(a, b)``, ``E = diag(1, 1, eps)``,
the moments of the moved object ``f(R^-1 x)`` are
``(hat F_R)_nl(zeta) = [(a* eps zeta - b)(b* eps zeta + a) / zeta]^l hat F_nl((a* eps zeta - b)/(b* eps zeta + a))``.
All of this is checked numerically in ``tests/moments/test_spherical.py`` (rotated and reflected
copies to 1e-12 relative).

References
----------
.. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects" (in
   German), internal report 4/95, TU Hamburg-Harburg, 1995, Secs. 3.1, 4 and eqs. (3)-(24).
"""

from __future__ import annotations

from functools import cache
from math import sqrt
from typing import Any

import numpy as np

from ..errors import InputError
from ..rotations import quaternion_of_orthogonal
from ._normalization import mobius_products, norm_weights, normalization
from .wigner import TABLE_MAX_L, action_blocks, mobius_stack

__all__ = [
    "normalization",
    "harmonic_polynomials",
    "spherical_moments",
    "spherical_moments_from_geometric",
    "spherical_moment_set",
    "moment_indices",
    "mobius_transform",
    "action_matrix",
    "transform_moment_set",
    "decompose_rotoreflection",
    "norm_weights",
    "invariant_norm",
]


def invariant_norm(F_hat: np.ndarray) -> float:
    """``|F_nl| = (sum_m |c_l^m hat F_nl^m|^2)^(1/2)``: the classical O(3) invariant of one subspace.

    The plain norm of ``hat F`` is not invariant (``hat e_l^m`` are not orthonormal); weighted by
    :func:`norm_weights` it is (Canterakis (1995), eq. (9): ``F = c hat F`` transform by a unitary matrix).

    Parameters
    ----------
    F_hat : complex ndarray of shape (2l+1,)
        ``hat F_nl^m``, ``m = l..-l``.

    Returns
    -------
    float
        The norm, unchanged when the object is rotated or reflected.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (8), (9).

    Examples
    --------
    >>> from invpose.moments import invariant_norm, spherical_moment_set, transform_moment_set
    >>> from invpose.rotations import matrix_from_rotvec
    >>> M = invpose.central_moments(np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3], [1, 1, 1]]), 3)
    >>> Fs = spherical_moment_set(M, 3)
    >>> Gs = transform_moment_set(Fs, matrix_from_rotvec([0.3, -0.2, 0.5]))
    >>> round(invariant_norm(Fs[3, 3]), 9) == round(invariant_norm(Gs[3, 3]), 9)
    True
    """
    F_hat = np.asarray(F_hat)
    x = norm_weights((F_hat.shape[0] - 1) // 2) * F_hat
    return sqrt(float(np.vdot(x, x).real))


#: The linear factors of Canterakis (1995), eq. (15): ``hat e_1^m`` for ``m = 1, 0, -1`` as ((p, q, r),
#: coefficient) terms, ``hat e_1 = S x`` with ``S = [[j/2, -1/2, 0], [0, 0, 1], [j/2, 1/2, 0]]``.
_E1_TERMS = (
    (((1, 0, 0), 0.5j), ((0, 1, 0), -0.5)),
    (((0, 0, 1), 1.0),),
    (((1, 0, 0), 0.5j), ((0, 1, 0), 0.5)),
)
#: ``r^2 = x^2 + y^2 + z^2`` as terms.
_R2_TERMS = (((2, 0, 0), 1.0), ((0, 2, 0), 1.0), ((0, 0, 2), 1.0))


def _times_terms(c: np.ndarray, terms: tuple, out: np.ndarray, lead: int = 0) -> None:
    """``out += c * sum_t coef_t x^p y^q z^r`` for polynomials ``c[..., p, q, r]`` (coefficient arrays whose
    last three axes are the exponents), the leading axis of ``out`` offset by ``lead``."""
    k, (P, Q, R) = c.shape[0], c.shape[1:]
    for (dp, dq, dr), coef in terms:
        out[lead : lead + k, dp : dp + P, dq : dq + Q, dr : dr + R] += coef * c


@cache
def harmonic_polynomials(l: int) -> np.ndarray:
    """Coefficients of the unnormalized solid harmonics ``hat e_l^m(x)`` (Canterakis (1995), eq. (3)).

    Parameters
    ----------
    l : int
        Degree, ``l >= 0``.

    Returns
    -------
    complex ndarray of shape (2l+1, l+1, l+1, l+1)
        ``out[k, p, q, r]`` is the coefficient of ``x^p y^q z^r`` in ``hat e_l^m``, ``m = l - k``.
        Built as the coefficient of ``zeta^m`` in ``(hat e_1^1 zeta + hat e_1^0 + hat e_1^-1 / zeta)^l``
        with ``hat e_1 = S x``, ``S = [[j/2, -1/2, 0], [0, 0, 1], [j/2, 1/2, 0]]`` (eqs. (15), (17)).

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (3), (14)-(17).

    Examples
    --------
    >>> from invpose.moments import harmonic_polynomials
    >>> e1 = harmonic_polynomials(1)  # hat e_1^1 = j (x + j y) / 2, hat e_1^0 = z
    >>> complex(e1[0, 1, 0, 0]), complex(e1[0, 0, 1, 0]), complex(e1[1, 0, 0, 1])
    (0.5j, (-0.5+0j), (1+0j))
    """
    if l < 0:
        raise ValueError("l must be >= 0")
    cur = np.ones((1, 1, 1, 1), dtype=complex)
    for lev in range(1, l + 1):  # the coefficient of zeta^m in (sum_m2 hat e_1^m2 zeta^m2)^lev (eqs. (16), (17))
        nxt = np.zeros((2 * lev + 1, lev + 1, lev + 1, lev + 1), dtype=complex)
        for k2, terms in enumerate(_E1_TERMS):  # m = m1 + m2 -> k = k1 + k2
            _times_terms(cur, terms, nxt, lead=k2)
        cur = nxt
    cur.setflags(write=False)
    return cur


def _degree_indices(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exponents ``(p, q, r)`` with ``p + q + r = n``, each an int array of length (n+1)(n+2)/2."""
    pq = [(p, q) for p in range(n, -1, -1) for q in range(n - p, -1, -1)]
    p = np.array([a for a, _ in pq], dtype=np.intp)
    q = np.array([b for _, b in pq], dtype=np.intp)
    return p, q, n - p - q


@cache
def _moment_weights(n: int, l: int) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], np.ndarray]:
    """Weights of Canterakis (1995), eq. (6): ``hat F_nl^m = sum_K w[k, K] M[p_K, q_K, r_K]``, ``m = l - k``.

    ``r^(n-l) conj(hat e_l^m)`` is homogeneous of degree ``n``, so only the (n+1)(n+2)/2 moments with
    ``p + q + r = n`` enter: returns those exponents and ``w`` of shape (2l+1, (n+1)(n+2)/2).
    """
    if l > n or (n - l) % 2:
        raise ValueError(f"spherical moments need n >= l and n - l even, got n={n}, l={l}")
    poly = np.conj(harmonic_polynomials(l))
    for _ in range((n - l) // 2):  # times r^2, (n - l) / 2 times
        grown = np.zeros((poly.shape[0],) + tuple(s + 2 for s in poly.shape[1:]), dtype=complex)
        _times_terms(poly, _R2_TERMS, grown)
        poly = grown
    idx = _degree_indices(n)
    w = np.ascontiguousarray(poly[:, idx[0], idx[1], idx[2]])
    for a in (*idx, w):
        a.setflags(write=False)
    return idx, w


def moment_indices(order: int) -> list[tuple[int, int]]:
    """All ``(n, l)`` with ``1 <= n <= order``, ``l = n, n-2, ... >= 0`` (Canterakis (1995), Sec. 3.1: the
    subspaces M_nl).

    Parameters
    ----------
    order : int
        Highest order ``n``.

    Returns
    -------
    list of (int, int)
        ``(n, l)``, by ``n`` then decreasing ``l``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 3.1.

    Examples
    --------
    >>> from invpose.moments import moment_indices
    >>> moment_indices(3)
    [(1, 1), (2, 2), (2, 0), (3, 3), (3, 1)]
    """
    return [(n, l) for n in range(1, order + 1) for l in range(n, -1, -2)]


def _as_geometric(M: np.ndarray, n: int) -> np.ndarray:
    M = np.asarray(M)
    if M.ndim != 3 or len(set(M.shape)) != 1 or M.shape[0] < n + 1:
        raise InputError(f"need geometric moments of shape (N+1,)*3 with N >= {n}, got {M.shape}")
    return M


def spherical_moments_from_geometric(M: np.ndarray, n: int, l: int, normalized: bool = False) -> np.ndarray:
    """``hat F_nl`` (or ``F_nl`` when ``normalized``) from geometric moments (Canterakis (1995), eqs. (6), (9)).

    Parameters
    ----------
    M : ndarray of shape (N+1, N+1, N+1), N >= n
        Geometric moments ``M[p, q, r]``.
    n, l : int
        Order and degree, ``n >= l``, ``n - l`` even.
    normalized : bool
        Return ``F_nl = c_l^m hat F_nl`` (eq. (9)) instead of ``hat F_nl``.

    Returns
    -------
    complex ndarray of shape (2l+1,)
        ``m = l, ..., -l``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (5), (6), (9).

    Examples
    --------
    >>> from invpose.moments import spherical_moments_from_geometric
    >>> M = invpose.geometric_moments(np.array([[0.0, 0.0, 2.0]]), 1)  # a unit mass on the z axis
    >>> print(spherical_moments_from_geometric(M, 1, 1))  # hat F_11^0 = z
    [0.+0.j 2.+0.j 0.+0.j]
    """
    M = _as_geometric(M, n)
    (p, q, r), w = _moment_weights(n, l)
    F = w @ M[p, q, r].astype(float)
    if normalized:
        F = F * np.array([normalization(l, l - k) for k in range(2 * l + 1)])
    return F


def _looks_like_moments(obj: Any, n: int) -> bool:
    if not isinstance(obj, np.ndarray) or obj.ndim != 3 or len(set(obj.shape)) != 1:
        return False
    N = obj.shape[0] - 1
    if N < max(n, 1):
        return False
    p, q, r = np.indices(obj.shape)
    return bool(np.all(obj[p + q + r > N] == 0)) and N < 32


def spherical_moments(data_or_moments: Any, n: int, l: int, *, normalized: bool = False, **opts: Any) -> np.ndarray:
    """Spherical moments ``hat F_nl^m``, ``m = l..-l``, of an object or of its geometric moments.

    A cubic float array of shape (N+1,)*3 whose entries with ``p + q + r > N`` are all zero is taken
    as geometric moments (what :func:`invpose.geometric_moments` returns); anything else is an object
    and is passed with ``opts`` to :func:`invpose.geometric_moments`. Use
    :func:`spherical_moments_from_geometric` to be explicit. Moments are about the world origin
    (pass central moments for translation invariance). See Canterakis (1995), eqs. (5), (6).

    Parameters
    ----------
    data_or_moments : object or ndarray of shape (N+1, N+1, N+1)
        Geometric moments, or anything :func:`invpose.geometric_moments` takes.
    n, l : int
        Order and degree, ``n >= l``, ``n - l`` even.
    normalized : bool, keyword-only
        Return ``F_nl = c_l^m hat F_nl`` (Canterakis (1995), eq. (9)) instead of ``hat F_nl``.
    **opts
        Passed to :func:`invpose.geometric_moments` when an object is given.

    Returns
    -------
    complex ndarray of shape (2l+1,)
        ``m = l, ..., -l``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (5), (6), (9).

    Examples
    --------
    >>> pts = np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3], [1, 1, 1]])
    >>> F = invpose.spherical_moments(pts, 1, 1)
    >>> bool(np.allclose(F, invpose.spherical_moments(invpose.geometric_moments(pts, 1), 1, 1)))
    True
    >>> print(F)  # hat F_11^0 is the sum of z
    [-1.5-1.j  4. +0.j  1.5-1.j]
    """
    if _looks_like_moments(data_or_moments, n):
        M = data_or_moments
    else:
        from .geometric import geometric_moments

        M = geometric_moments(data_or_moments, order=n, **opts)
    return spherical_moments_from_geometric(M, n, l, normalized=normalized)


def spherical_moment_set(M: np.ndarray, order: int) -> dict[tuple[int, int], np.ndarray]:
    """``{(n, l): hat F_nl}`` for all subspaces with ``1 <= n <= order`` (:func:`moment_indices`).

    The subspaces ``M_nl`` (Canterakis (1995), eq. (21)), each by eq. (6) from the geometric moments.

    Parameters
    ----------
    M : ndarray of shape (N+1, N+1, N+1), N >= order
        Geometric moments (central ones for translation invariance).
    order : int
        Highest order ``n``.

    Returns
    -------
    dict of (n, l) -> complex ndarray of shape (2l+1,)
        ``hat F_nl^m``, ``m = l..-l``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (6), (21).

    Examples
    --------
    >>> from invpose.moments import spherical_moment_set
    >>> Fs = spherical_moment_set(invpose.central_moments(np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3]]), 3), 3)
    >>> sorted(Fs), Fs[3, 3].shape
    ([(1, 1), (2, 0), (2, 2), (3, 1), (3, 3)], (7,))
    """
    return {(n, l): spherical_moments_from_geometric(M, n, l) for n, l in moment_indices(order)}


def mobius_transform(
    F: np.ndarray, alpha: complex, beta: complex, gamma: complex, delta: complex, kappa: complex = 1.0
) -> np.ndarray:
    """zeta-coded substitution ``G(zeta) = [(alpha zeta + beta)(gamma zeta + delta) / (kappa zeta)]^l F(w)``,
    ``w = (alpha zeta + beta) / (gamma zeta + delta)``.

    The form shared by eqs. (23), (24), (26) and (28) of Canterakis (1995): with ``F(zeta) = sum_m F^m zeta^m`` it is
    ``kappa^-l zeta^-l sum_m F^m (alpha zeta + beta)^(l+m) (gamma zeta + delta)^(l-m)``, again a
    Laurent polynomial from ``zeta^-l`` to ``zeta^l``.

    Parameters
    ----------
    F : complex ndarray of shape (2l+1,) or (2l+1, K)
        zeta-coded coefficients, ``m = l..-l``; K vectors at once for shape (2l+1, K).
    alpha, beta, gamma, delta : complex
        The coefficients of the substitution ``w``.
    kappa : complex, optional
        The divisor of ``zeta`` in the prefactor (1 by default).

    Returns
    -------
    complex ndarray of the same shape as ``F``
        ``G``'s coefficients, ``m = l..-l``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (23), (24), (26), (28).

    Examples
    --------
    >>> from invpose.moments import mobius_transform
    >>> F = np.array([1.0, 2.0, 3.0])
    >>> print(mobius_transform(F, 1.0, 0.0, 0.0, 1.0).real)  # the identity substitution
    [1. 2. 3.]
    >>> print(mobius_transform(F, 0.0, 1.0, 1.0, 0.0).real)  # zeta -> 1 / zeta reverses m
    [3. 2. 1.]
    """
    F = np.asarray(F, dtype=complex)
    l = (F.shape[0] - 1) // 2
    return (_mobius_matrix(l, alpha, beta, gamma, delta) @ F) * complex(kappa) ** (-l)


def _mobius_matrix(l: int, alpha: complex, beta: complex, gamma: complex, delta: complex) -> np.ndarray:
    """Column ``k`` (``m = l - k``): coefficients of ``zeta^-l (alpha zeta + beta)^(l+m) (gamma zeta + delta)^(l-m)``
    for ``zeta^l .. zeta^-l``; shape (2l+1, 2l+1). Up to ``wigner.TABLE_MAX_L`` from the binomial
    expansion's monomial table (:func:`~invpose.moments.wigner.mobius_stack`), beyond by
    :func:`_mobius_products` (faster there)."""
    if l > TABLE_MAX_L:
        return mobius_products(l, alpha, beta, gamma, delta)
    n = 2 * l + 1
    return mobius_stack((l,), np.array([[alpha, beta, gamma, delta]], dtype=complex)).reshape(n, n)


def action_matrix(l: int, a: complex, b: complex, eps: int = 1) -> np.ndarray:
    """Matrix ``D`` with ``hat F_R,nl = D hat F_nl`` for ``R = diag(1, 1, eps) P(a, b)`` (Canterakis (1995), eq. (23)).

    ``f_R(x) = f(R^-1 x)`` is the object moved (actively) by ``R``. Shape (2l+1, 2l+1).

    Parameters
    ----------
    l : int
        Degree.
    a, b : complex
        Cayley-Klein parameters of ``P``.
    eps : {1, -1}
        ``-1`` for the mirror ``diag(1, 1, -1)`` after ``P``.

    Returns
    -------
    complex ndarray of shape (2l+1, 2l+1)
        ``D``, rows and columns ``m = l..-l``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eq. (23).

    Examples
    --------
    >>> from invpose.moments import action_matrix, decompose_rotoreflection, linear_transform_moments
    >>> from invpose.moments import spherical_moments_from_geometric as sph
    >>> from invpose.rotations import matrix_from_rotvec
    >>> M = invpose.geometric_moments(np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3], [1, 1, 1]]), 3)
    >>> R = matrix_from_rotvec([0.3, -0.2, 0.5])
    >>> D = action_matrix(3, *decompose_rotoreflection(R))
    >>> bool(np.allclose(sph(linear_transform_moments(M, R), 3, 3), D @ sph(M, 3, 3)))
    True
    """
    eye = np.eye(2 * l + 1, dtype=complex)
    ac, bc = np.conj(a), np.conj(b)
    return mobius_transform(eye, ac * eps, -b, bc * eps, a)


def decompose_rotoreflection(R: np.ndarray) -> tuple[complex, complex, int]:
    """``(a, b, eps)`` with ``R = diag(1, 1, eps) P(a, b)`` for an orthogonal 3x3 ``R`` (Canterakis (1995), Sec. 4.2).

    Parameters
    ----------
    R : array_like of shape (3, 3)
        Orthogonal.

    Returns
    -------
    a, b : complex
        Cayley-Klein parameters of the proper part ``P``.
    eps : int
        ``sign(det R)``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, Sec. 4.2.

    Examples
    --------
    >>> from invpose.moments import decompose_rotoreflection
    >>> decompose_rotoreflection(np.diag([1.0, 1.0, -1.0]))
    ((1+0j), 0j, -1)
    """
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3):
        raise InputError(f"expected a 3x3 matrix, got {R.shape}")
    if not np.isfinite(R).all():
        raise InputError("the rotoreflection has non-finite entries")
    eps = 1 if np.linalg.det(R) > 0 else -1
    P = R.copy()
    P[2] *= eps  # diag(1, 1, eps) R: proper by construction
    w, x, y, z = quaternion_of_orthogonal(P).tolist()
    return complex(w, z), complex(x, y), eps


def transform_moment_set(
    Fs: dict[tuple[int, int], np.ndarray], R: np.ndarray
) -> dict[tuple[int, int], np.ndarray]:
    """Spherical moments of the object moved by the orthogonal ``R`` (Canterakis (1995), eq. (23)), for every (n, l).

    Parameters
    ----------
    Fs : dict of (n, l) -> complex ndarray of shape (2l+1,)
        Spherical moments, as :func:`spherical_moment_set` returns them.
    R : array_like of shape (3, 3)
        Orthogonal.

    Returns
    -------
    dict of (n, l) -> complex ndarray of shape (2l+1,)
        The moments of ``f_R(x) = f(R^-1 x)``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eq. (23).

    Examples
    --------
    >>> from invpose.moments import linear_transform_moments, spherical_moment_set, transform_moment_set
    >>> from invpose.rotations import matrix_from_rotvec
    >>> M = invpose.geometric_moments(np.array([[1.0, 0, 0], [0, 2, 0], [0, 0, 3], [1, 1, 1]]), 3)
    >>> R = matrix_from_rotvec([0.3, -0.2, 0.5])
    >>> moved = spherical_moment_set(linear_transform_moments(M, R), 3)
    >>> all(np.allclose(F, moved[key]) for key, F in transform_moment_set(spherical_moment_set(M, 3), R).items())
    True
    """

    D = action_blocks(tuple({l for _, l in Fs}), *decompose_rotoreflection(R))
    return {(n, l): D[l] @ F for (n, l), F in Fs.items()}
