"""The numba kernel of :mod:`invpose.imaging._warp_kernel` (imported only when numba is installed).

Arithmetic and conventions: see :mod:`invpose.imaging._warp_kernel` (the affine-group lecture notes (n.d.),
section "Interpolation"). A serial kernel over a range of output rows that releases the GIL (``nogil``): the
caller runs bands of rows on a thread pool (a ``parallel=True`` kernel measured 3x longer to compile,
for no gain). Compiled on first use per input dtype (about 2.5 s here), cached on disk where the
package directory is writable.

Layout of the work (measured on a 2-core Xeon, 2048^2 float32, ``benchmarks/bench_warp.py``):

* **Tiles** of ``TILE_ROWS x TILE_COLS`` output pixels. Along one output row the samples of a
  rotated image cross ~600 source rows, whose 8 KB stride maps them onto the same cache sets; a tile
  keeps what it reads in L2 (the whole kernel on one thread: 70 ms in row order, 44 ms in 128 x 128
  tiles; 64 x 64 and 256 x 256 tiles measured 5-20% slower than 128 x 128).
* Per tile row, three short loops over L1-resident buffers of ``TILE_COLS`` entries: (1) positions,
  weights, validity and flat indices, vectorized by LLVM (two float64 divisions a pixel are its floor);
  (2) the gathers, scalar loads (LLVM emits no ``vgather`` for this CPU; the same loop compiled
  with ``vgather`` by gcc measured slower here);
  (3) the lecture notes' bilinear formula in float64 and the fill, vectorized.
* No array is passed to a non-inlined function inside the loops (each such call updates reference
  counts: measured +25% here); the per-pixel helpers are inlined scalar functions. A reciprocal instead
  of the two divisions, and fma contraction, measured no gain: the positions stay bit-identical to the
  numpy path.
"""

from __future__ import annotations

import numba
import numpy as np


__all__ = ["warp_kernel", "TILE_ROWS", "TILE_COLS"]

#: output rows of one tile
TILE_ROWS = 128
#: output columns of one tile (the length of the per-row buffers)
TILE_COLS = 128


@numba.njit(inline="always")
def _sample(hinv, x, a1, b1, c1, w, h):  # pragma: no cover - compiled by numba
    """Sample position ``H^-1 (x, y, 1)`` of output pixel x on the row y (row terms ``a1, b1, c1 =
    hinv[:, 1] * y``) and its validity; (0, 0) where invalid. Same operation order as the numpy path."""
    q2 = hinv[2, 0] * x + c1 + hinv[2, 2]
    xs = (hinv[0, 0] * x + a1 + hinv[0, 2]) / q2
    ys = (hinv[1, 0] * x + b1 + hinv[1, 2]) / q2
    ok = (q2 > 0.0) & (xs >= -0.5) & (xs <= w - 0.5) & (ys >= -0.5) & (ys <= h - 0.5)
    # selects, not branches: the position loop vectorizes (and int() never sees NaN or inf)
    return (xs if ok else 0.0), (ys if ok else 0.0), ok


@numba.njit(inline="always")
def _bilinear(a, b, c, d, e, f):  # pragma: no cover - compiled by numba
    """Bilinear interpolation (affine-group lecture notes (n.d.), "Interpolation"):
    ``x_a + eps (x_b - x_a) + eta (x_c - x_a) + eps eta (x_a - x_b - x_c + x_d)``."""
    xa = np.float64(a)
    xb = np.float64(b)
    xc = np.float64(c)
    xd = np.float64(d)
    return xa + e * (xb - xa) + f * (xc - xa) + e * f * (xa - xb - xc + xd)


