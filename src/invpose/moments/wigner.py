"""The rotation action on one subspace of spherical moments as a Wigner-D block, and its generators.

Canterakis (1995), eq. (23), writes the action of ``R = diag(1, 1, eps) P(a, b)`` on the
zeta-coded moments as the Moebius substitution of :func:`invpose.moments.spherical.mobius_transform`
with ``(alpha, beta, gamma, delta) = (a* eps, -b, b* eps, a)``: column ``m`` of the (2l+1)-square
block holds the coefficients of ``zeta^-l (alpha zeta + beta)^(l+m) (gamma zeta + delta)^(l-m)``.
Expanded by the binomial theorem, the entry of row ``m'`` is

    ``D[m', m] = sum_i C(l+m, i) C(l-m, l+m'-i) alpha^i beta^(l+m-i) gamma^(l+m'-i) delta^(i-m-m')``,

a fixed table of monomials per ``l`` (:func:`action_block`, no polynomial products at run time).
In the coordinates ``c_l^m hat F`` (eq. (8), :func:`~invpose.moments.spherical.norm_weights`) the block
is unitary (:func:`unitary_block`), and since the action is a representation,
``D(R0 expm([w]_x)) = D(R0) D(expm([w]_x))``: the derivative with respect to the rotation vector at
``w = 0`` is ``D(R0) J_k`` with the Lie-algebra generators ``J_k`` of the ``l``-representation
(:func:`generators`). Differentiating the monomials at the identity (``alpha = delta = 1``,
``beta = gamma = 0``) gives a tridiagonal ``J``: diagonal ``(l+m) d alpha + (l-m) d delta``, from
``m`` to ``m-1``: ``(l+m) d beta``, from ``m`` to ``m+1``: ``(l-m) d gamma``; a turn by ``t`` about
axis ``k`` has the quaternion ``(1, t e_k / 2)`` to first order, so with ``(a, b) = (w + j z, x + j y)``
(:func:`invpose.rotations.cayley_klein_from_quaternion`) ``(da, db) = (0, 1/2), (0, j/2), (j/2, 0)``
for ``k = x, y, z``. Both are checked against finite differences in
``tests/moments/test_wigner.py`` (and the residual's Jacobian in ``tests/objects3d/test_refine.py``).

References
----------
.. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects" (in
   German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (7), (8), (23).
"""

from __future__ import annotations

from functools import cache
from math import comb

import numpy as np

from .. import _kernels
from ._normalization import mobius_products, norm_weights

__all__ = [
    "action_block", "action_blocks", "unitary_block", "stacked_blocks", "mobius_stack", "block_offsets", "generators",
    "action_substitution",
]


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


@cache
def block_offsets(ls: tuple[int, ...], top: bool = False) -> tuple[tuple[int, int], ...]:
    """Row and column offsets of each block ``l`` of ``ls`` in :func:`stacked_blocks`.

    Parameters
    ----------
    ls : tuple of int
        Degrees, in the order stacked.
    top : bool
        Only rows ``m' = l..0`` of each block (``l + 1`` rows instead of ``2l + 1``).

    Returns
    -------
    tuple of (int, int)
        The (row, column) offset of each degree's block, then the total (rows, columns).

    Examples
    --------
    >>> from invpose.moments import block_offsets
    >>> block_offsets((1, 2), top=True)
    ((0, 0), (2, 3), (5, 8))
    """
    out, r, c = [], 0, 0
    for l in ls:
        out.append((r, c))
        r, c = r + (l + 1 if top else 2 * l + 1), c + 2 * l + 1
    return (*out, (r, c))


