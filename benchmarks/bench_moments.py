"""Geometric moments and order-20 invariants: timings against peers, measured in one run, printed as ratios.

    python benchmarks/bench_moments.py [--size 256] [--repeat 5] [--no-zmpy]

Anchors and targets:
- a 256^3 float32 volume, order 3 and order 10, against one ``np.sum(vol)`` pass and against
  ``skimage.measure.moments(vol, order)``: order 3 <= 1.3x np.sum and never slower than scikit-image;
  order 10 <= 3x np.sum;
- exact solid moments of a 35k-face mesh against trimesh's ``mass_properties`` (the inertia compared),
  and of a ~1.3 M-triangle mesh (icosphere, 8 subdivisions; target <= 0.3 s at order 3);
- 2-D image moments (``image_moments``, order 3) of a 2048^2 float32 image against ``cv2.moments``;
- ``invpose.invariants(obj, order=20)`` of the 35k-face mesh and of a 100^3 volume against ZMPY3D's
  3-D Zernike descriptor of order 20 on the same voxel grid (the mesh voxelized at 100^3), with a
  rotation check: the relative change of each descriptor when the object is rotated.

Every figure is the median of ``--repeat`` runs (>= 5; >= 9 for the volume races, whose 10-ms figures
vary by +-20% from run to run on the shared machine) in one process, each case run in turns with
its anchors (a busy machine slows all alike); "ours" is what users call (``invpose.geometric_moments``
on the ndarray or mesh, value checks included: they ride on the moment pass). With numba installed
(extra ``[fast]``) the compiled kernels run; ``INVPOSE_NO_NUMBA=1`` times the pure-numpy path.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from _summary import met, summary


def rel_error(a: np.ndarray, b: np.ndarray) -> float:
    """Largest error per degree, relative to the largest moment of that degree."""
    p, q, r = np.indices(a.shape)
    deg = p + q + r
    return max(
        np.abs(a[deg == n] - b[deg == n]).max() / np.abs(b[deg == n]).max() for n in range(a.shape[0])
    )


def flag(ok: bool) -> str:
    return "meets target" if ok else "MISSES target"


def median_race(fns: dict[str, Callable[[], Any]], repeat: int) -> dict[str, float]:
    """Median time of each function over ``repeat`` runs, run in turns (a busy machine slows all alike)."""
    t: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeat):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            t[k].append(time.perf_counter() - t0)
    return {k: float(np.median(v)) for k, v in t.items()}


def bench_volume(size: int, repeat: int) -> None:
    """What users call: ``invpose.geometric_moments(ndarray, order)``, its value checks included."""
    import skimage.measure

    import invpose
    from invpose.density import Volume

    rng = np.random.default_rng(0)
    vol = rng.random((size,) * 3, dtype=np.float32)
    t_eager = median_race({"checks": lambda: Volume(vol)}, repeat)["checks"]
    print(f"volume {size}^3 float32 ({vol.nbytes / 2**20:.0f} MiB), median of {repeat} runs in turns, ours "
          f"with np.sum and, separately, ours with scikit-image; "
          f"ours = invpose.geometric_moments(ndarray, order), value checks included (they ride on the "
          f"moment pass; a separate min+max pass, as Volume(ndarray) does, takes {t_eager * 1e3:.1f} ms)")
    print("| order | np.sum ms | ours ms | ours / np.sum | target | skimage ms | ours / skimage |")
    print("|---|---|---|---|---|---|---|")
    for order, target in ((3, 1.3), (10, 3.0)):
        invpose.geometric_moments(vol, order)  # compiles the kernel (numba) once: not timed
        # two pairwise races (ours with np.sum, ours with scikit-image). In one three-way race our call
        # measured 1.5-1.7x np.sum where the pairwise race gives 0.95-0.97x: scikit-image's BLAS calls
        # leave OpenBLAS threads busy-waiting on the second core while our two kernel threads run (with
        # OPENBLAS_NUM_THREADS=1 ours is 11 ms in both races). The skimage column keeps that interference.
        t = median_race({"sum": lambda: np.sum(vol), "ours": lambda o=order: invpose.geometric_moments(vol, o)},
                        repeat)
        with np.errstate(over="ignore", invalid="ignore"):  # scikit-image overflows float32 at order 10
            t_sk = median_race({"ours": lambda o=order: invpose.geometric_moments(vol, o),
                                "skimage": lambda o=order: skimage.measure.moments(vol, o)}, repeat)
        t["skimage"], t["ours_sk"] = t_sk["skimage"], t_sk["ours"]
        ref = invpose.geometric_moments(vol.astype(np.float64), order)
        err = rel_error(invpose.geometric_moments(vol, order), ref)
        r = t["ours"] / t["sum"]
        print(f"| {order} | {t['sum'] * 1e3:.1f} | {t['ours'] * 1e3:.1f} | {r:.2f}x ({flag(r <= target)}) | "
              f"<= {target}x | {t['skimage'] * 1e3:.1f} | {t['ours_sk'] / t['skimage']:.2f}x | "
              f"float32 vs float64 input: rel. error {err:.1e}")
        summary(f"geometric_moments(v, order={order}), {size}^3 float32 ndarray", f"{t['ours'] * 1e3:.1f} ms",
                f"np.sum {t['sum'] * 1e3:.1f} ms", f"{r:.2f}x", f"<= {target}x np.sum", met(r <= target))
        summary(f"geometric_moments(v, order={order}) in the race with scikit-image", f"{t['ours_sk'] * 1e3:.1f} ms",
                f"skimage {t['skimage'] * 1e3:.1f} ms",
                f"{t['ours_sk'] / t['skimage']:.2f}x", "never slower than skimage" if order == 3 else "-",
                met(t["ours_sk"] <= t["skimage"]) if order == 3 else "-")
    t_exact = median_race({"exact": lambda: invpose.geometric_moments(vol, 3, exact=True),
                           "sum": lambda: np.sum(vol)}, repeat)
    print(f"exact=True, order 3: {t_exact['exact'] / t_exact['sum']:.2f}x np.sum")


def bumpy_mesh(faces: int = 35000):
    """A watertight, asymmetric star-shaped solid with about ``faces`` triangles (a deformed UV sphere)."""
    import trimesh

    k = int(round(np.sqrt(faces / 4.0))) + 1  # a UV sphere of k x k sections has about 4 k^2 faces
    s = trimesh.creation.uv_sphere(count=[k, k])
    u = s.vertices / np.linalg.norm(s.vertices, axis=1)[:, None]
    dirs = np.array([[1.0, 0.2, 0.1], [-0.3, 1.0, 0.4], [0.2, -0.5, -1.0]])
    dirs /= np.linalg.norm(dirs, axis=1)[:, None]
    r = 1.0 + (np.array([0.5, 0.3, 0.2]) * np.exp((u @ dirs.T - 1.0) / 0.3)).sum(axis=1)
    return trimesh.Trimesh(u * r[:, None] + [0.3, -0.2, 0.1], s.faces, process=False)


def _inertia_error(mesh, M: np.ndarray) -> float:
    """Largest difference of our inertia tensor (from the order-2 central moments) from trimesh's."""
    C = M
    cov = np.array([[C[2, 0, 0], C[1, 1, 0], C[1, 0, 1]], [C[1, 1, 0], C[0, 2, 0], C[0, 1, 1]],
                    [C[1, 0, 1], C[0, 1, 1], C[0, 0, 2]]])
    ref = np.asarray(mesh.mass_properties["inertia"])
    return float(np.abs(np.trace(cov) * np.eye(3) - cov - ref).max() / np.abs(ref).max())


