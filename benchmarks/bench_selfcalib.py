"""Simulation study of self-calibration (Rosenhahn (1999), section 5.1, Tables 2-3), repeated.

Setup of the thesis: k11 = k22 = 500, k13 = k23 = 256, 512x512 images, 12 correspondences, Gaussian
noise 0-3 px; scenario "y": one rotation about y with translation along all axes (Table 2, Table 1
row 7); scenario "xyz": rotation about all axes and translation along all axes (Table 3). Instead of
one trial per noise level, ``--trials`` (default 100) trials with new points and noise each.

Per trial and noise level:
  pascal   the Pascal method alone (``calibrate(..., refine=False)``): the thesis' equations, which
           use the two epipoles only (4 of F's 7 degrees of freedom; docs/selfcalib.md)
  transfer variant, not the thesis' method: Pascal plus the tangents carried through F into the
           other image (``pascal_transfer=True``, Kruppa's condition in Pascal form; 6 of 7)
  refined  Pascal followed by the maximum-likelihood refinement (what ``calibrate`` returns)
  ml       the maximum-likelihood K itself (Sampson error over k11, k22, k13, k23 with the motion
           known), started at the true K: the anchor the targets are measured against
  bougnoux Bougnoux's two-view focal length (principal point known) from the estimated F
  kruppa   Kruppa's equations (no motion) with three displacements of 12 correspondences each
Printed: median and inter-quartile range of each k_ij next to the thesis' single trials, the median
relative focal error of each estimator and the ratios pascal/ml and refined/ml (targets 1.5 and 1.1),
and the median focal error with 200 correspondences at 1 px (target <= 1 %).

    python benchmarks/bench_selfcalib.py [--trials 100] [--figures DIR]
    python benchmarks/bench_selfcalib.py --trials 100 --noise 1.0 --kruppa-trials 0 --skip-200

Runs in about 6 minutes on two cores (the second line, one noise level: under a minute).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from invpose.camera.selfcalib._ml import KModel, ml_refine
from invpose.camera.selfcalib.simulate import synthetic_pair
from invpose.camera.epipolar import estimate_fundamental, fundamental_from_motion
from invpose.camera.selfcalib.kruppa import bougnoux_focal
from invpose.camera.selfcalib import ImagePair, calibrate

K_TRUE = np.array([[500.0, 0, 256], [0, 500, 256], [0, 0, 1]])
SIZE = (512, 512)
NOISE = [0.0, 0.1, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0]
# the thesis' single trials: (k11, k13, k22, k23) per noise level
THESIS = {
    "y": [(500, 256, 500, 256), (505, 259, 509, 261), (504, 259.5, 503.5, 258), (498, 254, 503.5, 258),
          (482, 242, 485, 254), (473, 220, 440, 238), (517, 272, 518, 266), (508, 262.5, 504, 258.5),
          (515, 268, 501.9, 257), (510, 265, 524, 276)],
    "xyz": [(500, 256, 500, 256), (500, 255.5, 501, 258), (498, 254, 499, 255), (496, 252, 505, 261),
            (508, 263, 508.5, 266), (494, 250, 514, 272), (502, 255, 488, 240), (524, 276, 487, 242),
            (490, 252, 540, 334), (502, 258, 522, 284)],
}
MOTIONS = {
    "y": (Rotation.from_euler("y", 12, degrees=True).as_matrix(), np.array([0.6, -0.4, 0.5])),
    "xyz": (Rotation.from_euler("xyz", [7, 12, -9], degrees=True).as_matrix(), np.array([0.6, -0.4, 0.5])),
}
KRUPPA_MOTIONS = [
    (Rotation.from_euler("xyz", a, degrees=True).as_matrix(), np.array(t))
    for a, t in [([7, 12, -9], [0.6, -0.4, 0.5]), ([-10, 5, 8], [-0.5, 0.5, 0.4]), ([12, -9, 4], [0.4, 0.6, -0.5])]
]
IDX = {"k11": (0, 0), "k13": (0, 2), "k22": (1, 1), "k23": (1, 2)}


def _ml(pair: ImagePair) -> np.ndarray:
    est = estimate_fundamental(pair.x1, pair.x2, ransac=False)
    prep = type("P", (), {"x1": pair.x1, "x2": pair.x2, "R": pair.R, "t": pair.t, "F": est.F})
    return ml_refine([prep], K_TRUE, KModel(SIZE)).K


def run_trials(scenario: str, noise: float, trials: int, n: int, rng) -> dict[str, np.ndarray]:
    R, t = MOTIONS[scenario]
    out = {k: [] for k in ("pascal", "transfer", "refined", "ml", "bougnoux", "kruppa")}
    for _ in range(trials):
        pair = synthetic_pair(K_TRUE, R, t, n, noise=noise, image_size=SIZE, rng=rng)
        c = calibrate([pair], "pascal", SIZE, ransac=False)
        out["pascal"].append(c.K_method)
        out["refined"].append(c.K)
        out["transfer"].append(calibrate([pair], "pascal", SIZE, ransac=False, refine=False, pascal_transfer=True).K)
        out["ml"].append(_ml(pair))
        F = estimate_fundamental(pair.x1, pair.x2, ransac=False).F
        out["bougnoux"].append(bougnoux_focal(F, K_TRUE[:2, 2], K_TRUE[:2, 2]))
    return {k: np.array(v) for k, v in out.items()}


def run_kruppa(noise: float, trials: int, n: int, rng) -> np.ndarray:
    Ks = []
    for _ in range(trials):
        pairs = [synthetic_pair(K_TRUE, R, t, n, noise=noise, image_size=SIZE, rng=rng) for R, t in KRUPPA_MOTIONS]
        pairs = [ImagePair(p.x1, p.x2) for p in pairs]
        Ks.append(calibrate(pairs, "kruppa", SIZE, ransac=False).K)
    return np.array(Ks)


def focal_err(K: np.ndarray) -> np.ndarray:
    f = K if K.ndim == 1 else K[:, 0, 0]
    return np.abs(f - 500.0) / 500.0


def _iqr(v: np.ndarray) -> tuple[float, float, float]:
    q = np.nanpercentile(v, [25, 50, 75])
    return q[1], q[0], q[2]


def report(scenario: str, trials: int, rng, kruppa_trials: int, noise: list[float] = NOISE) -> list[dict]:
    print(f"\n=== scenario {scenario!r}: {trials} trials per noise level, 12 correspondences ===")
    print("noise | k_ij: thesis single trial | refined median [IQR] | pascal-alone median [IQR]")
    rows = []
    for s in noise:
        res = run_trials(scenario, s, trials, 12, rng)
        th = dict(zip(("k11", "k13", "k22", "k23"), THESIS[scenario][NOISE.index(s)] if s in NOISE else [np.nan] * 4))
        parts = []
        for name, ij in IDX.items():
            m, lo, hi = _iqr(res["refined"][:, ij[0], ij[1]])
            pm, plo, phi = _iqr(res["pascal"][:, ij[0], ij[1]])
            parts.append(f"{name} {th[name]:6.1f} | {m:6.1f} [{lo:6.1f},{hi:6.1f}] | {pm:6.1f} [{plo:6.1f},{phi:6.1f}]")
        print(f"{s:4.2f}  " + "\n      ".join(parts))
        e = {k: float(np.nanmedian(focal_err(v))) for k, v in res.items() if k != "kruppa"}
        fail_b = float(np.mean(~np.isfinite(res["bougnoux"])))
        if kruppa_trials and scenario == "xyz":
            e["kruppa"] = float(np.nanmedian(focal_err(run_kruppa(s, kruppa_trials, 12, rng))))
        ratio = {k: (e[k] / e["ml"] if e["ml"] > 0 else float("nan")) for k in ("pascal", "transfer", "refined")}
        ratios = ", ".join(f"{k}/ml {ratio[k]:.2f}" for k in ("pascal", "transfer", "refined"))
        print("      median |f-500|/500: " + ", ".join(f"{k} {v:.4f}" for k, v in e.items())
              + f"  (bougnoux undefined in {fail_b:.0%});  {ratios}")
        rows.append({"noise": s, **e, **{f"ratio_{k}": v for k, v in ratio.items()}})
    return rows


def figures(outdir: Path, rng) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from invpose.camera.epipolar import epipoles
    from invpose.camera.selfcalib.pascal import motion_invariants, pascal_residuals

    outdir.mkdir(parents=True, exist_ok=True)
    # Abb. 31: error surfaces over (k11, k22), k13 = k23 = 256 fixed; a general and a critical motion
    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    cases = [("xyz", MOTIONS["xyz"]), ("R_y, t_y = 0 (critical)", (MOTIONS["y"][0], np.array([0.6, 0.0, 0.5])))]
    k = np.linspace(300, 800, 81)
    for ax, (title, (R, t)) in zip(axes, cases):
        pair = synthetic_pair(K_TRUE, R, t, 12, noise=0.5, rng=rng)
        F = estimate_fundamental(pair.x1, pair.x2, ransac=False).F
        e1, e2 = epipoles(F)
        i1, i2 = motion_invariants(-R.T @ t), motion_invariants(t)
        N = np.array([[1 / 512, 0, -255.5 / 512], [0, 1 / 512, -255.5 / 512], [0, 0, 1]])
        Z = np.empty((k.size, k.size))
        for a, k11 in enumerate(k):
            for b, k22 in enumerate(k):
                Kc = N @ np.array([[k11, 0, 256], [0, k22, 256], [0, 0, 1.0]])
                r = np.concatenate([pascal_residuals(N @ e1, Kc, i1), pascal_residuals(N @ e2, Kc, i2)])
                Z[b, a] = np.log10(r @ r + 1e-12)
        cs = ax.contourf(k, k, Z, 30, cmap="viridis")
        ax.plot(500, 500, "r+", ms=12)
        ax.set(title=f"Pascal residual, {title}", xlabel="k11", ylabel="k22")
        fig.colorbar(cs, ax=ax, label="log10 residual")
    fig.tight_layout()
    fig.savefig(outdir / "selfcalib_error_surface.png", dpi=80)
    plt.close(fig)
    # Abb. 36: epipolar lines in image 2 of four points, from the measured F and from F(K_est, R, t)
    R, t = MOTIONS["xyz"]
    pair = synthetic_pair(K_TRUE, R, t, 12, noise=1.0, rng=rng)
    c = calibrate([pair], "pascal", SIZE, ransac=False)
    Fm = estimate_fundamental(pair.x1, pair.x2, ransac=False).F
    Fk = fundamental_from_motion(c.K, c.K, R, t)
    fig, ax = plt.subplots(figsize=(5, 5))
    xs = np.array([0, 511.0])
    for j in range(4):
        p = np.array([*pair.x1[j], 1.0])
        for F, style, lab in ((Fm, "b-", "measured F"), (Fk, "r--", "F from K, R, t")):
            l = F @ p
            ax.plot(xs, -(l[0] * xs + l[2]) / l[1], style, lw=1, label=lab if j == 0 else None)
        ax.plot(*pair.x2[j], "ko", ms=4)
    kd = np.round(np.diag(c.K)[:2]).astype(int).tolist() + np.round(c.K[:2, 2]).astype(int).tolist()
    ax.set(xlim=(0, 511), ylim=(511, 0), aspect="equal",
           title=f"epipolar lines in image 2\nK est. (k11, k22, k13, k23) = {tuple(kd)}, rms {c.residual:.2f} px")
    print("epipolar-line figure: K", kd, "residual", c.residual, "degenerate", c.degenerate)
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    fig.savefig(outdir / "selfcalib_epipolar_lines.png", dpi=80)
    plt.close(fig)
    print(f"figures written to {outdir}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--kruppa-trials", type=int, default=30)
    ap.add_argument("--figures", type=Path, default=None)
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--noise", type=float, nargs="+", default=NOISE, help="noise levels (px)")
    ap.add_argument("--skip-200", action="store_true", help="skip the 200-correspondence runs")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    t0 = time.time()
    for sc in ("y", "xyz"):
        report(sc, args.trials, rng, args.kruppa_trials, args.noise)
    # 200 correspondences at 1 px
    for sc in () if args.skip_200 else ("y", "xyz"):
        res = run_trials(sc, 1.0, args.trials, 200, rng)
        print(f"\n200 correspondences, 1 px, scenario {sc!r}: median focal error refined "
              f"{np.median(focal_err(res['refined'])):.4f}, ml {np.median(focal_err(res['ml'])):.4f}, "
              f"pascal alone {np.median(focal_err(res['pascal'])):.4f} (target refined <= 0.01)")
    if args.figures:
        figures(args.figures, rng)
    print(f"\ntotal {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