def _kernel(img, hinv, fill, nearest, out, valid, r0, r1):  # pragma: no cover - compiled by numba
    """Output rows ``r0 .. r1-1``: img (H, W, C), hinv (3, 3), out (Ho, Wo, C) float64, valid (Ho, Wo)."""
    h, w, nc = img.shape
    ho, wo = valid.shape
    src = img.reshape(h * w * nc)
    dst = out.reshape(ho * wo * nc)
    # the four neighbours as one index into four views: right (b), below (c), below right (d);
    # a one-pixel-wide or -high image replicates its only column or row (step 0)
    sx = nc if w > 1 else 0
    sy = w * nc if h > 1 else 0
    src_b = src[sx:]
    src_c = src[sy:]
    src_d = src[sx + sy:]
    # the upper-left neighbour at most (W-2, H-2): a sample on the last column or row takes weight 1
    # on its right or lower neighbour, the same value as the clamped formula (edge replication)
    jcap = max(w - 2, 0)
    icap = max(h - 2, 0)
    idx = np.empty(TILE_COLS, np.uintp)  # unsigned: no negative-index wrap-around test in the gathers
    eps = np.empty(TILE_COLS)
    eta = np.empty(TILE_COLS)
    ga = np.empty(TILE_COLS, img.dtype)
    gb = np.empty(TILE_COLS, img.dtype)
    gc = np.empty(TILE_COLS, img.dtype)
    gd = np.empty(TILE_COLS, img.dtype)
    for t0 in range(r0, r1, TILE_ROWS):
        for c0 in range(0, wo, TILE_COLS):
            m = min(TILE_COLS, wo - c0)
            for i in range(t0, min(t0 + TILE_ROWS, r1)):
                y = float(i)
                a1 = hinv[0, 1] * y
                b1 = hinv[1, 1] * y
                c1 = hinv[2, 1] * y
                ok = valid[i, c0 : c0 + m]
                seg = dst[(i * wo + c0) * nc : (i * wo + c0 + m) * nc]
                # (1) positions, validity, weights and indices (vectorized)
                if nearest:
                    for k in range(m):
                        xs, ys, ok[k] = _sample(hinv, float(c0 + k), a1, b1, c1, w, h)
                        # floor(x + 1/2) of a valid sample (x >= -1/2), its last half-pixel clamped in
                        idx[k] = (min(int(ys + 0.5), h - 1) * w + min(int(xs + 0.5), w - 1)) * nc
                else:
                    for k in range(m):
                        xs, ys, ok[k] = _sample(hinv, float(c0 + k), a1, b1, c1, w, h)
                        xs = min(max(xs, 0.0), w - 1.0)  # the outer half-pixel ring: edge replicated
                        ys = min(max(ys, 0.0), h - 1.0)
                        j0 = min(int(xs), jcap)
                        i0 = min(int(ys), icap)
                        eps[k] = xs - j0
                        eta[k] = ys - i0
                        idx[k] = (i0 * w + j0) * nc
                # (2) gathers (scalar loads), (3) float64 value and fill: one channel in two loops (the
                # second vectorized), several channels in one loop (a pixel's channels are adjacent)
                if nearest and nc == 1:
                    for k in range(m):
                        ga[k] = src[idx[k]]
                    for k in range(m):
                        seg[k] = np.float64(ga[k]) if ok[k] else fill
                elif nearest:
                    for k in range(m):
                        for c in range(nc):
                            seg[k * nc + c] = np.float64(src[idx[k] + np.uintp(c)]) if ok[k] else fill
                elif nc == 1:
                    for k in range(m):
                        a = idx[k]
                        ga[k] = src[a]
                        gb[k] = src_b[a]
                        gc[k] = src_c[a]
                        gd[k] = src_d[a]
                    for k in range(m):
                        v = _bilinear(ga[k], gb[k], gc[k], gd[k], eps[k], eta[k])
                        seg[k] = v if ok[k] else fill
                else:
                    for k in range(m):
                        for c in range(nc):
                            a = idx[k] + np.uintp(c)
                            v = _bilinear(src[a], src_b[a], src_c[a], src_d[a], eps[k], eta[k])
                            seg[k * nc + c] = v if ok[k] else fill


_OPTIONS = dict(nogil=True, error_model="numpy")
try:
    #: ``warp_kernel(img, hinv, fill, nearest, out, valid, r0, r1)``: see :func:`_kernel`
    warp_kernel = numba.njit(cache=True, **_OPTIONS)(_kernel)
except RuntimeError:  # pragma: no cover - no writable cache location: compile in each process
    warp_kernel = numba.njit(**_OPTIONS)(_kernel)
