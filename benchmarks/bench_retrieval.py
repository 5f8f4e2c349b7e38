"""Benchmark of shape retrieval under re-sampling: P@1 and mAP of ``invpose search``'s
distances beside ZMPY3D's 3D Zernike descriptor (order 20) on the same queries.

Shapes: the shared meshes (``/work/shared/data/meshes``, or ``--meshes``) plus generated ones (random
convex hulls, bumpy spheres, a cone, a torus). Queries, each rotoreflected, scaled (0.3..3x) and moved:
1% vertex noise (of the rms radius), one loop subdivision (re-mesh), quadric decimation to a third of
the faces, 3000 area-uniform surface points (equal weights) -- against a surface index -- and a 64^3
solid voxelization written as NIfTI with the voxel size in its affine (read as a scanner volume) --
against a solid index of the watertight shapes.

Run: ``python benchmarks/bench_retrieval.py [--order 6] [--seed 1] [--no-zmpy]`` (a few minutes); it
also prints the per-order sampling noise of the norms that :data:`invpose.retrieval.search.SAMPLING_NOISE` was
set from (order 12, seed 1, generated shapes only), and the default's misses.
"""

from __future__ import annotations

import argparse
import os
import pickle
import tempfile
import time
from pathlib import Path

import nibabel as nib
import numpy as np
import trimesh

from invpose.objects3d.invariants import invariants_from_moments
from invpose.objects3d._moments_of import object_moments
from invpose.rotations import random_rotoreflection
from invpose.retrieval.search import Index, Metric, distances_to

GENERATED = ("hull", "bumpy", "cone", "torus")
KINDS = ("noise", "remesh", "decimated", "points", "voxels")
MESH_DIR = Path(os.environ.get("INVPOSE_MESHES", "/work/shared/data/meshes"))


# ------------------------------------------------------------------------------------------ shapes


def generated_shapes(rng: np.random.Generator) -> dict[str, trimesh.Trimesh]:
    """Ten watertight shapes, finely meshed: 4 random convex hulls, 4 bumpy spheres, a cone, a torus."""
    out = {}
    for i in range(4):
        pts = rng.normal(size=(40, 3)) * rng.uniform(0.5, 1.5, size=3)
        out[f"hull{i}"] = trimesh.convex.convex_hull(pts)
    for i in range(4):
        s = trimesh.creation.icosphere(subdivisions=4)
        d = s.vertices
        bump = sum(rng.uniform(0.1, 0.3) * np.exp(-8 * np.sum((d - c) ** 2, axis=1))
                   for c in trimesh.sample.sample_surface_sphere(4, seed=int(rng.integers(1 << 30))))
        out[f"bumpy{i}"] = trimesh.Trimesh(d * (1 + bump)[:, None] * rng.uniform(0.7, 1.3, size=3), s.faces)
    out["cone"] = trimesh.creation.cone(radius=1.0, height=2.5, sections=48)
    out["torus"] = trimesh.creation.torus(major_radius=2.0, minor_radius=0.6)
    return {k: _fine(m) for k, m in out.items()}


def _fine(m: trimesh.Trimesh, parts: int = 25) -> trimesh.Trimesh:
    """The same surface with edges under 1/25 of its size (re-meshing then re-samples it, not reshapes it)."""
    v, f = trimesh.remesh.subdivide_to_size(m.vertices, m.faces, max_edge=float(np.max(m.extents)) / parts)
    return trimesh.Trimesh(v, f)


def shapes(mesh_dir: Path, rng: np.random.Generator) -> dict[str, trimesh.Trimesh]:
    found = {p.stem: trimesh.load(p, force="mesh") for p in sorted(mesh_dir.iterdir())
             if p.suffix.lower() in (".stl", ".ply", ".obj")} if mesh_dir.is_dir() else {}
    return found | generated_shapes(rng)


def _similarity(rng: np.random.Generator) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = random_rotoreflection(rng) * rng.uniform(0.3, 3.0)
    T[:3, 3] = rng.uniform(-50, 50, size=3)
    return T


