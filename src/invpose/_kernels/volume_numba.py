"""The numba kernel of the volume moment pass (imported only when numba is installed, extra ``[fast]``).

Same arithmetic as the BLAS path of :mod:`invpose.moments._volume` (the last-axis contraction
``g[row, r] = sum_k f[row, k] Wz[k, r]``, in the weights' floating type, then the axis-1 contraction
in float64, row by row, so no ``g`` array is written), with the row's sign bits gathered while the
row is in L1 cache: one read of the volume's memory for the moments and the value checks. Four
orders share one read of each row (register blocking: 5 loads for 4 fused multiply-adds); the
weight rows are padded with zeros to a multiple of 4.

The value checks need no min/max (numba does not vectorize a float min reduction; an integer OR
does): a NaN or inf reaches the row sums (``Wz[:, 0] = 1``), a negative value sets the sign bit of
the OR of the rows' bit patterns, and a volume with no sign bit set is all zero exactly when its
sum is zero. The caller re-reads a block (numpy min/max) only when a sum is not finite or a sign bit
is set.

Floating-point: the dot products may be re-associated (``fastmath={"reassoc", "contract"}``: SIMD
lanes, as BLAS does); no flag that assumes finite values is set, so NaN and inf propagate.
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["rows_moments"]

_DOT = dict(nogil=True, fastmath={"reassoc", "contract"}, error_model="numpy")


def _row_bits(bits):  # pragma: no cover - compiled by numba
    acc = bits[0] & 0
    for k in range(bits.shape[0]):
        acc |= bits[k]
    return acc


def _row_dots4(row, w0, w1, w2, w3):  # pragma: no cover - compiled by numba
    z = w0[0] - w0[0]  # zero of the weights' type (float32 stays float32)
    a0 = z
    a1 = z
    a2 = z
    a3 = z
    for k in range(row.shape[0]):
        v = row[k]
        a0 += v * w0[k]
        a1 += v * w1[k]
        a2 += v * w2[k]
        a3 += v * w3[k]
    return a0, a1, a2, a3


def _add_row(f, wT, hi, wj, gr):  # pragma: no cover - compiled by numba
    """One row ``f`` (K,): its axis-2 sums ``gr[r] = sum_k f[k] wT[r, k]`` (four weight rows per read of
    ``f``), then ``hi[q, r] += wj[q] gr[r]``, into its plane's axis-1 contraction."""
    m = gr.shape[0]
    for b in range(0, m, 4):
        a0, a1, a2, a3 = row_dots4(f, wT[b], wT[b + 1], wT[b + 2], wT[b + 3])
        gr[b] = a0
        gr[b + 1] = a1
        gr[b + 2] = a2
        gr[b + 3] = a3
    for q in range(m):
        wq = wj[q]
        for r in range(m):
            hi[q, r] += wq * gr[r]


def _rows_moments(flat, bits, check, wT, w1, h, r0, r1):  # pragma: no cover - compiled by numba
    """Rows ``r0 .. r1-1`` of a block (b0, b1, K) seen as flat (b0 * b1, K); ``r0`` and ``r1`` are
    multiples of b1 (each plane i is one thread's).

    bits (b0 * b1, K) is the same memory as signed integers (their OR is taken if ``check``), wT
    (m, K) the axis-2 weights transposed and padded (m a multiple of 4), w1 (b1, m) float64 the
    axis-1 weights padded; h (b0, m, m) float64 receives ``h[i, q, r] = sum_j w1[j, q] sum_k
    f[i, j, k] wT[r, k]`` for the planes i of the rows.

    Returns the OR of the rows' bit patterns (int64; negative iff a sign bit is set).
    """
    b1 = w1.shape[0]
    gr = np.empty(wT.shape[0])
    acc = 0
    for row in range(r0, r1):
        i = row // b1
        j = row - i * b1
        if j == 0:
            h[i] = 0.0
        add_row(flat[row], wT, h[i], w1[j], gr)
        if check:
            acc |= np.int64(row_bits(bits[row]))
    return acc


def _rows_moments_level(flat, level, wT, w1, h, r0, r1):  # pragma: no cover - compiled by numba
    """:func:`_rows_moments` of the density ``max(f - level, 0)`` (the background model; ``level`` of
    wT's type), without the value checks (a background model is applied to values already checked).
    A kernel of its own (a branch per row in the plain kernel measured 20-40% slower); the row's density
    is formed once in an L1 buffer, not once per block of 4 weights (that measured 2x the plain kernel)."""
    b1 = w1.shape[0]
    gr = np.empty(wT.shape[0])
    buf = np.empty(flat.shape[1], wT.dtype)  # the row's density, in L1: formed once for all weight blocks
    z = level - level  # zero of the weights' type
    for row in range(r0, r1):
        i = row // b1
        j = row - i * b1
        if j == 0:
            h[i] = 0.0
        f = flat[row]
        for k in range(buf.shape[0]):
            v = f[k] - level
            buf[k] = v * (v >= z)  # max(v, 0) as arithmetic (it vectorizes); NaN >= 0 is false, NaN * 0 is NaN
        add_row(buf, wT, h[i], w1[j], gr)
    return 0


row_bits = numba.njit(nogil=True)(_row_bits)
row_dots4 = numba.njit(**_DOT)(_row_dots4)
add_row = numba.njit(inline="always", **_DOT)(_add_row)
try:
    #: ``rows_moments(flat, bits, check, wT, w1, h, r0, r1) -> OR of the bit patterns``: see :func:`_rows_moments`
    rows_moments = numba.njit(cache=True, **_DOT)(_rows_moments)
    #: ``rows_moments_level(flat, level, wT, w1, h, r0, r1)``: see :func:`_rows_moments_level`
    rows_moments_level = numba.njit(cache=True, **_DOT)(_rows_moments_level)
except RuntimeError:  # pragma: no cover - no writable cache location: compile in each process
    rows_moments = numba.njit(**_DOT)(_rows_moments)
    rows_moments_level = numba.njit(**_DOT)(_rows_moments_level)
