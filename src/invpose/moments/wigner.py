"""The rotation action on one subspace of spherical moments as a Wigner-D block, and its generators.

000_9b22defe6574d790.txt eq. (23) writes the action of ``R = diag(1, 1, eps) P(a, b)`` on the
zeta-coded moments as the Moebius substitution of :func:`invpose.moments.spherical.mobius_transform`
with ``(alpha, beta, gamma, delta) = (a* eps, -b, b* eps, a)``: column ``m`` of the (2l+1)-square
block holds the coefficients of ``zeta^-l (alpha zeta + beta)^(l+m) (gamma zeta + delta)^(l-m)``.
Expanded by the binomial theorem, the entry of row ``m'`` is

    ``D[m', m] = sum_i C(l+m, i) C(l-m, l+m'-i) alpha^i beta^(l+m-i) gamma^(l+m'-i) delta^(i-m-m')``,

a fixed table of monomials per ``l`` (:func:`action_block`, no polynomial products at run time).
In the coordinates ``c_l^m hat F`` (eq. 8, :func:`~invpose.moments.spherical.norm_weights`) the block
is unitary (:func:`unitary_block`), and since the action is a representation,
``D(R0 expm([w]_x)) = D(R0) D(expm([w]_x))``: the derivative with respect to the rotation vector at
``w = 0`` is ``D(R0) J_k`` with the Lie-algebra generators ``J_k`` of the ``l``-representation
(:func:`generators`). Differentiating the monomials at the identity (``alpha = delta = 1``,
``beta = gamma = 0``) gives a tridiagonal ``J``: diagonal ``(l+m) d alpha + (l-m) d delta``, from
``m`` to ``m-1``: ``(l+m) d beta``, from ``m`` to ``m+1``: ``(l-m) d gamma``; a turn by ``t`` about
axis ``k`` has the quaternion ``(1, t e_k / 2)`` to first order, so with ``(a, b) = (w + j z, x + j y)``
(:func:`invpose.rotations.cayley_klein_from_quaternion`) ``(da, db) = (0, 1/2), (0, j/2), (j/2, 0)``
for ``k = x, y, z``. Both are checked against finite differences in ``tests/test_refine_jacobian.py``.
"""

from __future__ import annotations

from functools import cache
from math import comb

import numpy as np

from .spherical import norm_weights

__all__ = ["action_block", "unitary_block", "generators"]


@cache
def _monomial_table(l: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Coefficients and exponents ``(coef, e_alpha, e_beta, e_gamma, e_delta)``, each (2l+1, 2l+1, 2l+1)
    (row ``m' = l - k'``, column ``m = l - k``, summation index ``i``) of the expansion in the module
    docstring; invalid ``i`` have coefficient 0 and exponents 0."""
    n = 2 * l + 1
    shape = (n, n, n)
    coef = np.zeros(shape)
    exps = [np.zeros(shape, dtype=np.intp) for _ in range(4)]
    for kr in range(n):
        mr = l - kr
        for kc in range(n):
            m = l - kc
            for i in range(max(0, m + mr), min(l + m, l + mr) + 1):
                coef[kr, kc, i] = comb(l + m, i) * comb(l - m, l + mr - i)
                for e, v in zip(exps, (i, l + m - i, l + mr - i, i - m - mr)):
                    e[kr, kc, i] = v
    for x in (coef, *exps):
        x.setflags(write=False)
    return (coef, *exps)  # type: ignore[return-value]


def action_block(l: int, a: complex, b: complex, eps: int = 1) -> np.ndarray:
    """``D`` with ``hat F_R,nl = D hat F_nl`` for ``R = diag(1, 1, eps) P(a, b)`` (000 eq. 23).

    The same matrix as :func:`invpose.moments.spherical.action_matrix`, from the monomial table.

    Parameters
    ----------
    l, a, b, eps
        As :func:`~invpose.moments.spherical.action_matrix`: the degree, the Cayley-Klein parameters of
        ``P`` and the mirror sign.

    Returns
    -------
    complex ndarray of shape (2l+1, 2l+1)

    Examples
    --------
    >>> from invpose.moments import action_block, action_matrix, decompose_rotoreflection
    >>> from invpose.rotations import matrix_from_rotvec
    >>> abe = decompose_rotoreflection(matrix_from_rotvec([0.3, -0.2, 0.5]) @ np.diag([1.0, 1.0, -1.0]))
    >>> bool(np.allclose(action_block(3, *abe), action_matrix(3, *abe)))
    True
    """
    coef, ea, eb, eg, ed = _monomial_table(l)
    k = np.arange(2 * l + 1)
    ac, bc = np.conj(a), np.conj(b)
    pa, pb, pg, pd = (np.power(complex(z), k) for z in (ac * eps, -b, bc * eps, a))
    return np.einsum("rci,rci->rc", coef * pa[ea] * pb[eb], pg[eg] * pd[ed])


def unitary_block(l: int, a: complex, b: complex, eps: int = 1) -> np.ndarray:
    """``U = C D C^-1`` with ``C = diag(c_l^m)`` (000 eq. 8): the action in the coordinates
    ``c_l^m hat F`` where it is unitary. Shape (2l+1, 2l+1).

    Parameters
    ----------
    l, a, b, eps
        As :func:`~invpose.moments.spherical.action_matrix`: the degree, the Cayley-Klein parameters of
        ``P`` and the mirror sign.

    Returns
    -------
    complex ndarray of shape (2l+1, 2l+1)

    Examples
    --------
    >>> from invpose.moments import decompose_rotoreflection, unitary_block
    >>> from invpose.rotations import matrix_from_rotvec
    >>> U = unitary_block(2, *decompose_rotoreflection(matrix_from_rotvec([0.3, -0.2, 0.5])))
    >>> bool(np.allclose(U.conj().T @ U, np.eye(5)))
    True
    """
    c = norm_weights(l)
    return c[:, None] * action_block(l, a, b, eps) / c[None, :]


@cache
def generators(l: int) -> np.ndarray:
    """``J_k = d/dt U(expm(t [e_k]_x))`` at ``t = 0``, ``k = x, y, z``, in the unitary coordinates.

    ``U(R expm([w]_x)) = U(R) (I + sum_k w_k J_k) + O(|w|^2)``; each ``J_k`` is anti-Hermitian.

    Parameters
    ----------
    l : int
        Degree.

    Returns
    -------
    complex ndarray of shape (3, 2l+1, 2l+1), read-only

    Examples
    --------
    >>> from invpose.moments import decompose_rotoreflection, generators, unitary_block
    >>> from invpose.rotations import matrix_from_rotvec
    >>> t = 1e-6
    >>> U = unitary_block(2, *decompose_rotoreflection(matrix_from_rotvec([0.0, 0.0, t])))
    >>> bool(np.allclose((U - np.eye(5)) / t, generators(2)[2], atol=1e-5))
    True
    """
    n = 2 * l + 1
    c = norm_weights(l)
    out = np.zeros((3, n, n), dtype=complex)
    for k, (da, db) in enumerate(((0.0, 0.5), (0.0, 0.5j), (0.5j, 0.0))):
        dal, dbe, dga, dde = np.conj(da), -db, np.conj(db), da
        J = np.zeros((n, n), dtype=complex)
        for kc in range(n):
            m = l - kc
            J[kc, kc] = (l + m) * dal + (l - m) * dde
            if kc + 1 < n:
                J[kc + 1, kc] = (l + m) * dbe  # to m - 1
            if kc > 0:
                J[kc - 1, kc] = (l - m) * dga  # to m + 1
        out[k] = c[:, None] * J / c[None, :]
    out.setflags(write=False)
    return out
