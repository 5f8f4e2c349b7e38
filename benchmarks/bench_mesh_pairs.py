"""Two meshes that are no copies: a part of a mesh against the whole, remeshed copies, different shapes.

``align(a, b)``'s default for two meshes (``refine="auto"``) keeps the exact moments for copies and
finishes the others by ICP on their surfaces (``docs/clouds.md``, "The default"). Each pair: the
bunny, the rabbit or the fsaverage5 pial surface (``bench_clouds.meshes``) against b, moved by a random
rotation and shift: an exact copy; the faces on one side of a random plane (97/90/75% of them); a copy
decimated by Open3D's quadric decimation to 50/10% of the faces (where open3d imports). Reported per
case: the moments alone (``refine="moments"``) and the default, rotation error and exit (3 for
degenerate). Last, the three meshes against each other (scaled to a unit diagonal): different shapes,
where the default must keep the moments' best fit (exit 0, with a warning) rather than a surface fit.

Run: ``python benchmarks/bench_mesh_pairs.py [--seeds 2]`` (about a minute here).
"""

from __future__ import annotations

import argparse
import statistics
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

CASES = ("copy", "part 97%", "part 90%", "part 75%", "decimated 50%", "decimated 10%")


def variant(mesh: trimesh.Trimesh, case: str, rng: np.random.Generator) -> trimesh.Trimesh | None:
    """b before its motion (None where the case needs open3d and it does not import)."""
    if case == "copy":
        return mesh.copy()
    frac = float(case.split()[1].rstrip("%")) / 100
    if case.startswith("part"):
        u = rng.normal(size=3)
        h = mesh.triangles_center @ (u / np.linalg.norm(u))
        return mesh.submesh([np.nonzero(h <= np.quantile(h, frac))[0]], append=True)
    try:
        import open3d as o3d
    except ImportError:
        return None
    o = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(mesh.vertices), o3d.utility.Vector3iVector(mesh.faces))
    o = o.simplify_quadric_decimation(int(len(mesh.faces) * frac))
    return trimesh.Trimesh(np.asarray(o.vertices), np.asarray(o.triangles), process=False)


def run(a: trimesh.Trimesh, b: trimesh.Trimesh, R: np.ndarray, **kw) -> tuple[float, bool, str]:
    res = invpose.align(a, b, **kw)
    return angle_between(res.rotation, R), bool(res.degenerate), str(res.refine.get("method"))


def _cell(r: list[tuple[float, bool]]) -> str:
    exits = sum(d for _, d in r)
    return (f"median {statistics.median(e for e, _ in r):.3g} deg, max {max(e for e, _ in r):.3g}"
            + (f" ({exits} exit 3)" if exits else ""))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=2)
    args = ap.parse_args(argv)
    shapes = {k: v for k, v in meshes(False).items() if k != "ellipsoid"}
    rows: dict[str, dict[str, list]] = {c: {"moments": [], "default": []} for c in CASES}
    for name, mesh in shapes.items():
        for case in CASES:
            for seed in range(args.seeds):
                rng = np.random.default_rng([seed, CASES.index(case), len(name)])
                b = variant(mesh, case, rng)
                if b is None:
                    continue
                axis = rng.normal(size=3)
                R = Rotation.from_rotvec(np.radians(rng.uniform(35, 175)) * axis / np.linalg.norm(axis)).as_matrix()
                b.apply_transform(np.r_[np.c_[R, rng.normal(size=3)], [[0.0, 0.0, 0.0, 1.0]]])
                for label, kw in (("moments", {"refine": "moments"}), ("default", {})):
                    err, deg, how = run(mesh, b, R, **kw)
                    rows[case][label].append((err, deg))
                    print(f"{name:7s} {case:14s} s{seed} {label:8s} err {err:9.4f} deg {'exit3' if deg else 'ok':5s} "
                          f"finish {how}", flush=True)
    print("\n| case | moments alone | default |\n|---|---|---|")
    for case, r in rows.items():
        if r["default"]:
            print(f"| {case} | {_cell(r['moments'])} | {_cell(r['default'])} |")
    parts = [e for c in CASES if c.startswith("part") for e, d in rows[c]["default"] if not d]
    summary("bench_mesh_pairs: a part of a mesh against the whole, default, largest error", f"{max(parts):.3g} deg",
            f"moments alone {max(e for c in CASES if c.startswith('part') for e, _ in rows[c]['moments']):.3g} deg",
            "-", "<= 0.2 deg (issue 20's crops)", met(max(parts) <= 0.2))
    names = list(shapes)
    unit = {k: (lambda m: m.copy().apply_translation(-m.centroid).apply_scale(1 / np.linalg.norm(m.extents)))(v)
            for k, v in shapes.items()}
    for i, x in enumerate(names):
        for y in names[i + 1:]:
            res = invpose.align(unit[x], unit[y])
            print(f"different shapes {x} / {y}: finish {res.refine.get('method')}, degenerate {res.degenerate}, "
                  f"warnings: {'; '.join(w[:70] for w in res.warnings)}")


if __name__ == "__main__":
    main()
