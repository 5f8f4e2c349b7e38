"""Projective warps: ours vs ``cv2.warpPerspective`` vs ``scipy.ndimage.map_coordinates`` (one run).

    python benchmarks/bench_warp.py [--size 2048] [--repeat 7]

Times what a user calls (``invpose.imaging.warp.warp_projective``, float64 output with its validity
mask) for a 2048^2 float32 image under a camera-rotation homography, bilinear and nearest, with the
numba kernel (extra ``[fast]``) and with the pure-numpy fallback (``INVPOSE_NO_NUMBA``-equivalent),
against OpenCV (float32 output; its float32 path computes positions in float32, its float64 path
rounds them to 1/32 px) and a bare scipy ``map_coordinates``
(positions computed by numpy, no validity mask). Each figure is the median of ``--repeat`` runs in
this process (the first, compiling call is reported apart); ours and OpenCV are timed in turns (one
call each, repeated), so a load from other processes weighs on both alike, and the load average is
printed. Accuracy: the largest deviation from a
float64 bilinear reference (positions and the 002 formula in float64) over the valid pixels.
"""

from __future__ import annotations

import argparse
import os
import time
from functools import partial

import numpy as np
from _summary import met, summary
from scipy import ndimage
from scipy.spatial.transform import Rotation

from invpose.camera.pinhole import intrinsics, rotation_homography
from invpose.imaging import _warp_kernel
from invpose.imaging.warp import warp_projective

try:
    import cv2
except ImportError:  # pragma: no cover
    cv2 = None


def _median_ms(fn, repeat):
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return 1e3 * float(np.median(out))


def _paired_ms(fa, fb, repeat):
    """Medians (ms) of ``fa`` and ``fb`` called in turns, ``repeat`` times each."""
    ta, tb = [], []
    for _ in range(repeat):
        for fn, out in ((fa, ta), (fb, tb)):
            t = time.perf_counter()
            fn()
            out.append(time.perf_counter() - t)
    return 1e3 * float(np.median(ta)), 1e3 * float(np.median(tb))


def _positions(Hinv, shape):
    yy, xx = np.mgrid[0 : shape[0], 0 : shape[1]].astype(float)
    q = np.einsum("ij,jab->iab", Hinv, np.stack([xx, yy, np.ones_like(xx)]))
    return q[0] / q[2], q[1] / q[2], q[2]


