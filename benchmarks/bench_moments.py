"""Geometric moments: timings against anchors, measured in one run, printed as ratios.

    python benchmarks/bench_moments.py [--size 256] [--repeat 5]

Anchors and targets:
- a 256^3 float32 volume, order 3 and order 10, against one ``np.sum(vol)`` pass and against
  ``skimage.measure.moments(vol, order)``: order 3 <= 1.3x np.sum and never slower than scikit-image;
  order 10 <= 3x np.sum;
- exact moments (order 3) of a ~1.3 M-triangle mesh (icosphere, 8 subdivisions) against trimesh's
  ``mass_properties``: target <= 0.3 s.

Volume figures are the median of ``--repeat`` runs (>= 5) in one process, run in turns with their
anchors; "ours" is what users call, ``invpose.geometric_moments(ndarray, order)``, its value checks
included (they ride on the moment pass). Mesh figures are the best of ``--repeat`` runs.
"""

from __future__ import annotations

import argparse
import time
from typing import Any, Callable

import numpy as np


def best(fn: Callable[[], Any], repeat: int) -> float:
    t = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        t = min(t, time.perf_counter() - t0)
    return t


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
    print(f"volume {size}^3 float32 ({vol.nbytes / 2**20:.0f} MiB), median of {repeat} runs in turns; "
          f"ours = invpose.geometric_moments(ndarray, order), value checks included (they ride on the "
          f"moment pass; a separate min+max pass, as Volume(ndarray) does, takes {t_eager * 1e3:.1f} ms)")
    print("| order | np.sum ms | ours ms | ours / np.sum | target | skimage ms | ours / skimage |")
    print("|---|---|---|---|---|---|---|")
    for order, target in ((3, 1.3), (10, 3.0)):
        with np.errstate(over="ignore", invalid="ignore"):  # scikit-image overflows float32 at order 10
            t = median_race(
                {
                    "sum": lambda: np.sum(vol),
                    "ours": lambda: invpose.geometric_moments(vol, order),
                    "skimage": lambda: skimage.measure.moments(vol, order),
                },
                repeat,
            )
        ref = invpose.geometric_moments(vol.astype(np.float64), order)
        err = rel_error(invpose.geometric_moments(vol, order), ref)
        r = t["ours"] / t["sum"]
        print(f"| {order} | {t['sum'] * 1e3:.1f} | {t['ours'] * 1e3:.1f} | {r:.2f}x ({flag(r <= target)}) | "
              f"<= {target}x | {t['skimage'] * 1e3:.1f} | {t['ours'] / t['skimage']:.2f}x | "
              f"float32 vs float64 input: rel. error {err:.1e}")
    t_exact = median_race({"exact": lambda: invpose.geometric_moments(vol, 3, exact=True),
                           "sum": lambda: np.sum(vol)}, repeat)
    print(f"exact=True, order 3: {t_exact['exact'] / t_exact['sum']:.2f}x np.sum")


def bench_mesh(subdivisions: int, repeat: int) -> None:
    import trimesh

    from invpose.density import as_density
    from invpose.moments.geometric import central_moments, geometric_moments

    mesh = trimesh.creation.icosphere(subdivisions=subdivisions)
    mesh = trimesh.Trimesh(mesh.vertices * [1.0, 0.8, 0.6] + [0.3, -0.2, 0.1], mesh.faces, process=False)
    d = as_density(mesh, mode="solid")
    t_ours = best(lambda: geometric_moments(d, 3), repeat)

    def trimesh_mass() -> None:
        mesh._cache.clear()
        mesh.mass_properties  # noqa: B018

    t_tm = best(trimesh_mass, max(1, repeat // 2))
    mp = mesh.mass_properties
    C = central_moments(d, 2)
    cov = np.array([[C[2, 0, 0], C[1, 1, 0], C[1, 0, 1]], [C[1, 1, 0], C[0, 2, 0], C[0, 1, 1]],
                    [C[1, 0, 1], C[0, 1, 1], C[0, 0, 2]]])
    inertia_err = np.abs(np.trace(cov) * np.eye(3) - cov - mp["inertia"]).max() / np.abs(mp["inertia"]).max()
    t_s = best(lambda: geometric_moments(d, 3, mode="surface"), repeat)
    t_10 = best(lambda: geometric_moments(d, 10), 1)
    print(f"mesh {len(mesh.faces)} faces, solid, order 3: ours {t_ours:.3f} s (target <= 0.3 s: "
          f"{flag(t_ours <= 0.3)}), trimesh mass_properties {t_tm:.3f} s = {t_tm / t_ours:.1f}x ours; "
          f"inertia rel. difference {inertia_err:.1e}")
    print(f"  surface order 3: {t_s:.3f} s; solid order 10: {t_10:.3f} s")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--subdivisions", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    bench_volume(args.size, args.repeat)
    bench_mesh(args.subdivisions, args.repeat)


if __name__ == "__main__":
    main()
