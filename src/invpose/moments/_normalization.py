"""The normalization of the spherical moments, and the substitution matrices by polynomial products.

What both :mod:`invpose.moments.spherical` and :mod:`invpose.moments.wigner` build on, so that neither
imports the other in a circle: the factors ``c_l^m`` of Canterakis (1995), eq. (8), in which the action
of a rotation on the moments of degree ``l`` is unitary, and the substitution (Moebius) matrices of
eq. (23)-(28) from polynomial products, the reference for the binomial tables of
:func:`~invpose.moments.wigner.mobius_stack` and the path above their degree.

References
----------
.. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects" (in
   German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (8), (9), (23)-(28).
"""

from __future__ import annotations

from functools import cache
from math import factorial, sqrt

import numpy as np

__all__ = ["normalization", "norm_weights", "mobius_products"]


def normalization(l: int, m: int) -> float:
    """``c_l^m = sqrt((2l+1)(l+m)!(l-m)!) / l!`` of Canterakis (1995), eq. (8); ``F = c_l^m hat F`` (eq. (9)).

    Parameters
    ----------
    l, m : int
        Degree and order, ``|m| <= l``.

    Returns
    -------
    float
        ``c_l^m``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (8), (9).

    Examples
    --------
    >>> from invpose.moments import normalization
    >>> round(normalization(1, 1) ** 2, 12), round(normalization(1, 0) ** 2, 12)  # c_1^1 = sqrt 6, c_1^0 = sqrt 3
    (6.0, 3.0)
    """
    if abs(m) > l:
        raise ValueError(f"|m| = {abs(m)} > l = {l}")
    return sqrt((2 * l + 1) * factorial(l + m) * factorial(l - m)) / factorial(l)


@cache
def norm_weights(l: int) -> np.ndarray:
    """``c_l^m`` for ``m = l..-l`` (Canterakis (1995), eq. (8)): ``c * hat F`` are the coordinates in which the
    action of a rotation (eq. (23)) is unitary, so Euclidean norms there are rotation invariant. Read-only, (2l+1,).

    Parameters
    ----------
    l : int
        Degree, ``l >= 0``.

    Returns
    -------
    ndarray of shape (2l+1,), read-only
        ``c_l^l, ..., c_l^-l``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (8), (23).

    Examples
    --------
    >>> from invpose.moments import norm_weights
    >>> print(np.round(norm_weights(1) ** 2, 12))
    [6. 3. 6.]
    """
    w = np.array([normalization(l, m) for m in range(l, -l - 1, -1)])
    w.setflags(write=False)
    return w


def mobius_products(l: int, alpha: complex, beta: complex, gamma: complex, delta: complex) -> np.ndarray:
    """The substitution matrix of :func:`~invpose.moments.spherical.mobius_transform` by polynomial products.

    Column ``k`` (``m = l - k``) holds the coefficients of
    ``zeta^-l (alpha zeta + beta)^(l+m) (gamma zeta + delta)^(l-m)`` for ``zeta^l .. zeta^-l``
    (Canterakis (1995), eq. (23)-(28)); the reference for the binomial tables of
    :func:`~invpose.moments.wigner.mobius_stack`, and the faster path above their degree.

    Parameters
    ----------
    l : int
        Degree.
    alpha, beta, gamma, delta : complex
        The substitution's coefficients.

    Returns
    -------
    complex ndarray of shape (2l+1, 2l+1)
        The substitution matrix, rows and columns ``m = l..-l``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (23)-(28).

    Examples
    --------
    >>> from invpose.moments._normalization import mobius_products
    >>> print(mobius_products(1, 1.0, 0.0, 0.0, 1.0).real)  # the identity substitution
    [[1. 0. 0.]
     [0. 1. 0.]
     [0. 0. 1.]]
    """
    n = 2 * l
    P = [np.ones(1, dtype=complex)]  # P[k]: ascending coefficients of (beta + alpha zeta)^k
    Q = [np.ones(1, dtype=complex)]
    for _ in range(n):
        P.append(np.convolve(P[-1], [beta, alpha]))
        Q.append(np.convolve(Q[-1], [delta, gamma]))
    out = np.empty((n + 1, n + 1), dtype=complex)
    for k in range(n + 1):
        m = l - k
        out[:, k] = np.convolve(P[l + m], Q[l - m])[::-1]  # descending: row k' holds m' = l - k'
    return out
