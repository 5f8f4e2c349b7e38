"""Calibration of the ICP pose's uncertainty (``invpose.objects3d._icp_uncertainty``) against known truth.

The pairs of ``benchmarks/bench_clouds.py`` (its ``meshes``, ``make_pair`` and ``CASES``; the bunny, the
rabbit and the fsaverage5 pial surface, 9 cases x 2 seeds = 54 pairs of 20k points, no ellipsoid),
each aligned by ``invpose.align(a, b)`` (the default: the ICP finish for point sets); degenerate results
are skipped. The reported value is the result's ``uncertainty`` (what ``align`` returns: the finish calls
:func:`~invpose.objects3d._icp_uncertainty.icp_uncertainty` on a's points onto b's); for the raw sigma
and the time of one call it is recomputed at the result's pose on a's points (the source) against a
:class:`~invpose.objects3d.icp.Cloud` of b's (the target), pairs within ``reach`` = 3 median nearest
distances at the pose or 3 sampling distances, whichever is larger; in the outlier cases the points that
``inlier_weights`` gives 0 are dropped first.

Printed per pair: the true rotation error, the raw (uncalibrated) sigma, the calibrated value and their
ratio; per case and overall: the coverage (true error within 1x and 2x the reported value), the median
ratio error / reported, and the time of one call (the target's k-d tree already built, as in the finish;
the fastest of :data:`REPEATS`).

Run: ``python benchmarks/calibrate_icp_uncertainty.py [--seeds 2] [--points 20000]`` (about a minute).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _summary import met, summary  # noqa: E402
from bench_clouds import CASES, make_pair, meshes  # noqa: E402

import invpose  # noqa: E402
from invpose.density import PointSet  # noqa: E402
from invpose.objects3d import _icp_uncertainty as unc  # noqa: E402
from invpose.objects3d._outliers import inlier_weights  # noqa: E402
from invpose.objects3d.icp import Cloud, cloud_points  # noqa: E402
from invpose.rotations import angle_between  # noqa: E402

#: Coverage goal: the true rotation error within 2x the reported value on at least this fraction.
GOAL_2X = 0.90
#: Calls timed per pair (the fastest counts: the machine's other load is not the call's cost).
REPEATS = 5


def measure(a: np.ndarray, b: np.ndarray, res, case: str) -> dict:
    """The raw and calibrated uncertainty of ``res``'s pose (a onto b), and the time of one call."""
    if case.startswith("outliers"):
        a, b = a[inlier_weights(a) > 0], b[inlier_weights(b) > 0]
    pa = cloud_points(PointSet(a))
    target = Cloud(cloud_points(PointSet(b)))
    R, t = res.rotation, res.translation
    moved = pa @ R.T + t
    spacing = max(Cloud(pa, target.engine).spacing(), target.spacing())
    reach = max(3.0 * float(np.median(target.nearest(moved))), 3.0 * spacing)
    cov, variation = unc.raw_covariance(pa, target, R, t, reach)
    walls = []
    for _ in range(REPEATS):  # the tree was built by the call before: as in the finish
        t0 = time.perf_counter()
        u = unc.icp_uncertainty(pa, target, R, t, reach)
        walls.append(time.perf_counter() - t0)
    wall = min(walls)
    near = target.nearest(moved) <= reach
    centre = pa[near].mean(axis=0)
    return {"raw_deg": float(np.degrees(np.sqrt(np.linalg.eigvalsh(cov[:3, :3])[-1]))),
            "raw_shift": float(np.sqrt(np.linalg.eigvalsh(cov[3:, 3:])[-1])), "variation": variation,
            "u": u, "wall": wall, "centre": centre}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--points", type=int, default=20000)
    args = ap.parse_args(argv)
    rows: dict[str, list[dict]] = defaultdict(list)
    skipped = 0
    print(f"{'pair':28s} {'err deg':>9s} {'raw deg':>9s} {'reported':>9s} {'ratio':>6s} {'var':>6s} "
          f"{'t err':>9s} {'t rep':>9s} {'ms':>5s}")
    for name, mesh in meshes(False).items():
        if name == "ellipsoid":
            continue
        for case in CASES:
            for seed in range(args.seeds):
                rng = np.random.default_rng([seed, CASES.index(case), len(name)])
                a, b, R, t, diag = make_pair(mesh, case, args.points, rng)
                res = invpose.align(a, b)
                if res.degenerate:
                    skipped += 1
                    print(f"{name:7s} {case:14s} s{seed}  degenerate: skipped")
                    continue
                m = measure(a, b, res, case)
                err = angle_between(res.rotation, R)
                c = m["centre"]
                terr = float(np.linalg.norm(res.rotation @ c + res.translation - (R @ c + t)))
                rep, trep = res.uncertainty["rotation_deg"], res.uncertainty["translation"]  # what align reports
                row = {"err": err, "rep": rep, "terr": terr, "trep": trep, "wall": m["wall"], **m}
                rows[case].append(row)
                print(f"{name:7s} {case:14s} s{seed} {err:9.4f} {m['raw_deg']:9.4f} {rep:9.4f} {err / rep:6.2f} "
                      f"{m['variation']:6.3f} {terr:9.2e} {trep:9.2e} {1000 * m['wall']:5.1f}", flush=True)
    every = [r for rs in rows.values() for r in rs]
    print(f"\n{skipped} degenerate results skipped; gains: rotation {unc.ROTATION_GAIN}, translation "
          f"{unc.TRANSLATION_GAIN}, noise {unc.NOISE_GAIN} above surface variation {unc.VARIATION_FLOOR}")
    print("\n| case | pairs | rot <= 1x | rot <= 2x | median err/rep | max err/rep | min err/rep | "
          "shift <= 2x | median ms |")
    print("|---|---|---|---|---|---|---|---|---|")
    for case, rs in [*rows.items(), ("all", every)]:
        print(f"| {case} | {len(rs)} | {_cover(rs, 1)} | {_cover(rs, 2)} | {_ratio(rs, statistics.median):.2f} | "
              f"{_ratio(rs, max):.2f} | {_ratio(rs, min):.3f} | {_cover(rs, 2, 't')} | "
              f"{1000 * statistics.median(r['wall'] for r in rs):.1f} |")
    frac = float(np.mean([r["err"] <= 2 * r["rep"] for r in every]))
    summary("calibrate_icp_uncertainty: ICP rotation error within 2x the reported uncertainty",
            f"{frac:.0%} of {len(every)}", "-", f"median err/rep {_ratio(every, statistics.median):.2f}",
            f">= {GOAL_2X:.0%}", met(frac >= GOAL_2X))


def _cover(rs: list[dict], k: float, what: str = "") -> str:
    hit = sum(r[what + "err"] <= k * r[what + "rep"] for r in rs)
    return f"{hit}/{len(rs)}"


def _ratio(rs: list[dict], f) -> float:
    return float(f(r["err"] / r["rep"] for r in rs))


if __name__ == "__main__":
    main()
