"""Camera rotation under real imaging: gain, offset, noise, JPEG, clipping. One run.

    python benchmarks/bench_camera_real.py [--quick] [--pairs N]

Pairs: a region (a random polygon, ~9000 px) cut from a photograph (scikit-image's camera, coins,
astronaut; Middlebury temple views from ``../shared/data/middlebury`` when present) on a black
background, and textureless regions (uniform fill, smooth gradient fill). Both views are ray-cast
(:func:`invpose.camera.synthetic.render`, anti-aliased) under known camera rotations, 5-40 deg
apart (a roll about the region's ray plus a few degrees of tilt), at f = 1000 px, 480 x 640, 8-bit.
View A is left clean; only view B is perturbed (gain, then offset, then Gaussian noise, then
rounding and clipping to 0..255, then JPEG).

Columns (median / p90 of the rotation error in degrees; "eq" = share of pairs called equivalent):
``ours`` = the CLI default (``camrot``: border-ring background model and gain-free weights,
``background="auto"``); ``old default`` = the raw pixel values as weights (``--background none``,
the former default); ``Otsu`` = a hard mask at Otsu's threshold (``--threshold``); ``SIFT``
= OpenCV SIFT, cross-checked matches, RANSAC homography, then a rotation-only (Kabsch) fit to the
inliers' rays (``n/a k`` = no answer in k pairs: too few matches).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from invpose.camera import equivalence, estimate_camera_rotation, rotation_features
from invpose.camera import pair_weights
from invpose.camera.pinhole import intrinsics
from invpose.camera.synthetic import polygon_region, render

try:
    import cv2
except ImportError:  # pragma: no cover
    cv2 = None

F_PX = 1000.0
SHAPE = (480, 640)
CENTRE = np.array([319.5, 239.5])
TEMPLE = Path(__file__).resolve().parents[2] / "shared" / "data" / "middlebury" / "templeSparseRing"

#: view-B perturbations: (name, gain, offset, noise sigma, jpeg quality or None)
CONDITIONS = [
    ("clean", 1.0, 0.0, 0.0, None),
    ("gain 0.6", 0.6, 0.0, 0.0, None),
    ("gain 1.5 (clips)", 1.5, 0.0, 0.0, None),
    ("offset +1", 1.0, 1.0, 0.0, None),
    ("noise sigma 1", 1.0, 0.0, 1.0, None),
    ("JPEG q70", 1.0, 0.0, 0.0, 70),
    ("gain 0.6 + noise + JPEG", 0.6, 0.0, 1.0, 70),
    ("gain 1.5 + offset + noise + JPEG", 1.5, 1.0, 1.0, 70),
]


def _gray(rgb: np.ndarray) -> np.ndarray:
    return rgb.astype(float) @ [0.2125, 0.7154, 0.0721] if rgb.ndim == 3 else rgb.astype(float)


def textures() -> dict[str, np.ndarray]:
    from skimage import data

    out = {name: _gray(getattr(data, name)()) for name in ("camera", "coins", "astronaut")}
    if TEMPLE.is_dir():
        import imageio.v3 as iio

        out["temple"] = _gray(iio.imread(TEMPLE / "templeSR0003.png"))
    return out


def _fills(kind: str, rng: np.random.Generator) -> np.ndarray:
    """Textureless fills on a 400 x 400 canvas: uniform, or a smooth linear gradient."""
    if kind == "uniform":
        return np.full((400, 400), rng.uniform(120, 230))
    yy, xx = np.mgrid[0:400, 0:400].astype(float)
    t = rng.uniform(0, 2 * np.pi)
    g = (np.cos(t) * (xx - 200) + np.sin(t) * (yy - 200)) / 200.0  # about -0.7..0.7 over the region
    return 150.0 + 80.0 * g


def _region(rng: np.random.Generator, tex: np.ndarray):
    n = 9
    ang = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = 60 * rng.uniform(0.6, 1.35, n)
    reg = polygon_region(CENTRE + np.c_[r * np.cos(ang), r * np.sin(ang)])
    h, w = tex.shape
    while True:  # the texture point under the region's centre; the region mostly on the object
        ox, oy = rng.uniform(90, max(91, w - 90)), rng.uniform(90, max(91, h - 90))
        if np.mean(tex[int(oy) - 50:int(oy) + 50, int(ox) - 50:int(ox) + 50] > 20) > 0.8:
            break
    return reg.with_texture(tex, (CENTRE[0] - ox, CENTRE[1] - oy))


def _turn(rng: np.random.Generator, deg: float) -> np.ndarray:
    axis = np.array([*rng.normal(0, 0.12, 2), 1.0]) * rng.choice([-1, 1])
    return Rotation.from_rotvec(np.radians(deg) * axis / np.linalg.norm(axis)).as_matrix()


def make_pair(rng: np.random.Generator, tex: np.ndarray):
    """(clean view A, float view B before 8-bit, R from A to B)."""
    while True:
        reg = _region(rng, tex)
        RA = Rotation.from_rotvec([*rng.normal(0, 0.04, 2), rng.uniform(-np.pi, np.pi)]).as_matrix()
        R = _turn(rng, rng.uniform(5, 40))
        try:
            ia, ib = render(reg, SHAPE, F_PX, RA), render(reg, SHAPE, F_PX, RA @ R)
        except Exception:  # noqa: BLE001 (behind the camera: draw again)
            continue
        ring = np.r_[ia[:12].ravel(), ia[-12:].ravel(), ia[:, :12].ravel(), ia[:, -12:].ravel(),
                     ib[:12].ravel(), ib[-12:].ravel(), ib[:, :12].ravel(), ib[:, -12:].ravel()]
        if not ring.any() and ia.any() and ib.any():
            return np.clip(np.rint(ia), 0, 255), ib, R


def perturb(img: np.ndarray, gain: float, offset: float, sigma: float, jpeg: int | None,
            rng: np.random.Generator) -> np.ndarray:
    out = img * gain + offset
    if sigma:
        out = out + rng.normal(0, sigma, out.shape)
    out = np.clip(np.rint(out), 0, 255).astype(np.uint8)
    if jpeg is not None:
        ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, int(jpeg)])
        out = cv2.imdecode(buf, cv2.IMREAD_GRAYSCALE)
    return out.astype(float)


def _err(R_est: np.ndarray, R: np.ndarray) -> float:
    return float(np.degrees(Rotation.from_matrix(R_est @ R.T).magnitude()))


def _kanatani(wa: np.ndarray, wb: np.ndarray, fa=None, fb=None, overlap: bool = True):
    fa = rotation_features(wa, F_PX) if fa is None else fa
    fb = rotation_features(wb, F_PX) if fb is None else fb
    est = estimate_camera_rotation(fa, fb, images=(wa, wb) if overlap else None)
    return est.rotation, equivalence(fa, fb).equivalent


def _otsu(img: np.ndarray) -> np.ndarray:
    from skimage.filters import threshold_otsu

    return (img > threshold_otsu(img)).astype(float)


def sift_rotation(ia: np.ndarray, ib: np.ndarray, sift) -> np.ndarray | None:
    """SIFT matches, RANSAC homography, rotation-only (Kabsch) fit to the inliers' rays; None: too few."""
    ga, gb = (np.clip(np.rint(i), 0, 255).astype(np.uint8) for i in (ia, ib))
    ka, da = sift.detectAndCompute(ga, None)
    kb, db = sift.detectAndCompute(gb, None)
    if da is None or db is None or len(ka) < 4 or len(kb) < 4:
        return None
    m = cv2.BFMatcher(cv2.NORM_L2, crossCheck=True).match(da, db)
    if len(m) < 6:
        return None
    pa = np.float32([ka[x.queryIdx].pt for x in m])
    pb = np.float32([kb[x.trainIdx].pt for x in m])
    Hm, inl = cv2.findHomography(pa, pb, cv2.RANSAC, 2.0)
    if Hm is None or inl.sum() < 6:
        return None
    keep = inl.ravel().astype(bool)
    Kinv = np.linalg.inv(intrinsics(F_PX, (SHAPE[1] - 1) / 2, (SHAPE[0] - 1) / 2))
    va = np.c_[pa[keep], np.ones(keep.sum())] @ Kinv.T
    vb = np.c_[pb[keep], np.ones(keep.sum())] @ Kinv.T
    va /= np.linalg.norm(va, axis=1, keepdims=True)
    vb /= np.linalg.norm(vb, axis=1, keepdims=True)
    U, _, Vt = np.linalg.svd(vb.T @ va)  # vb ~ R^T va
    return (U @ np.diag([1, 1, np.linalg.det(U @ Vt)]) @ Vt).T


