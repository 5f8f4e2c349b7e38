"""Self-calibration beside PoseLib, in one run: synthetic trials, critical motions,
the Middlebury temple ring, and identifiability with two cameras (different intrinsics).

Peers (``pip install poselib``; a benchmark dependency only), each given the image centre as principal
point and the same F as ours where they take an F:

  bougnoux  ``poselib.focals_from_fundamental(F, pp, pp)`` (Bougnoux 1998), focal of camera 1
  kocur     ``poselib.focals_from_fundamental_iterative(F, prior, prior)`` (Kocur et al. CVPR 2024),
            prior focal 1.2 max(W, H) at the image centre (their experiments' choice), default weights
  6pt       ``poselib.estimate_shared_focal_relative_pose(x1, x2, pp)`` (6-point shared focal in
            RANSAC + bundle refinement; ``max_epipolar_error = max(1, 2 sigma)`` px)

Ours: ``calibrate(pairs, "pascal")`` (known motion, as the method assumes; Pascal then ML, k11..k23
free), the same with a known unit aspect ratio (``aspect=1``, PoseLib's assumption) and, stacked,
Kruppa (no motion): the classic equations (4.38)-(4.40) and Hartley's (4.47) fitted alone (LM over
k11, k22, k13, k23 from a focal sweep, no ML), and ``calibrate(pairs, "kruppa")`` (Hartley + ML with
the motions from E). A cell is "median |f - f_true| / f_true (answers / trials)": PoseLib answers when
it returns a finite positive focal, ours when it does not say degenerate. PoseLib's stacked answer is
the median of its per-pair focals.

    python benchmarks/bench_calib_peers.py                  # everything, about 30 min on two busy cores
    python benchmarks/bench_calib_peers.py --trials 10 --skip-temple   # a quick look

Needs poselib (columns skipped without it) and, for the temple ring, OpenCV and
``../shared/data/middlebury/templeSparseRing``.
"""

from __future__ import annotations

import argparse
import itertools
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from scipy.spatial.transform import Rotation

from invpose.camera.selfcalib._ml import KModel, identifiability, ml_refine
from invpose.camera.selfcalib.simulate import synthetic_pair
from invpose.camera.epipolar import estimate_fundamental, sampson_residuals, skew
from invpose.camera.selfcalib.kruppa import bougnoux_focal, kruppa_classic_residuals, kruppa_hartley_residuals
from invpose.camera.selfcalib import ImagePair, calibrate, weak_parameters

try:
    import poselib
except ImportError:  # the PoseLib columns are skipped
    poselib = None

K_TRUE = np.array([[500.0, 0, 256], [0, 500, 256], [0, 0, 1]])
SIZE = (512, 512)
TEMPLE = Path(__file__).resolve().parents[2] / "shared" / "data" / "middlebury" / "templeSparseRing"
PEERS = ("bougnoux", "kocur", "6pt")