def bench_mesh(subdivisions: int, repeat: int) -> None:
    """Solid moments of a 35k-face and a ~1.3M-face mesh vs trimesh's mass properties."""
    import trimesh

    from invpose.density import as_density
    from invpose.moments.geometric import central_moments, geometric_moments

    big = trimesh.creation.icosphere(subdivisions=subdivisions)
    big = trimesh.Trimesh(big.vertices * [1.0, 0.8, 0.6] + [0.3, -0.2, 0.1], big.faces, process=False)
    print(f"\nmesh moments (solid, exact), median of {repeat} runs in turns, each on the mesh as loaded "
          "(trimesh's cache cleared: ours includes the watertight test); trimesh = mesh.mass_properties "
          "(volume, centre, inertia: order <= 2)")
    print("| mesh | faces | ours order 2 ms | ours order 3 ms | ours order 3, trimesh cache warm ms | trimesh ms | "
          "trimesh / ours (order 2) | inertia rel. difference |")
    print("|---|---|---|---|---|---|---|---|")
    for name, mesh in (("bumpy sphere", bumpy_mesh()), (f"icosphere({subdivisions})", big)):
        def fresh(fn, m=mesh):  # each call on a mesh as loaded: trimesh's cache (watertight test, ...) cleared
            def run() -> None:
                m._cache.clear()
                fn(m)
            return run

        geometric_moments(mesh, 3, mode="solid")  # compiles the kernel once (not timed)
        t = median_race({"o2": fresh(lambda m: geometric_moments(m, 2, mode="solid")),
                         "o3": fresh(lambda m: geometric_moments(m, 3, mode="solid")),
                         "o3 warm": lambda m=mesh: geometric_moments(m, 3, mode="solid"),
                         "trimesh": fresh(lambda m: m.mass_properties)}, repeat)
        err = _inertia_error(mesh, central_moments(as_density(mesh, mode="solid"), 2))
        print(f"| {name} | {len(mesh.faces)} | {t['o2'] * 1e3:.1f} | {t['o3'] * 1e3:.1f} | {t['o3 warm'] * 1e3:.1f} | "
              f"{t['trimesh'] * 1e3:.1f} | {t['trimesh'] / t['o2']:.1f}x | {err:.1e} |")
        summary(f"geometric_moments(mesh, 2) as loaded, {name}, {len(mesh.faces)} faces", f"{t['o2'] * 1e3:.1f} ms",
                f"trimesh mass_properties {t['trimesh'] * 1e3:.1f} ms", f"{t['o2'] / t['trimesh']:.2f}x", "-",
                f"inertia rel. difference {err:.1e}")
        if mesh is big:
            print(f"order 3 of {len(big.faces)} faces: {t['o3']:.3f} s as loaded, {t['o3 warm']:.3f} s with trimesh's "
                  f"cache warm (target <= 0.3 s: {flag(t['o3'] <= 0.3)}; the watertight test is trimesh's)")


