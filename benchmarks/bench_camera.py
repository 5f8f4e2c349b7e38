"""Camera-rotation features, warps and rotation accuracy against their anchors (one run, ratios).

    python benchmarks/bench_camera.py [--quick]

1. Kanatani features (C, a, B, weight-3 T) of a 1024^2 image vs ``cv2.moments`` (target <= 3x).
2. Projective warps of a 1024^2 image vs ``cv2.warpPerspective`` and a bare
   ``scipy.ndimage.map_coordinates``; the accuracy of each on a linear ramp, where exact bilinear
   interpolation reproduces the ramp (OpenCV rounds sample positions to 1/32 pixel).
3. Rotation accuracy vs the OpenCV feature pipeline (ORB / SIFT + findHomography(RANSAC) +
   ``K^-1 H K``) on a textured and a textureless region, random camera rotations; "SIFT+rays" fits a
   rotation (3 dof) to the RANSAC inliers' rays instead of reading it off the 8-dof homography.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy import ndimage
from scipy.spatial.transform import Rotation

from invpose.camera import estimate_camera_rotation, rotation_features
from invpose.camera._features import _geometry
from invpose.camera.pinhole import intrinsics, rotation_homography
from invpose.camera.synthetic import polygon_region, render
from invpose.imaging.warp import warp_projective

try:
    import cv2
except ImportError:  # pragma: no cover
    cv2 = None


def _times(fn, repeat):
    out = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return np.array(out) * 1e3


def _row(name, ours, ref):
    print(f"  {name:<44s} ours {np.min(ours):7.2f} ms (median {np.median(ours):7.2f})   "
          f"anchor {np.min(ref):7.2f} ms (median {np.median(ref):7.2f})   ratio {np.min(ours) / np.min(ref):5.2f}x")


def bench_features(repeat):
    print(f"1. features of a 1024 x 1024 image vs cv2.moments (best of {repeat})")
    rng = np.random.default_rng(0)
    gray = rng.random((1024, 1024))
    mask = np.zeros((1024, 1024))
    yy, xx = np.mgrid[0:1024, 0:1024]
    mask[((xx - 500) / 300.0) ** 2 + ((yy - 540) / 200.0) ** 2 <= 1] = 1.0
    for name, img in (("gray float64", gray), ("mask (ellipse) float64", mask)):
        _geometry.cache_clear()
        t = time.perf_counter()
        rotation_features(img, 1000.0)
        cold = (time.perf_counter() - t) * 1e3
        ours = _times(lambda img=img: rotation_features(img, 1000.0), repeat)
        ref = _times(lambda img=img: cv2.moments(img), repeat)
        _row(name, ours, ref)
        print(f"  {'':<44s} first call (geometry not cached): {cold:.2f} ms")


def bench_warps(repeat):
    print(f"2. projective warp of a 1024 x 1024 image (best of {repeat})")
    rng = np.random.default_rng(1)
    img = rng.random((1024, 1024))
    K = intrinsics(1000.0, 511.5, 511.5)
    Hm = rotation_homography(K, Rotation.from_rotvec([0.02, -0.03, 0.3]).as_matrix())
    Hinv = np.linalg.inv(Hm)

    def bare_scipy():
        yy, xx = np.mgrid[0:1024, 0:1024].astype(float)
        q = np.stack([xx, yy, np.ones_like(xx)], -1) @ Hinv.T
        return ndimage.map_coordinates(img, [q[..., 1] / q[..., 2], q[..., 0] / q[..., 2]], order=1, mode="nearest")

    for interp, flag in (("bilinear", cv2.INTER_LINEAR), ("nearest", cv2.INTER_NEAREST)):
        ours = _times(lambda interp=interp: warp_projective(img, Hm, interp=interp), repeat)
        ref = _times(lambda flag=flag: cv2.warpPerspective(img, Hm, (1024, 1024), flags=flag), repeat)
        _row(f"{interp} vs cv2.warpPerspective", ours, ref)
    ours = _times(lambda: warp_projective(img, Hm), repeat)
    _row("bilinear vs bare map_coordinates", ours, _times(bare_scipy, repeat))
    # accuracy on a ramp f = x + 2 y: exact bilinear interpolation returns f at the sample position
    ramp = (np.arange(1024)[None, :] + 2.0 * np.arange(1024)[:, None]).astype(np.float64)
    yy, xx = np.mgrid[0:1024, 0:1024].astype(float)
    q = np.stack([xx, yy, np.ones_like(xx)], -1) @ Hinv.T
    truth = q[..., 0] / q[..., 2] + 2 * q[..., 1] / q[..., 2]
    ours, valid = warp_projective(ramp, Hm, return_mask=True)
    theirs = cv2.warpPerspective(ramp, Hm, (1024, 1024), flags=cv2.INTER_LINEAR)
    inner = valid & (q[..., 0] / q[..., 2] > 1) & (q[..., 0] / q[..., 2] < 1022) & (q[..., 1] / q[..., 2] > 1) & (
        q[..., 1] / q[..., 2] < 1022)
    print(f"  ramp x + 2y, max |error|: ours {np.abs(ours - truth)[inner].max():.2e}, "
          f"cv2.warpPerspective {np.abs(theirs - truth)[inner].max():.2e} (1/32 px rounding: <= 3/64 = 0.047)")


def _cv_rotation(img_a, img_b, K, detector, rays=False):
    ga, gb = (np.clip(np.rint(i), 0, 255).astype(np.uint8) for i in (img_a, img_b))
    ka, da = detector.detectAndCompute(ga, None)
    kb, db = detector.detectAndCompute(gb, None)
    if da is None or db is None or len(ka) < 4 or len(kb) < 4:
        return None
    norm = cv2.NORM_HAMMING if da.dtype == np.uint8 else cv2.NORM_L2
    matches = cv2.BFMatcher(norm, crossCheck=True).match(da, db)
    if len(matches) < 4:
        return None
    pa = np.float32([ka[m.queryIdx].pt for m in matches])
    pb = np.float32([kb[m.trainIdx].pt for m in matches])
    Hm, inl = cv2.findHomography(pa, pb, cv2.RANSAC, 2.0)
    if Hm is None:
        return None
    if rays:  # a fairer anchor: a rotation-only (Kabsch) fit to the RANSAC inliers' rays
        keep = inl.ravel().astype(bool)
        va = np.c_[pa[keep], np.ones(keep.sum())] @ np.linalg.inv(K).T
        vb = np.c_[pb[keep], np.ones(keep.sum())] @ np.linalg.inv(K).T
        va /= np.linalg.norm(va, axis=1, keepdims=True)
        vb /= np.linalg.norm(vb, axis=1, keepdims=True)
        U, _, Vt = np.linalg.svd(vb.T @ va)  # vb ~ R^T va
        Rt = U @ np.diag([1, 1, np.linalg.det(U @ Vt)]) @ Vt
        return Rt.T
    M = np.linalg.inv(K) @ Hm @ K  # = s R^T
    U, _, Vt = np.linalg.svd(M)
    Rt = U @ np.diag([1, 1, np.linalg.det(U @ Vt)]) @ Vt
    return Rt.T


def bench_accuracy(trials):
    print(f"3. rotation error (degrees) over {trials} random camera rotations, f = 1000 px, 480 x 640")
    from skimage import data

    tex = data.astronaut().astype(float) @ [0.2125, 0.7154, 0.0721]
    shape, f = (480, 640), 1000.0
    K = intrinsics(f, (shape[1] - 1) / 2, (shape[0] - 1) / 2)
    rng = np.random.default_rng(2)
    detectors = {"ORB": cv2.ORB_create(2000), "SIFT": cv2.SIFT_create()}
    for label in ("textured (astronaut)", "textureless (uniform)"):
        errs = {"invpose": [], "ORB": [], "SIFT": [], "SIFT+rays": []}
        fails = {k: 0 for k in errs}
        sizes = []
        for _ in range(trials):
            t = np.sort(rng.uniform(0, 2 * np.pi, 8))
            r = 70 * rng.uniform(0.6, 1.3, 8)
            reg = polygon_region(np.array([319.5, 239.5]) + np.c_[r * np.cos(t), r * np.sin(t)])
            if label.startswith("textured"):
                reg = reg.with_texture(tex, (60.0, 10.0))
            R = Rotation.from_rotvec(rng.normal(size=3) * [0.03, 0.03, 0.8]).as_matrix()
            ia, ib = render(reg, shape, f), render(reg, shape, f, R)
            if not label.startswith("textured"):
                ia, ib = ia * 255, ib * 255
            ia, ib = np.rint(ia), np.rint(ib)  # 8-bit images for everyone
            sizes.append(np.count_nonzero(ia))
            est = estimate_camera_rotation(rotation_features(ia, f), rotation_features(ib, f), images=(ia, ib))
            errs["invpose"].append(np.degrees(Rotation.from_matrix(est.rotation @ R.T).magnitude()))
            runs = [(n, d, False) for n, d in detectors.items()] + [("SIFT+rays", detectors["SIFT"], True)]
            for name, det, rays in runs:
                Rc = _cv_rotation(ia, ib, K, det, rays)
                if Rc is None:
                    fails[name] += 1
                else:
                    errs[name].append(np.degrees(Rotation.from_matrix(Rc @ R.T).magnitude()))
        print(f"  {label}, region {int(np.mean(sizes))} px on average")
        for name, e in errs.items():
            e = np.array(e)
            if e.size:
                print(f"    {name:<8s} median {np.median(e):8.4f}  max {e.max():8.4f}  "
                      f"<= 0.1 deg: {np.mean(e <= 0.1) * 100:5.1f}%   no answer: {fails[name]}/{trials}")
            else:
                print(f"    {name:<8s} no answer in {fails[name]}/{trials} trials")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer repeats and trials")
    args = ap.parse_args()
    if cv2 is None:
        raise SystemExit("opencv-python-headless is needed for the anchors")
    repeat = 5 if args.quick else 20
    bench_features(repeat)
    bench_warps(max(3, repeat // 4))
    bench_accuracy(5 if args.quick else 20)


if __name__ == "__main__":
    main()