# ---------------------------------------------------------------- motions
def general_motion(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Rotation about all axes (8-20 deg each), camera centre 0.3-0.8 along every axis."""
    ang = rng.uniform(8, 20, 3) * rng.choice([-1, 1], 3)
    R = Rotation.from_euler("xyz", ang, degrees=True).as_matrix()
    c = rng.uniform(0.3, 0.8, 3) * rng.choice([-1, 1], 3)
    return R, -R @ c


def critical_motion(kind: str, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Critical motions: planar (rotation about y, centre in the x-z plane), an orbit that keeps
    fixating a point 6 units ahead (optical axes meet: Bougnoux's critical case), pure translation."""
    a = np.radians(rng.uniform(8, 20) * rng.choice([-1, 1]))
    Ry = Rotation.from_rotvec([0, a, 0]).as_matrix()
    if kind == "planar":
        c = np.array([rng.uniform(0.3, 0.8) * rng.choice([-1, 1]), 0.0, rng.uniform(0.3, 0.8) * rng.choice([-1, 1])])
        return Ry, -Ry @ c
    if kind == "orbit":  # camera 2 looks at (0, 0, 6) from a point on the circle through camera 1
        d = np.array([0.0, 0.0, 6.0])
        R = Ry.T  # X2 = R (X1 - c): turning the camera by -a about y keeps the point on its axis
        c = d - R.T @ d
        return R, -R @ c
    if kind == "translation":
        return np.eye(3), rng.uniform(0.3, 0.8, 3) * rng.choice([-1, 1], 3)
    raise ValueError(kind)


# ---------------------------------------------------------------- methods
def peers(pair: ImagePair, F: np.ndarray, size: tuple[int, int], noise: float) -> dict[str, float]:
    """PoseLib's three focal lengths (NaN where it gives none)."""
    if poselib is None:
        return {k: float("nan") for k in PEERS}
    pp = np.array([(size[0] - 1) / 2, (size[1] - 1) / 2])
    out = {}
    try:
        out["bougnoux"] = poselib.focals_from_fundamental(F, pp, pp)[0].focal()
    except RuntimeError:
        out["bougnoux"] = float("nan")
    prior = {"model": "SIMPLE_PINHOLE", "width": size[0], "height": size[1], "params": [1.2 * max(size), *pp]}
    out["kocur"] = poselib.focals_from_fundamental_iterative(F, prior, prior)[0].focal()
    img, info = poselib.estimate_shared_focal_relative_pose(
        pair.x1, pair.x2, pp, {"max_epipolar_error": max(1.0, 2.0 * noise)}, {}
    )
    out["6pt"] = img.camera1.focal() if info.get("num_inliers", 0) >= 6 else float("nan")
    return {k: (float(v) if np.isfinite(v) and v > 0 else float("nan")) for k, v in out.items()}


def kruppa_alone(Fs: list[np.ndarray], size: tuple[int, int], form: str) -> tuple[float, bool]:
    """Kruppa's equations alone (no motion, no ML): focal k11 and whether the Jacobian is singular."""
    model = KModel(size)
    N = np.array([[1 / model.s, 0, -model.c[0] / model.s], [0, 1 / model.s, -model.c[1] / model.s], [0, 0, 1.0]])
    Ni = np.linalg.inv(N)
    Fn = [Ni.T @ F @ Ni for F in Fs]
    res_fn = kruppa_classic_residuals if form == "classic" else kruppa_hartley_residuals

    def fun(p: np.ndarray) -> np.ndarray:
        K = N @ model.to_K(p)
        return np.concatenate([res_fn(F, K @ K.T) for F in Fn])

    fb = [bougnoux_focal(F, model.c, model.c) for F in Fs]
    starts = [model.from_K(model.default_K(f * model.s)) for f in np.geomspace(0.3, 5.0, 9)]
    starts += [model.from_K(model.default_K(f)) for f in fb if np.isfinite(f)][:3]
    cost = []
    for p0 in starts:
        r0 = fun(p0)
        cost.append(float(r0 @ r0) if np.all(np.isfinite(r0)) else np.inf)
    best = None
    for p0 in [starts[i] for i in np.argsort(cost)[:3]]:  # LM from the 3 best starts (as calibrate)
        try:
            r = least_squares(fun, p0, method="lm", x_scale="jac", max_nfev=400)
        except (np.linalg.LinAlgError, ValueError):
            continue
        if np.all(np.isfinite(r.fun)) and (best is None or r.cost < best.cost):
            best = r
    if best is None:
        return float("nan"), True
    K = model.to_K(best.x)
    bad = bool(weak_parameters(best.jac, model.names)) or not (0.05 * model.s < K[0, 0] < 50 * model.s)
    return float(K[0, 0]), bad


class FocalOnly(KModel):
    """PoseLib's assumptions in our ML step: square pixels, principal point at the image centre, f free."""

    def __init__(self, image_size: tuple[int, int]):
        super().__init__(image_size, aspect=1.0)
        self.names = ("k11",)

    def to_K(self, p: np.ndarray) -> np.ndarray:
        return self.default_K(float(p[0]) * self.s)

    def from_K(self, K: np.ndarray) -> np.ndarray:
        return np.array([K[0, 0] / K[2, 2] / self.s])


def ours_focal_only(pairs: list[ImagePair], size) -> tuple[float, bool]:
    """Our maximum-likelihood step (Sampson error, motion known) over f alone, from the best of a
    focal sweep; degenerate when its Hessian leaves f undetermined (10 % at the 0.5 px floor)."""
    model = FocalOnly(size)

    def cost(f: float) -> float:
        Ki = np.linalg.inv(model.default_K(f))
        return sum(float(np.sum(sampson_residuals(Ki.T @ skew(p.t) @ p.R @ Ki, p.x1, p.x2) ** 2)) for p in pairs)

    f0 = min(np.geomspace(0.3, 5.0, 17) * model.s, key=cost)
    r = ml_refine(pairs, model.default_K(f0), model)
    return float(r.K[0, 0]), bool(r.undetermined)


def ours(pairs: list[ImagePair], size, method: str = "pascal", **kw) -> tuple[float, bool]:
    c = calibrate(pairs, method, size, **kw)
    return float(c.K[0, 0]), bool(c.degenerate)


# ---------------------------------------------------------------- bookkeeping
class Tally:
    """Relative focal errors per column, NaN for "no answer"."""

    def __init__(self, f_true: float):
        self.f_true = f_true
        self.err: dict[str, list[float]] = {}
        self.raw: dict[str, list[float]] = {}  # errors of refused answers too (what a trusting user gets)

    def add(self, name: str, f: float, refused: bool = False) -> None:
        e = abs(f - self.f_true) / self.f_true if np.isfinite(f) else float("nan")
        self.raw.setdefault(name, []).append(e)
        self.err.setdefault(name, []).append(float("nan") if refused else e)

    def raw_cell(self, name: str) -> str:
        e = np.array(self.raw.get(name, []))
        return f"{100 * np.median(e[np.isfinite(e)]):.2g}%" if np.isfinite(e).any() else "-"

    def median(self, name: str) -> float:
        e = np.array(self.err.get(name, []))
        return float(np.median(e[np.isfinite(e)])) if np.isfinite(e).any() else float("nan")

    def cell(self, name: str) -> str:
        e = np.array(self.err.get(name, []))
        if e.size == 0:
            return "-"
        m = self.median(name)
        return f"{100 * m:.2g}% ({np.isfinite(e).sum()}/{e.size})" if np.isfinite(m) else f"none (0/{e.size})"


def _print_table(title: str, header: list[str], rows: list[list[str]]) -> None:
    print(f"\n{title}")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print("| " + " | ".join(r) + " |")


# ---------------------------------------------------------------- synthetic
def synthetic(trials: int, points: list[int], noise: list[float], rng: np.random.Generator,
              with_stack: bool = True) -> None:
    single_cols = [*PEERS, "pascal", "pascal a=1", "ml f"]
    stack_cols = ["pascal", "kruppa classic", "kruppa hartley", "kruppa+ML", "bougnoux", "kocur", "6pt"]
    srows, trows = [], []
    for n, s in itertools.product(points, noise):
        single, stack = Tally(500.0), Tally(500.0)
        for _ in range(trials):
            pairs = [
                synthetic_pair(K_TRUE, *general_motion(rng), n, noise=s, image_size=SIZE, rng=rng) for _ in range(3)
            ]
            Fs = [estimate_fundamental(p.x1, p.x2, ransac=False).F for p in pairs]
            per = [peers(p, F, SIZE, s) for p, F in zip(pairs, Fs)]
            for p, pe in zip(pairs, per):
                for k in PEERS:
                    single.add(k, pe[k])
                single.add("pascal", *ours([p], SIZE, ransac=False))
                single.add("pascal a=1", *ours([p], SIZE, ransac=False, aspect=1.0))
                single.add("ml f", *ours_focal_only([p], SIZE))
            if not with_stack:
                continue
            stack.add("pascal", *ours(pairs, SIZE, ransac=False))
            stack.add("kruppa classic", *kruppa_alone(Fs, SIZE, "classic"))
            stack.add("kruppa hartley", *kruppa_alone(Fs, SIZE, "hartley"))
            stack.add("kruppa+ML", *ours([ImagePair(p.x1, p.x2) for p in pairs], SIZE, "kruppa", ransac=False))
            for k in PEERS:
                v = np.array([pe[k] for pe in per])
                stack.add(k, float(np.median(v[np.isfinite(v)])) if np.isfinite(v).any() else float("nan"))
        best = min((single.median(k) for k in PEERS), default=float("nan"))
        srows.append([str(n), f"{s:g}", *[single.cell(k) for k in single_cols], single.raw_cell("pascal"),
                      f"{best / single.median('pascal'):.1f}x", f"{best / single.median('ml f'):.1f}x"])
        trows.append([str(n), f"{s:g}", *[stack.cell(k) for k in stack_cols]])
    _print_table(
        f"single pairs, general motions ({trials} trials x 3 pairs per setting; K = 500, 512 x 512)",
        ["points", "noise px", "PoseLib Bougnoux", "PoseLib Kocur", "PoseLib 6-pt", "ours Pascal+ML",
         "ours Pascal+ML aspect 1", "ours ML f only", "ours Pascal+ML incl. degenerate",
         "best PoseLib / ours Pascal+ML", "best PoseLib / ours ML f only"], srows)
    if not with_stack:
        return
    _print_table(
        f"stacked, 3 general motions per trial ({trials} trials); PoseLib: median of its 3 per-pair focals",
        ["points", "noise px", "ours Pascal+ML", "Kruppa classic alone", "Kruppa Hartley alone", "Kruppa+ML",
         "PoseLib Bougnoux", "PoseLib Kocur", "PoseLib 6-pt"], trows)


def critical(trials: int, rng: np.random.Generator, n: int = 200, s: float = 1.0) -> None:
    rows = []
    for kind in ("planar", "orbit", "translation"):
        t = Tally(500.0)
        deg = {"pascal": 0, "pascal a=1": 0, "ml f": 0}
        for _ in range(trials):
            pair = synthetic_pair(K_TRUE, *critical_motion(kind, rng), n, noise=s, image_size=SIZE, rng=rng)
            F = estimate_fundamental(pair.x1, pair.x2, ransac=False).F
            for k, v in peers(pair, F, SIZE, s).items():
                t.add(k, v)
            for name, kw in (("pascal", {}), ("pascal a=1", {"aspect": 1.0})):
                f, d = ours([pair], SIZE, ransac=False, **kw)
                deg[name] += d
                t.add(name, f, d)
            f, d = ours_focal_only([pair], SIZE)
            deg["ml f"] += d
            t.add("ml f", f, d)
        rows.append([kind, *[t.cell(k) for k in PEERS],
                     *[f"{deg[k]}/{trials}, {t.cell(k)}" for k in ("pascal", "pascal a=1", "ml f")]])
    _print_table(
        f"critical motions, single pairs ({trials} trials, {n} points, {s:g} px): PoseLib's focal error "
        "(answers) beside our verdicts",
        ["motion", "PoseLib Bougnoux", "PoseLib Kocur", "PoseLib 6-pt", "ours Pascal+ML: degenerate, error",
         "ours aspect 1: degenerate, error", "ours ML f only: degenerate, error"], rows)


# ---------------------------------------------------------------- temple ring
def temple_pairs() -> tuple[list[ImagePair], np.ndarray, tuple[int, int]]:
    """SIFT + ratio test + MAGSAC inliers (>= 20) of every view pair, motions from the given poses
    (as ``tests/test_calib_real.py``)."""
    import cv2

    cams = {}
    for line in (TEMPLE / "templeSR_par.txt").read_text().splitlines()[1:]:
        parts = line.split()
        v = np.array(parts[1:], dtype=float)
        cams[parts[0]] = (v[:9].reshape(3, 3), v[9:18].reshape(3, 3), v[18:21])
    sift, matcher, feats = cv2.SIFT_create(), cv2.BFMatcher(), {}
    for name in sorted(cams):
        img = cv2.imread(str(TEMPLE / name), cv2.IMREAD_GRAYSCALE)
        kp, des = sift.detectAndCompute(img, None)
        feats[name] = (np.array([k.pt for k in kp]), des)
    pairs = []
    for a, b in itertools.combinations(sorted(cams), 2):
        (p1, d1), (p2, d2) = feats[a], feats[b]
        good = [m[0] for m in matcher.knnMatch(d1, d2, k=2) if len(m) == 2 and m[0].distance < 0.8 * m[1].distance]
        if len(good) < 20:
            continue
        x1, x2 = p1[[g.queryIdx for g in good]], p2[[g.trainIdx for g in good]]
        _, mask = cv2.findFundamentalMat(x1, x2, cv2.USAC_MAGSAC, 1.0, 0.999, 10000)
        if mask is None or mask.sum() < 20:
            continue
        x1, x2 = x1[mask.ravel() > 0], x2[mask.ravel() > 0]
        (_, Ra, ta), (_, Rb, tb) = cams[a], cams[b]
        R = Rb @ Ra.T  # X_b = R X_a + t
        pairs.append(ImagePair(x1, x2, R, tb - R @ ta))
    return pairs, cams[sorted(cams)[0]][0], (img.shape[1], img.shape[0])


def temple() -> None:
    if not TEMPLE.is_dir():
        print(f"\ntemple ring: {TEMPLE} not found, skipped")
        return
    pairs, K, size = temple_pairs()
    f_true = float(K[0, 0])
    single, stack = Tally(f_true), Tally(f_true)
    Fs = [estimate_fundamental(p.x1, p.x2).F for p in pairs]
    per = [peers(p, F, size, 1.0) for p, F in zip(pairs, Fs)]
    n_deg = 0
    for p, pe in zip(pairs, per):
        for k in PEERS:
            single.add(k, pe[k])
        f, d = ours([p], size)
        n_deg += d
        single.add("pascal", f, d)
    stack.add("pascal", *ours(pairs, size))
    stack.add("kruppa classic", *kruppa_alone(Fs, size, "classic"))
    stack.add("kruppa hartley", *kruppa_alone(Fs, size, "hartley"))
    c = calibrate([ImagePair(p.x1, p.x2) for p in pairs], "kruppa", size)
    stack.add("kruppa+ML", float(c.K[0, 0]), c.degenerate)
    for k in PEERS:
        v = np.array([pe[k] for pe in per])
        stack.add(k, float(np.median(v[np.isfinite(v)])) if np.isfinite(v).any() else float("nan"))
    print(f"\ntemple ring: {len(pairs)} pairs with >= 20 MAGSAC inliers ({sum(len(p.x1) for p in pairs)} matches), "
          f"true focal {f_true:.1f}; Kruppa+ML: k11 {c.K[0, 0]:.1f}, degenerate {c.degenerate} ({c.reason[:80]})")
    for k in PEERS:
        e = np.array(single.err[k])
        if np.isfinite(e).any():
            print(f"  {k}: single-pair p90 error {100 * np.nanpercentile(e, 90):.0f}%")
        else:
            print(f"  {k}: none")
    cols = ["bougnoux", "kocur", "6pt", "pascal"]
    _print_table("temple ring, single pairs", ["PoseLib Bougnoux", "PoseLib Kocur", "PoseLib 6-pt",
                 f"ours Pascal+ML ({n_deg} of {len(pairs)} degenerate)", "ours incl. degenerate"],
                 [[*[single.cell(k) for k in cols], single.raw_cell("pascal")]])
    for k in ("kruppa classic", "kruppa hartley", "kruppa+ML"):
        print(f"  {k} stacked: error {stack.raw_cell(k)}, refused: {not np.isfinite(stack.err[k][0])}")
    scols = ["pascal", "kruppa classic", "kruppa hartley", "kruppa+ML", *PEERS]
    _print_table("temple ring, all pairs stacked (PoseLib: median of its per-pair focals)",
                 ["ours Pascal+ML", "Kruppa classic alone", "Kruppa Hartley alone", "Kruppa+ML",
                  "PoseLib Bougnoux", "PoseLib Kocur", "PoseLib 6-pt"], [[stack.cell(k) for k in scols]])


# ---------------------------------------------------------------- identifiability, two cameras
TABLE1 = [  # (row, rotation axes, zero component of the centre displacement, displacements)
    (1, "y", "y", 3), (2, "y", "x", 3), (3, "x", "x", 3), (5, "xyz", "z", 1),
    (7, "y", None, 1), (9, "xy", None, 1), (12, "zyx", None, 1), ("12x3", "zyx", None, 3),
]


def _table1_motion(rng, axes: str, zero: str | None):
    ang = rng.uniform(8, 20, len(axes)) * rng.choice([-1, 1], len(axes))
    R = Rotation.from_euler(axes, ang, degrees=True).as_matrix()
    c = rng.uniform(0.3, 0.8, 3) * rng.choice([-1, 1], 3)
    if zero:
        c["xyz".index(zero)] = 0.0
    return R, -R @ c


def two_camera_identifiability(pairs: list[ImagePair], same_k2: bool) -> tuple[tuple, tuple]:
    """Entries of K (first images) and K' (second images) that the Sampson error with known motion
    does not determine, at the true K = K' (noise-free data; identifiability() with its defaults:
    null space, or a standard deviation above 10 % of the focal at 0.5 px noise). ``same_k2``: all
    second images share one K' (two cameras); otherwise each pair has its own K' (calibrate's mode)."""
    model = KModel(SIZE)
    nk, n2 = model.n, 1 if same_k2 else len(pairs)
    p0 = np.concatenate([model.from_K(K_TRUE)] * (1 + n2))

    def fun(p: np.ndarray) -> np.ndarray:
        Ki = np.linalg.inv(model.to_K(p[:nk]))
        out = []
        for i, pr in enumerate(pairs):
            j = 0 if same_k2 else i
            K2 = model.to_K(p[nk * (1 + j): nk * (2 + j)])
            out.append(sampson_residuals(np.linalg.inv(K2).T @ skew(pr.t) @ pr.R @ Ki, pr.x1, pr.x2))
        return np.concatenate(out)

    h = 1e-6
    jac = np.stack([(fun(p0 + h * e) - fun(p0 - h * e)) / (2 * h) for e in np.eye(len(p0))], axis=1)
    r = fun(p0)
    names2 = [f"{n}'" if same_k2 else f"{n}'{i + 1}" for i in range(n2) for n in model.names]
    _, _, und1 = identifiability(jac, r, range(nk), model.names, model.s, 500.0)
    _, _, und2 = identifiability(jac, r, range(nk, nk * (1 + n2)), names2, model.s, 500.0)
    return und1, und2


def table1_two_cameras() -> None:
    rows = []
    for row, axes, zero, n in TABLE1:
        rng = np.random.default_rng(100 + (row if isinstance(row, int) else 99))
        pairs = [synthetic_pair(K_TRUE, *_table1_motion(rng, axes, zero), 30, rng=rng) for _ in range(n)]
        same = calibrate(pairs, "pascal", SIZE, ransac=False)
        diff = calibrate(pairs, "pascal", SIZE, ransac=False, same_intrinsics=False)
        one_ep = calibrate(pairs, "pascal", SIZE, ransac=False, same_intrinsics=False, refine=False)
        u1, u2 = two_camera_identifiability(pairs, True)
        v1, v2 = two_camera_identifiability(pairs, False)

        def fmt(u) -> str:
            return ", ".join(u) if u else "determined"

        motion = f"{n}x R_{axes}" + (f", c_{zero} = 0" if zero else ", general c")
        rows.append([str(row), motion, fmt(same.undetermined), fmt(one_ep.method_undetermined),
                     fmt(u1) + " / " + fmt(u2), fmt(v1) + " / " + (fmt(v2) if len(v2) < 9 else f"{len(v2)} entries"),
                     fmt(diff.undetermined)])
    _print_table(
        "identifiability with different intrinsics (noise-free, 30 points per pair; c = centre displacement)",
        ["row", "motions", "one K (calibrate)", "K != K': Pascal one epipole (4.5.1)",
         "two cameras K / K' (ML Jacobian)", "K / own K' per pair (ML Jacobian)",
         "calibrate(same_intrinsics=False): K"], rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=10)
    ap.add_argument("--points", type=int, nargs="+", default=[12, 200])
    ap.add_argument("--noise", type=float, nargs="+", default=[0.5, 1.0, 2.0, 3.0])
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--skip-synthetic", action="store_true")
    ap.add_argument("--skip-stacked", action="store_true", help="synthetic single pairs only")
    ap.add_argument("--skip-temple", action="store_true")
    ap.add_argument("--skip-table", action="store_true")
    args = ap.parse_args()
    if poselib is None:
        print("poselib is not installed (pip install poselib): the PoseLib columns are empty")
    rng = np.random.default_rng(args.seed)
    t0 = time.time()
    if not args.skip_synthetic:
        synthetic(args.trials, args.points, args.noise, rng, not args.skip_stacked)
        critical(args.trials, rng)
    if not args.skip_temple:
        temple()
    if not args.skip_table:
        table1_two_cameras()
    print(f"\ntotal {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
