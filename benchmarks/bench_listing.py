"""Repeated-simulation study of ``invpose.eye.listing_plane`` (the fit's accuracy target).

Setting (the accuracy target of the Listing-plane fit): 1000 fixations uniform over a 25-degree cap
about a primary position drawn up to 15 degrees from the reference gaze, 0.5 degrees of torsional noise. Target: median
primary-position error <= 0.3 deg, thickness within 10 % of 0.5 deg. Real recordings have a Listing
plane 0.5-1 deg thick, as in real recordings: every scenario is run at each ``--noise`` level (default 0.5
and 1.0 deg), thickness errors relative to that level.

Scenarios: the target; the same with a random primary torsion of +-5 deg (the reference orientation
off Listing's plane) and 20 % outliers; 200 fixations instead of 1000. (A primary torsion alone changes
nothing: it turns the whole data set about the primary position, and the fit is equivariant.)
Anchor: the plain total-least-squares fit (smallest eigenvector of sum q q^T, no robustness, no
torsion weighting) on the same data; the script prints error and time ratios against it.

    python benchmarks/bench_listing.py [--repeats 200] [--noise 0.5 1.0]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from invpose.eye import listing_plane, primary_position_from_normal, simulate_listing


def _angle(u: np.ndarray, v: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip(u @ v, -1.0, 1.0))))


def _tls(q: np.ndarray) -> np.ndarray:
    return primary_position_from_normal(np.linalg.eigh(q.T @ q)[1][:, 0])


def run(
    repeats: int, outliers: float, torsion: float, seed: int, n: int = 1000, noise: float = 0.5
) -> dict[str, float]:
    rng = np.random.default_rng(seed)
    err, err_tls, thick, unc, t_fit, t_tls, caught = [], [], [], [], 0.0, 0.0, []
    for i in range(repeats):
        ang, az = np.radians(rng.uniform(0, 15)), rng.uniform(0, 2 * np.pi)
        p = np.array([np.cos(ang), np.sin(ang) * np.cos(az), np.sin(ang) * np.sin(az)])
        sim = simulate_listing(
            n, p, 25.0, noise, outlier_fraction=outliers, seed=seed * 100_000 + i,
            primary_torsion_deg=rng.uniform(-torsion, torsion),
        )
        t0 = time.perf_counter()
        fit = listing_plane(sim.quaternions)
        t1 = time.perf_counter()
        anchor = _tls(sim.quaternions)
        t2 = time.perf_counter()
        t_fit, t_tls = t_fit + t1 - t0, t_tls + t2 - t1
        err.append(_angle(fit.primary_position, sim.primary_position))
        err_tls.append(_angle(anchor, sim.primary_position))
        thick.append(fit.thickness)
        unc.append(fit.primary_position_uncertainty)
        if outliers:
            caught.append(np.mean(~fit.inliers[sim.outlier]))
    err, thick = np.array(err), np.array(thick)
    return {
        "median_err": float(np.median(err)),
        "p95_err": float(np.percentile(err, 95)),
        "rms_err": float(np.sqrt(np.mean(err**2))),
        "mean_unc": float(np.mean(unc)),
        "median_err_tls": float(np.median(err_tls)),
        "thick_mean": float(np.mean(thick)),
        "thick_worst_rel": float(np.max(np.abs(thick / noise - 1))),
        "ms_fit": 1e3 * t_fit / repeats,
        "ms_tls": 1e3 * t_tls / repeats,
        "outliers_caught": float(np.mean(caught)) if caught else float("nan"),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--noise", type=float, nargs="+", default=[0.5, 1.0], help="torsional noise levels, deg")
    args = ap.parse_args()
    print(f"{args.repeats} simulations per scenario: 25 deg cap, primary <= 15 deg off")
    header = (
        f"{'noise':>6} {'scenario':<26}{'median err':>11}{'p95 err':>9}{'rms/unc':>9}{'TLS med':>9}{'err ratio':>10}"
        f"{'thick':>8}{'worst':>7}{'ms fit':>8}{'time ratio':>11}{'caught':>8}"
    )
    print(header)
    scenarios = [
        ("target", 0.0, 0.0, 1000),
        ("20% outliers, torsion +-5", 0.2, 5.0, 1000),
        ("200 fixations", 0.0, 0.0, 200),
    ]
    for noise, (name, outl, tors, n) in ((s, c) for s in args.noise for c in scenarios):
        r = run(args.repeats, outl, tors, args.seed, n, noise)
        print(
            f"{noise:>5.2f}° {name:<26}{r['median_err']:>10.3f}°{r['p95_err']:>8.3f}°"
            f"{r['rms_err'] / r['mean_unc']:>9.2f}"
            f"{r['median_err_tls']:>8.3f}°{r['median_err'] / r['median_err_tls']:>10.2f}"
            f"{r['thick_mean']:>8.3f}{100 * r['thick_worst_rel']:>6.1f}%{r['ms_fit']:>8.1f}"
            f"{r['ms_fit'] / r['ms_tls']:>11.0f}{r['outliers_caught']:>8.3f}"
        )
    print("err ratio / time ratio: listing_plane against the plain total-least-squares anchor (TLS med)")
    print("thick: mean fitted thickness (deg); worst: largest |thickness / noise - 1| of the repeats")
    print("rms/unc: RMS primary-position error over the mean reported 1-sigma uncertainty (1 = calibrated)")


if __name__ == "__main__":
    main()