def bench_image(size: int, repeat: int) -> None:
    """2-D image moments (order 3) vs OpenCV's ``cv2.moments``."""
    import cv2

    from invpose.moments.geometric import image_moments

    img = (np.random.default_rng(1).random((size, size)) * 255).astype(np.float32)
    image_moments(img, 3)
    t = median_race({"ours": lambda: image_moments(img, 3), "cv2": lambda: cv2.moments(img),
                     "sum": lambda: np.sum(img)}, repeat)
    M, c = image_moments(img, 3), cv2.moments(img)
    keys = [(p, q) for p in range(4) for q in range(4 - p)]
    err = max(abs(M[p, q] - c[f"m{p}{q}"]) / abs(c[f"m{p}{q}"]) for p, q in keys)
    print(f"\nimage moments, {size}^2 float32, order 3, median of {repeat} runs in turns: ours (image_moments) "
          f"{t['ours'] * 1e3:.1f} ms, cv2.moments {t['cv2'] * 1e3:.1f} ms, ours / cv2 {t['ours'] / t['cv2']:.2f}x "
          f"(np.sum {t['sum'] * 1e3:.1f} ms); largest relative difference of the 10 moments {err:.1e}")
    summary(f"image_moments(img, 3), {size}^2 float32", f"{t['ours'] * 1e3:.1f} ms",
            f"cv2.moments {t['cv2'] * 1e3:.1f} ms", f"{t['ours'] / t['cv2']:.2f}x", "-",
            f"max rel. difference {err:.1e}")


def _rel_change(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.linalg.norm(a - b) / np.linalg.norm(a))


