"""The last ICP's neighbour count on line-scanner clouds (``icp.FINE_NEIGHBOURS``, ``docs/clouds.md``).

A line scanner (LiDAR rings, a laser line, structured light) samples a surface densely along lines and
sparsely across them: a point's few nearest neighbours then lie on one line, which the random surface
samples of ``bench_clouds.py`` never do. Each pair: the bunny, the rabbit or the fsaverage5 pial
surface cut by 120 parallel planes in a random direction, 20k points along the lines, for b or for both
sides (a: independent random surface samples otherwise), b moved by a random rotation and shift;
``align(a, b)`` with the last ICP's covariances from 10, 7, 6 and 5 neighbours.

Run: ``python benchmarks/neighbours_scan_lines.py [--seeds 3]`` (about 3 minutes here).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _summary import summary  # noqa: E402
from bench_clouds import meshes  # noqa: E402

import invpose  # noqa: E402
from invpose.objects3d import _clouds, _outliers  # noqa: E402
from invpose.rotations import angle_between  # noqa: E402

COUNTS = (10, 7, 6, 5)


def scan_lines(mesh: trimesh.Trimesh, n_lines: int, n_points: int, rng: np.random.Generator) -> np.ndarray:
    """``n_points`` points on the lines where ``n_lines`` parallel planes (a random direction) cut the mesh."""
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    h = mesh.vertices @ u
    heights = np.linspace(h.min(), h.max(), n_lines + 2)[1:-1]
    lines, to3d, _ = trimesh.intersections.mesh_multiplane(mesh, plane_origin=np.zeros(3), plane_normal=u,
                                                           heights=heights)
    segs = np.concatenate([(np.c_[seg.reshape(-1, 2), np.zeros(2 * len(seg)), np.ones(2 * len(seg))]
                            @ np.asarray(T).T)[:, :3].reshape(-1, 2, 3) for seg, T in zip(lines, to3d) if len(seg)])
    length = np.linalg.norm(segs[:, 1] - segs[:, 0], axis=1)
    pick = rng.choice(len(segs), n_points, p=length / length.sum())
    s = rng.random(n_points)[:, None]
    return segs[pick, 0] + s * (segs[pick, 1] - segs[pick, 0])


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args(argv)
    errors: dict[int, list[float]] = {k: [] for k in COUNTS}
    kept = _clouds.FINE_NEIGHBOURS
    for name, mesh in meshes(False).items():
        if name == "ellipsoid":
            continue
        for seed in range(args.seeds):
            for mode in ("b lines", "both lines"):
                rng = np.random.default_rng([seed, len(name), len(mode)])
                a = (scan_lines(mesh, 120, 20000, rng) if mode == "both lines" else
                     np.asarray(trimesh.sample.sample_surface(mesh, 20000, seed=int(rng.integers(1 << 30)))[0]))
                R = Rotation.random(random_state=int(rng.integers(1 << 30))).as_matrix()
                b = scan_lines(mesh, 120, 20000, rng) @ R.T + rng.normal(size=3) * 0.1
                row = []
                for k in COUNTS:
                    _clouds.FINE_NEIGHBOURS = _outliers.FINE_NEIGHBOURS = k
                    res = invpose.align(a, b)
                    row.append(float("nan") if res.degenerate else angle_between(res.rotation, R))
                    errors[k].append(row[-1])
                print(f"{name:7s} s{seed} {mode:10s} " + "  ".join(f"{k:2d}: {e:7.4f}" for k, e in zip(COUNTS, row)),
                      flush=True)
    _clouds.FINE_NEIGHBOURS = _outliers.FINE_NEIGHBOURS = kept
    for k in COUNTS:
        e = np.array(errors[k])
        print(f"{k:2d} neighbours: median {np.nanmedian(e):.4f} deg, max {np.nanmax(e):.4f}, "
              f"exit 3 {int(np.isnan(e).sum())}, over 2 deg {int((e > 2).sum())}")
    e = np.array(errors[kept])
    summary(f"neighbours_scan_lines: {kept} neighbours (the default), line-scanner pairs",
            f"median {np.nanmedian(e):.4f} deg", f"10 neighbours {np.nanmedian(errors[10]):.4f} deg", "-",
            "every pair within 2 deg", "met" if bool(np.all(e <= 2)) else "NOT met")


if __name__ == "__main__":
    main()
