"""The numba kernel of :mod:`invpose.imaging._warp_kernel` (imported only when numba is installed).

Arithmetic and conventions: see :mod:`invpose.imaging._warp_kernel` (002_b1031b989e1267fc.txt,
"Interpolation"). A serial kernel over a range of output rows that releases the GIL (``nogil``): the
caller runs bands of rows on a thread pool (a ``parallel=True`` kernel measured 3x longer to compile,
for no gain). Compiled on first use per input dtype (about 1 s), cached on disk where the package
directory is writable.
"""

from __future__ import annotations

import numba
import numpy as np


__all__ = ["warp_kernel"]


@numba.njit(inline="always")
def _coords(hinv, x, y, w, h):
    """Sample position of output pixel (x, y), clamped into [0, W-1] x [0, H-1], and its validity."""
    q2 = hinv[2, 0] * x + hinv[2, 1] * y + hinv[2, 2]
    xs = (hinv[0, 0] * x + hinv[0, 1] * y + hinv[0, 2]) / q2
    ys = (hinv[1, 0] * x + hinv[1, 1] * y + hinv[1, 2]) / q2
    ok = (q2 > 0.0) & (xs >= -0.5) & (xs <= w - 0.5) & (ys >= -0.5) & (ys <= h - 0.5)
    # selects, not branches: the position loop vectorizes
    xs = min(max(xs, 0.0), w - 1.0) if ok else 0.0
    ys = min(max(ys, 0.0), h - 1.0) if ok else 0.0
    return xs, ys, ok


def _kernel(img, hinv, fill, nearest, out, valid, r0, r1):  # pragma: no cover - compiled by numba
    """Output rows ``r0 .. r1-1``: img (H, W, C), hinv (3, 3), out (Ho, Wo, C) float64, valid (Ho, Wo)."""
    h, w, nc = img.shape
    ho, wo = valid.shape
    src = img.reshape(h * w * nc)
    dst = out.reshape(ho * wo * nc)
    # per output row: (1) positions, weights and flat indices (unsigned: no wrap-around test),
    # vectorized; (2) the gathers, one channel at a time, fill where invalid
    ia = np.empty(wo, np.uintp)
    ib = np.empty(wo, np.uintp)
    ic = np.empty(wo, np.uintp)
    id_ = np.empty(wo, np.uintp)
    eps = np.empty(wo)
    eta = np.empty(wo)
    ok = np.empty(wo, np.bool_)
    for i in range(r0, r1):
        y = float(i)
        if nearest:
            for j in range(wo):
                xs, ys, ok[j] = _coords(hinv, float(j), y, w, h)
                # floor(x + 1/2) of the unclamped sample = round-half-up of the clamped one
                ia[j] = (min(int(ys + 0.5), h - 1) * w + min(int(xs + 0.5), w - 1)) * nc
        else:
            for j in range(wo):
                xs, ys, ok[j] = _coords(hinv, float(j), y, w, h)
                # clamped into [0, W-1] x [0, H-1]: the edge replication (eps or eta is 0)
                j0 = int(xs)
                i0 = int(ys)
                eps[j] = xs - j0
                eta[j] = ys - i0
                a = (i0 * w + j0) * nc
                b = a + (nc if j0 < w - 1 else 0)
                down = w * nc if i0 < h - 1 else 0
                ia[j] = a
                ib[j] = b
                ic[j] = a + down
                id_[j] = b + down
        base = i * wo * nc
        for c in range(nc):
            cu = np.uintp(c)
            if nearest:
                for j in range(wo):
                    v = np.float64(src[ia[j] + cu])
                    dst[np.uintp(base + j * nc + c)] = v if ok[j] else fill
            else:
                for j in range(wo):
                    xa = np.float64(src[ia[j] + cu])
                    xb = np.float64(src[ib[j] + cu])
                    xc = np.float64(src[ic[j] + cu])
                    xd = np.float64(src[id_[j] + cu])
                    e = eps[j]
                    f = eta[j]
                    v = xa + e * (xb - xa) + f * (xc - xa) + e * f * (xa - xb - xc + xd)
                    dst[np.uintp(base + j * nc + c)] = v if ok[j] else fill
        valid[i] = ok


_OPTIONS = dict(nogil=True, error_model="numpy")
try:
    #: ``warp_kernel(img, hinv, fill, nearest, out, valid, r0, r1)``: see :func:`_kernel`
    warp_kernel = numba.njit(cache=True, **_OPTIONS)(_kernel)
except RuntimeError:  # pragma: no cover - no writable cache location: compile in each process
    warp_kernel = numba.njit(**_OPTIONS)(_kernel)
