"""The pixel loop of :func:`invpose.imaging.warp.warp_projective`: a compiled kernel and its fallback.

Both compute, for every output pixel centre ``(x', y')``, the sample ``q = H^-1 (x', y', 1)``, its
validity (``q_3 > 0`` and ``(q_1/q_3, q_2/q_3)`` inside the pixel area ``[-1/2, W-1/2] x [-1/2, H-1/2]``)
and the nearest or bilinear value in float64 with no rounding of the sample position. Bilinear is
the formula of the lecture notes "Die Gruppe der affinen Abbildungen" (n.d.), section "Interpolation"
(the recursion's closed form, Delta = 1)::

    x_a + eps (x_b - x_a) + eta (x_c - x_a) + eps eta (x_a - x_b - x_c + x_d)

with ``x_a, x_b`` the upper-left / upper-right and ``x_c, x_d`` the lower-left / lower-right
neighbours, edge pixels replicated (``scipy.ndimage.map_coordinates(order=1, mode="nearest")``).

* :func:`compiled_kernel`: a numba kernel (optional dependency, extra ``[fast]``) over bands of
  output rows, each band in 128 x 128 tiles (:mod:`._warp_numba` says why and what it measured), run
  on a thread pool (one thread per available core; the kernel releases the GIL).
  Compiled on first use per input dtype and cached on disk (``cache=True``).
* :func:`numpy_tile`: without numba, the same positions and validity in numpy and the bilinear
  formula by ``scipy.ndimage.map_coordinates(order=1, mode="nearest", prefilter=False)`` (the same
  formula, edges replicated), one band of output rows at a time (bounded temporaries); about 10-20x
  slower than the kernel (``benchmarks/bench_warp.py``).

Set ``INVPOSE_NO_NUMBA=1`` to force the numpy path.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from typing import Any
from collections.abc import Callable

import numpy as np
from scipy import ndimage

from .. import _kernels
from .._accel import worker_count, worker_pool

#: output pixels below which the compiled kernel runs in the calling thread only
SERIAL_PIXELS = 1 << 16
#: output pixels per band of the numpy fallback (bounds its float64 temporaries to ~8 MB each)
BAND_PIXELS = 1 << 20
#: dtypes the compiled kernel takes as they are (others are converted or go to numpy)
KERNEL_DTYPES = frozenset(np.dtype(t) for t in (
    np.uint8, np.int8, np.uint16, np.int16, np.uint32, np.int32, np.uint64, np.int64,
    np.float32, np.float64,
))


#: What the compiled warp saves over the numpy fallback, seconds per output pixel and channel (2048^2
#: bilinear: ~500 ms in numpy, ~45 ms compiled).
KERNEL_SAVING_S = 1.1e-7


def compiled_kernel(pixels: float = float("inf")) -> Callable[..., None] | None:
    """The numba kernel ``kernel(img (H, W, C), hinv (3, 3), fill, nearest, out (Ho, Wo, C) float64,
    valid (Ho, Wo) bool)``, or None without numba (or with ``INVPOSE_NO_NUMBA=1``)."""
    return _kernels.kernel("warp", "warp_kernel", KERNEL_SAVING_S * pixels)


def numpy_tile(img: np.ndarray, hinv: np.ndarray, fill: float, nearest: bool, out: np.ndarray,
               valid: np.ndarray) -> None:
    """The kernel's arithmetic in numpy, band by band of output rows (same arguments and result)."""
    h, w, nc = img.shape
    ho, wo = valid.shape
    rows = max(1, BAND_PIXELS // max(wo, 1))
    x = np.arange(wo, dtype=float)[None, :]
    planes = [] if nearest else [np.ascontiguousarray(img[..., c], dtype=np.float64) for c in range(nc)]
    for r0 in range(0, ho, rows):
        y = np.arange(r0, min(r0 + rows, ho), dtype=float)[:, None]
        q2 = hinv[2, 0] * x + hinv[2, 1] * y + hinv[2, 2]
        ok = q2 > 0
        with np.errstate(divide="ignore", invalid="ignore"):
            xs = (hinv[0, 0] * x + hinv[0, 1] * y + hinv[0, 2]) / q2
            ys = (hinv[1, 0] * x + hinv[1, 1] * y + hinv[1, 2]) / q2
            ok &= (xs >= -0.5) & (xs <= w - 0.5) & (ys >= -0.5) & (ys <= h - 0.5)
        xs = np.where(ok, xs, 0.0)
        ys = np.where(ok, ys, 0.0)
        band = out[r0 : r0 + len(y)]
        if nearest:
            jj = np.minimum(np.floor(xs + 0.5).astype(np.intp), w - 1)
            ii = np.minimum(np.floor(ys + 0.5).astype(np.intp), h - 1)
            band[...] = img[ii, jj]
        else:
            # scipy's order-1 spline with mode="nearest" is the lecture notes' formula with edges replicated
            coords = np.stack([ys.ravel(), xs.ravel()])
            for c in range(nc):
                band[..., c] = ndimage.map_coordinates(
                    planes[c], coords, order=1, mode="nearest", prefilter=False).reshape(xs.shape)
        band[~ok] = fill
        valid[r0 : r0 + len(y)] = ok


def kernel_input(img: np.ndarray) -> tuple[np.ndarray, bool]:
    """``img`` (C-contiguous, (H, W) or (H, W, C)) in a dtype the compiled kernel takes, and whether it
    takes it at all.

    bool is viewed as uint8 and float16 widened to float32; other dtypes (complex, object, non-native
    byte order) go to the numpy path.
    """
    arr = img
    if arr.dtype == bool:
        arr = arr.view(np.uint8)
    elif arr.dtype == np.float16:
        arr = arr.astype(np.float32)
    ok = arr.dtype in KERNEL_DTYPES and arr.dtype.isnative
    return (np.ascontiguousarray(arr) if ok else arr), ok


def _pool() -> ThreadPoolExecutor:
    return worker_pool("invpose-warp")


def _threads() -> int:
    return worker_count()


def run(img: np.ndarray, hinv: np.ndarray, out_shape: tuple[int, int], fill: float,
        nearest: bool) -> tuple[np.ndarray, np.ndarray]:
    """Warp ``img`` (H, W) or (H, W, C): returns (values (Ho, Wo[, C]) float64, valid (Ho, Wo) bool)."""
    arr, takes = kernel_input(img)
    chans = arr[..., None] if arr.ndim == 2 else arr
    ho, wo = out_shape
    out = np.empty((ho, wo, chans.shape[2]), dtype=np.float64)
    valid = np.empty((ho, wo), dtype=bool)
    kernel: Any = compiled_kernel(ho * wo * chans.shape[2]) if takes else None
    if kernel is None:
        numpy_tile(chans, hinv, float(fill), nearest, out, valid)
    elif ho * wo > 0:
        args = (chans, np.ascontiguousarray(hinv, dtype=np.float64), float(fill), bool(nearest), out, valid)
        nt = _threads() if ho * wo >= SERIAL_PIXELS else 1
        if nt == 1:
            kernel(*args, 0, ho)
        else:  # bands of rows on the pool (the kernel releases the GIL); 4 bands a thread balance load
            edges = np.linspace(0, ho, min(ho, 4 * nt) + 1).astype(int)
            list(_pool().map(lambda k: kernel(*args, edges[k], edges[k + 1]), range(len(edges) - 1)))
    return (out[..., 0] if img.ndim == 2 else out), valid