@cache
def _stacked_table(ls: tuple[int, ...], top: bool, unitary: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The monomial tables of the blocks ``ls`` flattened into one: coefficients (E, T), indices
    (E, T, 2) into the ravelled tables of ``alpha^i beta^j`` and ``gamma^k delta^m`` (each
    ``(2 max(ls) + 1)`` squared), and each entry's flat position in the block-diagonal stack (E,).
    Unitary: times ``c_l^m' / c_l^m``."""
    width = 2 * max(ls) + 1
    offsets = block_offsets(ls, top)
    cols = offsets[-1][1]
    coefs, idxs, pos = [], [], []
    for l, (r0, c0) in zip(ls, offsets):
        coef, ea, eb, eg, ed = _monomial_table(l)
        rows = l + 1 if top else 2 * l + 1
        n = 2 * l + 1
        c = np.asarray(coef[:rows]) * (norm_weights(l)[:rows, None, None] / norm_weights(l)[None, :, None]
                                       if unitary else 1.0)
        pad = ((0, 0), (0, 0), (0, width - n))
        coefs.append(np.pad(c, pad).reshape(rows * n, width))
        # alpha^i beta^j in the outer-product table (width, width), gamma^k delta^m likewise
        idx = np.stack([ea[:rows] * width + eb[:rows], eg[:rows] * width + ed[:rows]], axis=-1)
        idxs.append(np.pad(idx, (*pad, (0, 0))).reshape(rows * n, width, 2))
        rr, cc = np.meshgrid(np.arange(rows), np.arange(n), indexing="ij")
        pos.append(((r0 + rr) * cols + c0 + cc).ravel())
    out = (np.concatenate(coefs), np.concatenate(idxs), np.concatenate(pos))
    for x in out:
        x.setflags(write=False)
    return out


def stacked_table(ls: tuple[int, ...], *, top: bool = False,
                  unitary: bool = False) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """The flattened monomial tables of :func:`mobius_stack` ``(coef (E, T), idx (E, T, 2), pos (E,),
    width)``, cached per arguments: for callers that evaluate the same blocks many times.

    Parameters
    ----------
    ls : tuple of int
        Degrees.
    top, unitary : bool, keyword-only
        As :func:`stacked_blocks`.

    Returns
    -------
    coef, idx, pos : read-only ndarrays of shapes (E, T), (E, T, 2) and (E,)
        The coefficients, the indices into the power tables and each entry's flat position.
    width : int
        ``2 max(ls) + 1``, the length of each power table.

    Examples
    --------
    >>> from invpose.moments.wigner import stacked_table
    >>> coef, idx, pos, width = stacked_table((1, 2), top=True)
    >>> coef.shape, idx.shape, pos.shape, width
    ((21, 5), (21, 5, 2), (21,), 5)
    """
    return (*_stacked_table(tuple(int(l) for l in ls), bool(top), bool(unitary)), 2 * max(ls) + 1)


def stacked_blocks(ls: tuple[int, ...], a: complex | np.ndarray, b: complex | np.ndarray, eps: int | np.ndarray = 1,
                   *, top: bool = False, unitary: bool = False) -> np.ndarray:
    """The blocks ``D_l`` (or ``U_l``, :func:`unitary_block`) of every degree in ``ls`` for
    ``R = diag(1, 1, eps) P(a, b)`` (Canterakis (1995), eq. (23)), block-diagonally stacked, from
    one evaluation of the flattened monomial tables (the expansion in the module docstring); for one
    rotoreflection or for K at once.

    Parameters
    ----------
    ls : tuple of int
        Degrees ``l >= 0``, in the order stacked (offsets: :func:`block_offsets`).
    a, b, eps : scalars, or arrays of shape (K,)
        As :func:`~invpose.moments.spherical.action_matrix`.
    top : bool, keyword-only
        Only rows ``m' = l..0`` of each block (the rest follow from eq. (7) for real objects).
    unitary : bool, keyword-only
        The unitary blocks ``C D C^-1`` instead of ``D``.

    Returns
    -------
    complex ndarray of shape (rows, columns) or (K, rows, columns)
        The block-diagonal stack; ``(rows, columns)`` is :func:`block_offsets` ``(ls, top)[-1]``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eq. (23).

    Examples
    --------
    >>> from invpose.moments import action_matrix, block_offsets, decompose_rotoreflection, stacked_blocks
    >>> from invpose.rotations import matrix_from_rotvec
    >>> abe = decompose_rotoreflection(matrix_from_rotvec([0.3, -0.2, 0.5]))
    >>> S = stacked_blocks((1, 3), *abe)
    >>> (r, c), _, shape = block_offsets((1, 3))
    >>> shape, bool(np.allclose(S[3:, 3:], action_matrix(3, *abe))), bool(np.all(S[:3, 3:] == 0))
    ((10, 10), True, True)
    >>> stacked_blocks((1, 3), [abe[0]] * 4, [abe[1]] * 4, [1] * 4).shape
    (4, 10, 10)
    """
    ls = tuple(int(l) for l in ls)
    z = action_substitution(a, b, eps).reshape(-1, 4)
    return mobius_stack(ls, z, top=top, unitary=unitary).reshape(*np.shape(a), *block_offsets(ls, bool(top))[-1])


def action_substitution(a: complex | np.ndarray, b: complex | np.ndarray, eps: int | np.ndarray = 1) -> np.ndarray:
    """``(alpha, beta, gamma, delta) = (a* eps, -b, b* eps, a)``: the Moebius substitution by which
    ``R = diag(1, 1, eps) P(a, b)`` acts (Canterakis (1995), eq. (23); the module docstring).

    Parameters
    ----------
    a, b, eps : scalars, or arrays of shape (K,)
        As :func:`~invpose.moments.spherical.action_matrix`.

    Returns
    -------
    complex ndarray of shape (4,) or (K, 4)
        ``(alpha, beta, gamma, delta)``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eq. (23).

    Examples
    --------
    >>> from invpose.moments import action_substitution
    >>> print(action_substitution(1j, 0.0, -1))  # a half turn about z, then the mirror
    [ 0.+1.j -0.-0.j  0.+0.j  0.+1.j]
    """
    if np.shape(a):
        a, b, eps = np.asarray(a, dtype=complex), np.asarray(b, dtype=complex), np.asarray(eps)
        return np.stack([np.conj(a) * eps, -b, np.conj(b) * eps, a], axis=-1)
    a, b = complex(a), complex(b)  # one rotoreflection: Python complex arithmetic, no array temporaries
    return np.array([a.conjugate() * eps, -b, b.conjugate() * eps, a])


def mobius_stack(ls: tuple[int, ...], z: np.ndarray, *, top: bool = False, unitary: bool = False) -> np.ndarray:
    """The matrices of the zeta-coded Moebius substitution (:func:`~invpose.moments.spherical.mobius_transform`,
    without ``kappa``) for ``(alpha, beta, gamma, delta)`` = each row of ``z``, degrees ``ls`` stacked
    block-diagonally, from the flattened monomial tables; :func:`stacked_blocks` with
    ``z = (a* eps, -b, b* eps, a)`` is the rotation action (Canterakis (1995), eq. (23)).

    Parameters
    ----------
    ls : tuple of int
        Degrees.
    z : complex ndarray of shape (K, 4)
        ``(alpha, beta, gamma, delta)`` per substitution.
    top, unitary : bool, keyword-only
        As :func:`stacked_blocks`.

    Returns
    -------
    complex ndarray of shape (K, rows * columns)
        Each row the ravelled block-diagonal stack (shape :func:`block_offsets` ``(ls, top)[-1]``).

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eq. (23).

    Examples
    --------
    >>> from invpose.moments import mobius_stack, mobius_transform
    >>> F = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    >>> M = mobius_stack((2,), np.array([[1.0, 0.5, -0.25, 2.0]])).reshape(5, 5)
    >>> bool(np.allclose(M @ F, mobius_transform(F, 1.0, 0.5, -0.25, 2.0)))
    True
    """
    ls = tuple(int(l) for l in ls)
    coef, idx, pos, width = stacked_table(ls, top=top, unitary=unitary)
    z = np.asarray(z, dtype=complex)
    shape = block_offsets(ls, bool(top))[-1]
    out = np.zeros((z.shape[0], shape[0] * shape[1]), dtype=complex)
    kernel = _kernels.kernel("wigner", "stacked_values", 0.0)  # microseconds: never starts numba
    if kernel is not None:
        kernel(coef, idx, pos, width, z, out)
    else:
        p = np.power(z[..., None], np.arange(width))  # (K, 4, width)
        ab = (p[:, 0, :, None] * p[:, 1, None, :]).reshape(-1, width * width)  # alpha^i beta^j
        gd = (p[:, 2, :, None] * p[:, 3, None, :]).reshape(-1, width * width)  # gamma^k delta^m
        out[:, pos] = np.einsum("et,ket->ke", coef, ab[:, idx[..., 0]] * gd[:, idx[..., 1]])
    return out


#: Highest degree computed from the monomial tables (:func:`action_blocks`); beyond it the
#: polynomial products of :func:`~invpose.moments.spherical.action_matrix` are faster (l = 12: 0.45
#: vs 0.41 ms, l = 20: 2 vs 0.75 ms; l = 3: 0.05 vs 0.3 ms).
TABLE_MAX_L = 10


def action_blocks(ls: tuple[int, ...], a: complex, b: complex, eps: int = 1) -> dict[int, np.ndarray]:
    """``D_l`` of :func:`action_block` for each degree of ``ls`` (Canterakis (1995), eq. (23)): those up to
    :data:`TABLE_MAX_L` in one :func:`stacked_blocks` evaluation, the others by
    :func:`~invpose.moments.spherical.action_matrix`.

    Parameters
    ----------
    ls : tuple of int
        Degrees.
    a, b : complex
        Cayley-Klein parameters of ``P``, as :func:`~invpose.moments.spherical.action_matrix`.
    eps : {1, -1}
        The mirror sign.

    Returns
    -------
    dict of l -> complex ndarray of shape (2l+1, 2l+1)
        ``D_l`` for each degree.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eq. (23).

    Examples
    --------
    >>> from invpose.moments import action_blocks, action_matrix, decompose_rotoreflection
    >>> from invpose.rotations import matrix_from_rotvec
    >>> abe = decompose_rotoreflection(matrix_from_rotvec([0.3, -0.2, 0.5]))
    >>> D = action_blocks((2, 12), *abe)
    >>> all(np.allclose(D[l], action_matrix(l, *abe)) for l in (2, 12))
    True
    """
    small = tuple(sorted({int(l) for l in ls if l <= TABLE_MAX_L}))
    out = {l: mobius_products(l, np.conj(a) * eps, -b, np.conj(b) * eps, a) for l in ls if l > TABLE_MAX_L}
    if small:
        S = stacked_blocks(small, a, b, eps)
        for l, (r, c) in zip(small, block_offsets(small)):
            out[l] = S[r : r + 2 * l + 1, c : c + 2 * l + 1]
    return out


def action_block(l: int, a: complex, b: complex, eps: int = 1) -> np.ndarray:
    """``D`` with ``hat F_R,nl = D hat F_nl`` for ``R = diag(1, 1, eps) P(a, b)`` (Canterakis (1995), eq. (23)).

    The same matrix as :func:`invpose.moments.spherical.action_matrix`, from the monomial table.

    Parameters
    ----------
    l, a, b, eps
        As :func:`~invpose.moments.spherical.action_matrix`: the degree, the Cayley-Klein parameters of
        ``P`` and the mirror sign.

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
    >>> from invpose.moments import action_block, action_matrix, decompose_rotoreflection
    >>> from invpose.rotations import matrix_from_rotvec
    >>> abe = decompose_rotoreflection(matrix_from_rotvec([0.3, -0.2, 0.5]) @ np.diag([1.0, 1.0, -1.0]))
    >>> bool(np.allclose(action_block(3, *abe), action_matrix(3, *abe)))
    True
    """
    return stacked_blocks((l,), a, b, eps)


def unitary_block(l: int, a: complex, b: complex, eps: int = 1) -> np.ndarray:
    """``U = C D C^-1`` with ``C = diag(c_l^m)`` (Canterakis (1995), eq. (8)): the action in the coordinates
    ``c_l^m hat F`` where it is unitary. Shape (2l+1, 2l+1).

    Parameters
    ----------
    l, a, b, eps
        As :func:`~invpose.moments.spherical.action_matrix`: the degree, the Cayley-Klein parameters of
        ``P`` and the mirror sign.

    Returns
    -------
    complex ndarray of shape (2l+1, 2l+1)
        ``U``, unitary.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (8), (23).

    Examples
    --------
    >>> from invpose.moments import decompose_rotoreflection, unitary_block
    >>> from invpose.rotations import matrix_from_rotvec
    >>> U = unitary_block(2, *decompose_rotoreflection(matrix_from_rotvec([0.3, -0.2, 0.5])))
    >>> bool(np.allclose(U.conj().T @ U, np.eye(5)))
    True
    """
    return stacked_blocks((l,), a, b, eps, unitary=True)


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
        ``J_x, J_y, J_z``.

    References
    ----------
    .. [1] N. Canterakis, "Complete invariants and pose computation for general rotoreflections of 3-D objects"
       (in German), internal report 4/95, TU Hamburg-Harburg, 1995, eqs. (8), (23).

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