def bench_invariants(repeat: int, zmpy: bool) -> None:
    """Order-20 invariants (ours) vs ZMPY3D's order-20 3-D Zernike descriptor on the same voxel grid."""
    from scipy.spatial.transform import Rotation

    import invpose
    from invpose import datasets

    mesh = bumpy_mesh()
    R = Rotation.from_rotvec([0.3, -0.5, 0.8]).as_matrix()
    moved = mesh.copy()
    moved.apply_transform(np.block([[R, np.zeros((3, 1))], [np.zeros((1, 3)), np.ones((1, 1))]]))
    shape = (100,) * 3
    vol = np.asarray(datasets.sample_volume("asymmetric", shape, dtype=np.float32).data)
    c = datasets.volume_center(shape)
    vol_r = np.asarray(datasets.rotoreflected_volume(datasets.sample_blobs("asymmetric", shape), R, c - R @ c, shape,
                                                     dtype=np.float32).data)
    grid, grid_r = voxel_grid(mesh, 100), voxel_grid(moved, 100)
    opts = {"reflection_invariant": False}
    invpose.invariants(mesh, order=20, **opts)  # compiles the kernels and fills the tables once (not timed)
    fns = {"mesh": lambda: invpose.invariants(mesh, order=20, **opts),
           "volume": lambda: invpose.invariants(vol, order=20, **opts)}
    zm = None
    if zmpy:
        try:
            from bench_retrieval import Zernike

            zm = Zernike(20)
        except (ImportError, OSError) as exc:  # ZMPY3D missing: our columns only
            print(f"(ZMPY3D unavailable: {exc})")
    if zm is not None:
        zm.descriptor(grid)
        fns["zm mesh grid"] = lambda: zm.descriptor(grid)
        fns["zm volume"] = lambda: zm.descriptor(vol.astype(np.float64))
    t = median_race(fns, repeat)
    ch = {"mesh": _rel_change(invpose.invariants(mesh, order=20, **opts), invpose.invariants(moved, order=20, **opts)),
          "volume": _rel_change(invpose.invariants(vol, order=20, **opts), invpose.invariants(vol_r, order=20, **opts))}
    print(f"\norder-20 invariants, median of {repeat} runs in turns; ours = invpose.invariants(obj, order=20) "
          f"(1768 numbers); ZMPY3D = its 3DZD (121 norms) of order 20 on the same voxel grid (the mesh voxelized "
          "at 100^3); rotation check = |d(R x) - d(x)| / |d(x)| for the rotation R = rotvec(0.3, -0.5, 0.8)")
    print("| object | ours s | ZMPY3D s (100^3 grid) | ours / ZMPY3D | ours rotation check | ZMPY3D rotation check |")
    print("|---|---|---|---|---|---|")
    for name, key, g, g_r in ((f"mesh, {len(mesh.faces)} faces", "mesh", grid, grid_r),
                              ("volume 100^3 float32", "volume", vol, vol_r)):
        if zm is None:
            print(f"| {name} | {t[key]:.2f} | - | - | {ch[key]:.1e} | - |")
            continue
        tz = t["zm mesh grid" if key == "mesh" else "zm volume"]
        dz = _rel_change(zm.descriptor(np.asarray(g, float))[0], zm.descriptor(np.asarray(g_r, float))[0])
        print(f"| {name} | {t[key]:.2f} | {tz:.2f} | {t[key] / tz:.2f}x | {ch[key]:.1e} | {dz:.1e} |")
        summary(f"invariants(order=20), {name}", f"{t[key]:.2f} s", f"ZMPY3D order 20 (100^3 grid) {tz:.2f} s",
                f"{t[key] / tz:.2f}x", "-", f"rotation check ours {ch[key]:.1e}, ZMPY3D {dz:.1e}")
    print("(ours on the mesh is exact (polyhedral integrals, no grid); the volume rotation is a resampling, "
          "so both columns there include the interpolation error)")


def voxel_grid(mesh, n: int) -> np.ndarray:
    """A solid voxelization of ``mesh`` in an n^3 grid (float64), the mesh's bounding box fitted with a border."""
    pitch = float(np.max(mesh.extents)) / (n - 6)
    mat = mesh.voxelized(pitch).fill().matrix.astype(np.float64)
    grid = np.zeros((n, n, n))
    o = [(n - s) // 2 for s in mat.shape]
    grid[o[0]:o[0] + mat.shape[0], o[1]:o[1] + mat.shape[1], o[2]:o[2] + mat.shape[2]] = mat
    return grid


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--subdivisions", type=int, default=8)
    ap.add_argument("--image", type=int, default=2048)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-zmpy", action="store_true", help="skip the ZMPY3D columns")
    args = ap.parse_args()
    repeat = max(5, args.repeat)
    bench_volume(args.size, max(repeat, 9))  # 10-ms figures: medians of more runs (they vary +-20% run to run)
    bench_image(args.image, repeat)
    bench_mesh(args.subdivisions, repeat)
    bench_invariants(repeat, not args.no_zmpy)


if __name__ == "__main__":
    main()