def perturbed(mesh: trimesh.Trimesh, kind: str, rng: np.random.Generator) -> trimesh.Trimesh | np.ndarray:
    """One query of ``kind`` (not yet moved); points as an (N, 3) array."""
    m = mesh.copy()
    if kind == "noise":
        r = np.sqrt(np.mean(np.sum((m.vertices - m.vertices.mean(0)) ** 2, axis=1)))
        return trimesh.Trimesh(m.vertices + rng.normal(scale=0.01 * r, size=m.vertices.shape), m.faces, process=False)
    if kind == "remesh":
        try:
            v, f = trimesh.remesh.subdivide_loop(m.vertices, m.faces, iterations=1)
        except (ValueError, AssertionError):  # non-manifold edges: loop subdivision of each part that allows it
            parts = []
            for c in m.split(only_watertight=False):
                try:
                    parts.append(trimesh.Trimesh(*trimesh.remesh.subdivide_loop(c.vertices, c.faces, iterations=1)))
                except (ValueError, AssertionError):
                    parts.append(c.subdivide())  # midpoint split: the same surface
            return trimesh.util.concatenate(parts)
        return trimesh.Trimesh(v, f, process=False)
    if kind == "decimated":
        return m.simplify_quadric_decimation(face_count=max(4, len(m.faces) // 3))
    if kind == "points":
        pts, _ = trimesh.sample.sample_surface(m, 3000, seed=int(rng.integers(1 << 30)))
        return np.asarray(pts)
    raise ValueError(kind)


def voxelized(mesh: trimesh.Trimesh, T: np.ndarray, path: Path, n: int = 64) -> np.ndarray:
    """A 64^3 solid voxelization of the moved mesh written to ``path`` (NIfTI, voxel size in the affine)."""
    m = mesh.copy()
    m.apply_transform(T)
    pitch = float(np.max(m.extents)) / (n - 6)
    vox = m.voxelized(pitch).fill()
    mat = vox.matrix.astype(np.float32)
    grid = np.zeros((n, n, n), np.float32)
    o = [(n - s) // 2 for s in mat.shape]
    grid[o[0]:o[0] + mat.shape[0], o[1]:o[1] + mat.shape[1], o[2]:o[2] + mat.shape[2]] = mat
    aff = vox.transform.copy()
    aff[:3, 3] -= aff[:3, :3] @ np.array(o, float)
    nib.save(nib.Nifti1Image(grid, aff), path)
    return grid


# ------------------------------------------------------------------------------------ our features


def measure(obj, order: int, mode: str) -> tuple[np.ndarray, np.ndarray, bool, float]:
    """Scale-invariant O(3) invariants and norms of a mesh, point array or file (as ``invpose batch``)."""
    t0 = time.perf_counter()
    moms = object_moments(obj, order=order, mode=mode if isinstance(obj, trimesh.Trimesh) else "auto")
    inv = invariants_from_moments(moms, order, reflection_invariant=True, scale_invariant=True)
    return inv.values, inv.norms, inv.degenerate, time.perf_counter() - t0


# ---------------------------------------------------------------------------------------- ZMPY3D


class Zernike:
    """ZMPY3D's 3DZD (the 121-norm descriptor) of a density grid, order 20, mass-normalized, the object
    scaled into the unit ball by its largest radius (its default radius, 1.8x the mean, leaves elongated
    shapes partly outside, where the high orders blow up)."""

    def __init__(self, order: int = 20) -> None:
        import ZMPY3D as z

        self.z, self.order = z, order
        root = Path(z.__file__).parent / "cache_data"
        with open(root / f"LogG_CLMCache_MaxOrder{order:02d}.pkl", "rb") as f:
            c = pickle.load(f)
        self.cache = (c["GCache_complex"], c["GCache_pqr_linear"], c["GCache_complex_index"], c["CLMCache3D"])
        self.param = z.get_global_parameter()

    def descriptor(self, grid: np.ndarray) -> tuple[np.ndarray, float]:
        t0 = time.perf_counter()
        z = self.z
        v = np.pad(grid / grid.sum(), 4)  # its moment routine needs an empty border
        dims = v.shape
        xyz = {k: np.arange(d + 1) for k, d in zip(("X_sample", "Y_sample", "Z_sample"), dims)}
        mass, center, _ = z.calculate_bbox_moment(v, 1, xyz)
        _, rmax = z.calculate_molecular_radius(v, center, mass, self.param["default_radius_multiplier"])
        sph = z.get_bbox_moment_xyz_sample(center, rmax, dims)  # the object inside the unit ball (Novotni-Klein)
        _, _, mom = z.calculate_bbox_moment(v, self.order, sph)
        scaled, _ = z.calculate_bbox_moment_2_zm(self.order, *self.cache, mom)
        d = np.asarray(z.get_3dzd_121_descriptor(scaled), float)
        return np.nan_to_num(d), time.perf_counter() - t0


def splat(points: np.ndarray, n: int = 64) -> np.ndarray:
    """Points binned into an n^3 grid fitted to their bounding box (a surface density)."""
    lo, hi = points.min(0), points.max(0)
    pitch = float(np.max(hi - lo)) / (n - 1) * 1.0001
    idx = np.floor((points - lo) / pitch).astype(int)
    g = np.zeros((n, n, n))
    np.add.at(g, tuple(idx.T), 1.0)
    return g


def surface_points(obj, rng: np.random.Generator, count: int = 30000) -> np.ndarray:
    if isinstance(obj, np.ndarray):
        return obj
    pts, _ = trimesh.sample.sample_surface(obj, count, seed=int(rng.integers(1 << 30)))
    return np.asarray(pts)


# -------------------------------------------------------------------------------------- scoring


def rank_scores(D: np.ndarray, truth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """P@1 hits and average precision (one relevant item: 1/rank) per query row of D (Q, F)."""
    order = np.argsort(D, axis=1, kind="stable")
    rank = np.argmax(order == truth[:, None], axis=1) + 1
    return rank == 1, 1.0 / rank


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--order", type=int, default=6)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--meshes", type=Path, default=MESH_DIR)
    ap.add_argument("--no-zmpy", action="store_true")
    ap.add_argument("--cache", type=Path, default=None, help="pickle the measured features here")
    ap.add_argument("--rescore", type=Path, default=None, help="score the features of a --cache file again")
    args = ap.parse_args()
    if args.rescore:
        with open(args.rescore, "rb") as f:
            c = pickle.load(f)
        report(c["names"], c["solid"], c["order"], c, bool(c["t_zm"]))
        return
    rng = np.random.default_rng(args.seed)
    objs = shapes(args.meshes, rng)
    names = list(objs)
    solid = [n for n in names if objs[n].is_watertight]
    zm = None if args.no_zmpy else Zernike(20)
    feats: dict = {"index": {}, "solid": {}, "queries": [], "t_ours": [], "t_zm": []}
    with tempfile.TemporaryDirectory() as tmp:
        for n in names:
            feats["index"][n] = measure(objs[n], args.order, "surface")
            feats["t_ours"].append(feats["index"][n][3])
            if zm:
                feats["index"][n] += zm.descriptor(splat(surface_points(objs[n], rng)))
                feats["t_zm"].append(feats["index"][n][5])
        for n in solid:
            feats["solid"][n] = measure(objs[n], args.order, "solid")
            if zm:
                g = voxelized(objs[n], np.eye(4), Path(tmp) / "ref.nii.gz")
                feats["solid"][n] += zm.descriptor(g)
        for n in names:
            for kind in KINDS:
                if kind == "voxels" and n not in solid:
                    continue
                T = _similarity(rng)
                if kind == "voxels":
                    f = Path(tmp) / f"{n}.nii.gz"
                    g = voxelized(objs[n], T, f)
                    ours = measure(str(f), args.order, "auto")
                    theirs = zm.descriptor(g) if zm else ()
                else:
                    q = perturbed(objs[n], kind, rng)
                    if isinstance(q, np.ndarray):
                        q = q @ T[:3, :3].T + T[:3, 3]
                    else:
                        q.apply_transform(T)
                    ours = measure(q, args.order, "surface")
                    theirs = zm.descriptor(splat(surface_points(q, rng))) if zm else ()
                feats["queries"].append((n, kind, ours + theirs))
    if args.cache:
        with open(args.cache, "wb") as f:
            pickle.dump({"names": names, "solid": solid, "order": args.order, **feats}, f)
    report(names, solid, args.order, feats, zm is not None)


def _index_of(table: dict, order: int, mode: str) -> Index:
    files = tuple(table)
    vals = np.array([table[n][0] for n in files])
    norms = np.array([table[n][1] for n in files])
    return Index(files, vals, norms, np.array([table[n][2] for n in files]), order, mode)


def noise_table(feats: dict, order: int) -> np.ndarray:
    """Median |change| of the scale-invariant norms per order n under the perturbations, over the
    generated shapes only (the shared meshes are not used to set the defaults)."""
    from invpose.objects3d.invariants import block_layout

    keys = block_layout(order)[0]
    ns = np.array([n if (n, l) != (2, 0) else 0 for n, l in keys])  # (2, 0) is 1 for every object
    diffs = [np.abs(f[1] - (feats["solid"] if k == "voxels" else feats["index"])[n][1])
             for n, k, f in feats["queries"] if n.startswith(GENERATED)]
    D = np.array(diffs)
    return np.array([np.median(D[:, ns == n]) for n in range(2, order + 1)])


def report(names: list[str], solid: list[str], order: int, feats: dict, with_zm: bool) -> None:
    surf_idx, solid_idx = _index_of(feats["index"], order, "surface"), _index_of(feats["solid"], order, "solid")
    methods = {"invpose old distance (complete, plain)": Metric("euclidean"),
               "invpose classical norms, plain": Metric("norms"),
               "invpose robust, complete invariants": Metric(terms="complete"),
               "invpose robust, both": Metric(terms="both"),
               "invpose robust, orders <= 6": Metric(orders=tuple(range(2, 7))),
               "**invpose robust (default: norms)**": Metric()}
    rows = {}
    for label, opts in methods.items():
        res = {k: ([], []) for k in KINDS}
        for n, kind, f in feats["queries"]:
            idx = solid_idx if kind == "voxels" else surf_idx
            d = distances_to(f[0], f[1], bool(f[2]), idx, opts)
            hit, ap = rank_scores(d[None], np.array([idx.files.index(n)]))
            res[kind][0].append(hit[0])
            res[kind][1].append(ap[0])
        rows[label] = res
    if with_zm:
        res = {k: ([], []) for k in KINDS}
        for n, kind, f in feats["queries"]:
            table = feats["solid"] if kind == "voxels" else feats["index"]
            files = list(table)
            D = np.array([[np.linalg.norm(table[m][4] - f[4]) for m in files]])
            hit, ap = rank_scores(D, np.array([files.index(n)]))
            res[kind][0].append(hit[0])
            res[kind][1].append(ap[0])
        rows["ZMPY3D 3DZD order 20"] = res
    print(f"{len(names)} shapes ({len(solid)} watertight for the solid index), order {order}; "
          f"P@1 (hits/queries) and mAP per perturbation\n")
    print("| method | " + " | ".join(KINDS) + " | all P@1 | all mAP |")
    print("|---|" + "---|" * (len(KINDS) + 2))
    for label, res in rows.items():
        cells = [f"{sum(res[k][0])}/{len(res[k][0])} ({np.mean(res[k][1]):.2f})" for k in KINDS]
        hits = np.concatenate([res[k][0] for k in KINDS])
        aps = np.concatenate([res[k][1] for k in KINDS])
        print(f"| {label} | " + " | ".join(cells) + f" | {hits.mean():.3f} | {aps.mean():.3f} |")
    t = np.array(feats["t_ours"])
    line = f"\ntime per shape (surface index): invpose order {order} median {1e3 * np.median(t):.1f} ms"
    if with_zm:
        line += f", ZMPY3D order 20 median {1e3 * np.median(feats['t_zm']):.0f} ms (64^3 grid + border)"
    print(line)
    print("\nsampling noise of the norms per order n = 2.. (generated shapes, median |change|):")
    print(", ".join(f"{v:.2g}" for v in noise_table(feats, order)))
    default = Metric()
    misses = []
    for n, kind, f in feats["queries"]:
        idx = solid_idx if kind == "voxels" else surf_idx
        d = distances_to(f[0], f[1], bool(f[2]), idx, default)
        if idx.files[int(np.argmin(d))] != n:
            misses.append(f"{kind} {n} -> {idx.files[int(np.argmin(d))]}")
    print("misses of the default:", "; ".join(misses) or "none")


if __name__ == "__main__":
    main()