METHODS = ("ours", "old default", "Otsu", "SIFT")


def run(pairs: list, conditions, rng: np.random.Generator) -> dict:
    sift = cv2.SIFT_create()
    res = {c[0]: {m: [] for m in METHODS} | {"eq ours": [], "eq old": []} for c in conditions}
    for ia, ib_float, R in pairs:
        for name, gain, off, sig, q in conditions:
            ib = perturb(ib_float, gain, off, sig, q, rng)
            r = res[name]
            wa, wb, (ma, mb) = pair_weights(ia, ib, F_PX)  # what camrot does by default
            fa, fb = (rotation_features(im, F_PX, background=m) for im, m in ((ia, ma), (ib, mb)))
            Rk, eq = _kanatani(wa, wb, fa, fb)
            r["ours"].append(_err(Rk, R))
            r["eq ours"].append(eq)
            # the old columns skip the overlap test: with the frame as weight it warps dozens of
            # candidates (~25 s a pair here), and the answer is ~100 deg off either way
            Rk, eq = _kanatani(ia, ib, overlap=False)
            r["old default"].append(_err(Rk, R))
            r["eq old"].append(eq)
            r["Otsu"].append(_err(_kanatani(_otsu(ia), _otsu(ib), overlap=False)[0], R))
            Rs = sift_rotation(ia, ib, sift)
            r["SIFT"].append(np.nan if Rs is None else _err(Rs, R))
    return res


