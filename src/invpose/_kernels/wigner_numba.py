"""The numba kernel of :func:`invpose.moments.wigner.stacked_blocks` (imported only when numba is
installed, extra ``[fast]``).

The same sums as the numpy path: entry ``e`` of the stacked blocks is
``sum_t coef[e, t] alpha^i beta^j gamma^k delta^m`` (Canterakis (1995), eq. (23), expanded by the
binomial theorem, :mod:`invpose.moments.wigner`), with ``(i, j)`` and ``(k, m)`` read from the flat
indices ``idx[e, t] = (i width + j, k width + m)``. The refinement of :func:`invpose.align` evaluates
a few blocks of degree <= 3 some twenty times per call, where numpy's per-call overhead (tens of
microseconds) outweighs the arithmetic (a few hundred complex products); :func:`acted_parts` also
multiplies the blocks into the refinement's constant matrix and reads the residual and its derivatives
out of the product (:meth:`invpose.objects3d.refine.MomentMismatch._parts`), in one call.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["stacked_values", "acted_parts"]


def _stacked_values(coef, idx, pos, width, z, out):  # pragma: no cover - compiled by numba
    """coef (E, T), idx (E, T, 2), pos (E,), z (K, 4) = (alpha, beta, gamma, delta), out (K, size)."""
    p = np.empty((4, width), np.complex128)
    for k in range(z.shape[0]):
        for v in range(4):
            p[v, 0] = 1.0
            for i in range(1, width):
                p[v, i] = p[v, i - 1] * z[k, v]
        for e in range(coef.shape[0]):
            acc = 0j
            for t in range(coef.shape[1]):
                c = coef[e, t]
                if c != 0.0:
                    ab = idx[e, t, 0]
                    gd = idx[e, t, 1]
                    acc += c * ((p[0, ab // width] * p[1, ab % width]) * (p[2, gd // width] * p[3, gd % width]))
            out[k, pos[e]] = acc


_OPTIONS = dict(nogil=True, error_model="numpy")
try:
    #: ``stacked_values(coef, idx, pos, width, z, out)``: see :func:`_stacked_values`
    stacked_values = numba.njit(cache=True, **_OPTIONS)(_stacked_values)
except RuntimeError:  # pragma: no cover - no writable cache location: compile in each process
    stacked_values = numba.njit(**_OPTIONS)(_stacked_values)


def _normal_sums(out, m, red):  # pragma: no cover - compiled by numba
    """From ``out = (r (m,), D (m, 9) ravelled)``: ``red = (r.r, r @ D (9), J^T J (6: i <= j))``, ``J = D[:, :3]``."""
    for k in range(red.shape[0]):
        red[k] = 0.0
    for i in range(m):
        ri = out[i]
        red[0] += ri * ri
        d = out[m + 9 * i : m + 9 * i + 9]
        for j in range(9):
            red[1 + j] += ri * d[j]
        red[10] += d[0] * d[0]
        red[11] += d[0] * d[1]
        red[12] += d[0] * d[2]
        red[13] += d[1] * d[1]
        red[14] += d[1] * d[2]
        red[15] += d[2] * d[2]


_normal_sums = numba.njit(nogil=True, error_model="numpy")(_normal_sums)


def _acted_parts(coef, idx, pos, width, z, rows, M, sel, target, scale, out, red):  # pragma: no cover - numba
    """``out[i] = (view(U @ M)[sel[i]] - target[i]) * scale``: the stacked blocks ``U`` (rows, cols) of the
    one substitution ``z`` (4,) as in :func:`_stacked_values`, times ``M`` (cols, K), read at the flat
    indices ``sel`` of the product's real view (``2 (r K + k) + (0 real | 1 imaginary)``). Where ``red``
    has 16 entries, ``out`` is ``(r (m,), D (m, 9))`` and ``red`` receives :func:`_normal_sums`."""
    cols, K = M.shape
    U = np.zeros(rows * cols, np.complex128)
    stacked_values(coef, idx, pos, width, z.reshape(1, 4), U.reshape(1, rows * cols))
    P = np.zeros(rows * K, np.complex128)  # U @ M, skipping U's zeros (its blocks are diagonal)
    for r in range(rows):
        for c in range(cols):
            u = U[r * cols + c]
            if u != 0:
                for k in range(K):
                    P[r * K + k] += u * M[c, k]
    for i in range(sel.shape[0]):
        v = P[sel[i] >> 1]
        out[i] = ((v.imag if sel[i] & 1 else v.real) - target[i]) * scale
    if red.shape[0] == 16:
        _normal_sums(out, sel.shape[0] // 10, red)


try:
    #: ``acted_parts(coef, idx, pos, width, z, rows, M, sel, target, scale, out)``: see :func:`_acted_parts`
    acted_parts = numba.njit(cache=True, **_OPTIONS)(_acted_parts)
except RuntimeError:  # pragma: no cover - no writable cache location
    acted_parts = numba.njit(**_OPTIONS)(_acted_parts)
