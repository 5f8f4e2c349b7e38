"""How close the ICP finish comes to what noisy points allow: the Cramer-Rao bound of the rotation.

``bench_clouds.py``'s noisy cases add Gaussian noise of 0.5% and 1% of the bounding-box diagonal (per
coordinate) to both samplings. No estimator is better on average than the Cramer-Rao bound (Kay 1993,
ch. 3): for point-to-surface residuals ``n . (R x + t - y)`` the Fisher information of the pose is
``J^T J / s2`` with ``J = [x x n, n]`` per point (Censi 2007 gives the same matrix for ICP's
covariance), and its inverse's rotation block is the bound. Two bounds per case:

- **one side**: b's surface known exactly, a's 20k points noisy (``s2 = sigma^2``). A lower bound for
  any estimator that sees b's noisy points instead of its surface.
- **both sides**: the variance of one point-to-plane residual between two raw noisy clouds
  (``s2 = 2 sigma^2``), what an ICP on the raw points works against.

The "scan noise" cases (noise on b alone, a clean samples of the model) are set against the one-side
bound.

Beside them, the error of Procrustes with *known* correspondences (one sampling, independent noise on
its two copies: information ICP never has, the tangential components included), and invpose's default
(``align(a, b)``) on the benchmark's own 24 noisy pairs (bunny, rabbit, pial; seeds 0 and 1). The bounds
are medians of ``|theta|`` over draws of the bound's Gaussian (the benchmark reports median errors).

Run: ``python benchmarks/icp_noise_floor.py`` (about 10 s here).

References
----------
.. [1] S. M. Kay, "Fundamentals of Statistical Signal Processing: Estimation Theory", Prentice Hall,
   1993, ch. 3 (the Cramer-Rao lower bound).
.. [2] A. Censi, "An accurate closed-form estimate of ICP's covariance", IEEE International Conference
   on Robotics and Automation, 2007, 3167-3172.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import trimesh

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _summary import met, summary  # noqa: E402
from bench_clouds import CASES, make_pair, meshes  # noqa: E402

import invpose  # noqa: E402
from invpose.rotations import angle_between  # noqa: E402

POINTS = 20000
#: bench_clouds' noisy cases: noise on both sides, and on the scan (b) alone against clean samples (a).
CASES_NOISY = ("noise 0.5%", "noise 1%", "scan noise 0.5%", "scan noise 1%")
SEEDS = (0, 1)
TARGET_DEG = 0.05


def bound_deg(mesh: trimesh.Trimesh, pct: float, sides: int, rng: np.random.Generator) -> float:
    """Median ``|theta|`` (degrees) under the Cramer-Rao bound of the rotation from :data:`POINTS` surface
    points with normal noise ``pct`` % of the diagonal (variance ``sides`` times that of one point)."""
    x, face = trimesh.sample.sample_surface(mesh, POINTS, seed=int(rng.integers(1 << 30)))
    x = np.asarray(x) - np.mean(x, axis=0)
    n = mesh.face_normals[face]
    sigma2 = sides * (pct / 100 * float(np.linalg.norm(np.ptp(x, axis=0)))) ** 2
    J = np.hstack([np.cross(x, n), n])  # d residual / d (rotation vector, shift)
    cov = np.linalg.inv(J.T @ J / sigma2)[:3, :3]
    theta = rng.multivariate_normal(np.zeros(3), cov, 20000)
    return float(np.degrees(np.median(np.linalg.norm(theta, axis=1))))


def procrustes_deg(mesh: trimesh.Trimesh, pct: float, rng: np.random.Generator, draws: int = 10) -> float:
    """Median rotation error (degrees) of Procrustes between two noisy copies of one sampling (known pairs)."""
    errs = []
    for _ in range(draws):
        x = np.asarray(trimesh.sample.sample_surface(mesh, POINTS, seed=int(rng.integers(1 << 30)))[0])
        s = pct / 100 * float(np.linalg.norm(np.ptp(x, axis=0)))
        p, q = x + rng.normal(scale=s, size=x.shape), x + rng.normal(scale=s, size=x.shape)
        p, q = p - p.mean(0), q - q.mean(0)
        U, _, Vt = np.linalg.svd(q.T @ p)
        R = U @ np.diag([1.0, 1.0, np.linalg.det(U @ Vt)]) @ Vt
        errs.append(angle_between(R, np.eye(3)))
    return float(np.median(errs))


def main() -> None:
    shapes = {k: v for k, v in meshes(False).items() if k != "ellipsoid"}
    rng = np.random.default_rng(0)
    print(f"{'case':16s} {'mesh':7s} {'one side':>9s} {'both':>7s} {'known pairs':>12s} {'invpose':>16s}")
    for case in CASES_NOISY:
        pct, sides = float(case.split()[-1].rstrip("%")), 1 if case.startswith("scan") else 2
        ours, bounds = [], []
        for name, mesh in shapes.items():
            lo, hi = bound_deg(mesh, pct, 1, rng), bound_deg(mesh, pct, 2, rng)
            known = procrustes_deg(mesh, pct, rng) if sides == 2 else float("nan")
            errs = []
            for seed in SEEDS:
                rng_pair = np.random.default_rng([seed, CASES.index(case), len(name)])  # bench_clouds' own pairs
                a, b, R, _, _ = make_pair(mesh, case, POINTS, rng_pair)
                res = invpose.align(a, b)
                errs.append(float("nan") if res.degenerate else angle_between(res.rotation, R))
            ours += errs
            bounds += [hi if sides == 2 else lo] * len(errs)
            print(f"{case:16s} {name:7s} {lo:9.4f} {hi:7.4f} {known:12.4f} {'  '.join(f'{e:.4f}' for e in errs):>16s}")
        med, bound = float(np.median(ours)), float(np.median(bounds))
        which = "raw points both sides" if sides == 2 else "one side noisy"
        print(f"{case}: invpose median {med:.4f} deg, {med / bound:.2f}x the bound of {which} ({bound:.4f} deg)")
        status = met(med <= TARGET_DEG) + ("; the goal is below the bound" if bound > TARGET_DEG else "")
        summary(f"ICP on two clouds, {case}: median rotation error", f"{med:.3f} deg",
                f"Cramer-Rao bound, {which} {bound:.3f} deg", f"{med / bound:.2f}",
                f"{TARGET_DEG} deg per case (issue 20)" if sides == 2 else "-", status if sides == 2 else "-")

if __name__ == "__main__":
    main()
