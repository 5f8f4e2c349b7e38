"""Benchmark of invpose.align : speed against reading the volumes, accuracy against
principal axes with third-order sign fixing and SimpleITK's CenteredVersorTransformInitializer.

Run: ``python benchmarks/bench_align.py [--size 256] [--trials 6] [--only-speed]``; first the two
speed rows (point sets against two ``pose()`` calls, 192^3 volumes against two order-4
moment passes). Prints one table per part;
every ratio is measured in this one run.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import nibabel as nib
import numpy as np
from _summary import met, summary

import invpose
from invpose import datasets
from invpose.io import load
from invpose.rotations import angle_between, random_rotoreflection


def _best(fn, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def _in_turns(fns, repeat: int) -> list[float]:
    """Median time of each function, the functions timed in turns (one call of each per round), so that
    a change of machine load hits them alike."""
    times: list[list[float]] = [[] for _ in fns]
    for _ in range(repeat):
        for t, fn in zip(times, fns):
            t0 = time.perf_counter()
            fn()
            t.append(time.perf_counter() - t0)
    return [float(np.median(t)) for t in times]


def speed_rows(n_points: int = 400, size: int = 192, repeat: int = 9) -> None:
    """The two speed rows: public calls on plain arrays, validation included, medians of calls timed in
    turns with their anchor."""
    rng = np.random.default_rng(0)
    X, _ = datasets.sample_points("asymmetric", n_points, seed=0)
    R = random_rotoreflection(rng, False)
    Y = X @ R.T + 1.0
    invpose.align(X, Y)  # warm caches (imports, lru tables)
    t_pose, t_pts = _in_turns([lambda: (invpose.pose(X), invpose.pose(Y)), lambda: invpose.align(X, Y)], repeat)
    shape = (size,) * 3
    va = np.asarray(datasets.sample_volume("asymmetric", shape, dtype=np.float32).data)
    c = datasets.volume_center(shape)
    vb = np.asarray(datasets.rotoreflected_volume(datasets.sample_blobs("asymmetric", shape), R, c - R @ c, shape,
                                                  dtype=np.float32).data)
    invpose.align(va, vb)  # first call of the volume path (compiled kernels load from the disk cache)
    t_mom, t_vol = _in_turns([lambda: (invpose.geometric_moments(va, order=4), invpose.geometric_moments(vb, order=4)),
                              lambda: invpose.align(va, vb)], repeat)
    print(f"\n## speed rows (median of {repeat} runs each, timed in turns with the anchor, one process)")
    print(f"align(X, Y), {n_points}-point sets: {1e3 * t_pts:.2f} ms; two pose() {1e3 * t_pose:.2f} ms; "
          f"ratio {t_pts / t_pose:.2f}x (goal <= 3x)")
    print(f"align(a, b), two {size}^3 float32 arrays: {1e3 * t_vol:.1f} ms; two order-4 geometric_moments "
          f"{1e3 * t_mom:.1f} ms; ratio {t_vol / t_mom:.2f}x (goal <= 1.5x)")
    summary(f"align(X, Y), {n_points}-point sets", f"{1e3 * t_pts:.2f} ms", f"two pose() {1e3 * t_pose:.2f} ms",
            f"{t_pts / t_pose:.2f}x", "<= 3x", met(t_pts / t_pose <= 3.0))
    summary(f"align(a, b), two {size}^3 float32 arrays", f"{1e3 * t_vol:.1f} ms",
            f"two order-4 geometric_moments {1e3 * t_mom:.1f} ms", f"{t_vol / t_mom:.2f}x", "<= 1.5x",
            met(t_vol / t_mom <= 1.5))


def speed(size: int) -> None:
    shape = (size,) * 3
    rng = np.random.default_rng(0)
    va = datasets.sample_volume("asymmetric", shape, dtype=np.float32)
    c = datasets.volume_center(shape)
    R = random_rotoreflection(rng, False)
    blobs = datasets.sample_blobs("asymmetric", shape)
    vb = datasets.rotoreflected_volume(blobs, R, c - R @ c, shape, dtype=np.float32)
    with tempfile.TemporaryDirectory() as d:
        paths = [Path(d) / "a.nii", Path(d) / "b.nii"]
        for p, v in zip(paths, (va, vb)):
            nib.save(nib.Nifti1Image(np.asarray(v.data), v.affine), p)

        def read_both() -> None:
            for p in paths:
                np.asarray(nib.load(p).dataobj).sum()  # touch every voxel once

        t_read = _best(read_both)
        a, b = load(paths[0]), load(paths[1])
        t_align = _best(lambda: invpose.align(a, b))
        t_load_align = _best(lambda: invpose.align(load(paths[0]), load(paths[1])))
        err = angle_between(R, invpose.align(a, b).rotation)
    print(f"\n## align of two {size}^3 float32 NIfTI volumes (target: align <= 3x reading both)")
    print(f"read both once (nibabel, uncompressed .nii, every voxel touched): {t_read:.3f} s")
    print(
        f"invpose.align on the loaded volumes:                              {t_align:.3f} s"
        f"  ratio {t_align / t_read:.2f}x"
    )
    print(
        f"load + align:                                                     {t_load_align:.3f} s"
        f"  ratio {t_load_align / t_read:.2f}x"
    )
    print(f"rotation error {err:.4f} deg")


def _sitk_rotation(va, vb) -> np.ndarray:
    import SimpleITK as sitk

    def img(v):
        im = sitk.GetImageFromArray(np.ascontiguousarray(np.asarray(v.data, dtype=np.float32).transpose(2, 1, 0)))
        im.SetSpacing([float(s) for s in np.diag(v.affine)[:3]])
        im.SetOrigin([float(o) for o in v.affine[:3, 3]])
        return im

    tx = sitk.CenteredVersorTransformInitializer(img(va), img(vb), sitk.VersorRigid3DTransform(), True)
    tx = sitk.VersorRigid3DTransform(tx)
    return np.array(tx.GetMatrix()).reshape(3, 3)  # maps fixed (a) points to moving (b) points


def accuracy(trials: int, size: int) -> None:
    try:
        import SimpleITK  # noqa: F401

        have_sitk = True
    except ImportError:
        have_sitk = False
    rng = np.random.default_rng(1)
    rows = []
    shape = (size,) * 3
    for kind in ("asymmetric", "isotropic"):
        va = datasets.sample_volume(kind, shape)
        c = datasets.volume_center(shape)
        for order, label in ((1, "trilinear"), (3, "cubic")):
            errs = {"invpose": [], "principal+signs": [], "canterakis only": [], "sitk": []}
            for _ in range(trials):
                R = random_rotoreflection(rng, False)  # proper: SimpleITK cannot reflect
                vb = datasets.rotoreflected_volume(va, R, c - R @ c, order=order)
                errs["invpose"].append(angle_between(R, invpose.align(va, vb).rotation))
                pa = invpose.align(va, vb, method="principal", refine=False)
                errs["principal+signs"].append(angle_between(R, pa.rotation) if not pa.degenerate else np.nan)
                ca = invpose.align(va, vb, method="canterakis", refine=False)
                errs["canterakis only"].append(angle_between(R, ca.rotation))
                if have_sitk:
                    errs["sitk"].append(angle_between(R, _sitk_rotation(va, vb)))
            rows.append((f"{kind} {size}^3 {label}", errs))
    mesh = datasets.sample_mesh("isotropic")
    errs = {"invpose": [], "principal+signs": [], "canterakis only": [], "sitk": []}
    for _ in range(trials):
        R = random_rotoreflection(rng, False)
        T = np.eye(4)
        T[:3, :3] = R
        mb = mesh.copy()
        mb.apply_transform(T)
        errs["invpose"].append(angle_between(R, invpose.align(mesh, mb).rotation))
        pa = invpose.align(mesh, mb, method="principal", refine=False)
        errs["principal+signs"].append(angle_between(R, pa.rotation) if not pa.degenerate else np.nan)
        ca = invpose.align(mesh, mb, method="canterakis", refine=False)
        errs["canterakis only"].append(angle_between(R, ca.rotation))
    rows.append(("isotropic mesh (exact)", errs))
    print(f"\n## accuracy: median (max) rotation error in degrees over {trials} random rotations; nan = degenerate")
    print(f"{'data':32s} " + " ".join(f"{k:>22s}" for k in errs))
    for name, e in rows:
        cells = []
        for k in errs:
            v = np.array(e[k], dtype=float)
            if v.size == 0:
                cells.append(f"{'-':>22s}")
                continue
            worst = np.nanmax(v) if np.isfinite(v).any() else np.nan
            cells.append(f"{np.median(v):>12.2e} ({worst:.1e})")
        print(f"{name:32s} " + " ".join(cells))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--acc-size", type=int, default=64)
    ap.add_argument("--trials", type=int, default=6)
    ap.add_argument(
        "--only-speed", action="store_true", help="print only the two speed rows (align vs pose(), vs moment passes)"
    )
    args = ap.parse_args()
    speed_rows()
    if args.only_speed:
        return
    speed(args.size)
    accuracy(args.trials, args.acc_size)


if __name__ == "__main__":
    main()