def _cell(e: list) -> str:
    e = np.asarray(e, dtype=float)
    ok = e[np.isfinite(e)]
    if ok.size == 0:
        return f"n/a {e.size}"
    s = f"{np.median(ok):.3f} / {np.quantile(ok, 0.9):.2f}"
    return s + (f" (n/a {e.size - ok.size})" if ok.size < e.size else "")


def table(title: str, res: dict, n: int) -> None:
    print(f"\n{title} ({n} pairs): rotation error median / p90 in degrees; eq = called equivalent")
    print("| view B | ours | eq | old default | eq | Otsu | SIFT + rotation fit on inlier rays |")
    print("|---|---|---|---|---|---|---|")
    for name, r in res.items():
        print(f"| {name} | {_cell(r['ours'])} | {100 * np.mean(r['eq ours']):.0f}% | {_cell(r['old default'])} | "
              f"{100 * np.mean(r['eq old']):.0f}% | {_cell(r['Otsu'])} | {_cell(r['SIFT'])} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="1 pair per texture, 2 per fill (~2 min)")
    ap.add_argument("--pairs", type=int, default=12,
                    help="pairs per texture, half as many per fill (default 12: 48 textured, 12 textureless)")
    args = ap.parse_args()
    if cv2 is None:
        raise SystemExit("opencv-python-headless is needed for the SIFT column and the JPEG views")
    per = 1 if args.quick else args.pairs
    rng = np.random.default_rng(13)
    t0 = time.perf_counter()
    tex = textures()
    textured = [make_pair(rng, t) for t in tex.values() for _ in range(per)]
    fills = [make_pair(rng, _fills(k, rng)) for k in ("uniform", "gradient") for _ in range(max(2, per // 2))]
    table(f"textured regions ({', '.join(tex)})", run(textured, CONDITIONS, rng), len(textured))
    table("textureless regions (uniform, smooth gradient)", run(fills, CONDITIONS, rng), len(fills))
    print(f"\n{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
