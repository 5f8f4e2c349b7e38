"""A scan as a scanner gives it against the model's mesh: a partial view, noise and outliers at once.

``bench_clouds.py`` varies one thing a pair; a real scan has them together. Each pair: the bunny, the
rabbit or the fsaverage5 pial mesh (``bench_clouds.meshes``) as a, and b 20k independent surface
samples, cut to 75% or 50% by a half-space (or left whole), with Gaussian noise of 0.5% or 1% of the
diagonal and 5-20% uniform outliers in its bounding box, moved by 35-175 deg and a shift;
``align(mesh, scan)`` with the defaults. Reported: right (<= 2 deg), exit 3, wrong with exit 0 (> 2
deg), the median and largest errors of the answers given.

Run: ``python benchmarks/bench_scan_combos.py [--seeds 3]`` (about a minute here).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _summary import met, summary  # noqa: E402
from bench_clouds import meshes  # noqa: E402

import invpose  # noqa: E402
from invpose.rotations import angle_between  # noqa: E402

#: (kept fraction, noise % of the diagonal, outlier fraction) of each case.
CASES = ((0.75, 0.5, 0.05), (0.5, 0.5, 0.05), (0.75, 1.0, 0.2), (0.5, 1.0, 0.1), (1.0, 1.0, 0.0), (1.0, 0.5, 0.0))


def scan(mesh: trimesh.Trimesh, keep: float, pct: float, out: float, rng: np.random.Generator):
    """(b, R): the scan of the mesh moved by R (and a shift)."""
    b = np.asarray(trimesh.sample.sample_surface(mesh, 20000, seed=int(rng.integers(1 << 30)))[0])
    diag = float(np.linalg.norm(mesh.extents))
    u = rng.normal(size=3)
    h = b @ (u / np.linalg.norm(u))
    b = b[h <= np.quantile(h, keep)]
    b = b + rng.normal(scale=pct / 100 * diag, size=b.shape)
    lo, hi = b.min(axis=0), b.max(axis=0)
    b = np.r_[b, lo + rng.random((int(out * len(b)), 3)) * (hi - lo)]
    axis = rng.normal(size=3)
    R = Rotation.from_rotvec(np.radians(rng.uniform(35, 175)) * axis / np.linalg.norm(axis)).as_matrix()
    return b @ R.T + rng.normal(size=3) * diag, R


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args(argv)
    right, exits, wrong, errors = 0, 0, 0, []
    for name, mesh in ((k, v) for k, v in meshes(False).items() if k != "ellipsoid"):
        for keep, pct, out in CASES:
            cells = []
            for seed in range(args.seeds):
                rng = np.random.default_rng([seed, int(keep * 100), len(name), int(pct * 10)])
                b, R = scan(mesh, keep, pct, out, rng)
                res = invpose.align(mesh, b)
                if res.degenerate:
                    exits += 1
                    cells.append("exit3")
                    continue
                err = angle_between(res.rotation, R)
                errors.append(err)
                right, wrong = right + (err <= 2.0), wrong + (err > 2.0)
                cells.append(f"{err:.3f}")
            print(f"{name:7s} view {keep:.0%} noise {pct:g}% outliers {out:.0%}: {' '.join(cells)}", flush=True)
    n = right + exits + wrong
    print(f"\n{n} pairs: {right} right, {exits} exit 3, {wrong} wrong with exit 0; "
          f"median error {np.median(errors):.3f} deg, largest {max(errors):.3f}")
    summary("bench_scan_combos: a partial noisy scan with outliers against the mesh, wrong with exit 0",
            f"{wrong}/{n}", "-", "-", "0", met(wrong == 0))


if __name__ == "__main__":
    main()