def _reference(img, Hinv):
    """float64 bilinear with edge replication (the documented convention), written out in numpy."""
    h, w = img.shape
    x, y, q2 = _positions(Hinv, img.shape)
    valid = (q2 > 0) & (x >= -0.5) & (x <= w - 0.5) & (y >= -0.5) & (y <= h - 0.5)
    x, y = np.clip(np.where(valid, x, 0), 0, w - 1), np.clip(np.where(valid, y, 0), 0, h - 1)
    x0, y0 = np.minimum(np.floor(x), w - 2), np.minimum(np.floor(y), h - 2)
    e, f = x - x0, y - y0
    j, i = x0.astype(int), y0.astype(int)
    f64 = img.astype(float)
    xa, xb, xc, xd = f64[i, j], f64[i, j + 1], f64[i + 1, j], f64[i + 1, j + 1]
    return xa + e * (xb - xa) + f * (xc - xa) + e * f * (xa - xb - xc + xd), valid


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=2048)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    n, rep = args.size, args.repeat
    img = (np.random.default_rng(0).random((n, n)) * 255).astype(np.float32)
    K = intrinsics(float(n), (n - 1) / 2, (n - 1) / 2)
    Hm = rotation_homography(K, Rotation.from_rotvec([0.02, -0.03, 0.3]).as_matrix())
    Hinv = np.linalg.inv(Hm)
    ref, rvalid = _reference(img, Hinv)
    print(f"# warp_projective, {n}x{n} float32, camera rotation; {os.cpu_count()} CPUs; median of {rep} runs")
    print("load average at start: " + " / ".join(f"{x:.2f}" for x in os.getloadavg()) + " (1 / 5 / 15 min)")
    print(f"numba kernel available: {_warp_kernel.compiled_kernel() is not None}")
    t = time.perf_counter()
    warp_projective(img, Hm)
    print(f"first call (compiles the kernel unless cached): {1e3 * (time.perf_counter() - t):.0f} ms\n")

    rows = []
    for interp in ("bilinear", "nearest"):
        ours = partial(warp_projective, img, Hm, interp=interp)
        if cv2 is None:
            rows.append({"interp": interp, "ours": _median_ms(ours, rep)})
            continue
        flag = cv2.INTER_LINEAR if interp == "bilinear" else cv2.INTER_NEAREST
        fast, cv = _paired_ms(ours, lambda flag=flag: cv2.warpPerspective(img, Hm, (n, n), flags=flag), rep)
        rows.append({"interp": interp, "ours": fast, "cv2": cv})
    saved = _warp_kernel.compiled_kernel
    _warp_kernel.compiled_kernel = lambda *args: None
    try:
        for row in rows:
            repeat = max(3, rep // 2)
            row["numpy"] = _median_ms(lambda interp=row["interp"]: warp_projective(img, Hm, interp=interp), repeat)
    finally:
        _warp_kernel.compiled_kernel = saved
    x, y, _ = _positions(Hinv, (n, n))
    scipy_ms = _median_ms(lambda: ndimage.map_coordinates(img, [y, x], order=1, mode="nearest", prefilter=False),
                          max(3, rep // 2))

    print("| interp | ours (numba) ms | ours (numpy fallback) ms | cv2.warpPerspective ms | ours / cv2 |")
    print("|---|---|---|---|---|")
    for r in rows:
        cv = r.get("cv2", np.nan)
        print(f"| {r['interp']} | {r['ours']:.1f} | {r['numpy']:.0f} | {cv:.1f} | {r['ours'] / cv:.2f}x |")
    print(f"\nbare scipy map_coordinates(order=1) on precomputed positions: {scipy_ms:.0f} ms "
          f"({scipy_ms / rows[0].get('cv2', np.nan):.1f}x cv2)")

    print("\nlargest |deviation| from the float64 bilinear reference over valid pixels (grey levels, 0..255):")
    ours, valid = warp_projective(img, Hm, return_mask=True)
    deviation = np.abs(ours - ref)[valid & rvalid].max()
    print(f"  ours (numba):  {deviation:.2e}   masks equal: {np.array_equal(valid, rvalid)}")
    _warp_kernel.compiled_kernel = lambda *args: None
    try:
        slow = warp_projective(img, Hm)
    finally:
        _warp_kernel.compiled_kernel = saved
    print(f"  ours (numpy):  {np.abs(slow - ref)[rvalid].max():.2e}")
    sc = ndimage.map_coordinates(img.astype(float), [np.clip(y, 0, n - 1), np.clip(x, 0, n - 1)], order=1,
                                 mode="nearest", prefilter=False)
    print(f"  scipy (float64 input): {np.abs(sc - ref)[rvalid].max():.2e}")
    if cv2 is not None:
        cv = cv2.warpPerspective(img, Hm, (n, n), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        inner = rvalid.copy()
        inner[[0, -1]] = False
        inner[:, [0, -1]] = False
        cv64 = cv2.warpPerspective(img.astype(float), Hm, (n, n), flags=cv2.INTER_LINEAR,
                                   borderMode=cv2.BORDER_REPLICATE)
        print(f"  cv2, float32 input: {np.abs(cv - ref)[inner].max():.2e}   "
              f"float64 input: {np.abs(cv64 - ref)[inner].max():.2e} (OpenCV's float32 path computes in "
              "float32; other types round positions to 1/32 px)")
    exact = bool(deviation <= 1e-4 and np.array_equal(valid, rvalid))
    for r in rows:
        if "cv2" in r:
            ratio = r["ours"] / r["cv2"]
            bilinear = r["interp"] == "bilinear"
            summary(f"warp_projective, {r['interp']}, {n}^2 float32, camera rotation", f"{r['ours']:.1f} ms",
                    f"cv2.warpPerspective {r['cv2']:.1f} ms", f"{ratio:.2f}x",
                    "<= 2x OpenCV, exact to 1e-4 grey levels" if bilinear else "<= 2x OpenCV",
                    met(ratio <= 2 and (exact or not bilinear))
                    + (f" (deviation {deviation:.1e})" if bilinear else ""))


if __name__ == "__main__":
    main()
